//! The follow track's direction where the drone is: from its place forward,
//! at least as far ahead as it is off the trail (docs/method.md, "Follow the
//! road").

use escapefield_onboard::gme::GmeEstimate;
use escapefield_onboard::planner::{attraction, AttractionGains, Gates, RelativeState};
use escapefield_onboard::trail::Trail;
use escapefield_onboard::types::{FollowConfig, VehicleState};
use glam::DVec3;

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
