//! The closest point of a segment to a point: the project's one definition.

use glam::DVec3;

/// The point of the segment `a_m`-`b_m` nearest to `p_m`: its fraction of the
/// way from `a_m` to `b_m` (0 to 1; 0 for a segment of zero length) and the
/// point itself, m.
///
/// ```
/// use escapefield_onboard::geometry::closest_on_segment;
/// use glam::DVec3;
/// let (f, q) = closest_on_segment(DVec3::new(3.0, 4.0, 0.0), DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0));
/// assert_eq!((f, q), (0.3, DVec3::new(3.0, 0.0, 0.0)));
/// // Beyond an end: the end itself.
/// assert_eq!(closest_on_segment(DVec3::new(-5.0, 1.0, 0.0), DVec3::ZERO, DVec3::X).0, 0.0);
/// ```
pub fn closest_on_segment(p_m: DVec3, a_m: DVec3, b_m: DVec3) -> (f64, DVec3) {
    let ab = b_m - a_m;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p_m - a_m).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (t, a_m + ab * t)
}
