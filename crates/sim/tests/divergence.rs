//! A run whose state goes NaN or infinite stops there and says so (issue 12):
//! the scenario loader refuses such input, so these scenarios are built in code.

use escapefield_onboard::planner::PlannerKind;
use escapefield_scenario::{bounds, parse_str, Scenario};
use escapefield_sim::log::DivergedQuantity;
use escapefield_sim::{run, Simulation};
use escapefield_vehicle::VelocityCommand;
use glam::DVec3;

fn scene() -> Scenario {
    parse_str(
        "name = \"div\"\nduration_s = 10.0\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n",
        "div.toml",
    )
    .unwrap()
}

#[test]
fn a_wind_of_1e308_stops_the_run_as_diverged_not_completed() {
    let mut s = scene();
    s.wind.mean_mps = DVec3::new(1e308, 0.0, 0.0);
    let log = run(&s, PlannerKind::Escape).unwrap();
    let d = log.divergence.expect("no divergence recorded");
    assert!(log.collision.is_none());
    assert!(d.t_s <= 0.1, "diverged only at {} s", d.t_s);
    assert!(log.end_s < 1.0, "ran on to {} s", log.end_s);
    assert!(d.last_pos_m.is_finite());
    assert!(log.rows.iter().all(|r| r.pos_m.is_finite()));
}

#[test]
fn a_gust_std_of_1e308_stops_the_run_as_diverged() {
    let mut s = scene();
    s.wind.gust_std_mps = 1e308;
    let log = run(&s, PlannerKind::Escape).unwrap();
    assert!(log.divergence.is_some());
    assert!(log.end_s < 1.0, "ran on to {} s", log.end_s);
}

#[test]
fn a_nan_setpoint_does_not_diverge_the_vehicle() {
    let mut sim = Simulation::new(&scene());
    let nan = VelocityCommand {
        vel_mps: DVec3::new(f64::NAN, 0.0, f64::INFINITY),
        yaw_rad: Some(f64::NAN),
    };
    for _ in 0..1000 {
        sim.step(&nan);
    }
    assert!(sim.divergence().is_none());
    assert!(sim.truth().pos_m.is_finite());
}

#[test]
fn after_a_divergence_the_simulation_stops_stepping() {
    let mut s = scene();
    s.wind.mean_mps = DVec3::new(1e308, 0.0, 0.0);
    let mut sim = Simulation::new(&s);
    assert!(sim.step(&VelocityCommand::default()).is_none());
    let d = sim.divergence().expect("no divergence");
    assert_eq!(d.quantity, DivergedQuantity::Position);
    assert!(sim.stopped());
    let steps = sim.steps();
    sim.step(&VelocityCommand::default());
    assert_eq!(sim.steps(), steps, "stepped after the divergence");
}

#[test]
fn a_finite_run_records_no_divergence() {
    let log = run(&scene(), PlannerKind::Escape).unwrap();
    assert!(log.divergence.is_none());
    assert!((log.end_s - 10.0).abs() < 1e-9);
}

#[test]
fn the_beam_estimate_equals_the_lidar_layout() {
    let mut s = scene();
    for (az, el, fov, lo, hi) in [
        (1.0, 3.0, 360.0, -45.0, 45.0),
        (0.7, 0.4, 120.0, -10.0, 30.0),
        (0.1, 2.0, 360.0, -15.0, 15.0),
        (5.0, 0.5, 270.0, -90.0, 90.0),
    ] {
        s.sensor.azimuth_step_deg = az;
        s.sensor.elevation_step_deg = el;
        s.sensor.azimuth_fov_deg = fov;
        s.sensor.elevation_deg = [lo, hi];
        let layout = escapefield_sensor::BeamLayout::new(&s.sensor);
        assert_eq!(
            bounds::beams_per_scan(&s.sensor),
            layout.beam_count() as u64,
            "az {az} el {el} fov {fov}"
        );
    }
}
