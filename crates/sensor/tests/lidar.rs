//! The simulated lidar: beam layout, ranges against analytic and independent
//! (parry3d) ray casts, the ground, noise, dropout and determinism.

use escapefield_onboard::perception::LidarScan;
use escapefield_scenario::{MotionCfg, ObstacleCfg, SensorCfg, SensorKind, SensorMount, ShapeCfg};
use escapefield_sensor::Lidar;
use escapefield_world::obstacles::World;
use glam::{DQuat, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::{Ball, Cuboid, Cylinder};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// parry3d casts rays on cylinders iteratively (GJK), to about 1e-6 m.
const PARRY_TOL_M: f64 = 1e-5;

fn still(shape: ShapeCfg) -> ObstacleCfg {
    ObstacleCfg {
        shape,
        motion: MotionCfg::Still,
        line: 1,
    }
}

fn unit(rng: &mut ChaCha8Rng) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.length();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

fn random_attitude(rng: &mut ChaCha8Rng) -> DQuat {
    DQuat::from_euler(
        glam::EulerRot::ZYX,
        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
        rng.random_range(-0.5..0.5),
        rng.random_range(-0.5..0.5),
    )
}

#[test]
fn default_lidar_is_360_by_31_ring_by_ring() {
    let mut lidar = Lidar::new(&SensorCfg::default(), 1);
    assert!((lidar.period_s() - 0.1).abs() < 1e-15);
    let world = World::from_obstacles(&[]);
    let scan = lidar.scan(&world, 2.0, DVec3::new(0.0, 0.0, 10.0), DQuat::IDENTITY);
    assert_eq!((scan.azimuth_count, scan.ring_count), (360, 31));
    assert_eq!(scan.beams.len(), 11_160);
    assert!(scan.azimuth_wraps);
    assert_eq!((scan.t_s, scan.max_range_m), (2.0, 40.0));
    for ring in 0..31 {
        let el = f64::to_radians(-45.0 + 3.0 * ring as f64);
        for az in 0..360 {
            let a = f64::to_radians(az as f64);
            let want = DVec3::new(el.cos() * a.cos(), el.cos() * a.sin(), el.sin());
            let got = scan.beams[ring * 360 + az].dir_world;
            assert!((got - want).length() < 1e-12, "ring {ring} az {az}");
        }
    }
}

#[test]
fn lidar2d_is_one_level_ring_of_360() {
    let cfg = SensorCfg {
        kind: SensorKind::Lidar2d,
        ..SensorCfg::default()
    };
    let mut lidar = Lidar::new(&cfg, 1);
    let scan = lidar.scan(
        &World::from_obstacles(&[]),
        0.0,
        DVec3::new(0.0, 0.0, 10.0),
        DQuat::IDENTITY,
    );
    assert_eq!(
        (scan.azimuth_count, scan.ring_count, scan.beams.len()),
        (360, 1, 360)
    );
    assert!(scan.beams.iter().all(|b| b.dir_world.z.abs() < 1e-15));
    // Level at 10 m, nothing around: no return anywhere.
    assert!(scan.beams.iter().all(|b| b.range_m == f64::INFINITY));
}

#[test]
fn partial_fov_is_centred_on_the_heading() {
    let cfg = SensorCfg {
        azimuth_fov_deg: 90.0,
        azimuth_step_deg: 2.0,
        elevation_deg: [-10.0, 10.0],
        elevation_step_deg: 5.0,
        ..SensorCfg::default()
    };
    let lidar = Lidar::new(&cfg, 1);
    let layout = lidar.layout();
    assert_eq!((layout.azimuth_count, layout.ring_count), (46, 5));
    assert!(!layout.azimuth_wraps);
    assert!((layout.azimuths_rad[0] + 45f64.to_radians()).abs() < 1e-12);
    assert!((layout.azimuths_rad[45] - 45f64.to_radians()).abs() < 1e-12);
    assert!((layout.elevations_rad[4] - 10f64.to_radians()).abs() < 1e-12);
}

#[test]
fn the_ground_is_seen_at_its_range() {
    let mut lidar = Lidar::new(&SensorCfg::default(), 1);
    let world = World::from_obstacles(&[]);
    let h = 10.0;
    let scan = lidar.scan(&world, 0.0, DVec3::new(3.0, 4.0, h), DQuat::IDENTITY);
    for ring in 0..31 {
        let el = f64::to_radians(-45.0 + 3.0 * ring as f64);
        // Down at -45 deg: 10 / sin 45 = 14.142 m; above -14.5 deg beyond 40 m.
        let want = if el < 0.0 && h / -el.sin() <= 40.0 {
            h / -el.sin()
        } else {
            f64::INFINITY
        };
        for az in 0..360 {
            let got = scan.beams[ring * 360 + az].range_m;
            assert!(
                got == want || (got - want).abs() < 1e-9,
                "ring {ring}: {got} vs {want}"
            );
        }
    }
    assert!((scan.beams[0].range_m - 200f64.sqrt()).abs() < 1e-12);
    // Rolled 30 deg right wing down (+30 deg about the forward axis): the
    // level beam to the right (azimuth 270 deg) points 30 deg down, 20 m to
    // the ground.
    let roll = DQuat::from_rotation_x(30f64.to_radians());
    let scan = lidar.scan(&world, 0.0, DVec3::new(0.0, 0.0, h), roll);
    let beam = scan.beams[15 * 360 + 270];
    assert!((beam.range_m - 20.0).abs() < 1e-9, "{}", beam.range_m);
    // A sensor on the ground sees no ground.
    let scan = lidar.scan(&world, 0.0, DVec3::ZERO, DQuat::IDENTITY);
    assert!(scan.beams.iter().all(|b| b.range_m == f64::INFINITY));
}

#[test]
fn beams_are_fixed_in_the_body() {
    // A sphere of radius 0.5 at 20 m north of the sensor.
    let world = World::from_obstacles(&[still(ShapeCfg::Sphere {
        center: DVec3::new(0.0, 20.0, 10.0),
        radius_m: 0.5,
    })]);
    let mut lidar = Lidar::new(&SensorCfg::default(), 1);
    // Yawed 90 deg: the body's forward beam (azimuth 0, elevation 0) looks north.
    let scan = lidar.scan(
        &world,
        0.0,
        DVec3::new(0.0, 0.0, 10.0),
        DQuat::from_rotation_z(90f64.to_radians()),
    );
    let forward = scan.beams[15 * 360];
    assert!((forward.dir_world - DVec3::Y).length() < 1e-12);
    assert!((forward.range_m - 19.5).abs() < 1e-9);
    // Pitched nose-down 6 deg as well: the forward beam dips below it; the
    // ring at +6 deg elevation looks level at it.
    let att =
        DQuat::from_rotation_z(90f64.to_radians()) * DQuat::from_rotation_y(6f64.to_radians());
    let scan = lidar.scan(&world, 0.0, DVec3::new(0.0, 0.0, 10.0), att);
    assert_eq!(scan.beams[15 * 360].range_m, f64::INFINITY);
    assert!((scan.beams[17 * 360].range_m - 19.5).abs() < 1e-9);
}

/// parry3d's shape and pose of a scenario shape: an independent ray caster.
fn parry_reference(shape: &ShapeCfg) -> (Box<dyn RayCast>, Pose) {
    match *shape {
        ShapeCfg::Sphere { center, radius_m } => (
            Box::new(Ball::new(radius_m)),
            Pose::from_translation(center),
        ),
        ShapeCfg::Box {
            center,
            size_m,
            yaw_deg,
        } => (
            Box::new(Cuboid::new(0.5 * size_m)),
            Pose::from_parts(center, DQuat::from_rotation_z(yaw_deg.to_radians())),
        ),
        ShapeCfg::Cylinder {
            center,
            radius_m,
            length_m,
            axis,
        } => (
            Box::new(Cylinder::new(0.5 * length_m, radius_m)),
            Pose::from_parts(center, DQuat::from_rotation_arc(DVec3::Y, axis)),
        ),
    }
}

/// Checks every beam of scans from random poses around `shape` against the
/// nearer of the ground and the closed-form distance `analytic` to the
/// shape, and that distance against parry3d's independent ray cast; returns
/// the number of beams that hit the shape.
fn check_against_reference(
    shape: ShapeCfg,
    seed: u64,
    analytic: impl Fn(DVec3, DVec3) -> Option<f64>,
) -> usize {
    let world = World::from_obstacles(&[still(shape.clone())]);
    let (reference, pose) = parry_reference(&shape);
    let cfg = SensorCfg {
        azimuth_step_deg: 6.0,
        elevation_step_deg: 6.0,
        elevation_deg: [-60.0, 60.0],
        ..SensorCfg::default()
    };
    let mut lidar = Lidar::new(&cfg, seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut hits, mut poses) = (0, 0);
    let on_surface = |p: DVec3| world.clearance_to(0, p, 0.0).abs() < 1e-6;
    let agree = |a: f64, b: f64| (a.is_infinite() && b.is_infinite()) || (a - b).abs() < 1e-6;
    while poses < 40 {
        let origin = shape.center() + unit(&mut rng) * rng.random_range(0.0..45.0);
        if origin.z <= 0.5 || world.clearance_to(0, origin, 0.0) < 0.1 {
            continue;
        }
        poses += 1;
        let scan: LidarScan = lidar.scan(&world, 0.0, origin, random_attitude(&mut rng));
        for beam in &scan.beams {
            let d = beam.dir_world;
            let ground = if d.z < 0.0 {
                origin.z / -d.z
            } else {
                f64::INFINITY
            };
            let exact = analytic(origin, d).unwrap_or(f64::INFINITY);
            let mut want = ground.min(exact);
            if want > 40.0 {
                want = f64::INFINITY;
            }
            if exact < ground && exact <= 40.0 {
                hits += 1;
            }
            let got = beam.range_m;
            // A ray grazing the surface may be a hit for one caster only: the
            // hit must then lie on the surface.
            let grazing = |a: f64, b: f64| {
                a.is_finite() != b.is_finite()
                    && on_surface(origin + if a.is_finite() { a } else { b } * d)
            };
            assert!(
                agree(got, want) || grazing(got, want),
                "range {got} vs analytic {want}"
            );
            let independent = reference
                .cast_ray(&pose, &Ray::new(origin, d), 40.0, true)
                .unwrap_or(f64::INFINITY);
            let exact40 = if exact <= 40.0 { exact } else { f64::INFINITY };
            assert!(
                (independent.is_infinite() && exact40.is_infinite())
                    || (independent - exact40).abs() < PARRY_TOL_M
                    || grazing(independent, exact40),
                "parry {independent} vs analytic {exact40}"
            );
        }
    }
    hits
}

/// Distance along `d` from `o` to a sphere, in closed form.
fn sphere_hit(center: DVec3, radius: f64) -> impl Fn(DVec3, DVec3) -> Option<f64> {
    move |o, d| {
        let oc = center - o;
        let b = oc.dot(d);
        let disc = b * b - oc.length_squared() + radius * radius;
        (disc >= 0.0 && b - disc.sqrt() >= 0.0).then(|| b - disc.sqrt())
    }
}

/// Distance along `d` from `o` to a yawed box, in closed form: the nearest
/// crossing of one of its six face planes that lies on the face.
fn box_hit(center: DVec3, half: DVec3, yaw: f64) -> impl Fn(DVec3, DVec3) -> Option<f64> {
    move |o, d| {
        let to_box = DQuat::from_rotation_z(-yaw);
        let (o, d) = (to_box * (o - center), to_box * d);
        let mut best: Option<f64> = None;
        for k in 0..3 {
            for sign in [-1.0, 1.0] {
                if d[k] == 0.0 {
                    continue;
                }
                let t = (sign * half[k] - o[k]) / d[k];
                let p = o + t * d;
                let on_face = (0..3).all(|j| j == k || p[j].abs() <= half[j]);
                if t >= 0.0 && on_face && best.is_none_or(|b| t < b) {
                    best = Some(t);
                }
            }
        }
        best
    }
}

/// Distance along `d` from `o` to a cylinder, in closed form: the nearest of
/// the crossings of its curved side (within its length) and of its two cap
/// discs.
fn cylinder_hit(
    center: DVec3,
    axis: DVec3,
    r: f64,
    hl: f64,
) -> impl Fn(DVec3, DVec3) -> Option<f64> {
    move |o, d| {
        let v = o - center;
        let (y0, dy) = (v.dot(axis), d.dot(axis));
        let (w0, wd) = (v - y0 * axis, d - dy * axis);
        let mut candidates = Vec::new();
        let a = wd.length_squared();
        if a > 0.0 {
            let (b, c) = (w0.dot(wd), w0.length_squared() - r * r);
            let disc = b * b - a * c;
            if disc >= 0.0 {
                for t in [(-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a] {
                    if (y0 + t * dy).abs() <= hl {
                        candidates.push(t);
                    }
                }
            }
        }
        if dy != 0.0 {
            for cap in [-hl, hl] {
                let t = (cap - y0) / dy;
                if (w0 + t * wd).length() <= r {
                    candidates.push(t);
                }
            }
        }
        candidates
            .into_iter()
            .filter(|&t| t >= 0.0)
            .min_by(f64::total_cmp)
    }
}

#[test]
fn ranges_to_spheres_are_exact() {
    let c = DVec3::new(150.0, 0.0, 10.0);
    let hits = check_against_reference(
        ShapeCfg::Sphere {
            center: c,
            radius_m: 6.0,
        },
        3,
        sphere_hit(c, 6.0),
    );
    assert!(hits > 2000, "{hits} hits");
}

#[test]
fn ranges_to_yawed_boxes_are_exact() {
    let c = DVec3::new(137.5, 3.0, 7.5);
    let size = DVec3::new(25.0, 14.0, 15.0);
    let mut hits = 0;
    for (k, yaw_deg) in [0.0, 25.0, -70.0].into_iter().enumerate() {
        let shape = ShapeCfg::Box {
            center: c,
            size_m: size,
            yaw_deg,
        };
        hits += check_against_reference(
            shape,
            4 + k as u64,
            box_hit(c, 0.5 * size, f64::to_radians(yaw_deg)),
        );
    }
    assert!(hits > 5000, "{hits} hits");
}

#[test]
fn ranges_to_cylinders_of_any_axis_are_exact() {
    let c = DVec3::new(250.0, 0.0, 10.0);
    let mut hits = 0;
    for (k, axis) in [DVec3::Z, DVec3::Y, DVec3::new(1.0, 1.0, 1.0).normalize()]
        .into_iter()
        .enumerate()
    {
        let shape = ShapeCfg::Cylinder {
            center: c,
            radius_m: 5.0,
            length_m: 24.0,
            axis,
        };
        hits += check_against_reference(shape, 10 + k as u64, cylinder_hit(c, axis, 5.0, 12.0));
    }
    assert!(hits > 5000, "{hits} hits");
}

#[test]
fn a_moving_obstacle_is_seen_where_it_is() {
    let mut world = World::from_obstacles(&[ObstacleCfg {
        shape: ShapeCfg::Sphere {
            center: DVec3::new(150.0, 0.0, 10.0),
            radius_m: 0.5,
        },
        motion: MotionCfg::Velocity(DVec3::new(-3.0, 0.0, 0.0)),
        line: 1,
    }]);
    let mut lidar = Lidar::new(&SensorCfg::default(), 1);
    world.set_time(40.0); // centre at x = 30
    let scan = lidar.scan(&world, 40.0, DVec3::new(0.0, 0.0, 10.0), DQuat::IDENTITY);
    assert!((scan.beams[15 * 360].range_m - 29.5).abs() < 1e-9);
}

fn noisy_cfg(noise_std_m: f64, dropout: f64) -> SensorCfg {
    SensorCfg {
        noise_std_m,
        dropout,
        ..SensorCfg::default()
    }
}

/// Ranges of a noise-free scan and of noisy scans of the same scene (the
/// ground seen from 10 m, and a box ahead).
fn scene() -> World {
    World::from_obstacles(&[still(ShapeCfg::Box {
        center: DVec3::new(20.0, 0.0, 7.5),
        size_m: DVec3::new(5.0, 30.0, 15.0),
        yaw_deg: 10.0,
    })])
}

#[test]
fn dropout_rate_is_as_configured() {
    let world = scene();
    let origin = DVec3::new(0.0, 0.0, 10.0);
    let truth = Lidar::new(&SensorCfg::default(), 1).scan(&world, 0.0, origin, DQuat::IDENTITY);
    let returning = truth.beams.iter().filter(|b| b.range_m.is_finite()).count();
    assert!(returning > 4000, "{returning}");
    let mut lidar = Lidar::new(&noisy_cfg(0.0, 0.2), 7);
    let (mut dropped, mut total) = (0usize, 0usize);
    for _ in 0..20 {
        let scan = lidar.scan(&world, 0.0, origin, DQuat::IDENTITY);
        for (b, t) in scan.beams.iter().zip(&truth.beams) {
            if t.range_m.is_finite() {
                total += 1;
                if b.range_m.is_infinite() {
                    dropped += 1;
                } else {
                    assert_eq!(b.range_m, t.range_m);
                }
            } else {
                assert!(b.range_m.is_infinite());
            }
        }
    }
    // Binomial: std of the rate sqrt(0.2 * 0.8 / 80000) = 0.0014.
    let rate = dropped as f64 / total as f64;
    assert!(
        (rate - 0.2).abs() < 0.007,
        "dropout rate {rate} over {total} beams"
    );
}

#[test]
fn range_noise_has_the_configured_spread() {
    let world = scene();
    let origin = DVec3::new(0.0, 0.0, 10.0);
    let truth = Lidar::new(&SensorCfg::default(), 1).scan(&world, 0.0, origin, DQuat::IDENTITY);
    let mut lidar = Lidar::new(&noisy_cfg(0.05, 0.0), 9);
    let (mut n, mut sum, mut sum_sq) = (0.0, 0.0, 0.0);
    for _ in 0..10 {
        let scan = lidar.scan(&world, 0.0, origin, DQuat::IDENTITY);
        for (b, t) in scan.beams.iter().zip(&truth.beams) {
            assert_eq!(b.range_m.is_finite(), t.range_m.is_finite());
            if t.range_m.is_finite() {
                let e = b.range_m - t.range_m;
                n += 1.0;
                sum += e;
                sum_sq += e * e;
            }
        }
    }
    let mean = sum / n;
    let std = (sum_sq / n - mean * mean).sqrt();
    // Over ~50,000 samples: mean within 5 standard errors, std within 2 %.
    assert!(mean.abs() < 5.0 * 0.05 / n.sqrt(), "mean {mean}");
    assert!((std - 0.05).abs() < 0.001, "std {std}");
}

#[test]
fn the_same_seed_gives_the_same_scans() {
    let world = scene();
    let origin = DVec3::new(0.0, 0.0, 10.0);
    let cfg = noisy_cfg(0.05, 0.1);
    let (mut a, mut b, mut c) = (
        Lidar::new(&cfg, 42),
        Lidar::new(&cfg, 42),
        Lidar::new(&cfg, 43),
    );
    let att = |k: usize| DQuat::from_rotation_z(0.1 * k as f64);
    for k in 0..3 {
        let t = 0.1 * k as f64;
        let sa = a.scan(&world, t, origin, att(k));
        let sb = b.scan(&world, t, origin, att(k));
        let sc = c.scan(&world, t, origin, att(k));
        assert!(sa == sb, "same seed, scan {k}: scans differ");
        assert!(sa != sc, "seeds 42 and 43, scan {k}: scans identical");
        // The reusable variant, after the same history, writes the same scan.
        let mut d = Lidar::new(&cfg, 42);
        let mut reused = sa.clone();
        for j in 0..k {
            d.scan_into(&mut reused, &world, 0.1 * j as f64, origin, att(j));
        }
        d.scan_into(&mut reused, &world, t, origin, att(k));
        assert!(reused == sa, "scan_into differs from scan at scan {k}");
    }
}

#[test]
fn a_level_ring_stays_level_when_the_body_pitches_and_a_body_fixed_one_tilts() {
    let pitched = DQuat::from_rotation_y(0.3); // nose down 17 deg
    let ring = |mount| SensorCfg {
        kind: SensorKind::Lidar2d,
        mount,
        ..SensorCfg::default()
    };
    let origin = DVec3::new(0.0, 0.0, 10.0);
    let world = World::from_obstacles(&[]);
    let level = Lidar::new(&ring(None), 1).scan(&world, 0.0, origin, pitched);
    assert!(level.beams.iter().all(|b| b.dir_world.z.abs() < 1e-12));
    assert!(level.beams.iter().all(|b| b.range_m == f64::INFINITY));
    let body = Lidar::new(&ring(Some(SensorMount::Body)), 1).scan(&world, 0.0, origin, pitched);
    // The forward beam of the tilted ring meets the ground 10 / sin(0.3) = 33.8 m out.
    let ahead = body.beams[0];
    assert!(ahead.dir_world.z < -0.29, "{:?}", ahead.dir_world);
    assert!((ahead.range_m - 10.0 / 0.3f64.sin()).abs() < 1e-6);
}

#[test]
fn a_level_ring_turns_with_the_yaw() {
    let cfg = SensorCfg {
        kind: SensorKind::Lidar2d,
        azimuth_fov_deg: 2.0,
        azimuth_step_deg: 1.0,
        ..SensorCfg::default()
    };
    let yawed_and_rolled = DQuat::from_rotation_z(1.0) * DQuat::from_rotation_x(0.2);
    let scan = Lidar::new(&cfg, 1).scan(
        &World::from_obstacles(&[]),
        0.0,
        DVec3::new(0.0, 0.0, 10.0),
        yawed_and_rolled,
    );
    let mid = scan.beams[scan.beams.len() / 2].dir_world;
    assert!(
        (mid.y.atan2(mid.x) - 1.0).abs() < 0.02 && mid.z.abs() < 1e-12,
        "{mid:?}"
    );
}

/// A random shape within `spread_m` of the origin of the world's x-y plane.
fn random_shape(rng: &mut ChaCha8Rng, spread_m: f64) -> ShapeCfg {
    let center = DVec3::new(
        rng.random_range(-spread_m..spread_m),
        rng.random_range(-spread_m..spread_m),
        rng.random_range(0.0..20.0),
    );
    match rng.random_range(0..3) {
        0 => ShapeCfg::Sphere {
            center,
            radius_m: rng.random_range(0.3..6.0),
        },
        1 => ShapeCfg::Box {
            center,
            size_m: DVec3::new(
                rng.random_range(0.5..30.0),
                rng.random_range(0.5..30.0),
                rng.random_range(0.5..30.0),
            ),
            yaw_deg: rng.random_range(-180.0..180.0),
        },
        _ => ShapeCfg::Cylinder {
            center,
            radius_m: rng.random_range(0.2..5.0),
            length_m: rng.random_range(1.0..30.0),
            axis: unit(rng),
        },
    }
}

/// The scan casts each beam only against the obstacles whose bounding
/// spheres its cone of beams can meet; every range must be, to the bit, the
/// one of casting the beam against every obstacle of the fan (nearest first)
/// after the ground, whatever the layout, the mount, the attitude, and where
/// the sensor is (inside a bounding sphere, above a box, among many shapes).
#[test]
fn a_scan_gives_each_beam_the_range_of_one_ray_cast_against_every_obstacle() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let cfgs = [
        SensorCfg {
            azimuth_step_deg: 2.0,
            elevation_step_deg: 4.0,
            ..SensorCfg::default()
        },
        SensorCfg {
            kind: SensorKind::Lidar2d,
            ..SensorCfg::default()
        },
        SensorCfg {
            azimuth_fov_deg: 120.0,
            azimuth_step_deg: 1.5,
            elevation_deg: [-80.0, 85.0],
            elevation_step_deg: 5.0,
            mount: Some(SensorMount::Level),
            ..SensorCfg::default()
        },
    ];
    let (mut hits, mut beams) = (0usize, 0usize);
    for round in 0..12 {
        let shapes: Vec<ObstacleCfg> = (0..rng.random_range(1..40))
            .map(|_| still(random_shape(&mut rng, 35.0)))
            .collect();
        let world = World::from_obstacles(&shapes);
        for cfg in &cfgs {
            let mut lidar = Lidar::new(cfg, round);
            for _ in 0..6 {
                let origin = DVec3::new(
                    rng.random_range(-30.0..30.0),
                    rng.random_range(-30.0..30.0),
                    rng.random_range(0.5..25.0),
                );
                let scan = lidar.scan(&world, 0.0, origin, random_attitude(&mut rng));
                let fan = world.ray_fan(origin, lidar.range_m());
                for beam in &scan.beams {
                    let d = beam.dir_world;
                    let mut want = f64::INFINITY;
                    if d.z < 0.0 && origin.z / -d.z <= lidar.range_m() {
                        want = origin.z / -d.z;
                    }
                    if let Some((t, _)) = fan.cast(d, want.min(lidar.range_m())) {
                        want = t;
                        hits += 1;
                    }
                    assert_eq!(
                        beam.range_m.to_bits(),
                        want.to_bits(),
                        "beam {d} from {origin}: {} against {want}",
                        beam.range_m
                    );
                    beams += 1;
                }
            }
        }
    }
    assert!(hits > 20_000, "{hits} obstacle hits of {beams} beams");
}
