//! [`describe`]: the obstacles as the escape force sees them from the drone,
//! in the follow frame, grouped where the drone cannot pass between them.

use std::f64::consts::FRAC_PI_2;

use glam::{DVec2, DVec3};

use super::obstacle::SUPPORT_TIE_M;
use super::view::{Edge, ObstacleView, Passage, SideEdges};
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
    /// The lowest part counted for passing under, m (world z).
    under_lo_z_m: f64,
    /// Left, right: the nearest along the axis of its parts that lie beside
    /// the drone in the way of a side-step to that side ([`beside`]), m;
    /// infinite when none does.
    beside_along_m: [f64; 2],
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
    describe_with(
        obstacles,
        drone_m,
        frame,
        drone_radius_m,
        clearance_m,
        Grouping::default(),
    )
}

/// How [`describe_with`] measures a group's edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Grouping {
    /// A group's over and under edges count only the members that reach
    /// within twice the corridor's half-width of the travel line (laterally
    /// within `2 w`, at any height; all members when none does): a tall member beside the
    /// road, grouped with a low wall across it, does not make the wall too
    /// tall to climb. For a point cluster the same holds of its points.
    /// Default false: every member counts, as for the sides.
    pub vertical_in_band: bool,
    /// A side is no way past when a part of the view lies in the way of a
    /// side-step to it: beside the drone, nearer than the corridor entry and
    /// no farther ahead than it is to the side, at the drone's height (a
    /// block beside the road that a wall across it meets; a canyon wall the
    /// block at the road's end meets): that side's edge is then infinite.
    /// Default false: the side's far edge is that of its farthest part.
    pub beside_blocks_side: bool,
}

/// [`describe`], with the group edges measured as `grouping` says.
pub fn describe_with(
    obstacles: &[TrackedObstacle],
    drone_m: DVec3,
    frame: &FollowFrame,
    drone_radius_m: f64,
    clearance_m: f64,
    grouping: Grouping,
) -> Vec<ObstacleView> {
    let frame_ok = frame.e_par.is_finite() && frame.e_perp.is_finite() && frame.e_z.is_finite();
    if !drone_m.is_finite() || !frame_ok {
        return Vec::new();
    }
    let w = finite_nonneg(drone_radius_m) + finite_nonneg(clearance_m);
    let singles: Vec<(usize, Single)> = obstacles
        .iter()
        .enumerate()
        .filter_map(|(i, o)| single(o, drone_m, frame, w, grouping).map(|s| (i, s)))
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
        views.push(group_view(
            obstacles, &singles, &members, drone_m, frame, w, grouping,
        ));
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
fn single(
    o: &TrackedObstacle,
    drone_m: DVec3,
    frame: &FollowFrame,
    w: f64,
    grouping: Grouping,
) -> Option<Single> {
    let s = match &o.shape {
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
            let along = |dir: DVec3| (g.support_point(dir, drone_m) - drone_m).dot(frame.e_par);
            let (along_lo_m, along_hi_m) = (along(-frame.e_par), along(frame.e_par));
            // A shape wholly to one side beyond w, at the drone's height: its
            // nearest part along the axis, if beside.
            let at_height = lo_m.z <= drone_m.z + w && hi_m.z >= drone_m.z - w;
            let beside_along_m: [f64; 2] = std::array::from_fn(|k| {
                let near_lateral_m = -edges[1 - k].offset_m;
                let along_m = along_lo_m.max(-w);
                let is_beside = grouping.beside_blocks_side
                    && at_height
                    && along_hi_m >= -w
                    && beside(along_m, near_lateral_m, w);
                if is_beside {
                    along_m
                } else {
                    f64::INFINITY
                }
            });
            let nearest_m = g.nearest_point(drone_m);
            Single {
                nearest_m,
                d1_m: (nearest_m - drone_m).length(),
                a_m,
                edges,
                lo_m,
                hi_m,
                under_lo_z_m: lo_m.z,
                beside_along_m,
            }
        }
        ObstacleShape::Points(pts) => points_single(pts, drone_m, frame, w, grouping)?,
    };
    let finite = s.nearest_m.is_finite()
        && s.d1_m.is_finite()
        && !s.a_m.is_nan()
        && !s.under_lo_z_m.is_nan()
        && s.edges
            .iter()
            .all(|e| e.offset_m.is_finite() && e.along_m.is_finite());
    finite.then_some(s)
}

/// The band whose parts count for a view's top and bottom
/// ([`Grouping::vertical_in_band`]) is this many times the corridor's
/// half-width `w` either side of the travel line: a pole just outside the
/// corridor, that the drone drifting aside while it climbs could meet, still
/// counts (with the corridor's own width the top of a short pole in it,
/// beside a taller one, changed with every metre the drone moved sideways,
/// and the side chosen with it: three `forest` runs at 15 m/s lost).
const VERTICAL_BAND_PER_W: f64 = 2.0;

/// The half-width of that band, m.
fn band_m(w: f64) -> f64 {
    VERTICAL_BAND_PER_W * w
}

/// A surface this much nearer along the axis than the corridor entry comes
/// toward the drone beside the corridor, m (above the lidar's range noise).
const BESIDE_NEARER_M: f64 = 0.5;

/// Whether a surface at `along_m` ahead and `lateral_m` to one side of the
/// drone (at its height) lies beside it in the way of a side-step to that
/// side: beyond the corridor's half-width `w`, no farther ahead than it is
/// to the side (a side-step sideways as fast as on reaches it first) and
/// not behind the drone. It blocks that side of a view whose corridor entry
/// is more than [`BESIDE_NEARER_M`] farther ahead.
fn beside(along_m: f64, lateral_m: f64, w: f64) -> bool {
    lateral_m > w && along_m >= -w && along_m <= lateral_m
}

/// [`single`] for a point cluster, in two passes over its points: the
/// nearest point, the corridor entry, the bounds and the largest offset to
/// each side (over all points and over those not cut; over and under, with
/// `grouping.vertical_in_band`, over the points laterally within `2 w` of
/// the travel line where there are any); then, for each side, of the points
/// that tie for it the one nearest to the drone; with `grouping.beside_blocks_side`,
/// the nearest along the axis of the points beside the drone to the left
/// and to the right ([`beside`], at the drone's height).
fn points_single(
    pts: &[SurfacePoint],
    drone_m: DVec3,
    frame: &FollowFrame,
    w: f64,
    grouping: Grouping,
) -> Option<Single> {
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
    // over and under of the points within 2 w of the travel line (all, known)
    let mut band_all = [f64::NEG_INFINITY; 2];
    let mut band_known = [f64::NEG_INFINITY; 2];
    let mut band_lo_z = f64::INFINITY;
    let mut beside_along = [f64::INFINITY; 2];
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
        if grouping.beside_blocks_side && r.z.abs() <= w {
            for k in 0..2 {
                if r.x < beside_along[k] && beside(r.x, side[k], w) {
                    beside_along[k] = r.x;
                }
            }
        }
        if grouping.vertical_in_band && r.y.abs() <= band_m(w) {
            band_lo_z = band_lo_z.min(p.pos_m.z);
            for k in 0..2 {
                band_all[k] = band_all[k].max(side[2 + k]);
                if !p.cut {
                    band_known[k] = band_known[k].max(side[2 + k]);
                }
            }
        }
    }
    let mut under_lo_z = lo.z;
    if grouping.vertical_in_band && band_lo_z.is_finite() {
        max_all[2..].copy_from_slice(&band_all);
        max_known[2..].copy_from_slice(&band_known);
        under_lo_z = band_lo_z;
    }
    let in_band =
        |r: DVec3| !grouping.vertical_in_band || !band_lo_z.is_finite() || r.y.abs() <= band_m(w);
    let mut best = [(f64::INFINITY, 0.0f64); 4]; // (distance^2, along) of the tie-break point
    for p in pts {
        let rel = p.pos_m - drone_m;
        let r = frame.to_frame(rel);
        let side = [r.y, -r.y, r.z, -r.z];
        let d2 = rel.length_squared();
        for k in 0..4 {
            if (k < 2 || in_band(r)) && side[k] >= max_all[k] - SUPPORT_TIE_M && d2 < best[k].0 {
                best[k] = (d2, r.x);
            }
        }
    }
    let edges: [RawEdge; 4] = std::array::from_fn(|k| RawEdge {
        offset_m: max_all[k],
        along_m: best[k].1,
        cut: max_known[k] < max_all[k] - SUPPORT_TIE_M,
    });
    Some(Single {
        nearest_m: nearest.1,
        d1_m: nearest.0.sqrt(),
        a_m,
        edges,
        lo_m: lo,
        hi_m: hi,
        under_lo_z_m: under_lo_z,
        beside_along_m: beside_along,
    })
}

fn group_view(
    obstacles: &[TrackedObstacle],
    singles: &[(usize, Single)],
    members: &[usize],
    drone_m: DVec3,
    frame: &FollowFrame,
    w: f64,
    grouping: Grouping,
) -> ObstacleView {
    let mut nearest = &singles[members[0]].1;
    let mut a_m = f64::INFINITY;
    let mut vel_mps = DVec3::ZERO;
    // Laterally within 2 w of the travel line (an extent cut by the sensor counts).
    let in_band =
        |s: &Single| !(s.edges[0].offset_m < -band_m(w) || s.edges[1].offset_m < -band_m(w));
    let vertical: Vec<usize> =
        if grouping.vertical_in_band && members.iter().any(|&k| in_band(&singles[k].1)) {
            members
                .iter()
                .copied()
                .filter(|&k| in_band(&singles[k].1))
                .collect()
        } else {
            members.to_vec()
        };
    let mut lo_z = f64::INFINITY;
    for &k in &vertical {
        lo_z = lo_z.min(singles[k].1.under_lo_z_m);
    }
    for &k in members {
        let s = &singles[k].1;
        if s.d1_m < nearest.d1_m {
            nearest = s;
        }
        a_m = a_m.min(s.a_m);
        let v = obstacles[singles[k].0].vel_mps;
        if v.is_finite() && v.length_squared() > vel_mps.length_squared() {
            vel_mps = v;
        }
    }
    // (the edge, the edge as far as seen)
    let side_edge = |side: usize, members: &[usize]| -> (Edge, Edge) {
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
    // A part beside the drone nearer than the corridor entry: no way past on that side.
    let blocked = |k: usize| {
        members
            .iter()
            .any(|&m| singles[m].1.beside_along_m[k] < a_m - BESIDE_NEARER_M)
    };
    let no_way = Edge {
        offset_m: f64::INFINITY,
        alpha_rad: FRAC_PI_2,
    };
    let (left, seen_left) = if blocked(0) {
        (no_way, no_way)
    } else {
        side_edge(0, members)
    };
    let (right, seen_right) = if blocked(1) {
        (no_way, no_way)
    } else {
        side_edge(1, members)
    };
    let (over, seen_over) = side_edge(2, &vertical);
    let (mut under, mut seen_under) = side_edge(3, &vertical);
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
        passage: passage(singles, members),
    }
}

/// The passage between a group's members whose middle lies nearest to the
/// travel line ([`Passage`]): the members' lateral extents, `[-right,
/// left]` (unbounded on a side whose edge the sensor cut), merged; `None`
/// for fewer than two members or where they leave no gap between them.
fn passage(singles: &[(usize, Single)], members: &[usize]) -> Option<Passage> {
    if members.len() < 2 {
        return None;
    }
    let mut spans: Vec<(f64, f64)> = members
        .iter()
        .map(|&k| {
            let e = &singles[k].1.edges;
            let lo = if e[1].cut {
                f64::NEG_INFINITY
            } else {
                -e[1].offset_m
            };
            let hi = if e[0].cut {
                f64::INFINITY
            } else {
                e[0].offset_m
            };
            (lo, hi)
        })
        .collect();
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best: Option<Passage> = None;
    let mut reach_hi = spans[0].1;
    for &(lo, hi) in &spans[1..] {
        if lo > reach_hi {
            let p = Passage {
                right_m: reach_hi,
                left_m: lo,
            };
            if best.is_none_or(|b| p.middle_m().abs() < b.middle_m().abs()) {
                best = Some(p);
            }
        }
        reach_hi = reach_hi.max(hi);
    }
    best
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
