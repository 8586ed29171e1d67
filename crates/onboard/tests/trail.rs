//! The follow track's direction where the drone is: from its place forward,
//! at least as far ahead as it is off the trail (docs/method.md, "Follow the
//! road").

use escapefield_onboard::gme::GmeEstimate;
use escapefield_onboard::planner::{attraction, AttractionGains, Gates, RelativeState};
use escapefield_onboard::trail::Trail;
use escapefield_onboard::types::{FollowConfig, VehicleState};
use glam::DVec3;

mod noise_support;
use noise_support::Noise;

/// A GME that drove 30 m east along y = 0 and then `south_m` south along x = 30,
/// its follow points laid every 0.5 m, with a rounded corner of `radius_m`
/// (0: square) as a GME estimate smooths it.
fn east_then_south(south_m: f64, radius_m: f64) -> Trail {
    let mut t = Trail::new();
    let mut k = 0.0;
    while k <= 30.0 - radius_m {
        t.push(DVec3::new(k, 0.0, 10.0));
        k += 0.5;
    }
    if radius_m > 0.0 {
        // A quarter circle about (30 - r, -r) from (30 - r, 0) to (30, -r).
        for i in 1..=20 {
            let a = std::f64::consts::FRAC_PI_2 * (1.0 - i as f64 / 20.0);
            t.push(DVec3::new(
                30.0 - radius_m + radius_m * a.cos(),
                -radius_m + radius_m * a.sin(),
                10.0,
            ));
        }
    }
    let mut y = radius_m;
    while y <= south_m {
        t.push(DVec3::new(30.0, -y, 10.0));
        y += 0.5;
    }
    t
}

fn drone_at(x: f64, y: f64, vel_mps: DVec3) -> VehicleState {
    VehicleState {
        t_s: 0.0,
        pos_m: DVec3::new(x, y, 10.0),
        vel_mps,
        yaw_rad: 0.0,
    }
}

/// The GME 20 m down the new road, driving south at 8 m/s.
fn gme_south() -> GmeEstimate {
    GmeEstimate {
        t_s: 0.0,
        valid: true,
        pos_m: DVec3::new(30.0, -20.0, 0.0),
        vel_mps: DVec3::new(0.0, -8.0, 0.0),
        heading_rad: -std::f64::consts::FRAC_PI_2,
        age_s: 0.0,
        stale: false,
    }
}

#[test]
fn a_drone_past_a_square_corner_is_pulled_down_the_new_road_not_on_past_the_corner() {
    // Side-stepped left before the GME turned right, the drone is 3 m past the
    // corner and 4 m left of the old road, still moving east.
    let mut trail = east_then_south(20.0, 0.0);
    let drone = drone_at(33.0, 4.0, DVec3::new(6.0, 0.0, 0.0));
    // First placed on the old road, then where it is now.
    trail.locate(DVec3::new(25.0, 0.0, 10.0), 8.0).unwrap();
    let place = trail.locate(drone.pos_m, 8.0).unwrap();
    assert!((place.point_m.x - 30.0).abs() < 1e-6 && place.point_m.y.abs() < 1e-6);
    // The road's direction there is the new road's (south), not the corner's
    // chord from behind it (south-east, away from the new road for this drone).
    assert!(
        place.dir.y < -0.999 && place.dir.x.abs() < 0.03,
        "{:?}",
        place.dir
    );
    let rel = RelativeState::on_track(&gme_south(), &drone, &FollowConfig::default(), &place);
    let f = attraction(&rel, &AttractionGains::default(), Gates::NONE);
    // The pull goes back west toward the new road and south along it.
    assert!(f.x < 0.0 && f.y < -10.0, "{f:?}");
}

#[test]
fn a_drone_far_off_a_rounded_corner_heads_down_the_new_road() {
    // The GME estimate rounds the corner (radius 3 m); the drone overshot it
    // and is 14 m off, north-east of the corner.
    let mut trail = east_then_south(30.0, 3.0);
    trail.locate(DVec3::new(25.0, 0.0, 10.0), 5.0).unwrap();
    let drone = drone_at(36.0, 11.0, DVec3::new(3.0, -1.0, 0.0));
    let place = trail.locate(drone.pos_m, 5.0).unwrap();
    assert!(place.off_track_m > 10.0, "{place:?}");
    // Looking at least as far ahead as it is off the trail, the direction is
    // the new road's, give or take the corner: within 15 deg of south.
    assert!(place.dir.y < -(15f64.to_radians().cos()), "{:?}", place.dir);
    let rel = RelativeState::on_track(&gme_south(), &drone, &FollowConfig::default(), &place);
    let f = attraction(&rel, &AttractionGains::default(), Gates::NONE);
    // Not pushed on east (away from the road, into what faces its end).
    assert!(f.x < 0.0, "{f:?}");
}

#[test]
fn on_a_straight_road_the_direction_does_not_depend_on_how_far_off_the_drone_is() {
    let mut trail = Trail::new();
    for k in 0..=100 {
        trail.push(DVec3::new(k as f64, 0.0, 10.0));
    }
    for off_m in [0.0, 3.0, 12.0, 25.0] {
        let mut t = trail.clone();
        let place = t.locate(DVec3::new(40.0, off_m, 10.0), 6.0).unwrap();
        assert!(
            (place.dir.x - 1.0).abs() < 1e-12 && place.dir.y.abs() < 1e-12,
            "{off_m}: {:?}",
            place.dir
        );
    }
}

/// The RMS error of the trail's direction at the drone, degrees, over 60 s
/// of a GME driving east at 5 m/s along y = 0, reported every 0.3 s with
/// 0.5 m of noise on each coordinate, 30 % of the reports lost and each
/// arriving 0.1 s late (the benchmark's `degraded` reports), the drone 2 m
/// behind its follow point; and the trail's length over the GME's travel.
/// `from_fixes`: the trail laid as `trail_from_fixes` lays it, else from
/// the estimate extrapolated to each 20 Hz cycle.
fn direction_error_under_noisy_reports(from_fixes: bool) -> (f64, f64) {
    use escapefield_onboard::gme::{GmeEstimator, GmeEstimatorConfig, GmeReport};
    let speed_mps = 5.0;
    let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
    let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    let mut trail = Trail::new();
    let mut pending: Vec<GmeReport> = Vec::new();
    let (mut next_fix_s, mut sum_sq_deg, mut n) = (0.0, 0.0, 0usize);
    for k in 0..1200 {
        let t_s = 0.05 * k as f64;
        while next_fix_s <= t_s + 1e-9 {
            if noise.uniform() >= 0.3 {
                pending.push(GmeReport {
                    t_s: next_fix_s,
                    pos_m: DVec3::new(
                        speed_mps * next_fix_s + 0.5 * noise.normal(),
                        0.5 * noise.normal(),
                        0.0,
                    ),
                });
            }
            next_fix_s += 0.3;
        }
        for r in pending.iter().filter(|r| r.t_s + 0.1 <= t_s + 1e-9) {
            est.push(*r);
        }
        pending.retain(|r| r.t_s + 0.1 > t_s + 1e-9);
        let e = est.estimate(t_s);
        if !e.valid {
            continue;
        }
        let up = DVec3::new(0.0, 0.0, 10.0);
        let heading = glam::DVec2::from_angle(e.heading_rad);
        if from_fixes {
            let fix_m = e.pos_m - e.vel_mps * e.age_s;
            trail.push_fix(t_s - e.age_s, fix_m + up, e.vel_mps);
        } else {
            trail.push(e.pos_m + up);
        }
        let drone = DVec3::new(speed_mps * t_s - 2.0, 0.0, 10.0);
        // The supervisor's look ahead at 5 m/s: 1 s plus v^2 / (2 a_max).
        let look_m = speed_mps + speed_mps * speed_mps / 10.0;
        let place = if from_fixes {
            trail.locate_toward(drone, look_m, heading)
        } else {
            trail.locate(drone, look_m)
        };
        if let (Some(p), true) = (place, t_s > 5.0) {
            sum_sq_deg += p.dir.y.atan2(p.dir.x).to_degrees().powi(2);
            n += 1;
        }
    }
    let end_s = trail
        .locate(DVec3::new(speed_mps * 60.0, 0.0, 10.0), 3.0)
        .map_or(f64::NAN, |p| p.end_s_m);
    ((sum_sq_deg / n as f64).sqrt(), end_s / (speed_mps * 60.0))
}

#[test]
fn under_noisy_reports_a_trail_laid_from_fixes_points_down_the_road() {
    let (fixes_deg, fixes_len) = direction_error_under_noisy_reports(true);
    let (extrapolated_deg, extrapolated_len) = direction_error_under_noisy_reports(false);
    // The filter's fixes give the road's direction within the filter's own
    // heading noise (6.0 deg RMS at 5 m/s here); the estimate extrapolated
    // between reports jumps back and aside at each one and swings the
    // direction three times as far (17.9 deg).
    assert!(fixes_deg < 8.0, "from fixes: {fixes_deg:.2} deg RMS");
    assert!(
        extrapolated_deg > 2.0 * fixes_deg,
        "extrapolated: {extrapolated_deg:.2} deg RMS, from fixes {fixes_deg:.2}"
    );
    // A trail laid from fixes does not fold back on itself: its length is the
    // road's (1.000); the extrapolated one zig-zags (1.088).
    assert!(fixes_len < 1.02, "from fixes: {fixes_len:.3} of the road");
    assert!(
        extrapolated_len > fixes_len + 0.04,
        "extrapolated: {extrapolated_len:.3} of the road"
    );
}
