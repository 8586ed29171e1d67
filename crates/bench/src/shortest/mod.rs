//! The physical limit: the shortest path from a start to a goal that keeps
//! the clearance `d0` (from a collision sphere of radius `r`) to every static
//! obstacle, stays within the altitude band and, if given, within a corridor
//! either side of the road.
//!
//! Method (documented in `docs/benchmarks.md`):
//! 1. a Lazy Theta* search (Nash, Koenig and Tovey, AAAI 2010: A* whose
//!    nodes may take any earlier node in line of sight as parent, so paths are
//!    not bound to grid directions) on a 3-D grid of `cell_m` (2 m by default),
//!    whose cells and segments are checked with the world's exact swept-sphere
//!    query ([`World::sweep`]); run twice: once with the exact inflation
//!    `r + d0 - cell/2`, optimistic: it also finds gaps narrower than a cell;
//!    its path is repaired (its vertices pushed out to the exact inflation
//!    `r + d0`); only if that fails, once more with the exact inflation (any
//!    path it finds is feasible);
//! 2. a refinement of each path in the continuous world: string pulling (drop
//!    every vertex the path can skip), then repeated subdivision and shrinking
//!    (each vertex moved toward the chord of its neighbours as far as the
//!    segments stay free), which pulls the path taut around curved and edged
//!    obstacles; the result is within centimetres of the analytic optimum on
//!    the hand-made scenes of the tests;
//! 3. a final check of every segment with the exact inflation.
//!
//! Moving obstacles are not part of the world given here: the caller builds it
//! from the static obstacles only.

mod grid;
mod refine;

use escapefield_onboard::geometry::closest_on_segment;
use escapefield_world::World;
use glam::{DVec2, DVec3};

pub use refine::path_length_m;

/// Distance to the exact inflation kept by every check, m: the path keeps
/// `d0 - CHECK_SLACK_M` at worst (a tangent to an obstacle counts as free).
pub const CHECK_SLACK_M: f64 = 1e-4;

/// Margin of the bounds test that skips a segment in [`Corridor::contains_within`], m.
const WITHIN_MARGIN_M: f64 = 1e-6;

/// Default grid cell, m.
pub const DEFAULT_CELL_M: f64 = 2.0;

/// Where the path may go in plan: a band either side of a ground polyline
/// (the road), widened by rectangles (around the obstacles, where detours are
/// needed). Points outside both are out of bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Corridor {
    /// The polyline's points (x, y), m; at least one.
    pub points_m: Vec<DVec2>,
    /// Largest horizontal distance from the polyline, m.
    pub half_width_m: f64,
    /// Axis-aligned rectangles (lowest and highest corner, m) also in bounds.
    pub zones_m: Vec<(DVec2, DVec2)>,
}

impl Corridor {
    /// A plain band of `half_width_m` either side of `points_m`.
    pub fn band(points_m: Vec<DVec2>, half_width_m: f64) -> Self {
        Corridor {
            points_m,
            half_width_m,
            zones_m: Vec::new(),
        }
    }

    /// Horizontal distance from `p` to the polyline, m.
    pub fn distance_m(&self, p: DVec2) -> f64 {
        polyline_distance_m(&self.points_m, p)
    }

    /// Whether `p` lies within the band or a zone, each widened by `slack_m`.
    pub fn contains_within(&self, p: DVec2, slack_m: f64) -> bool {
        polyline_within(&self.points_m, p, self.half_width_m + slack_m)
            || self
                .zones_m
                .iter()
                .any(|(lo, hi)| p.cmpge(*lo - slack_m).all() && p.cmple(*hi + slack_m).all())
    }

    /// Whether `p` lies within the band or a zone (with a small tolerance).
    pub fn contains(&self, p: DVec2) -> bool {
        self.contains_within(p, 1e-9)
    }

    /// The point in bounds nearest to `p` (p itself if inside).
    pub fn project(&self, p: DVec2) -> DVec2 {
        if self.contains(p) {
            return p;
        }
        let (d, q) = polyline_nearest(&self.points_m, p);
        let mut best = if d > 0.0 {
            q + (p - q) * ((self.half_width_m - 1e-6) / d)
        } else {
            q
        };
        for (lo, hi) in &self.zones_m {
            let c = p.clamp(*lo, *hi);
            if c.distance(p) < best.distance(p) {
                best = c;
            }
        }
        best
    }

    /// The bounding rectangle of everything in bounds (lowest, highest corner), m.
    pub fn bounds_m(&self) -> (DVec2, DVec2) {
        let w = DVec2::splat(self.half_width_m);
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for p in &self.points_m {
            lo = lo.min(*p - w);
            hi = hi.max(*p + w);
        }
        for (a, b) in &self.zones_m {
            lo = lo.min(*a);
            hi = hi.max(*b);
        }
        (lo, hi)
    }
}

/// The distance from `p` to a polyline (a single point if it has one), m.
pub fn polyline_distance_m(points: &[DVec2], p: DVec2) -> f64 {
    polyline_nearest(points, p).0
}

/// Whether `p` is within `limit_m` (m) of a polyline: the same answer as
/// `polyline_distance_m(points, p) <= limit_m`, with the segments whose
/// bounds widened by the limit (and a margin far above rounding) leave `p`
/// out skipped, and the first near enough ending the search.
fn polyline_within(points: &[DVec2], p: DVec2, limit_m: f64) -> bool {
    if points.len() < 2 || !limit_m.is_finite() {
        return polyline_distance_m(points, p) <= limit_m;
    }
    let reach = DVec2::splat(limit_m.max(0.0) + WITHIN_MARGIN_M);
    points.windows(2).any(|w| {
        let (lo, hi) = (w[0].min(w[1]) - reach, w[0].max(w[1]) + reach);
        if p.cmplt(lo).any() || p.cmpgt(hi).any() {
            return false;
        }
        let (_, q) = closest_on_segment(p.extend(0.0), w[0].extend(0.0), w[1].extend(0.0));
        p.distance(q.truncate()) <= limit_m
    })
}

/// The distance from `p` to a polyline and its nearest point.
fn polyline_nearest(points: &[DVec2], p: DVec2) -> (f64, DVec2) {
    let mut best = (f64::INFINITY, p);
    if points.len() == 1 {
        return (p.distance(points[0]), points[0]);
    }
    for w in points.windows(2) {
        // The 2-D points lifted to z = 0: the same arithmetic, exactly.
        let (_, q) = closest_on_segment(p.extend(0.0), w[0].extend(0.0), w[1].extend(0.0));
        let q = q.truncate();
        let d = p.distance(q);
        if d < best.0 {
            best = (d, q);
        }
    }
    best
}

/// What the search is asked: the world of static obstacles, the end points and
/// the space the path must stay in.
#[derive(Debug, Clone)]
pub struct PathQuery<'a> {
    /// The static obstacles.
    pub world: &'a World,
    /// Start, m (in the free space).
    pub start_m: DVec3,
    /// Goal, m (in the free space).
    pub goal_m: DVec3,
    /// Radius of the drone's collision sphere, m.
    pub radius_m: f64,
    /// Clearance d0 kept from the collision sphere, m.
    pub clearance_m: f64,
    /// Lowest altitude, m.
    pub z_min_m: f64,
    /// Highest altitude, m.
    pub z_max_m: f64,
    /// The corridor, if the path must stay near a road.
    pub corridor: Option<Corridor>,
    /// Horizontal margin around start, goal and corridor of the searched box, m
    /// (used when there is no corridor).
    pub margin_m: f64,
    /// Grid cell, m.
    pub cell_m: f64,
}

impl<'a> PathQuery<'a> {
    /// A query with the default grid (2 m) and margin (30 m), no corridor.
    pub fn new(
        world: &'a World,
        start_m: DVec3,
        goal_m: DVec3,
        radius_m: f64,
        clearance_m: f64,
        z_band_m: (f64, f64),
    ) -> Self {
        PathQuery {
            world,
            start_m,
            goal_m,
            radius_m,
            clearance_m,
            z_min_m: z_band_m.0,
            z_max_m: z_band_m.1,
            corridor: None,
            margin_m: 30.0,
            cell_m: DEFAULT_CELL_M,
        }
    }

    /// The exact inflation `r + d0`, m.
    pub fn inflation_m(&self) -> f64 {
        self.radius_m + self.clearance_m
    }

    /// Whether `p` is within the altitude band and the corridor.
    pub fn in_space(&self, p: DVec3) -> bool {
        p.z >= self.z_min_m - 1e-9
            && p.z <= self.z_max_m + 1e-9
            && self
                .corridor
                .as_ref()
                .is_none_or(|c| c.contains(p.truncate()))
    }

    /// Whether the straight segment `a`-`b` stays in the space and keeps the
    /// inflation `inflation_m` (less [`CHECK_SLACK_M`]) from every obstacle.
    pub fn segment_free(&self, a: DVec3, b: DVec3, inflation_m: f64) -> bool {
        self.corridor_free(a, b) && self.sweep_free(a, b, inflation_m)
    }

    /// Whether the segment `a`-`b` stays within the altitude band and the
    /// corridor (sampled every metre: the band is not convex at the inside of a turn).
    pub fn corridor_free(&self, a: DVec3, b: DVec3) -> bool {
        if !self.in_space(a) || !self.in_space(b) {
            return false;
        }
        if let Some(c) = &self.corridor {
            let len = a.truncate().distance(b.truncate());
            let n = len.ceil() as usize;
            for k in 1..n {
                let p = a.lerp(b, k as f64 / n as f64);
                if !c.contains(p.truncate()) {
                    return false;
                }
            }
        }
        true
    }

    /// Whether a sphere of `inflation_m` (less [`CHECK_SLACK_M`]) moving from `a`
    /// to `b` touches no obstacle.
    pub fn sweep_free(&self, a: DVec3, b: DVec3, inflation_m: f64) -> bool {
        self.world
            .sweep(a, b, (inflation_m - CHECK_SLACK_M).max(0.0))
            .is_none()
    }

    /// Whether every segment of `path` keeps the exact inflation.
    pub fn path_free(&self, path: &[DVec3]) -> bool {
        let r = self.inflation_m();
        path.windows(2).all(|w| self.segment_free(w[0], w[1], r))
    }
}

/// A shortest path found.
#[derive(Debug, Clone, PartialEq)]
pub struct ShortestPath {
    /// The path's vertices, from start to goal, m.
    pub points_m: Vec<DVec3>,
    /// Its length, m.
    pub length_m: f64,
    /// Grid nodes expanded by the searches (a measure of the effort).
    pub expansions: usize,
}

/// The shortest path for `q`, or `None` when no path keeping the clearance
/// exists (as far as the search can tell: gaps much narrower than a grid cell
/// beyond the exact inflation may be missed).
pub fn shortest_path(q: &PathQuery<'_>) -> Option<ShortestPath> {
    if !q.in_space(q.start_m) || !q.in_space(q.goal_m) {
        return None;
    }
    let exact = q.inflation_m();
    if q.segment_free(q.start_m, q.goal_m, exact) {
        let points_m = vec![q.start_m, q.goal_m];
        return Some(ShortestPath {
            length_m: path_length_m(&points_m),
            points_m,
            expansions: 0,
        });
    }
    let mut expansions = 0;
    let finish = |p: Vec<DVec3>| q.path_free(&p).then_some(p);
    // The optimistic search first: it sees every gap the exact one sees, and
    // narrower ones; the exact search is needed only when its path cannot be
    // repaired (a gap that is too narrow after all).
    let loose_inflation = (exact - 0.5 * q.cell_m).max(0.0);
    let loose = grid::search(q, loose_inflation);
    expansions += loose.expansions;
    let mut best = loose
        .path
        .and_then(|p| refine::repair(q, p))
        .and_then(|p| finish(refine::refine(q, p)));
    if best.is_none() {
        let strict = grid::search(q, exact);
        expansions += strict.expansions;
        best = strict.path.and_then(|p| finish(refine::refine(q, p)));
    }
    best.map(|points_m| ShortestPath {
        length_m: path_length_m(&points_m),
        points_m,
        expansions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The corridor test with skipped segments answers as the distance to
    /// the whole polyline does, at the band's edge too.
    #[test]
    fn within_is_the_distance_to_the_whole_polyline_against_the_limit() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut inside, mut total) = (0, 0);
        for n in [1usize, 2, 5, 80] {
            let mut p = DVec2::ZERO;
            let points: Vec<DVec2> = (0..n)
                .map(|_| {
                    p += DVec2::new(rng.random_range(-5.0..20.0), rng.random_range(-15.0..15.0));
                    p
                })
                .collect();
            for _ in 0..3000 {
                let q = points[rng.random_range(0..n)]
                    + DVec2::new(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0));
                let limit = rng.random_range(0.0..12.0);
                let d = polyline_distance_m(&points, q);
                // Exactly at the limit, from either side.
                for limit in [limit, d, d.next_up(), d.next_down()] {
                    let want = d <= limit;
                    assert_eq!(polyline_within(&points, q, limit), want, "{q} {limit}");
                    inside += usize::from(want);
                    total += 1;
                }
            }
        }
        assert!(inside > total / 3 && inside < total, "{inside} of {total}");
    }
}
