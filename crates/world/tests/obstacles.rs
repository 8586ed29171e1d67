//! Obstacle geometry of the world: clearance, nearest points, ray casts,
//! motion, swept contact and the BVH, against analytic values and brute force.

use escapefield_scenario::{MotionCfg, ObstacleCfg, ShapeCfg};
use escapefield_world::obstacles::World;
use glam::{DQuat, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::{PointQuery, Ray, RayCast};
use parry3d_f64::shape::{Ball, Cuboid, Cylinder};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const TOL: f64 = 1e-9;

fn still(shape: ShapeCfg) -> ObstacleCfg {
    ObstacleCfg {
        shape,
        motion: MotionCfg::Still,
        line: 1,
    }
}

fn sphere(center: DVec3, radius_m: f64) -> ShapeCfg {
    ShapeCfg::Sphere { center, radius_m }
}

fn boxed(center: DVec3, size_m: DVec3, yaw_deg: f64) -> ShapeCfg {
    ShapeCfg::Box {
        center,
        size_m,
        yaw_deg,
    }
}

fn cylinder(center: DVec3, radius_m: f64, length_m: f64, axis: DVec3) -> ShapeCfg {
    ShapeCfg::Cylinder {
        center,
        radius_m,
        length_m,
        axis: axis.normalize(),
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

/// A random surface point of a shape given in its own frame, with its
/// outward unit normal (one of the normal cone at edges and corners) and the
/// largest depth to which the point may be pushed inward along the normal
/// while staying nearest to that point (0 where that is not a face point).
type SurfaceSample = (DVec3, DVec3, f64);

/// Box of half extents `h` centred at the origin, unrotated.
fn box_surface(rng: &mut ChaCha8Rng, h: DVec3) -> SurfaceSample {
    let axis = rng.random_range(0..3usize);
    let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
    let kind = rng.random_range(0..3u8); // 0 face, 1 edge, 2 corner
    let mut q = DVec3::new(
        rng.random_range(-h.x..h.x) * 0.98,
        rng.random_range(-h.y..h.y) * 0.98,
        rng.random_range(-h.z..h.z) * 0.98,
    );
    q[axis] = sign * h[axis];
    let mut n = DVec3::ZERO;
    n[axis] = sign;
    match kind {
        0 => {
            let (o1, o2) = ((axis + 1) % 3, (axis + 2) % 3);
            let depth = (h[o1] - q[o1].abs()).min(h[o2] - q[o2].abs()).min(h[axis]);
            (q, n, depth)
        }
        1 => {
            let other = (axis + 1 + rng.random_range(0..2usize)) % 3;
            let s2 = if rng.random::<bool>() { 1.0 } else { -1.0 };
            q[other] = s2 * h[other];
            let a: f64 = rng.random_range(0.05..1.5);
            let mut m = DVec3::ZERO;
            m[axis] = sign * a.cos();
            m[other] = s2 * a.sin();
            (q, m, 0.0)
        }
        _ => {
            let s = DVec3::new(
                if rng.random::<bool>() { 1.0 } else { -1.0 },
                if rng.random::<bool>() { 1.0 } else { -1.0 },
                if rng.random::<bool>() { 1.0 } else { -1.0 },
            );
            let q = s * h;
            let m = (s * DVec3::new(
                rng.random_range(0.05..1.0),
                rng.random_range(0.05..1.0),
                rng.random_range(0.05..1.0),
            ))
            .normalize();
            (q, m, 0.0)
        }
    }
}

/// Cylinder along +z of radius `r` and half length `hl` centred at the origin.
fn cylinder_surface(rng: &mut ChaCha8Rng, r: f64, hl: f64) -> SurfaceSample {
    let phi = rng.random_range(0.0..std::f64::consts::TAU);
    let u = DVec3::new(phi.cos(), phi.sin(), 0.0);
    let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
    match rng.random_range(0..3u8) {
        0 => {
            let y = rng.random_range(-hl..hl) * 0.98;
            let depth = r.min(hl - y.abs());
            (y * DVec3::Z + r * u, u, depth)
        }
        1 => {
            let rho = rng.random_range(0.0..r) * 0.98;
            let depth = (r - rho).min(hl);
            (sign * hl * DVec3::Z + rho * u, sign * DVec3::Z, depth)
        }
        _ => {
            let a: f64 = rng.random_range(0.05..1.5);
            let n = a.cos() * u + a.sin() * sign * DVec3::Z;
            (sign * hl * DVec3::Z + r * u, n, 0.0)
        }
    }
}

/// Checks clearance and nearest point of obstacle 0 of `world` at points
/// pushed out (and, at faces, in) from known surface points.
fn check_constructed(
    world: &World,
    frame: DQuat,
    center: DVec3,
    mut sample: impl FnMut(&mut ChaCha8Rng) -> SurfaceSample,
    seed: u64,
) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..3000 {
        let (q, n, depth) = sample(&mut rng);
        let surface = center + frame * q;
        let normal = frame * n;
        let d = rng.random_range(0.001..20.0);
        let radius = rng.random_range(0.0..1.0);
        let p = surface + d * normal;
        let c = world.clearance_to(0, p, radius);
        assert!(
            (c - (d - radius)).abs() < TOL,
            "outside: {c} vs {}",
            d - radius
        );
        let near = world.nearest_point(0, p);
        assert!((near - surface).length() < TOL, "{near} vs {surface}");
        assert!((world.normal(0, p) - normal).length() < 1e-7);
        let (cmin, which) = world.clearance(p, radius).unwrap();
        assert_eq!(which, 0);
        assert!((cmin - c).abs() < 1e-15);
        if depth > 0.0 {
            let e = rng.random_range(0.0..0.99) * depth * 0.5;
            let p_in = surface - e * normal;
            let c_in = world.clearance_to(0, p_in, radius);
            assert!(
                (c_in - (-e - radius)).abs() < TOL,
                "inside: {c_in} vs {}",
                -e - radius
            );
            assert!((world.nearest_point(0, p_in) - surface).length() < TOL);
        }
    }
}

#[test]
fn sphere_clearance_and_nearest_point_are_analytic() {
    let c = DVec3::new(3.0, -4.0, 7.0);
    let world = World::from_obstacles(&[still(sphere(c, 2.5))]);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..5000 {
        let p = c + unit(&mut rng) * rng.random_range(0.01..30.0);
        let r = rng.random_range(0.0..1.0);
        let expect = (p - c).length() - 2.5 - r;
        assert!((world.clearance_to(0, p, r) - expect).abs() < TOL);
        let near = c + (p - c).normalize() * 2.5;
        assert!((world.nearest_point(0, p) - near).length() < TOL);
    }
    // Radius 2.5, centre 10 m away along x: 7.5 m to the surface, 7.2 m for a 0.3 m sphere.
    let (clear, which) = world
        .clearance(c + DVec3::new(10.0, 0.0, 0.0), 0.3)
        .unwrap();
    assert_eq!(which, 0);
    assert!((clear - 7.2).abs() < TOL);
    // The centre is 2.5 m deep.
    assert!((world.clearance_to(0, c, 0.0) + 2.5).abs() < TOL);
}

#[test]
fn yawed_box_clearance_and_nearest_point_are_analytic() {
    for (seed, yaw_deg) in [(2u64, 0.0), (3, 30.0), (4, -117.0), (5, 90.0)] {
        let c = DVec3::new(137.5, 3.0, 7.5);
        let size = DVec3::new(25.0, 14.0, 15.0);
        let world = World::from_obstacles(&[still(boxed(c, size, yaw_deg))]);
        let frame = DQuat::from_rotation_z(f64::to_radians(yaw_deg));
        check_constructed(&world, frame, c, |r| box_surface(r, 0.5 * size), seed);
    }
    // Box 2 x 2 x 2 yawed 45 deg: the corner direction along x is sqrt(2) from the centre.
    let world = World::from_obstacles(&[still(boxed(DVec3::ZERO, DVec3::splat(2.0), 45.0))]);
    let c = world.clearance_to(0, DVec3::new(5.0, 0.0, 0.0), 0.0);
    assert!((c - (5.0 - 2f64.sqrt())).abs() < TOL);
}

#[test]
fn cylinder_clearance_and_nearest_point_are_analytic_for_any_axis() {
    let axes = [
        DVec3::Z,
        DVec3::Y,
        DVec3::new(1.0, 2.0, 3.0).normalize(),
        DVec3::new(-0.3, 0.1, -0.9).normalize(),
    ];
    for (k, axis) in axes.into_iter().enumerate() {
        let c = DVec3::new(250.0, 0.0, 10.0);
        let world = World::from_obstacles(&[still(cylinder(c, 5.0, 24.0, axis))]);
        let frame = DQuat::from_rotation_arc(DVec3::Z, axis);
        check_constructed(
            &world,
            frame,
            c,
            |r| cylinder_surface(r, 5.0, 12.0),
            10 + k as u64,
        );
    }
    // Upright cylinder r 10, h 15 at (60, 11.5, 7.5): a drone at (60, 0, 10)
    // is 1.5 m from its surface (experiment 1).
    let world = World::from_obstacles(&[still(cylinder(
        DVec3::new(60.0, 11.5, 7.5),
        10.0,
        15.0,
        DVec3::Z,
    ))]);
    assert!((world.clearance_to(0, DVec3::new(60.0, 0.0, 10.0), 0.0) - 1.5).abs() < TOL);
}

/// parry3d's shape, pose of a scenario shape.
fn parry_reference(shape: &ShapeCfg) -> (Box<dyn ParryShape>, Pose) {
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

trait ParryShape: PointQuery + RayCast {}
impl<T: PointQuery + RayCast> ParryShape for T {}

fn random_shapes(rng: &mut ChaCha8Rng, n: usize, spread_m: f64) -> Vec<ShapeCfg> {
    (0..n)
        .map(|_| {
            let c = DVec3::new(
                rng.random_range(-spread_m..spread_m),
                rng.random_range(-spread_m..spread_m),
                rng.random_range(0.0..spread_m * 0.5),
            );
            match rng.random_range(0..3u8) {
                0 => sphere(c, rng.random_range(0.3..5.0)),
                1 => boxed(
                    c,
                    DVec3::new(
                        rng.random_range(0.2..15.0),
                        rng.random_range(0.2..15.0),
                        rng.random_range(0.2..15.0),
                    ),
                    rng.random_range(-180.0..180.0),
                ),
                _ => cylinder(
                    c,
                    rng.random_range(0.3..8.0),
                    rng.random_range(0.3..20.0),
                    unit(rng),
                ),
            }
        })
        .collect()
}

#[test]
fn clearance_and_nearest_point_agree_with_parry_projection() {
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let shapes = random_shapes(&mut rng, 60, 20.0);
    let world = World::from_obstacles(&shapes.iter().cloned().map(still).collect::<Vec<_>>());
    for (i, shape) in shapes.iter().enumerate() {
        let (reference, pose) = parry_reference(shape);
        for _ in 0..300 {
            let p = shape.center() + unit(&mut rng) * rng.random_range(0.0..25.0);
            let proj = reference.project_point(&pose, p, false);
            let dist = (proj.point - p).length();
            let signed = if proj.is_inside { -dist } else { dist };
            assert!(
                (world.clearance_to(i, p, 0.0) - signed).abs() < TOL,
                "shape {i}"
            );
            assert!(
                (world.nearest_point(i, p) - proj.point).length() < TOL,
                "shape {i}"
            );
        }
    }
}

#[test]
fn rays_entering_at_known_surface_points_hit_there() {
    let mut rng = ChaCha8Rng::seed_from_u64(30);
    let c = DVec3::new(10.0, -5.0, 8.0);
    let cases: Vec<(ShapeCfg, DQuat)> = vec![
        (
            boxed(c, DVec3::new(25.0, 14.0, 15.0), 37.0),
            DQuat::from_rotation_z(37f64.to_radians()),
        ),
        (cylinder(c, 5.0, 24.0, DVec3::Z), DQuat::IDENTITY),
        (
            cylinder(c, 5.0, 24.0, DVec3::Y),
            DQuat::from_rotation_arc(DVec3::Z, DVec3::Y),
        ),
        (
            cylinder(c, 5.0, 24.0, DVec3::new(1.0, -2.0, 0.5)),
            DQuat::from_rotation_arc(DVec3::Z, DVec3::new(1.0, -2.0, 0.5).normalize()),
        ),
    ];
    for (shape, frame) in cases {
        let world = World::from_obstacles(&[still(shape.clone())]);
        for _ in 0..3000 {
            // A surface point and a strictly interior point (0.9 of the size).
            let (q, inner) = match shape {
                ShapeCfg::Box { size_m, .. } => {
                    let h = 0.5 * size_m;
                    let (q, _, _) = box_surface(&mut rng, h);
                    let inner = DVec3::new(
                        rng.random_range(-0.9..0.9) * h.x,
                        rng.random_range(-0.9..0.9) * h.y,
                        rng.random_range(-0.9..0.9) * h.z,
                    );
                    (q, inner)
                }
                _ => {
                    let (q, _, _) = cylinder_surface(&mut rng, 5.0, 12.0);
                    let phi = rng.random_range(0.0..std::f64::consts::TAU);
                    let rho = 4.5 * rng.random::<f64>().sqrt();
                    let inner = DVec3::new(
                        rho * phi.cos(),
                        rho * phi.sin(),
                        rng.random_range(-10.8..10.8),
                    );
                    (q, inner)
                }
            };
            // The ray from outside through `hit` toward an interior point
            // enters the convex solid at `hit` (every supporting plane there
            // separates the interior point from the points before `hit`).
            let hit = c + frame * q;
            let d = (c + frame * inner - hit).normalize();
            let t = rng.random_range(0.01..40.0);
            let origin = hit - t * d;
            let got = world.cast_ray(origin, d, 50.0).map(|(t, _)| t);
            assert!(got.is_some_and(|g| (g - t).abs() < 1e-9), "{got:?} vs {t}");
            assert!(world.cast_ray(origin, d, t - 1e-6).is_none());
        }
    }
    // Sphere r 0.5 at 20 m straight ahead: 19.5 m; from inside: 0.
    let world = World::from_obstacles(&[still(sphere(DVec3::new(20.0, 0.0, 10.0), 0.5))]);
    let (t, i) = world
        .cast_ray(DVec3::new(0.0, 0.0, 10.0), DVec3::X, 40.0)
        .unwrap();
    assert_eq!(i, 0);
    assert!((t - 19.5).abs() < 1e-12);
    assert_eq!(
        world.cast_ray(DVec3::new(20.1, 0.0, 10.0), DVec3::Y, 40.0),
        Some((0.0, 0))
    );
    assert!(world
        .cast_ray(DVec3::new(0.0, 0.0, 10.0), -DVec3::X, 40.0)
        .is_none());
    assert!(world
        .cast_ray(DVec3::new(0.0, 0.0, 10.0), DVec3::X, 19.0)
        .is_none());
}

#[test]
fn ray_casts_agree_with_parry() {
    let mut rng = ChaCha8Rng::seed_from_u64(40);
    let shapes = random_shapes(&mut rng, 40, 15.0);
    let world = World::from_obstacles(&shapes.iter().cloned().map(still).collect::<Vec<_>>());
    let (mut hits, mut disagreements) = (0, 0);
    for (i, shape) in shapes.iter().enumerate() {
        let (reference, pose) = parry_reference(shape);
        for _ in 0..500 {
            let origin = shape.center() + unit(&mut rng) * rng.random_range(0.0..30.0);
            let target = shape.center() + unit(&mut rng) * rng.random_range(0.0..8.0);
            let dir = (target - origin).normalize();
            let ray = Ray::new(origin, dir);
            let want = reference.cast_ray(&pose, &ray, 40.0, true);
            let got = world.cast_ray_to(i, origin, dir, 40.0);
            match (want, got) {
                (Some(w), Some(g)) => {
                    hits += 1;
                    // parry casts on cylinders iteratively (GJK), to about 1e-6 m.
                    assert!((w - g).abs() < 1e-5, "shape {i}: parry {w} vs {g}");
                }
                (None, None) => {}
                // Grazing rays may differ; the hit must then be on the surface.
                (w, g) => {
                    disagreements += 1;
                    let t = w.or(g).unwrap_or(0.0);
                    let p = origin + t * dir;
                    assert!(
                        world.clearance_to(i, p, 0.0).abs() < 1e-6,
                        "shape {i}: parry {w:?} vs {g:?}"
                    );
                }
            }
        }
    }
    assert!(hits > 10_000, "{hits} hits");
    assert!(
        disagreements * 1000 < hits,
        "{disagreements} grazing disagreements"
    );
}

#[test]
fn bvh_gives_the_same_answers_as_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(50);
    let shapes = random_shapes(&mut rng, 40, 60.0);
    let cfgs: Vec<ObstacleCfg> = shapes
        .iter()
        .cloned()
        .enumerate()
        .map(|(i, shape)| ObstacleCfg {
            shape,
            motion: if i % 3 == 0 {
                MotionCfg::Velocity(unit(&mut rng) * 4.0)
            } else {
                MotionCfg::Still
            },
            line: i + 1,
        })
        .collect();
    let mut world = World::from_obstacles(&cfgs);
    let mut ray_hits = 0;
    for t_s in [0.0, 2.5, 7.0] {
        world.set_time(t_s);
        for _ in 0..4000 {
            let origin = DVec3::new(
                rng.random_range(-70.0..70.0),
                rng.random_range(-70.0..70.0),
                rng.random_range(0.0..30.0),
            );
            let dir = unit(&mut rng);
            let brute = (0..world.len())
                .filter_map(|i| world.cast_ray_to(i, origin, dir, 40.0).map(|t| (t, i)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let bvh = world.cast_ray(origin, dir, 40.0);
            assert_eq!(bvh.map(|h| h.0), brute.map(|h| h.0));
            // The lidar's path: a fan of rays from one origin.
            let fan = world.ray_fan(origin, 40.0);
            assert_eq!(fan.cast(dir, 40.0).map(|h| h.0), brute.map(|h| h.0));
            ray_hits += usize::from(bvh.is_some());

            let r = 0.3;
            let brute = (0..world.len())
                .map(|i| (world.clearance_to(i, origin, r), i))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            assert_eq!(world.clearance(origin, r).map(|c| c.0), brute.map(|c| c.0));

            let p1 = origin + unit(&mut rng) * rng.random_range(0.0..10.0);
            let brute = (0..world.len())
                .filter_map(|i| world.sweep_to(i, origin, p1, r).map(|f| (f, i)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            assert_eq!(world.sweep(origin, p1, r).map(|s| s.0), brute.map(|s| s.0));
        }
    }
    assert!(ray_hits > 1000, "{ray_hits} hits");
}

#[test]
fn empty_world_answers_nothing() {
    let mut world = World::from_obstacles(&[]);
    world.set_time(3.0);
    assert!(world.is_empty());
    assert_eq!(world.time_s(), 3.0);
    assert!(world.cast_ray(DVec3::ZERO, DVec3::X, 100.0).is_none());
    assert!(world.clearance(DVec3::ZERO, 0.3).is_none());
    assert!(world.sweep(DVec3::ZERO, DVec3::X, 0.3).is_none());
}

#[test]
fn moving_obstacles_are_where_their_motion_says() {
    let path = vec![
        DVec3::new(0.0, 0.0, 10.0),
        DVec3::new(10.0, 0.0, 10.0),
        DVec3::new(10.0, 20.0, 10.0),
    ];
    let cfgs = vec![
        ObstacleCfg {
            shape: sphere(DVec3::new(150.0, 0.0, 10.0), 0.5),
            motion: MotionCfg::Velocity(DVec3::new(-3.0, 0.0, 0.0)),
            line: 1,
        },
        ObstacleCfg {
            shape: boxed(path[0], DVec3::splat(1.0), 20.0),
            motion: MotionCfg::Path {
                points: path,
                speed_mps: 2.0,
            },
            line: 2,
        },
        still(cylinder(DVec3::new(60.0, 11.5, 7.5), 10.0, 15.0, DVec3::Z)),
    ];
    let mut world = World::from_obstacles(&cfgs);
    assert!(world.obstacle(0).moving && world.obstacle(1).moving && !world.obstacle(2).moving);
    // (time, sphere centre, box centre, box velocity): the box drives 10 m
    // along +x, then 20 m along +y at 2 m/s, and rests after 15 s.
    let expected = [
        (
            0.0,
            150.0,
            DVec3::new(0.0, 0.0, 10.0),
            DVec3::new(2.0, 0.0, 0.0),
        ),
        (
            2.5,
            142.5,
            DVec3::new(5.0, 0.0, 10.0),
            DVec3::new(2.0, 0.0, 0.0),
        ),
        (
            10.0,
            120.0,
            DVec3::new(10.0, 10.0, 10.0),
            DVec3::new(0.0, 2.0, 0.0),
        ),
        (40.0, 30.0, DVec3::new(10.0, 20.0, 10.0), DVec3::ZERO),
        (
            7.5,
            127.5,
            DVec3::new(10.0, 5.0, 10.0),
            DVec3::new(0.0, 2.0, 0.0),
        ),
    ];
    for (t, sphere_x, box_c, box_v) in expected {
        world.set_time(t);
        let s = world.obstacle(0);
        assert!(
            (s.center_m - DVec3::new(sphere_x, 0.0, 10.0)).length() < 1e-12,
            "t {t}"
        );
        assert_eq!(s.vel_mps, DVec3::new(-3.0, 0.0, 0.0));
        let b = world.obstacle(1);
        assert!(
            (b.center_m - box_c).length() < 1e-12,
            "t {t}: {}",
            b.center_m
        );
        assert!((b.vel_mps - box_v).length() < 1e-12, "t {t}");
        assert_eq!(world.obstacle(2).center_m, DVec3::new(60.0, 11.5, 7.5));
        // The queries see the moved shapes (the BVH is refitted): a ray along
        // -x from 5 m beyond the sphere's centre hits it at 4.5 m.
        let from = DVec3::new(sphere_x + 5.0, 0.0, 10.0);
        let (d, i) = world.cast_ray(from, -DVec3::X, 4.9).unwrap();
        assert_eq!(i, 0);
        assert!((d - 4.5).abs() < 1e-9);
        let (c, i) = world
            .clearance(box_c + DVec3::new(0.0, 0.0, 3.0), 0.0)
            .unwrap();
        assert_eq!(i, 1);
        assert!((c - 2.5).abs() < 1e-9);
        match world.geometry(0) {
            escapefield_onboard::geometry::Geometry::Sphere { center_m, radius_m } => {
                assert_eq!(center_m, s.center_m);
                assert_eq!(radius_m, 0.5);
            }
            g => panic!("sphere expected, got {g:?}"),
        }
    }
    // Where the sphere was at t = 0 there is nothing any more.
    assert!(world
        .cast_ray(DVec3::new(155.0, 0.0, 10.0), -DVec3::X, 10.0)
        .is_none());
}

#[test]
fn sweep_catches_a_thin_wall_at_25_mps() {
    // Wall 0.2 m thick at x = 10 (faces at 9.9 and 10.1), 20 m wide and high.
    let world = World::from_obstacles(&[still(boxed(
        DVec3::new(10.0, 0.0, 10.0),
        DVec3::new(0.2, 20.0, 20.0),
        0.0,
    ))]);
    let r = 0.3;
    // 25 m/s with 2 ms steps: 5 cm per step; contact at x = 9.9 - 0.3 = 9.6.
    let step = DVec3::new(25.0 * 0.002, 0.0, 0.0);
    let mut p = DVec3::new(0.0, 0.0, 10.0);
    let mut contact = None;
    for _ in 0..400 {
        if let Some((f, i)) = world.sweep(p, p + step, r) {
            contact = Some((p + f * step, i));
            break;
        }
        p += step;
    }
    let (at, which) = contact.unwrap();
    assert_eq!(which, 0);
    assert!((at.x - 9.6).abs() < 1e-9, "{at}");
    // One 1 m step from 9.5 to 10.5: both ends clear the wall (0.4 m from a
    // face), the path does not; contact at 0.1 of the way.
    let (p0, p1) = (DVec3::new(9.5, 0.0, 10.0), DVec3::new(10.5, 0.0, 10.0));
    assert!(world.clearance(p0, r).unwrap().0 > 0.09);
    assert!(world.clearance(p1, r).unwrap().0 > 0.09);
    let (f, _) = world.sweep(p0, p1, r).unwrap();
    assert!((f - 0.1).abs() < 1e-9, "{f}");
    // Oblique and from the other side: also caught.
    let (f, _) = world
        .sweep(DVec3::new(10.5, -0.5, 9.0), DVec3::new(9.5, 0.5, 11.0), r)
        .unwrap();
    assert!((f - 0.1).abs() < 1e-9, "{f}");
    // Beside the wall's end (y = 10) with 0.05 m to spare: no contact.
    assert!(world
        .sweep(
            DVec3::new(9.0, 10.35, 10.0),
            DVec3::new(11.0, 10.35, 10.0),
            r
        )
        .is_none());
    // Starting in contact: fraction 0.
    assert_eq!(
        world.sweep(DVec3::new(9.8, 0.0, 10.0), DVec3::new(8.0, 0.0, 10.0), r),
        Some((0.0, 0))
    );
}

#[test]
fn sweep_grazing_a_sphere_decides_by_the_gap() {
    let world = World::from_obstacles(&[still(sphere(DVec3::ZERO, 2.0))]);
    let r = 0.3;
    for (offset, hits) in [(2.3 + 1e-6, false), (2.3 - 1e-6, true), (0.0, true)] {
        let got = world.sweep(
            DVec3::new(-5.0, offset, 0.0),
            DVec3::new(5.0, offset, 0.0),
            r,
        );
        assert_eq!(got.is_some(), hits, "offset {offset}");
    }
    // Head-on: contact 2.3 m before the centre, at 2.7 m of 10 m.
    let (f, _) = world
        .sweep(DVec3::new(-5.0, 0.0, 0.0), DVec3::new(5.0, 0.0, 0.0), r)
        .unwrap();
    assert!((f - 0.27).abs() < 1e-9);
}

#[test]
fn sweep_contact_is_first_touch_for_random_segments() {
    let mut rng = ChaCha8Rng::seed_from_u64(60);
    let shapes = random_shapes(&mut rng, 30, 10.0);
    let world = World::from_obstacles(&shapes.iter().cloned().map(still).collect::<Vec<_>>());
    let mut contacts = 0;
    for (i, shape) in shapes.iter().enumerate() {
        let c = shape.center();
        for _ in 0..200 {
            let p0 = c + unit(&mut rng) * rng.random_range(5.0..20.0);
            let p1 = c + unit(&mut rng) * rng.random_range(0.0..20.0);
            let r = rng.random_range(0.0..1.0);
            let gap0 = world.clearance_to(i, p0, r);
            let got = world.sweep_to(i, p0, p1, r);
            // Dense samples before the contact (or along all of a miss) are clear.
            let end = got.unwrap_or(1.0);
            for k in 0..=200 {
                let f = end * k as f64 / 200.0;
                let gap = world.clearance_to(i, p0 + f * (p1 - p0), r);
                assert!(
                    gap > -1e-9 || gap0 <= 0.0,
                    "obstacle {i}: gap {gap} at {f} before {got:?}"
                );
            }
            if let Some(f) = got {
                if gap0 > 0.0 {
                    contacts += 1;
                    let gap = world.clearance_to(i, p0 + f * (p1 - p0), r);
                    assert!(gap.abs() < 1e-6, "obstacle {i}: gap {gap} at contact");
                }
            }
        }
    }
    assert!(contacts > 1000, "{contacts} contacts");
}

#[test]
fn worlds_and_fans_can_go_to_other_threads() {
    fn send_sync<T: Send + Sync + Clone>() {}
    send_sync::<World>();
    send_sync::<escapefield_world::obstacles::RayFan>();
}
