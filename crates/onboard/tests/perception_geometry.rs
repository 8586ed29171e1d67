//! `Geometry` queries against brute force on seeded random shapes and points.

#[path = "perception_util/scan.rs"]
mod scan;

use escapefield_onboard::geometry::Geometry;
use glam::DVec3;
use scan::Noise;

fn random_shape(n: &mut Noise) -> Geometry {
    let c = DVec3::new(n.normal() * 5.0, n.normal() * 5.0, 5.0 + n.normal() * 3.0);
    match (n.uniform() * 3.0) as u32 {
        0 => Geometry::Sphere {
            center_m: c,
            radius_m: 0.2 + 4.0 * n.uniform(),
        },
        1 => Geometry::Cylinder {
            center_m: c,
            axis: DVec3::new(n.normal(), n.normal(), n.normal()).normalize(),
            radius_m: 0.2 + 4.0 * n.uniform(),
            half_length_m: 0.2 + 5.0 * n.uniform(),
        },
        _ => Geometry::Box {
            center_m: c,
            half_extents_m: DVec3::new(
                0.2 + 4.0 * n.uniform(),
                0.2 + 4.0 * n.uniform(),
                0.2 + 4.0 * n.uniform(),
            ),
            yaw_rad: 6.0 * n.uniform(),
        },
    }
}

/// Lattice cells per side of the bounds.
const CELLS: usize = 40;

/// The points of a lattice over the shape's bounds that lie inside it, and
/// the lattice's cell diagonal (no surface point is further from a lattice
/// point than that, m).
fn inside_points(g: &Geometry) -> (Vec<DVec3>, f64) {
    let (lo, hi) = g.aabb();
    let step = (hi - lo) / CELLS as f64;
    let mut pts = Vec::new();
    for i in 0..=CELLS {
        for j in 0..=CELLS {
            for k in 0..=CELLS {
                let p = lo + step * DVec3::new(i as f64, j as f64, k as f64);
                if g.distance(p) <= 1e-12 {
                    pts.push(p);
                }
            }
        }
    }
    (pts, step.length())
}

#[test]
fn nearest_point_is_on_the_surface_at_the_distance() {
    let mut n = Noise::new(1);
    for _ in 0..300 {
        let g = random_shape(&mut n);
        for _ in 0..20 {
            let p = g.center() + DVec3::new(n.normal(), n.normal(), n.normal()) * 6.0;
            let d = g.distance(p);
            let q = g.nearest_point(p);
            assert!(g.distance(q).abs() < 1e-9, "{g:?} {p} -> {q}");
            assert!(
                ((p - q).length() - d.abs()).abs() < 1e-9,
                "{g:?} {p}: {d} vs {}",
                (p - q).length()
            );
        }
    }
}

#[test]
fn distance_outside_is_the_minimum_over_inside_samples() {
    let mut n = Noise::new(2);
    for _ in 0..30 {
        let g = random_shape(&mut n);
        let (pts, cell) = inside_points(&g);
        let p = g.center() + DVec3::new(n.normal(), n.normal(), n.normal()).normalize() * 12.0;
        let d = g.distance(p);
        let sampled = pts
            .iter()
            .map(|q| (*q - p).length())
            .fold(f64::INFINITY, f64::min);
        assert!(d <= sampled + 1e-9, "{g:?}: {d} > sampled {sampled}");
        assert!(sampled - d <= cell, "{g:?}: {d} vs sampled {sampled}");
    }
}

#[test]
fn support_bounds_every_point_and_is_reached() {
    let mut n = Noise::new(3);
    for _ in 0..30 {
        let g = random_shape(&mut n);
        let (pts, cell) = inside_points(&g);
        let (lo, hi) = g.aabb();
        for _ in 0..10 {
            let dir = DVec3::new(n.normal(), n.normal(), n.normal()).normalize();
            let s = g.support(dir);
            let best = pts
                .iter()
                .map(|q| q.dot(dir))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(best <= s + 1e-9);
            assert!(s - best <= cell, "{g:?} {dir}: {s} vs {best}");
            let sp = g.support_point(dir, DVec3::ZERO);
            assert!((sp.dot(dir) - s).abs() < 1e-9, "support point reaches it");
            assert!(g.distance(sp).abs() < 1e-9);
        }
        for q in &pts {
            assert!(q.cmpge(lo - 1e-9).all() && q.cmple(hi + 1e-9).all());
        }
        // The aabb is tight: its faces are the supports along the axes.
        assert!((hi.x - g.support(DVec3::X)).abs() < 1e-9);
        assert!((lo.z + g.support(-DVec3::Z)).abs() < 1e-9);
    }
}

#[test]
fn ray_cast_lands_on_the_surface() {
    let mut n = Noise::new(4);
    let mut hits = 0;
    for _ in 0..300 {
        let g = random_shape(&mut n);
        let o = g.center() + DVec3::new(n.normal(), n.normal(), n.normal()).normalize() * 15.0;
        let target = g.center() + DVec3::new(n.normal(), n.normal(), n.normal());
        let dir = (target - o).normalize();
        match g.ray_cast(o, dir) {
            Some(t) => {
                hits += 1;
                assert!(g.distance(o + dir * t).abs() < 1e-7, "{g:?}");
                // Just before the hit the ray is outside.
                assert!(g.distance(o + dir * (t - 1e-3)) > 0.0);
            }
            None => {
                // A miss: the ray's samples all stay outside.
                for k in 0..3000 {
                    assert!(g.distance(o + dir * (k as f64 * 0.01)) > -1e-9);
                }
            }
        }
        assert_eq!(g.ray_cast(g.center(), dir), Some(0.0), "from inside");
    }
    assert!(hits > 100);
}
