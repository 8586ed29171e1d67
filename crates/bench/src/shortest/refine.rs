//! Refinement of a grid path in the continuous world: string pulling,
//! subdivision and shrinking (taut-string), and the repair of a path found
//! with an optimistic inflation.

use escapefield_onboard::geometry::closest_on_segment;
use glam::DVec3;

use super::PathQuery;

/// Length of a polyline, m.
///
/// ```
/// use escapefield_bench::shortest::path_length_m;
/// use glam::DVec3;
/// let p = [DVec3::ZERO, DVec3::new(3.0, 4.0, 0.0), DVec3::new(3.0, 4.0, 2.0)];
/// assert_eq!(path_length_m(&p), 7.0);
/// ```
pub fn path_length_m(points: &[DVec3]) -> f64 {
    points.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// Shrink sweeps per round.
const SHRINK_ITERATIONS: usize = 60;
/// Subdivision spacing of the rounds, m.
const ROUND_SPACING_M: [f64; 3] = [2.0, 1.0, 0.5];

/// Drops every vertex the path can skip: from each kept vertex, the farthest
/// later vertex in line of sight is the next.
fn string_pull(q: &PathQuery<'_>, path: &[DVec3]) -> Vec<DVec3> {
    let r = q.inflation_m();
    let mut out = vec![path[0]];
    let mut i = 0;
    while i + 1 < path.len() {
        let mut j = path.len() - 1;
        while j > i + 1 && !q.segment_free(path[i], path[j], r) {
            j -= 1;
        }
        out.push(path[j]);
        i = j;
    }
    out
}

/// Splits every segment longer than `spacing_m` evenly.
fn densify(path: &[DVec3], spacing_m: f64) -> Vec<DVec3> {
    let mut out = vec![path[0]];
    for w in path.windows(2) {
        let n = (w[0].distance(w[1]) / spacing_m).ceil().max(1.0) as usize;
        for k in 1..=n {
            out.push(w[0].lerp(w[1], k as f64 / n as f64));
        }
    }
    out
}

/// Clamps a vertex into the altitude band and the corridor.
fn into_space(q: &PathQuery<'_>, p: DVec3) -> DVec3 {
    let z = p.z.clamp(q.z_min_m, q.z_max_m);
    let xy = match &q.corridor {
        Some(c) => c.project(p.truncate()),
        None => p.truncate(),
    };
    xy.extend(z)
}

/// Moves each interior vertex toward the chord of its neighbours, as far as
/// both its segments stay free, until the length stops falling.
fn shrink(q: &PathQuery<'_>, path: &mut [DVec3]) {
    let r = q.inflation_m();
    let n = path.len();
    if n < 3 {
        return;
    }
    for _ in 0..SHRINK_ITERATIONS {
        let before = path_length_m(path);
        for i in 1..n - 1 {
            let (a, b, p) = (path[i - 1], path[i + 1], path[i]);
            let (_, target) = closest_on_segment(p, a, b);
            let step = target - p;
            if step.length() < 1e-7 {
                continue;
            }
            let mut lambda = 1.0;
            for _ in 0..7 {
                let cand = into_space(q, p + step * lambda);
                if q.segment_free(a, cand, r) && q.segment_free(cand, b, r) {
                    path[i] = cand;
                    break;
                }
                lambda *= 0.5;
            }
        }
        if before - path_length_m(path) < 1e-6 {
            break;
        }
    }
}

/// Pulls a feasible path taut: string pulling, then rounds of subdivision
/// and shrinking, each followed by string pulling.
pub(crate) fn refine(q: &PathQuery<'_>, path: Vec<DVec3>) -> Vec<DVec3> {
    let mut p = string_pull(q, &path);
    for spacing in ROUND_SPACING_M {
        let mut d = densify(&p, spacing);
        shrink(q, &mut d);
        p = string_pull(q, &d);
    }
    p
}

/// Makes a path found with an optimistic inflation keep the exact one: its
/// vertices are pushed out of the inflated obstacles along the distance
/// field's normal, failing segments are split; `None` if that does not
/// succeed within a bounded number of rounds.
pub(crate) fn repair(q: &PathQuery<'_>, path: Vec<DVec3>) -> Option<Vec<DVec3>> {
    let r = q.inflation_m();
    let target = r + 0.02;
    let mut p = densify(&path, 1.0);
    for _ in 0..80 {
        let mut moved = false;
        let n = p.len();
        for v in &mut p[1..n - 1] {
            if let Some((d, k)) = q.world.clearance(*v, 0.0) {
                if d < r + 0.005 {
                    let normal = q.world.normal(k, *v);
                    let normal = if normal.is_finite() && normal.length() > 0.5 {
                        normal
                    } else {
                        DVec3::Z
                    };
                    *v = into_space(q, *v + normal * ((target - d) * 0.7));
                    moved = true;
                }
            }
        }
        if moved {
            continue;
        }
        let mut out = vec![p[0]];
        let mut split = false;
        for w in p.windows(2) {
            if !q.segment_free(w[0], w[1], r) {
                if w[0].distance(w[1]) < 0.01 {
                    return None;
                }
                out.push(w[0].lerp(w[1], 0.5));
                split = true;
            }
            out.push(w[1]);
        }
        p = out;
        if !split {
            return q.path_free(&p).then_some(p);
        }
        if p.len() > 20_000 {
            return None;
        }
    }
    None
}
