//! [`describe`]: the obstacles as the escape force sees them from the drone,
//! in the follow frame, grouped where the drone cannot pass between them.

use std::f64::consts::FRAC_PI_2;

use glam::{DVec2, DVec3};

use super::obstacle::SUPPORT_TIE_M;
use super::view::{Edge, ObstacleView, SideEdges};
use super::{ObstacleShape, SurfacePoint, TrackedObstacle};
use crate::follow::FollowFrame;
use crate::geometry::Geometry;

/// Rays per side of the corridor's cross-section when the corridor entry of
/// a shape without a closed form (a tilted cylinder) is found by ray casting.
const CORRIDOR_RAYS_PER_SIDE: usize = 9;

/// Iterations of the alternating projection that finds the gap between two
/// exact shapes.
const GAP_ITERATIONS: usize = 64;

/// One side's far edge of one obstacle, before grouping.
#[derive(Debug, Clone, Copy)]
struct RawEdge {
    /// Displacement toward the side from the drone's centre, m.
    offset_m: f64,
    /// Along-axis distance from the drone's centre to the edge point, m.
    along_m: f64,
    /// The extent is cut by the sensor's coverage.
    cut: bool,
}

/// What [`describe`] derives of one obstacle.
#[derive(Debug, Clone, Copy)]
struct Single {
    nearest_m: DVec3,
    d1_m: f64,
    a_m: f64,
    /// left, right, over, under.
    edges: [RawEdge; 4],
    lo_m: DVec3,
    hi_m: DVec3,
}

/// The obstacles as the escape force sees them from `drone_m`, travelling
/// along `frame.e_par`, nearest first.
///
/// Obstacles whose gap is narrower than `2 (clearance_m + drone_radius_m)`
/// (the drone cannot pass between them keeping `clearance_m` from both) form
/// one view, transitively. For each view:
/// - `nearest_m`, `d1_m`: the surface point nearest to the drone's centre and
///   its distance; `beta1_rad`: the angle between `e_par` and the direction
///   to it, positive when it lies to the left (`d1 sin|beta1|` is its
///   distance from the travel line, `d1 cos(beta1)` its distance along it);
/// - `a_m`: the along-axis distance from the drone's centre to the first part
///   of the view ahead inside the corridor, the square tube of half-width
///   `w = clearance_m + drone_radius_m` around the travel line (0 when the
///   drone is already level with such a part; `f64::INFINITY` when none);
/// - far edges, whole obstacle: left `max (x - drone)·e_perp`, right
///   `max -(x - drone)·e_perp`, over `max z - drone z`, under `drone z - min z`,
///   `f64::INFINITY` when that extent is cut by the sensor's coverage, and
///   for under also when the view comes lower than `2 w` above the ground
///   (z = 0), so that the drone cannot pass beneath; `alpha_rad` =
///   `atan2(offset, along distance to the edge point)`, where of the points
///   on the edge the one nearest to the drone counts;
/// - `seen_edges`: the same where known; where cut, the largest offset seen
///   (a lower bound of the extent); under infinite as above;
/// - `vel_mps`: the member's velocity (of a group: the fastest member's).
///
/// Obstacles without points or with a non-finite description are left out;
/// a non-finite `drone_m` or `frame` gives no views. Never NaN.
///
/// ```
/// use escapefield_onboard::follow::FollowFrame;
/// use escapefield_onboard::geometry::Geometry;
/// use escapefield_onboard::perception::{describe, ObstacleShape, TrackedObstacle};
/// use glam::DVec3;
/// // The box of the paper's experiment 1, seen from 25 m before its face.
/// let b = Geometry::Box {
///     center_m: DVec3::new(137.5, 3.0, 7.5), half_extents_m: DVec3::new(12.5, 7.0, 7.5), yaw_rad: 0.0,
/// };
/// let obstacles = [TrackedObstacle { id: 2, t_s: 0.0, vel_mps: DVec3::ZERO, shape: ObstacleShape::Exact(b) }];
/// let v = &describe(&obstacles, DVec3::new(100.0, 0.0, 10.0), &FollowFrame::from_heading(0.0), 0.3, 1.0)[0];
/// assert!((v.a_m - 25.0).abs() < 1e-9 && (v.d1_m - 25.0).abs() < 1e-9);
/// assert!((v.edges.right.offset_m - 4.0).abs() < 1e-9); // edge at y = -4
/// assert!((v.edges.left.offset_m - 10.0).abs() < 1e-9);
/// assert!((v.edges.over.offset_m - 5.0).abs() < 1e-9); // top at z = 15
/// assert!((v.edges.right.alpha_rad - (4.0f64).atan2(25.0)).abs() < 1e-9);
/// assert_eq!(v.edges.under.offset_m, f64::INFINITY); // stands on the ground
/// ```
pub fn describe(
    obstacles: &[TrackedObstacle],
    drone_m: DVec3,
    frame: &FollowFrame,
    drone_radius_m: f64,
    clearance_m: f64,
) -> Vec<ObstacleView> {
    let frame_ok = frame.e_par.is_finite() && frame.e_perp.is_finite() && frame.e_z.is_finite();
    if !drone_m.is_finite() || !frame_ok {
        return Vec::new();
    }
    let w = finite_nonneg(drone_radius_m) + finite_nonneg(clearance_m);
    let singles: Vec<(usize, Single)> = obstacles
        .iter()
        .enumerate()
        .filter_map(|(i, o)| single(o, drone_m, frame, w).map(|s| (i, s)))
        .collect();

    // Group: union-find over the pairs closer than 2 w.
    let n = singles.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for i in 0..n {
        for j in (i + 1)..n {
            let (si, sj) = (&singles[i].1, &singles[j].1);
            if aabb_gap(si.lo_m, si.hi_m, sj.lo_m, sj.hi_m) >= 2.0 * w {
                continue;
            }
            let (oi, oj) = (&obstacles[singles[i].0], &obstacles[singles[j].0]);
            if closer_than(oi, oj, 2.0 * w) {
                let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut views = Vec::new();
    for root in 0..n {
        if find(&mut parent, root) != root {
            continue;
        }
        let members: Vec<usize> = (0..n).filter(|&k| find(&mut parent, k) == root).collect();
        views.push(group_view(obstacles, &singles, &members, drone_m, frame, w));
    }
    views.sort_by(|a, b| a.d1_m.total_cmp(&b.d1_m));
    views
}

fn finite_nonneg(x: f64) -> f64 {
    if x.is_finite() {
        x.max(0.0)
    } else {
        0.0
    }
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// The gap between two axis-aligned boxes (0 when they overlap), m.
pub(crate) fn aabb_gap(lo_a: DVec3, hi_a: DVec3, lo_b: DVec3, hi_b: DVec3) -> f64 {
    let d = (lo_a - hi_b).max(lo_b - hi_a).max(DVec3::ZERO);
    d.length()
}

/// The distance from `p` to an axis-aligned box (0 inside), m.
fn point_aabb_dist(p: DVec3, lo: DVec3, hi: DVec3) -> f64 {
    (lo - p).max(p - hi).max(DVec3::ZERO).length()
}

/// Whether the gap between two obstacles is below `limit_m`.
fn closer_than(a: &TrackedObstacle, b: &TrackedObstacle, limit_m: f64) -> bool {
    match (&a.shape, &b.shape) {
        (ObstacleShape::Exact(ga), ObstacleShape::Exact(gb)) => exact_gap(ga, gb) < limit_m,
        (ObstacleShape::Points(pts), ObstacleShape::Exact(g))
        | (ObstacleShape::Exact(g), ObstacleShape::Points(pts)) => {
            pts.iter().any(|p| g.distance(p.pos_m) < limit_m)
        }
        (ObstacleShape::Points(pa), ObstacleShape::Points(pb)) => {
            let (Some((lo_a, hi_a)), Some((lo_b, hi_b))) = (a.aabb(), b.aabb()) else {
                return false;
            };
            let near_b: Vec<DVec3> = pb
                .iter()
                .map(|p| p.pos_m)
                .filter(|&p| point_aabb_dist(p, lo_a, hi_a) < limit_m)
                .collect();
            let lim2 = limit_m * limit_m;
            pa.iter()
                .map(|p| p.pos_m)
                .filter(|&p| point_aabb_dist(p, lo_b, hi_b) < limit_m)
                .any(|p| near_b.iter().any(|&q| (p - q).length_squared() < lim2))
        }
    }
}

/// Projection onto the solid shape (points inside stay), m.
fn project(g: &Geometry, p: DVec3) -> DVec3 {
    if g.distance(p) <= 0.0 {
        p
    } else {
        g.nearest_point(p)
    }
}

/// The gap between two convex solids by alternating projection (an upper
/// bound that converges to the gap; 0 when they overlap), m.
fn exact_gap(a: &Geometry, b: &Geometry) -> f64 {
    let mut p = project(a, b.center());
    let mut q = project(b, p);
    let mut gap = (p - q).length();
    for _ in 0..GAP_ITERATIONS {
        let p_next = project(a, q);
        let q_next = project(b, p_next);
        let moved = (p_next - p).length() + (q_next - q).length();
        p = p_next;
        q = q_next;
        gap = gap.min((p - q).length());
        if moved < 1e-9 || gap <= 0.0 {
            break;
        }
    }
    gap
}

/// The description of one obstacle, or `None` if it has no points or gives
/// a non-finite value.
fn single(o: &TrackedObstacle, drone_m: DVec3, frame: &FollowFrame, w: f64) -> Option<Single> {
    let (nearest_m, a_m, edges, lo_m, hi_m) = match &o.shape {
        ObstacleShape::Exact(g) => {
            let (lo_m, hi_m) = g.aabb();
            let a_m = corridor_entry_exact(g, drone_m, frame, w);
            let dirs = [frame.e_perp, -frame.e_perp, frame.e_z, -frame.e_z];
            let edges = dirs.map(|dir| {
                let x = g.support_point(dir, drone_m);
                RawEdge {
                    offset_m: (x - drone_m).dot(dir),
                    along_m: (x - drone_m).dot(frame.e_par),
                    cut: false,
                }
            });
            (g.nearest_point(drone_m), a_m, edges, lo_m, hi_m)
        }
        ObstacleShape::Points(pts) => points_single(pts, drone_m, frame, w)?,
    };
    let d1_m = (nearest_m - drone_m).length();
    let finite = nearest_m.is_finite()
        && d1_m.is_finite()
        && !a_m.is_nan()
        && edges
            .iter()
            .all(|e| e.offset_m.is_finite() && e.along_m.is_finite());
    finite.then_some(Single {
        nearest_m,
        d1_m,
        a_m,
        edges,
        lo_m,
        hi_m,
    })
}

/// [`single`] for a point cluster, in two passes over its points: the
/// nearest point, the corridor entry, the bounds and the largest offset to
/// each side (over all points and over those not cut); then, for each side,
/// of the points that tie for it the one nearest to the drone.
#[allow(clippy::type_complexity)]
fn points_single(
    pts: &[SurfacePoint],
    drone_m: DVec3,
    frame: &FollowFrame,
    w: f64,
) -> Option<(DVec3, f64, [RawEdge; 4], DVec3, DVec3)> {
    if pts.is_empty() {
        return None;
    }
    let mut nearest = (f64::INFINITY, pts[0].pos_m);
    let mut a_m = f64::INFINITY;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    // left, right, over, under
    let mut max_all = [f64::NEG_INFINITY; 4];
    let mut max_known = [f64::NEG_INFINITY; 4];
    for p in pts {
        let rel = p.pos_m - drone_m;
        let d2 = rel.length_squared();
        if d2 < nearest.0 {
            nearest = (d2, p.pos_m);
        }
        lo = lo.min(p.pos_m);
        hi = hi.max(p.pos_m);
        let r = frame.to_frame(rel);
        if r.x >= 0.0 && r.y.abs() <= w && r.z.abs() <= w {
            a_m = a_m.min(r.x);
        }
        let side = [r.y, -r.y, r.z, -r.z];
        for k in 0..4 {
            max_all[k] = max_all[k].max(side[k]);
            if !p.cut {
                max_known[k] = max_known[k].max(side[k]);
            }
        }
    }
    let mut best = [(f64::INFINITY, 0.0f64); 4]; // (distance^2, along) of the tie-break point
    for p in pts {
        let rel = p.pos_m - drone_m;
        let r = frame.to_frame(rel);
        let side = [r.y, -r.y, r.z, -r.z];
        let d2 = rel.length_squared();
        for k in 0..4 {
            if side[k] >= max_all[k] - SUPPORT_TIE_M && d2 < best[k].0 {
                best[k] = (d2, r.x);
            }
        }
    }
    let edges: [RawEdge; 4] = std::array::from_fn(|k| RawEdge {
        offset_m: max_all[k],
        along_m: best[k].1,
        cut: max_known[k] < max_all[k] - SUPPORT_TIE_M,
    });
    Some((nearest.1, a_m, edges, lo, hi))
}

fn group_view(
    obstacles: &[TrackedObstacle],
    singles: &[(usize, Single)],
    members: &[usize],
    drone_m: DVec3,
    frame: &FollowFrame,
    w: f64,
) -> ObstacleView {
    let mut nearest = &singles[members[0]].1;
    let mut a_m = f64::INFINITY;
    let mut vel_mps = DVec3::ZERO;
    let mut lo_z = f64::INFINITY;
    for &k in members {
        let s = &singles[k].1;
        if s.d1_m < nearest.d1_m {
            nearest = s;
        }
        a_m = a_m.min(s.a_m);
        lo_z = lo_z.min(s.lo_m.z);
        let v = obstacles[singles[k].0].vel_mps;
        if v.is_finite() && v.length_squared() > vel_mps.length_squared() {
            vel_mps = v;
        }
    }
    // (the edge, the edge as far as seen)
    let side_edge = |side: usize| -> (Edge, Edge) {
        let mut best = singles[members[0]].1.edges[side];
        for &k in members {
            let e = singles[k].1.edges[side];
            if e.offset_m > best.offset_m {
                best = e;
            }
        }
        let seen = Edge {
            offset_m: best.offset_m,
            alpha_rad: best.offset_m.atan2(best.along_m),
        };
        if best.cut {
            let edge = Edge {
                offset_m: f64::INFINITY,
                alpha_rad: f64::INFINITY.atan2(best.along_m),
            };
            (edge, seen)
        } else {
            (seen, seen)
        }
    };
    let (left, seen_left) = side_edge(0);
    let (right, seen_right) = side_edge(1);
    let (over, seen_over) = side_edge(2);
    let (mut under, mut seen_under) = side_edge(3);
    if lo_z < 2.0 * w {
        under = Edge {
            offset_m: f64::INFINITY,
            alpha_rad: FRAC_PI_2,
        };
        seen_under = under;
    }
    let rel = frame.to_frame(nearest.nearest_m - drone_m);
    let lateral = (rel.y * rel.y + rel.z * rel.z).sqrt();
    let beta_abs = lateral.atan2(rel.x);
    let beta1_rad = if rel.y >= 0.0 { beta_abs } else { -beta_abs };
    let mut ids: Vec<u64> = members
        .iter()
        .map(|&k| obstacles[singles[k].0].id)
        .collect();
    ids.sort_unstable();
    ObstacleView {
        members: ids,
        nearest_m: nearest.nearest_m,
        d1_m: nearest.d1_m,
        beta1_rad,
        a_m,
        edges: SideEdges {
            left,
            right,
            over,
            under,
        },
        seen_edges: SideEdges {
            left: seen_left,
            right: seen_right,
            over: seen_over,
            under: seen_under,
        },
        vel_mps,
    }
}

/// Along-axis entry of an exact shape into the corridor ahead (see
/// [`describe`]), m, or `f64::INFINITY`.
fn corridor_entry_exact(g: &Geometry, drone_m: DVec3, frame: &FollowFrame, w: f64) -> f64 {
    let upright_frame = (frame.e_z - DVec3::Z).length() < 1e-9;
    // The interval [lo, hi] of along values, clipped to along >= 0.
    let entry = |lo: f64, hi: f64| {
        if hi < 0.0 || lo > hi {
            f64::INFINITY
        } else {
            lo.max(0.0)
        }
    };
    match *g {
        Geometry::Sphere { center_m, radius_m } => {
            let c = frame.to_frame(center_m - drone_m);
            let dp = c.y - c.y.clamp(-w, w);
            let dv = c.z - c.z.clamp(-w, w);
            let d2 = dp * dp + dv * dv;
            if d2 > radius_m * radius_m {
                return f64::INFINITY;
            }
            let h = (radius_m * radius_m - d2).sqrt();
            entry(c.x - h, c.x + h)
        }
        Geometry::Cylinder {
            center_m,
            axis,
            radius_m,
            half_length_m,
        } if upright_frame && axis.truncate().length() <= 1e-9 * axis.z.abs() => {
            let c = frame.to_frame(center_m - drone_m);
            if c.z - half_length_m > w || c.z + half_length_m < -w {
                return f64::INFINITY;
            }
            let dp = (c.y - c.y.clamp(-w, w)).abs();
            if dp > radius_m {
                return f64::INFINITY;
            }
            let h = (radius_m * radius_m - dp * dp).sqrt();
            entry(c.x - h, c.x + h)
        }
        Geometry::Box {
            center_m,
            half_extents_m: he,
            yaw_rad,
        } if upright_frame => {
            let c = frame.to_frame(center_m - drone_m);
            if c.z - he.z > w || c.z + he.z < -w {
                return f64::INFINITY;
            }
            let (s, co) = yaw_rad.sin_cos();
            let ux = DVec3::new(co, s, 0.0) * he.x;
            let uy = DVec3::new(-s, co, 0.0) * he.y;
            let to2 = |v: DVec3| DVec2::new(v.dot(frame.e_par), v.dot(frame.e_perp));
            let c2 = DVec2::new(c.x, c.y);
            let (x2, y2) = (to2(ux), to2(uy));
            let poly = [c2 + x2 + y2, c2 - x2 + y2, c2 - x2 - y2, c2 + x2 - y2];
            min_along_in_strip(&poly, w)
        }
        _ => {
            let n = CORRIDOR_RAYS_PER_SIDE;
            let mut a = f64::INFINITY;
            for i in 0..n {
                for j in 0..n {
                    let fp = -w + 2.0 * w * i as f64 / (n - 1) as f64;
                    let fv = -w + 2.0 * w * j as f64 / (n - 1) as f64;
                    let o = drone_m + frame.e_perp * fp + frame.e_z * fv;
                    if let Some(t) = g.ray_cast(o, frame.e_par) {
                        a = a.min(t);
                    }
                }
            }
            a
        }
    }
}

/// The smallest `x` over a convex polygon clipped to `|y| <= w` and `x >= 0`
/// (`f64::INFINITY` when nothing is left).
fn min_along_in_strip(poly: &[DVec2], w: f64) -> f64 {
    // Half-planes n·p <= c.
    let planes = [
        (DVec2::new(0.0, 1.0), w),
        (DVec2::new(0.0, -1.0), w),
        (DVec2::new(-1.0, 0.0), 0.0),
    ];
    let mut cur: Vec<DVec2> = poly.to_vec();
    for (nrm, c) in planes {
        let mut next = Vec::with_capacity(cur.len() + 2);
        for k in 0..cur.len() {
            let p = cur[k];
            let q = cur[(k + 1) % cur.len()];
            let (dp, dq) = (nrm.dot(p) - c, nrm.dot(q) - c);
            if dp <= 0.0 {
                next.push(p);
            }
            if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
                let t = dp / (dp - dq);
                next.push(p + (q - p) * t);
            }
        }
        cur = next;
        if cur.is_empty() {
            return f64::INFINITY;
        }
    }
    cur.iter()
        .map(|p| p.x.max(0.0))
        .fold(f64::INFINITY, f64::min)
}
