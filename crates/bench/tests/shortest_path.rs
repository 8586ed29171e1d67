//! The shortest-path search returns the known optimum on hand-made scenes.

use escapefield_bench::shortest::{shortest_path, PathQuery};
use escapefield_scenario::{MotionCfg, ObstacleCfg, ShapeCfg};
use escapefield_world::World;
use glam::{DVec2, DVec3};

const R: f64 = 0.3;
const D0: f64 = 1.0;

fn boxed(center: DVec3, size: DVec3) -> ObstacleCfg {
    ObstacleCfg {
        shape: ShapeCfg::Box {
            center,
            size_m: size,
            yaw_deg: 0.0,
        },
        motion: MotionCfg::Still,
        line: 0,
    }
}

fn upright(center: DVec3, radius_m: f64, length_m: f64) -> ObstacleCfg {
    ObstacleCfg {
        shape: ShapeCfg::Cylinder {
            center,
            radius_m,
            length_m,
            axis: DVec3::Z,
        },
        motion: MotionCfg::Still,
        line: 0,
    }
}

/// Length of the shortest path from `p` to `q` (2-D) around a disc of radius
/// `rho` centred at `c` that blocks the chord: tangent, arc, tangent.
fn around_disc(p: DVec2, q: DVec2, c: DVec2, rho: f64) -> f64 {
    let (dp, dq) = (p.distance(c), q.distance(c));
    let tp = (dp * dp - rho * rho).sqrt();
    let tq = (dq * dq - rho * rho).sqrt();
    let angle = (p - c).angle_to(q - c).abs();
    let arc = angle - (rho / dp).acos() - (rho / dq).acos();
    tp + tq + rho * arc
}

/// Arc length from the tangent point of `p` on the circle (c, rho) to the circle's
/// point in direction `top` (unit), plus the tangent: the way from `p` onto the
/// circle as far as its point in direction `top`.
fn onto_circle(p: DVec2, c: DVec2, rho: f64, top: DVec2) -> f64 {
    let d = p.distance(c);
    let t = (d * d - rho * rho).sqrt();
    let angle = (p - c).angle_to(top).abs();
    t + rho * (angle - (rho / d).acos())
}

#[test]
fn empty_world_gives_the_straight_line() {
    let world = World::from_obstacles(&[]);
    let a = DVec3::new(0.0, 0.0, 10.0);
    let b = DVec3::new(300.0, 40.0, 25.0);
    let q = PathQuery::new(&world, a, b, R, D0, (10.0, 120.0));
    let p = shortest_path(&q).unwrap();
    let straight = a.distance(b);
    assert!(
        (p.length_m - straight).abs() < 1e-9,
        "{} vs {straight}",
        p.length_m
    );
    assert_eq!(p.points_m.len(), 2);
}

#[test]
fn one_wall_too_tall_to_climb_is_passed_by_the_analytic_side_detour() {
    // A wall 2 m thick (x in [99, 101]), 20 m wide (y in [-6, 14]), 200 m tall;
    // ceiling 60 m. The shortest way from (0,0,10) to (200,0,10) passes its nearer
    // edge y = -6 in the horizontal plane: around the inflated corners (radius 1.3 m)
    // of the rectangle [99, 101] x [-6, 14]: tangent, quarter arcs, the 2 m face, tangent.
    let world = World::from_obstacles(&[boxed(
        DVec3::new(100.0, 4.0, 100.0),
        DVec3::new(2.0, 20.0, 200.0),
    )]);
    let a = DVec3::new(0.0, 0.0, 10.0);
    let b = DVec3::new(200.0, 0.0, 10.0);
    let q = PathQuery::new(&world, a, b, R, D0, (10.0, 60.0));
    let p = shortest_path(&q).unwrap();
    let rho = R + D0;
    let down = DVec2::new(0.0, -1.0);
    let expected = onto_circle(DVec2::new(0.0, 0.0), DVec2::new(99.0, -6.0), rho, down)
        + 2.0
        + onto_circle(DVec2::new(200.0, 0.0), DVec2::new(101.0, -6.0), rho, down);
    // analytic: 2 * (sqrt(99^2 + 6^2 - 1.3^2) + 1.3 * (angle - acos)) + 2 = 200.689 m
    eprintln!(
        "found {:.4} m, analytic {:.4} m, {} expansions",
        p.length_m, expected, p.expansions
    );
    assert!(
        (p.length_m - expected).abs() < 0.02,
        "found {:.4} m, analytic {:.4} m",
        p.length_m,
        expected
    );
    assert!(
        p.points_m.iter().all(|v| (v.z - 10.0).abs() < 0.05),
        "stays level"
    );
    assert!(q.path_free(&p.points_m));
}

#[test]
fn one_wide_low_wall_is_passed_by_the_analytic_climb_over() {
    // A wall 4 m thick (x in [98, 102]), 400 m wide, 14 m tall. From (0,0,10) to
    // (200,0,10): over its inflated top edges (radius 1.3 m) in the x-z plane.
    let world = World::from_obstacles(&[boxed(
        DVec3::new(100.0, 0.0, 7.0),
        DVec3::new(4.0, 400.0, 14.0),
    )]);
    let a = DVec3::new(0.0, 0.0, 10.0);
    let b = DVec3::new(200.0, 0.0, 10.0);
    let q = PathQuery::new(&world, a, b, R, D0, (10.0, 120.0));
    let p = shortest_path(&q).unwrap();
    let rho = R + D0;
    let up = DVec2::new(0.0, 1.0);
    let expected = onto_circle(DVec2::new(0.0, 10.0), DVec2::new(98.0, 14.0), rho, up)
        + 4.0
        + onto_circle(DVec2::new(200.0, 10.0), DVec2::new(102.0, 14.0), rho, up);
    eprintln!(
        "found {:.4} m, analytic {:.4} m, {} expansions",
        p.length_m, expected, p.expansions
    );
    assert!(
        (p.length_m - expected).abs() < 0.02,
        "found {:.4} m, analytic {:.4} m",
        p.length_m,
        expected
    );
    let top = p.points_m.iter().map(|v| v.z).fold(0.0, f64::max);
    assert!((top - (14.0 + rho)).abs() < 0.05, "tops out at {top:.3} m");
}

#[test]
fn one_tall_pole_is_passed_by_tangent_arc_tangent() {
    // An upright cylinder r = 5 m centred 2 m left of the line, 300 m tall.
    let world = World::from_obstacles(&[upright(DVec3::new(80.0, 2.0, 150.0), 5.0, 300.0)]);
    let a = DVec3::new(0.0, 0.0, 10.0);
    let b = DVec3::new(160.0, 0.0, 10.0);
    let q = PathQuery::new(&world, a, b, R, D0, (10.0, 60.0));
    let p = shortest_path(&q).unwrap();
    let expected = around_disc(
        DVec2::new(0.0, 0.0),
        DVec2::new(160.0, 0.0),
        DVec2::new(80.0, 2.0),
        5.0 + R + D0,
    );
    eprintln!(
        "found {:.4} m, analytic {:.4} m, {} expansions",
        p.length_m, expected, p.expansions
    );
    assert!(
        (p.length_m - expected).abs() < 0.02,
        "found {:.4} m, analytic {:.4} m",
        p.length_m,
        expected
    );
}

#[test]
fn a_gap_narrower_than_a_cell_is_found() {
    // Two tall poles r = 3 m with 3.0 m between their surfaces: 0.4 m of free
    // width beyond the inflation (2 x 1.3 m), less than the 2 m cell. The straight
    // line through the gap's middle is the optimum.
    let world = World::from_obstacles(&[
        upright(DVec3::new(100.0, 4.5 + 0.37, 150.0), 3.0, 300.0),
        upright(DVec3::new(100.0, -4.5 + 0.37, 150.0), 3.0, 300.0),
    ]);
    let a = DVec3::new(0.0, 0.37, 10.0);
    let b = DVec3::new(200.0, 0.37, 10.0);
    let q = PathQuery::new(&world, a, b, R, D0, (10.0, 60.0));
    let p = shortest_path(&q).unwrap();
    assert!((p.length_m - 200.0).abs() < 1e-6, "{}", p.length_m);
    // a gap 0.2 m too narrow: around (or over the 300 m poles: not within the ceiling)
    let world = World::from_obstacles(&[
        upright(DVec3::new(100.0, 4.2, 150.0), 3.0, 300.0),
        upright(DVec3::new(100.0, -4.2, 150.0), 3.0, 300.0),
    ]);
    let q = PathQuery::new(
        &world,
        DVec3::new(0.0, 0.0, 10.0),
        DVec3::new(200.0, 0.0, 10.0),
        R,
        D0,
        (10.0, 60.0),
    );
    let p = shortest_path(&q).unwrap();
    assert!(p.length_m > 200.5, "{}", p.length_m);
    assert!(q.path_free(&p.points_m));
}

#[test]
fn no_path_when_the_corridor_is_walled_off() {
    use escapefield_bench::shortest::Corridor;
    // A wall 100 m wide and 200 m tall across a corridor 30 m either side of the road.
    let world = World::from_obstacles(&[boxed(
        DVec3::new(100.0, 0.0, 100.0),
        DVec3::new(2.0, 100.0, 200.0),
    )]);
    let mut q = PathQuery::new(
        &world,
        DVec3::new(0.0, 0.0, 10.0),
        DVec3::new(200.0, 0.0, 10.0),
        R,
        D0,
        (10.0, 120.0),
    );
    q.corridor = Some(Corridor::band(
        vec![DVec2::new(0.0, 0.0), DVec2::new(200.0, 0.0)],
        30.0,
    ));
    assert!(shortest_path(&q).is_none());
}
