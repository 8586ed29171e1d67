//! Tracking and velocity estimation from 10 Hz synthetic lidar scans.

#[path = "perception_util/scan.rs"]
mod scan;

use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::perception::{Perception, PerceptionConfig, TrackedObstacle};
use glam::DVec3;
use scan::{aligned_box, upright_cylinder, vehicle, Pattern};

const SCAN_PERIOD_S: f64 = 0.1;

/// Runs `steps` scans; `drone(t)` and `shapes(t)` give the scene at each.
/// Returns the obstacle list after every scan.
fn run(
    steps: usize,
    drone: impl Fn(f64) -> (DVec3, DVec3),
    shapes: impl Fn(f64) -> Vec<Geometry>,
) -> Vec<Vec<TrackedObstacle>> {
    let mut p = Perception::new(PerceptionConfig::default());
    let mut out = Vec::new();
    for k in 0..steps {
        let t = SCAN_PERIOD_S * k as f64;
        let (pos, vel) = drone(t);
        let s = scan::scan(&Pattern::DEFAULT, t, pos, &shapes(t));
        p.update_scan(&s, &vehicle(t, pos, vel));
        out.push(p.obstacles().to_vec());
    }
    out
}

/// The obstacle nearest to `p_m` in a list.
fn nearest_to(list: &[TrackedObstacle], p_m: DVec3) -> &TrackedObstacle {
    list.iter()
        .min_by(|a, b| a.distance(p_m).total_cmp(&b.distance(p_m)))
        .expect("an obstacle is seen")
}

fn pole() -> Geometry {
    upright_cylinder(DVec3::new(20.0, 5.0, 0.0), 0.5, 30.0)
}

#[test]
fn static_pole_from_a_hovering_drone_is_static() {
    let hist = run(
        20,
        |_| (DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO),
        |_| vec![pole()],
    );
    for list in &hist {
        assert_eq!(list.len(), 1);
        assert_eq!(list[0].vel_mps, DVec3::ZERO);
        assert_eq!(list[0].id, hist[0][0].id);
    }
}

#[test]
fn static_pole_stays_static_while_the_drone_flies_past_at_10_mps() {
    // From x = 0 to x = 40 past a pole 5 m to the side at x = 20.
    let hist = run(
        41,
        |t| (DVec3::new(10.0 * t, 0.0, 10.0), DVec3::new(10.0, 0.0, 0.0)),
        |_| vec![pole()],
    );
    let id = hist[0][0].id;
    for (k, list) in hist.iter().enumerate() {
        let o = nearest_to(list, DVec3::new(20.0, 5.0, 10.0));
        assert_eq!(o.id, id, "scan {k}: the same track");
        assert_eq!(o.vel_mps, DVec3::ZERO, "scan {k}: {:?}", o.vel_mps);
    }
}

#[test]
fn small_static_obstacles_stay_static_during_a_fly_by_at_10_mps() {
    // Small enough (box diagonal < 6 m) to be judged from their motion: a
    // 1 m cube at the drone's altitude 3 m to the side, and a 4 m post r 0.5.
    let cube = aligned_box(DVec3::new(20.0, 3.0, 10.0), DVec3::ONE);
    let post = upright_cylinder(DVec3::new(25.0, -4.0, 0.0), 0.5, 4.0);
    for shape in [cube, post] {
        let hist = run(
            41,
            |t| (DVec3::new(10.0 * t, 0.0, 10.0), DVec3::new(10.0, 0.0, 0.0)),
            |_| vec![shape],
        );
        for (k, list) in hist.iter().enumerate() {
            for o in list {
                assert_eq!(o.vel_mps, DVec3::ZERO, "scan {k}: {shape:?}");
            }
        }
    }
}

#[test]
fn big_cylinder_and_box_stay_static_during_a_fly_by() {
    // Experiment 1's cylinder (r 10, 1.5 m from the path) and box (passed 1.3 m
    // beside its right face), flown past at 20 m/s.
    let cyl = upright_cylinder(DVec3::new(60.0, 11.5, 0.0), 10.0, 15.0);
    let bx = aligned_box(DVec3::new(137.5, 3.0, 7.5), DVec3::new(25.0, 14.0, 15.0));
    let hist = run(
        91,
        |t| {
            (
                DVec3::new(20.0 + 20.0 * t, -5.3, 10.0),
                DVec3::new(20.0, 0.0, 0.0),
            )
        },
        |_| vec![cyl, bx],
    );
    let mut worst: f64 = 0.0;
    for (k, list) in hist.iter().enumerate() {
        for o in list {
            if o.vel_mps.length() > 0.0 {
                eprintln!(
                    "scan {k}: id {} moving {:?}, {:?}",
                    o.id,
                    o.vel_mps,
                    o.aabb()
                );
            }
            worst = worst.max(o.vel_mps.length());
        }
    }
    eprintln!("largest reported speed of a static obstacle: {worst} m/s");
    assert_eq!(worst, 0.0);
}

fn sphere_at(c: DVec3) -> Geometry {
    Geometry::Sphere {
        center_m: c,
        radius_m: 0.5,
    }
}

fn assert_velocity_after_1_s(
    hist: &[Vec<TrackedObstacle>],
    truth: DVec3,
    where_m: impl Fn(f64) -> DVec3,
) {
    // Scans at 0, 0.1, ..., 1.0 s: the eleventh is 1 s after the first.
    for (k, list) in hist.iter().enumerate().skip(10) {
        let t = SCAN_PERIOD_S * k as f64;
        let o = nearest_to(list, where_m(t));
        let err = (o.vel_mps - truth).length();
        assert!(
            err <= 0.1 * truth.length(),
            "t {t}: {:?} vs {truth}",
            o.vel_mps
        );
    }
    let ids: Vec<u64> = hist
        .iter()
        .map(|l| nearest_to(l, where_m(0.0)).id)
        .collect();
    assert!(
        ids.windows(2).all(|w| w[0] == w[1] || ids[0] != ids[1]),
        "{ids:?}"
    );
}

#[test]
fn sphere_approaching_at_3_mps_is_within_10_percent_after_1_s() {
    let c = |t: f64| DVec3::new(30.0 - 3.0 * t, 0.0, 10.0);
    let hist = run(
        21,
        |_| (DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO),
        |t| vec![sphere_at(c(t))],
    );
    let last = &hist[20][0];
    eprintln!("approaching sphere after 2 s: {:?}", last.vel_mps);
    assert_velocity_after_1_s(&hist, DVec3::new(-3.0, 0.0, 0.0), c);
}

#[test]
fn sphere_approaching_a_moving_drone_is_within_10_percent_after_1_s() {
    // The paper's experiment 3: the drone at 5 m/s, the intruder at 3 m/s head-on.
    let c = |t: f64| DVec3::new(38.0 - 3.0 * t, 0.0, 10.0);
    let hist = run(
        21,
        |t| (DVec3::new(5.0 * t, 0.0, 10.0), DVec3::new(5.0, 0.0, 0.0)),
        |t| vec![sphere_at(c(t))],
    );
    assert_velocity_after_1_s(&hist, DVec3::new(-3.0, 0.0, 0.0), c);
}

#[test]
fn sphere_crossing_at_3_mps_is_within_10_percent_after_1_s() {
    let c = |t: f64| DVec3::new(15.0, -6.0 + 3.0 * t, 10.0);
    let hist = run(
        21,
        |_| (DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO),
        |t| vec![sphere_at(c(t))],
    );
    assert_velocity_after_1_s(&hist, DVec3::new(0.0, 3.0, 0.0), c);
}

#[test]
fn noisy_scans_still_give_the_intruder_velocity_and_a_static_pole() {
    // 5 cm range noise and 5 % dropped beams.
    let mut noise = scan::Noise::new(7);
    let mut p = Perception::new(PerceptionConfig::default());
    let c = |t: f64| DVec3::new(25.0 - 3.0 * t, 0.0, 10.0);
    let drone = DVec3::new(0.0, 0.0, 10.0);
    for k in 0..21 {
        let t = SCAN_PERIOD_S * k as f64;
        let s = scan::scan(&Pattern::DEFAULT, t, drone, &[sphere_at(c(t)), pole()]);
        let s = scan::degrade(s, &mut noise, 0.05, 0.05);
        p.update_scan(&s, &vehicle(t, drone, DVec3::ZERO));
        if k >= 10 {
            let sphere = nearest_to(p.obstacles(), c(t));
            let err = (sphere.vel_mps - DVec3::new(-3.0, 0.0, 0.0)).length();
            assert!(err <= 0.3, "t {t}: {:?}", sphere.vel_mps);
            let post = nearest_to(p.obstacles(), DVec3::new(20.0, 5.0, 10.0));
            assert_eq!(post.vel_mps, DVec3::ZERO, "t {t}");
        }
    }
}

#[test]
fn two_obstacles_keep_their_own_tracks() {
    let c = |t: f64| DVec3::new(20.0 - 3.0 * t, -3.0, 10.0);
    let hist = run(
        15,
        |_| (DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO),
        |t| vec![sphere_at(c(t)), pole()],
    );
    let last = &hist[14];
    assert_eq!(last.len(), 2);
    let s = nearest_to(last, c(1.4));
    let p = nearest_to(last, DVec3::new(20.0, 5.0, 10.0));
    assert_ne!(s.id, p.id);
    assert_eq!(p.vel_mps, DVec3::ZERO);
    assert!(
        (s.vel_mps - DVec3::new(-3.0, 0.0, 0.0)).length() < 0.3,
        "{:?}",
        s.vel_mps
    );
}

/// The velocity of a crosser first seen as it comes into range (its first
/// cluster cut by the range), a drone closing on it at 20 m/s, after `scans`
/// scans from first sight, with the baseline rule `measurable_baseline`.
fn crosser_entering_range(measurable_baseline: bool, scans: usize) -> DVec3 {
    let c = |t: f64| DVec3::new(61.0 - 3.0 * t, -8.0 + 4.8 * t, 10.0);
    let drone = |t: f64| (DVec3::new(20.0 * t, 0.0, 10.0), DVec3::new(20.0, 0.0, 0.0));
    let cfg = PerceptionConfig {
        measurable_baseline,
        ..PerceptionConfig::default()
    };
    let mut p = Perception::new(cfg);
    let mut first: Option<usize> = None;
    for k in 0..40 {
        let t = SCAN_PERIOD_S * k as f64;
        let (pos, vel) = drone(t);
        let shape = Geometry::Sphere {
            center_m: c(t),
            radius_m: 1.4,
        };
        let s = scan::scan(&Pattern::DEFAULT, t, pos, &[shape]);
        p.update_scan(&s, &vehicle(t, pos, vel));
        if first.is_none() && !p.obstacles().is_empty() {
            first = Some(k);
        }
        if first.is_some_and(|f| k == f + scans) {
            return nearest_to(p.obstacles(), c(t)).vel_mps;
        }
    }
    panic!("the crosser was never seen");
}

/// A crosser coming into range is first seen cut by the range: that first
/// cluster has no real end to measure its motion against, and taken as the
/// baseline (the oldest in the 0.5 s window) it read as not moved, so the
/// velocity stayed zero for half a second of the 1.5 s a drone closing at
/// 20 m/s has. Measured against the oldest observation with real ends, the
/// velocity is known 0.5 s after first sight.
#[test]
fn a_crosser_coming_into_range_gets_its_velocity_within_half_a_second() {
    let truth = DVec3::new(-3.0, 4.8, 0.0);
    let v = crosser_entering_range(true, 5);
    assert!(
        (v - truth).length() <= 0.35 * truth.length(),
        "{v:?} vs {truth}"
    );
    // The baseline rule as it was: still taken for still at that time.
    assert_eq!(crosser_entering_range(false, 5), DVec3::ZERO);
}

/// The two inner faces of a 3.8 m gap, tall slabs 10 m ahead: the left one
/// alone in one scan, the right one alone in the next (as when beam dropout
/// loses one face's fragment).
fn gap_faces_one_at_a_time(cfg: PerceptionConfig) -> (u64, u64) {
    let left = aligned_box(DVec3::new(15.0, 2.9, 20.0), DVec3::new(10.0, 2.0, 40.0));
    let right = aligned_box(DVec3::new(15.0, -2.9, 20.0), DVec3::new(10.0, 2.0, 40.0));
    let mut p = Perception::new(cfg);
    let pos = DVec3::new(0.0, 0.0, 10.0);
    let mut ids = Vec::new();
    let faces = [
        (left, DVec3::new(10.0, 1.9, 10.0)),
        (right, DVec3::new(10.0, -1.9, 10.0)),
    ];
    for (k, (shape, face_m)) in faces.into_iter().enumerate() {
        let t = SCAN_PERIOD_S * k as f64;
        let s = scan::scan(&Pattern::DEFAULT, t, pos, &[shape]);
        p.update_scan(&s, &vehicle(t, pos, DVec3::ZERO));
        let list = p.obstacles();
        ids.push(nearest_to(list, face_m).id);
    }
    (ids[0], ids[1])
}

#[test]
fn the_two_faces_of_a_gap_never_share_a_track_id() {
    let (left, right) = gap_faces_one_at_a_time(PerceptionConfig::default());
    assert_ne!(left, right, "the right face is a new track");
    // With the centroid gate alone (2 m plus half the slabs' 40 m box
    // diagonal) the right face took the left one's id.
    let (left, right) = gap_faces_one_at_a_time(PerceptionConfig {
        gate_by_box_gap: false,
        ..PerceptionConfig::default()
    });
    assert_eq!(left, right);
}
