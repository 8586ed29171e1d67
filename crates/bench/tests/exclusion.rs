//! Scenes out of reach of any planner are told apart from the others.

use escapefield_bench::exclusion::optimum_lag;
use escapefield_scenario::parse_str;
use glam::DVec3;

fn scenario(speed_mps: f64) -> escapefield_scenario::Scenario {
    let text = format!(
        "name = \"lag\"\nduration_s = 60.0\n[gme]\npath = [[0.0, 0.0], [1200.0, 0.0]]\nspeed_mps = {speed_mps}\n"
    );
    parse_str(&text, "lag.toml").unwrap()
}

#[test]
fn a_straight_optimum_keeps_up_with_the_follow_point() {
    let sc = scenario(20.0);
    let path = [DVec3::new(0.0, 0.0, 10.0), DVec3::new(1200.0, 0.0, 10.0)];
    let lag = optimum_lag(&sc, &path);
    // 25 m/s against 20 m/s, no acceleration limit: never behind after the check
    // starts, but for the model's resolution (track samples 0.1 s apart: 2 m)
    assert!(lag.max_lag_m <= 2.0 + 1e-6, "{}", lag.max_lag_m);
    assert!(!lag.excluded);
}

#[test]
fn an_optimum_that_must_climb_100_m_falls_behind_and_is_set_apart() {
    // Over a 110 m tall wall at x = 100: climbing 100 m at 3 m/s takes 33 s, in which a
    // 20 m/s GME drives 667 m: the model drone falls hundreds of metres behind.
    let sc = scenario(20.0);
    let path = [
        DVec3::new(0.0, 0.0, 10.0),
        DVec3::new(100.0, 0.0, 110.0),
        DVec3::new(110.0, 0.0, 110.0),
        DVec3::new(210.0, 0.0, 10.0),
        DVec3::new(1200.0, 0.0, 10.0),
    ];
    let lag = optimum_lag(&sc, &path);
    assert!(lag.excluded && lag.max_lag_m > 300.0, "{}", lag.max_lag_m);
    // At 2 m/s the GME is slow enough: not set apart.
    let lag = optimum_lag(&scenario(2.0), &path);
    assert!(!lag.excluded, "{}", lag.max_lag_m);
}
