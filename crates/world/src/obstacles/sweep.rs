//! First contact of a moving sphere with a convex shape.
//!
//! Along the segment p(s) = p0 + s u (unit u, 0 <= s <= L) the distance to a
//! convex solid is a convex, continuously differentiable function outside it.
//! Newton's method started at s = 0 on a convex decreasing function never
//! passes its first root, so the search cannot tunnel through a thin solid
//! whatever the step length; where the slope turns non-negative before
//! contact, the sphere misses.

use escapefield_onboard::geometry::Geometry;
use glam::DVec3;

/// Contact tolerance on the gap between sphere and surface, m.
const CONTACT_TOL_M: f64 = 1e-9;
/// Newton iterations before giving up (grazing contacts converge linearly).
const MAX_ITERATIONS: usize = 100;

/// Fraction in [0, 1] of the way from `p0_m` to `p1_m` at which a sphere of
/// `radius_m` first touches `shape`; 0 if it touches at the start.
pub(crate) fn first_contact(
    shape: &Geometry,
    p0_m: DVec3,
    p1_m: DVec3,
    radius_m: f64,
) -> Option<f64> {
    let start = shape.proximity(p0_m);
    let mut gap_m = start.dist_m - radius_m;
    if gap_m <= CONTACT_TOL_M {
        return Some(0.0);
    }
    let seg = p1_m - p0_m;
    let len_m = seg.length();
    if len_m <= 0.0 {
        return None;
    }
    let u = seg / len_m;
    let mut normal = start.normal;
    let mut s_m = 0.0;
    for _ in 0..MAX_ITERATIONS {
        let slope = u.dot(normal);
        if slope >= 0.0 {
            return None;
        }
        s_m -= gap_m / slope;
        if s_m > len_m {
            return None;
        }
        let here = shape.proximity(p0_m + u * s_m);
        gap_m = here.dist_m - radius_m;
        normal = here.normal;
        if gap_m <= CONTACT_TOL_M {
            return Some(s_m / len_m);
        }
    }
    None
}
