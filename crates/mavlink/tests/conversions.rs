//! The NED/ENU, FRD/FLU, yaw, attitude and geodetic conversions, with
//! numbers a reader can check by hand.

use std::f64::consts::{FRAC_PI_2, PI};

use escapefield_mavlink::frames::*;
use escapefield_mavlink::geodetic::{LatLonAlt, LocalOrigin, EARTH_RADIUS_M};
use glam::DVec3;

const TOL: f64 = 1e-9;

#[test]
fn ned_and_enu_swap_the_horizontal_axes_and_flip_z() {
    // 1 m north, 2 m east, 3 m down is 2 m east, 1 m north, 3 m below.
    assert_eq!(ned_to_enu([1.0, 2.0, 3.0]), DVec3::new(2.0, 1.0, -3.0));
    assert_eq!(enu_to_ned(DVec3::new(2.0, 1.0, -3.0)), [1.0, 2.0, 3.0]);
    // A climb at 3 m/s is vz = -3 in NED.
    assert_eq!(enu_to_ned(DVec3::new(0.0, 0.0, 3.0))[2], -3.0);
    // FRD forward-right-down is FLU forward-left-up with y and z negated.
    assert_eq!(frd_to_flu([1.0, 2.0, 3.0]), DVec3::new(1.0, -2.0, -3.0));
    assert_eq!(flu_to_frd(DVec3::new(1.0, -2.0, -3.0)), [1.0, 2.0, 3.0]);
}

#[test]
fn yaw_from_north_clockwise_becomes_yaw_from_east_counter_clockwise() {
    let cases = [
        (0.0, FRAC_PI_2),     // facing north
        (FRAC_PI_2, 0.0),     // facing east
        (PI, -FRAC_PI_2),     // facing south
        (-FRAC_PI_2, PI),     // facing west
        (PI / 4.0, PI / 4.0), // north-east is 45 deg in both
    ];
    for (ned, enu) in cases {
        assert!(
            (yaw_ned_to_enu(ned) - enu).abs() < TOL,
            "NED {ned} -> {}",
            yaw_ned_to_enu(ned)
        );
        assert!((wrap_pi(yaw_enu_to_ned(enu) - ned)).abs() < TOL);
    }
    for k in -50..=50 {
        let a = 0.13 * f64::from(k);
        let w = wrap_pi(a);
        assert!(w > -PI && w <= PI);
        assert!((w.sin() - a.sin()).abs() < TOL && (w.cos() - a.cos()).abs() < TOL);
        assert!((wrap_pi(yaw_enu_to_ned(yaw_ned_to_enu(a))) - wrap_pi(a)).abs() < 1e-9);
    }
    assert_eq!(wrap_pi(f64::NAN), 0.0);
}

#[test]
fn attitude_maps_body_axes_where_the_angles_say() {
    // Yaw 90 deg (NED, facing east), level: the nose (FLU x) points east, the left side north.
    let q = world_from_body(0.0, 0.0, FRAC_PI_2);
    assert!((q * DVec3::X - DVec3::X).length() < TOL);
    assert!((q * DVec3::Y - DVec3::Y).length() < TOL);
    assert!((q * DVec3::Z - DVec3::Z).length() < TOL);
    // Yaw 0 (facing north): the nose points north, the left side west.
    let q = world_from_body(0.0, 0.0, 0.0);
    assert!((q * DVec3::X - DVec3::Y).length() < TOL);
    assert!((q * DVec3::Y + DVec3::X).length() < TOL);
    // Pitch up 10 deg: the nose rises; roll right 10 deg: the left side rises.
    let up = 10f64.to_radians();
    assert!(((world_from_body(0.0, up, 0.0) * DVec3::X).z - up.sin()).abs() < TOL);
    assert!(((world_from_body(up, 0.0, 0.0) * DVec3::Y).z - up.sin()).abs() < TOL);
    // Euler angles survive the round trip.
    for (r, p, y) in [
        (0.1, -0.2, 2.0),
        (-0.5, 0.4, -3.0),
        (0.0, 1.2, 0.7),
        (0.3, 0.0, -0.1),
    ] {
        let (r2, p2, y2) = euler_ned_frd(world_from_body(r, p, y));
        assert!((r2 - r).abs() < 1e-9 && (p2 - p).abs() < 1e-9 && (wrap_pi(y2 - y)).abs() < 1e-9);
    }
    // The NED quaternion of a yaw of 90 deg (NED) is a rotation about down by 90 deg.
    let [w, x, y, z] = quat_ned_frd(world_from_body(0.0, 0.0, FRAC_PI_2));
    let h = FRAC_PI_2 / 2.0;
    assert!((w.abs() - h.cos()).abs() < 1e-9 && x.abs() < 1e-9 && y.abs() < 1e-9);
    assert!((z * w.signum() - h.sin()).abs() < 1e-9);
}

#[test]
fn geodetic_projection_is_px4s_and_round_trips() {
    let o = LocalOrigin::new(LatLonAlt {
        lat_deg: 47.397742,
        lon_deg: 8.545594,
        alt_m: 488.0,
    });
    // A thousandth of a degree north is R * pi / 180 / 1000 = 111.19 m north.
    let north = o.to_local(LatLonAlt {
        lat_deg: 47.398742,
        lon_deg: 8.545594,
        alt_m: 500.0,
    });
    let m_per_mdeg = EARTH_RADIUS_M * PI / 180.0 / 1000.0;
    assert!((north.y - m_per_mdeg).abs() < 1e-3, "{north:?}");
    assert!(north.x.abs() < 1e-9);
    assert!(
        (north.z - 12.0).abs() < 1e-9,
        "z is the altitude above the origin's"
    );
    // A thousandth of a degree east is 111.19 m * cos(47.4 deg) = 75.29 m east.
    let east = o.to_local(LatLonAlt {
        lat_deg: 47.397742,
        lon_deg: 8.546594,
        alt_m: 488.0,
    });
    assert!(
        (east.x - m_per_mdeg * 47.397742f64.to_radians().cos()).abs() < 1e-3,
        "{east:?}"
    );
    assert!(east.y.abs() < 0.01, "{east:?}");
    for p in [
        DVec3::new(800.0, 0.0, 10.0),
        DVec3::new(-350.0, 1200.0, -3.0),
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(12.5, -7.25, 120.0),
    ] {
        let back = o.to_local(o.to_geodetic(p));
        assert!((back - p).length() < 1e-6, "{p:?} -> {back:?}");
    }
    // Integer forms: degE7 and mm, rounded.
    let g = o.to_geodetic(DVec3::new(0.0, 0.0, 0.0));
    assert_eq!(g.lat_lon_e7(), (473_977_420, 85_455_940));
    assert_eq!(g.alt_mm(), 488_000);
    let back = LatLonAlt::from_int(473_977_420, 85_455_940, 488_000);
    assert!((back.lat_deg - 47.397742).abs() < 1e-9 && (back.alt_m - 488.0).abs() < 1e-9);
    // The integer round trip loses at most a centimetre.
    let p = DVec3::new(123.456, -78.9, 10.0);
    let g = o.to_geodetic(p);
    let (lat, lon) = g.lat_lon_e7();
    let q = o.to_local(LatLonAlt::from_int(lat, lon, g.alt_mm()));
    assert!((q - p).length() < 0.012, "{q:?}");
    assert!(!LatLonAlt {
        lat_deg: 91.0,
        lon_deg: 0.0,
        alt_m: 0.0
    }
    .is_valid());
}
