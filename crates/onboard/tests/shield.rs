//! The braking guarantee (`pilot::Shield`) on hand-made point sets: it lets
//! through what can stop, limits what cannot, keeps a canyon's speed, bounds
//! the speed by the sensor's range, backs away when nothing is safe, dodges a
//! mover across its path (on one side, held), and is off when disabled.

use escapefield_onboard::perception::{ObstacleShape, SurfacePoint, TrackedObstacle};
use escapefield_onboard::pilot::{Shield, ShieldAction, ShieldConfig};
use escapefield_onboard::types::VehicleLimits;
use glam::DVec3;

const DT_S: f64 = 0.05;

/// A vertical wall of points from (x0, y0) to (x1, y1), z 0 to 20, every 0.5 m.
fn wall(id: u64, (x0, y0): (f64, f64), (x1, y1): (f64, f64)) -> TrackedObstacle {
    let (from, to) = (DVec3::new(x0, y0, 0.0), DVec3::new(x1, y1, 0.0));
    let steps = ((to - from).length() / 0.5).round() as usize;
    let mut pts = Vec::new();
    for i in 0..=steps {
        let at = from + (to - from) * (i as f64 / steps.max(1) as f64);
        for k in 0..=40 {
            pts.push(SurfacePoint {
                pos_m: at + DVec3::Z * (0.5 * k as f64),
                cut: false,
            });
        }
    }
    TrackedObstacle {
        id,
        t_s: 0.0,
        shape: ObstacleShape::Points(pts),
        vel_mps: DVec3::ZERO,
    }
}

/// A wall across the x axis at x = `x_m`, from y0 to y1.
fn wall_across(id: u64, x_m: f64, y0: f64, y1: f64) -> TrackedObstacle {
    wall(id, (x_m, y0), (x_m, y1))
}

/// A wall along the x axis at y = `y_m`, from x0 to x1.
fn wall_along(id: u64, y_m: f64, x0: f64, x1: f64) -> TrackedObstacle {
    wall(id, (x0, y_m), (x1, y_m))
}

/// The guarantee on, its other constants at their defaults.
fn on() -> ShieldConfig {
    ShieldConfig {
        enabled: true,
        ..ShieldConfig::default()
    }
}

fn shield() -> Shield {
    Shield::new(on())
}

fn at_10m() -> DVec3 {
    DVec3::new(0.0, 0.0, 10.0)
}

#[test]
fn open_space_at_10_mps_passes_the_setpoint_unchanged() {
    let mut s = shield();
    let v = DVec3::new(10.0, 0.0, 0.0);
    let (out, action) = s.apply(v, at_10m(), v, &[], &VehicleLimits::default(), DT_S);
    assert_eq!(action, ShieldAction::Passed);
    assert_eq!(out, v);
}

#[test]
fn a_wall_too_near_to_stop_for_at_full_speed_limits_the_speed_toward_it() {
    let mut s = shield();
    let v = DVec3::new(15.0, 0.0, 0.0);
    let wall = [wall_across(1, 21.5, -30.0, 30.0)];
    let (out, action) = s.apply(v, at_10m(), v, &wall, &VehicleLimits::default(), DT_S);
    assert_eq!(action, ShieldAction::Limited, "{out}");
    assert!(out.x < 15.0, "{out}");
    assert!(out.is_finite());
    // Far enough away it passes.
    let far = [wall_across(1, 35.0, -30.0, 30.0)];
    let (out, action) = s.apply(v, at_10m(), v, &far, &VehicleLimits::default(), DT_S);
    assert_eq!((out, action), (v, ShieldAction::Passed));
}

#[test]
fn a_street_canyon_4_m_each_side_keeps_its_speed() {
    let mut s = shield();
    let v = DVec3::new(15.0, 0.0, 0.0);
    let canyon = [
        wall_along(1, 4.0, -20.0, 60.0),
        wall_along(2, -4.0, -20.0, 60.0),
    ];
    let (out, action) = s.apply(v, at_10m(), v, &canyon, &VehicleLimits::default(), DT_S);
    assert_eq!((out, action), (v, ShieldAction::Passed));
}

#[test]
fn in_the_open_the_speed_is_bounded_by_what_stops_within_the_sensor_range() {
    let cfg = on();
    let vmax = cfg.max_speed_in_range_mps(0.3, DT_S);
    assert!(vmax > 18.0 && vmax < 22.0, "{vmax}");
    let mut s = shield();
    let v = DVec3::new(24.0, 0.0, 0.0);
    let (out, action) = s.apply(v, at_10m(), v, &[], &VehicleLimits::default(), DT_S);
    assert_eq!(action, ShieldAction::Limited);
    assert!(out.length() < 24.0, "{out}");
    // Without a range (the oracle) nothing limits it.
    let mut s = Shield::new(ShieldConfig {
        sensor_range_m: f64::INFINITY,
        ..cfg
    });
    let (out, action) = s.apply(v, at_10m(), v, &[], &VehicleLimits::default(), DT_S);
    assert_eq!((out, action), (v, ShieldAction::Passed));
}

#[test]
fn too_fast_and_too_near_it_backs_away_from_the_wall() {
    let mut s = shield();
    let v = DVec3::new(15.0, 0.0, 0.0);
    let wall = [wall_across(1, 6.0, -30.0, 30.0)];
    let (out, action) = s.apply(v, at_10m(), v, &wall, &VehicleLimits::default(), DT_S);
    assert_eq!(action, ShieldAction::CannotStop);
    assert!(out.x < 0.0, "backs away: {out}");
}

#[test]
fn a_mover_closing_head_on_is_dodged_across_its_path() {
    let mut s = shield();
    let mut m = wall_across(7, 12.0, -0.5, 0.5);
    m.vel_mps = DVec3::new(-8.0, 0.0, 0.0);
    let v = DVec3::ZERO;
    let (out, action) = s.apply(v, at_10m(), v, &[m], &VehicleLimits::default(), DT_S);
    assert_ne!(action, ShieldAction::Passed);
    let across = out.y.abs();
    assert!(
        across >= 2.0 && across > out.x.abs(),
        "dodges sideways: {out}"
    );
}

/// A small mover on the drone's line, `(y0, y1)` across it, at `x_m`,
/// closing head-on at `speed_mps`.
fn head_on_mover(x_m: f64, (y0, y1): (f64, f64), speed_mps: f64) -> TrackedObstacle {
    let mut m = wall_across(9, x_m, y0, y1);
    m.vel_mps = DVec3::new(-speed_mps, 0.0, 0.0);
    m
}

#[test]
fn a_head_on_mover_too_near_to_stop_for_is_dodged_at_speed_on_one_side_held_from_step_to_step() {
    let mut s = shield();
    let limits = VehicleLimits::default();
    let v = DVec3::new(20.0, 0.0, 0.0);
    // Its centre a little to the left (+y): the dodge goes right (-y),
    // keeping the speed along the mover's line (the acceleration goes into
    // the dodge, not into braking).
    let (out, action) = s.apply(
        v,
        at_10m(),
        v,
        &[head_on_mover(25.0, (-0.2, 0.6), 8.0)],
        &limits,
        DT_S,
    );
    assert_eq!(action, ShieldAction::CannotStop);
    assert!(out.y < -7.0 && out.x > 15.0, "dodges right at speed: {out}");
    // The next step its centre is a little to the right: the side holds.
    let p = at_10m() + v * DT_S;
    let (out, _) = s.apply(
        v,
        p,
        v,
        &[head_on_mover(23.6, (-0.6, 0.2), 8.0)],
        &limits,
        DT_S,
    );
    assert!(out.y < -7.0, "the side holds: {out}");
    // Then its velocity estimate is gone for a scan: the dodge goes on.
    let p = p + v * DT_S;
    let (out, _) = s.apply(
        v,
        p,
        v,
        &[head_on_mover(22.2, (-0.6, 0.2), 0.0)],
        &limits,
        DT_S,
    );
    assert!(
        out.y < -7.0,
        "the dodge goes on through a still-looking step: {out}"
    );
    // A fresh guarantee facing the same still points backs away from them.
    let mut fresh = shield();
    let (out, _) = fresh.apply(
        v,
        p,
        v,
        &[head_on_mover(22.2, (-0.6, 0.2), 0.0)],
        &limits,
        DT_S,
    );
    assert!(out.x < 0.0 && out.y.abs() < 1.0, "backs away: {out}");
}

/// A wall across the x axis at `x_m`, 60 m wide, its points every 0.5 m
/// from the ground up to `top_m`; with `top_cut`, the scan's top ring ended
/// there (a cut point 1.5 m above each column: the wall may go on up).
fn low_wall(x_m: f64, top_m: f64, top_cut: bool) -> TrackedObstacle {
    let mut pts = Vec::new();
    for i in 0..=120 {
        let y = -30.0 + 0.5 * i as f64;
        let mut z = 0.0;
        while z <= top_m + 1e-9 {
            pts.push(SurfacePoint {
                pos_m: DVec3::new(x_m, y, z),
                cut: false,
            });
            z += 0.5;
        }
        if top_cut {
            pts.push(SurfacePoint {
                pos_m: DVec3::new(x_m, y, top_m + 1.5),
                cut: true,
            });
        }
    }
    TrackedObstacle {
        id: 3,
        t_s: 0.0,
        shape: ObstacleShape::Points(pts),
        vel_mps: DVec3::ZERO,
    }
}

#[test]
fn too_fast_to_stop_for_a_low_wall_it_brakes_keeping_the_planners_climb_only_where_the_top_is_seen()
{
    let limits = VehicleLimits::default();
    let v = DVec3::new(15.0, 0.0, 0.0);
    // The planner escapes over: slowing, climbing.
    let u = DVec3::new(15.0, 0.0, 1.0);
    let (out, action) =
        shield().apply(u, at_10m(), v, &[low_wall(12.0, 9.8, false)], &limits, DT_S);
    assert_eq!(action, ShieldAction::Limited);
    assert!(out.z >= 1.0 && out.x < 15.0, "brakes, climbing: {out}");
    // The same wall seen only up to the top ring: the climb is not kept.
    let (out, action) = shield().apply(u, at_10m(), v, &[low_wall(12.0, 9.8, true)], &limits, DT_S);
    assert_ne!(action, ShieldAction::Passed);
    assert!(
        out.z < 0.5,
        "no climb into what was not seen: {out} ({action:?})"
    );
}

#[test]
fn it_is_off_by_default() {
    assert!(!ShieldConfig::default().enabled);
}

#[test]
fn disabled_and_without_the_range_speed_it_passes_anything_finite() {
    let mut s = Shield::new(ShieldConfig {
        enabled: false,
        range_speed: false,
        ..ShieldConfig::default()
    });
    let v = DVec3::new(20.0, 0.0, 0.0);
    let wall = [wall_across(1, 5.0, -30.0, 30.0)];
    let (out, action) = s.apply(v, at_10m(), v, &wall, &VehicleLimits::default(), DT_S);
    assert_eq!((out, action), (v, ShieldAction::Passed));
}

#[test]
fn disabled_it_still_holds_the_setpoint_to_the_speed_it_can_stop_from_within_the_range() {
    let cfg = ShieldConfig::default();
    assert!(!cfg.enabled && cfg.range_speed);
    let lim = VehicleLimits::default();
    let vmax = cfg.max_speed_in_range_mps(lim.radius_m, DT_S);
    let mut s = Shield::new(cfg);
    let wanted = DVec3::new(24.0, 7.0, 1.5);
    // At the range speed already: held to it, its direction and climb kept.
    let vel = DVec3::new(vmax, 0.0, 0.0);
    let (out, action) = s.apply(wanted, at_10m(), vel, &[], &lim, DT_S);
    assert_eq!(action, ShieldAction::RangeSpeed);
    assert!((out.truncate().length() - vmax).abs() < 1e-9, "{out}");
    assert!(
        out.truncate()
            .normalize()
            .dot(wanted.truncate().normalize())
            > 1.0 - 1e-12
    );
    assert_eq!(out.z, wanted.z);
    // Faster than it: sent twice the excess below it.
    let (out, _) = s.apply(wanted, at_10m(), vel * 1.05, &[], &lim, DT_S);
    assert!((out.truncate().length() - 0.9 * vmax).abs() < 1e-9, "{out}");
    // Still accelerating from 10 m/s: the planner's 25 m/s go out as asked.
    let (out, action) = s.apply(
        wanted,
        at_10m(),
        DVec3::new(10.0, 0.0, 0.0),
        &[],
        &lim,
        DT_S,
    );
    assert_eq!((out, action), (wanted, ShieldAction::Passed));
    // The oracle has no range: nothing is held.
    let mut oracle = Shield::new(ShieldConfig {
        sensor_range_m: f64::INFINITY,
        ..cfg
    });
    let (out, action) = oracle.apply(wanted, at_10m(), vel, &[], &lim, DT_S);
    assert_eq!((out, action), (wanted, ShieldAction::Passed));
    // A huge setpoint is held like any other; a vehicle velocity that is not
    // finite counts as rest (the setpoint at most three times the range speed).
    let (out, _) = s.apply(DVec3::new(1e300, 0.0, 0.0), at_10m(), vel, &[], &lim, DT_S);
    assert!((out.length() - vmax).abs() < 1e-9, "{out}");
    let (out, _) = s.apply(
        wanted * 10.0,
        at_10m(),
        DVec3::splat(f64::NAN),
        &[],
        &lim,
        DT_S,
    );
    assert!(
        out.is_finite() && out.truncate().length() <= 3.0 * vmax + 1e-9,
        "{out}"
    );
}

#[test]
fn the_stop_model_runs_at_least_as_long_as_the_quadrotor_did_up_to_18_mps() {
    // Measured with `cargo run --release -p escapefield-vehicle --example
    // stopping_distance` (docs/method.md): speed, distance from the setpoint's drop.
    let measured = [
        (2.0, 1.19),
        (4.0, 2.56),
        (6.0, 4.08),
        (10.0, 8.13),
        (15.0, 17.01),
        (18.0, 25.10),
    ];
    let c = on();
    for (v, d) in measured {
        let model = v * (c.reaction_s + DT_S) + c.stop_distance_m(v);
        assert!(model >= d, "{v} m/s: model {model:.2} m < measured {d} m");
    }
}

#[test]
fn the_highest_speeds_the_guarantee_allows_with_the_40_m_lidar() {
    let tilt = on();
    let five = ShieldConfig {
        autopilot_accel_mps2: 5.0,
        ..tilt
    };
    let v_tilt = tilt.max_speed_in_range_mps(0.3, DT_S);
    let v_five = five.max_speed_in_range_mps(0.3, DT_S);
    println!("tilt-limited braking: {v_tilt:.1} m/s; at 5 m/s^2: {v_five:.1} m/s");
    assert!(v_five < v_tilt);
    assert!((20.0..21.0).contains(&v_tilt), "{v_tilt}");
    assert!((16.5..17.5).contains(&v_five), "{v_five}");
}

#[test]
fn a_vehicle_a_little_over_the_range_speed_is_slowed_to_it_not_sent_to_rest() {
    let cfg = on();
    let vmax = cfg.max_speed_in_range_mps(VehicleLimits::default().radius_m, DT_S);
    let mut s = shield();
    let vel = DVec3::new(vmax + 0.3, 0.0, 0.0);
    let wanted = DVec3::new(24.0, 0.0, 0.0);
    let (out, action) = s.apply(wanted, at_10m(), vel, &[], &VehicleLimits::default(), DT_S);
    assert_eq!(action, ShieldAction::Limited, "{out}");
    assert!(
        out.x > vmax - 0.5 && out.x <= vmax + 1e-9,
        "slowed to the range's speed {vmax}: {out}"
    );
}

#[test]
fn too_fast_to_stop_for_a_face_ahead_it_brakes_keeping_the_planners_side_step() {
    let mut s = shield();
    let vel = DVec3::new(20.0, 0.0, 0.0);
    // The planner side-steps to the right (-y) round a face 4 m wide 30 m
    // ahead: too near to stop for from 20 m/s.
    let wanted = DVec3::new(20.0, -3.0, 0.0);
    let face = [wall_across(1, 30.0, -2.0, 2.0)];
    let (out, action) = s.apply(
        wanted,
        at_10m(),
        vel,
        &face,
        &VehicleLimits::default(),
        DT_S,
    );
    assert_eq!(action, ShieldAction::Limited, "{out}");
    assert!(out.x < 1.0, "brakes: {out}");
    assert!(out.y <= -3.0, "keeps the side-step, faster: {out}");
    // The next step the side-step kept is offered again, whatever the
    // planner now asks (here: straight on).
    let vel = DVec3::new(19.6, -0.1, 0.0);
    let pos = at_10m() + DVec3::new(1.0, 0.0, 0.0);
    let (next, action) = s.apply(
        DVec3::new(20.0, 0.0, 0.0),
        pos,
        vel,
        &face,
        &VehicleLimits::default(),
        DT_S,
    );
    assert_eq!(action, ShieldAction::Limited, "{next}");
    assert!(next.y < 0.0, "goes on round the face: {next}");
}
