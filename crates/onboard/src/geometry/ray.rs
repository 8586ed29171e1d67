//! Ray casts: where a ray first meets a shape. [`SeenFrom`] holds what all
//! rays from one origin share (the many beams of one lidar scan). Lengths in m.

use glam::DVec3;

use super::{to_box_frame, unit_axis, Geometry};

/// Ray direction components below this magnitude count as parallel to a slab.
const PARALLEL_EPS: f64 = 1e-15;

impl Geometry {
    /// Casts the ray `origin_m + t dir` (t >= 0, `dir` need not be unit) and
    /// returns the first `t` at which it is inside the shape (0 when the origin
    /// is inside), or `None` if it never is. For a unit `dir`, `t` is in m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::new(10.0, 0.0, 0.0), radius_m: 1.0 };
    /// assert!((s.ray_cast(DVec3::ZERO, DVec3::X).unwrap_or(0.0) - 9.0).abs() < 1e-12);
    /// assert!((s.ray_cast(DVec3::ZERO, 2.0 * DVec3::X).unwrap_or(0.0) - 4.5).abs() < 1e-12);
    /// assert_eq!(s.ray_cast(DVec3::ZERO, -DVec3::X), None);
    /// ```
    pub fn ray_cast(&self, origin_m: DVec3, dir: DVec3) -> Option<f64> {
        let n = dir.length();
        if !(n > 0.0 && n.is_finite()) {
            return (self.distance(origin_m) <= 0.0).then_some(0.0);
        }
        if n == 1.0 {
            return self.cast_ray(origin_m, dir, f64::INFINITY);
        }
        self.cast_ray(origin_m, dir / n, f64::INFINITY)
            .map(|t_m| t_m / n)
    }

    /// Distance (m) along the unit direction `dir` from `origin_m` to the
    /// first point of the shape, if it is at most `max_m` (m); 0 when the
    /// origin is inside.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let b = Geometry::Box { center_m: DVec3::new(5.0, 0.0, 0.0), half_extents_m: DVec3::ONE, yaw_rad: 0.0 };
    /// assert_eq!(b.cast_ray(DVec3::ZERO, DVec3::X, 10.0), Some(4.0));
    /// assert_eq!(b.cast_ray(DVec3::ZERO, DVec3::X, 3.0), None);
    /// ```
    pub fn cast_ray(&self, origin_m: DVec3, dir: DVec3, max_m: f64) -> Option<f64> {
        self.seen_from(origin_m).cast(dir, max_m)
    }

    /// The shape as seen from `origin_m` (m): what every ray cast from there shares.
    pub fn seen_from(&self, origin_m: DVec3) -> SeenFrom {
        match *self {
            Geometry::Sphere { center_m, radius_m } => {
                let oc = origin_m - center_m;
                SeenFrom::Sphere {
                    oc,
                    radius_sq: radius_m * radius_m,
                    c: oc.length_squared() - radius_m * radius_m,
                }
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let (sin_yaw, cos_yaw) = yaw_rad.sin_cos();
                SeenFrom::Box {
                    o: to_box_frame(origin_m - center_m, cos_yaw, sin_yaw),
                    half_m: half_extents_m,
                    cos_yaw,
                    sin_yaw,
                }
            }
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let axis = unit_axis(axis);
                let v = origin_m - center_m;
                let y0 = v.dot(axis);
                let w0 = v - y0 * axis;
                SeenFrom::Cylinder {
                    axis,
                    y0,
                    w0,
                    c: w0.length_squared() - radius_m * radius_m,
                    half_length_m,
                }
            }
        }
    }
}

/// A shape relative to a fixed ray origin, with the origin-dependent terms
/// of its ray cast precomputed (for the many beams of one lidar scan).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SeenFrom {
    /// A ball.
    Sphere {
        /// Origin minus centre, m.
        oc: DVec3,
        /// Squared radius, m².
        radius_sq: f64,
        /// |oc|² - r², m² (<= 0: the origin is inside).
        c: f64,
    },
    /// A yawed box.
    Box {
        /// The origin in the box's frame, m.
        o: DVec3,
        /// Half extents, m.
        half_m: DVec3,
        /// Cosine of the yaw.
        cos_yaw: f64,
        /// Sine of the yaw.
        sin_yaw: f64,
    },
    /// A cylinder.
    Cylinder {
        /// Unit axis.
        axis: DVec3,
        /// Axial coordinate of the origin, m.
        y0: f64,
        /// Radial offset of the origin from the axis, m.
        w0: DVec3,
        /// |w0|² - r², m².
        c: f64,
        /// Half length, m.
        half_length_m: f64,
    },
}

impl SeenFrom {
    /// Distance along the unit direction `dir` to the first point of the
    /// shape, if it is at most `max_m`; 0 when the origin is inside.
    #[inline]
    pub fn cast(&self, dir: DVec3, max_m: f64) -> Option<f64> {
        let (t_in, t_out) = match *self {
            SeenFrom::Sphere { oc, radius_sq, c } => {
                if c <= 0.0 {
                    return Some(0.0);
                }
                let b = oc.dot(dir);
                if b >= 0.0 {
                    return None;
                }
                // Perpendicular offset of the centre from the ray: robust discriminant.
                let perp = oc - b * dir;
                let disc = radius_sq - perp.length_squared();
                if disc < 0.0 {
                    return None;
                }
                // -b - sqrt(disc), written without cancellation.
                let t = c / (-b + disc.sqrt());
                return (t <= max_m).then_some(t);
            }
            SeenFrom::Box {
                o,
                half_m,
                cos_yaw,
                sin_yaw,
            } => {
                let d = to_box_frame(dir, cos_yaw, sin_yaw);
                // Slabs. A zero component gives infinite bounds of the right
                // sign; a NaN (origin exactly on a face plane of a parallel
                // ray) is ignored by min/max, a grazing miss.
                let inv = d.recip();
                let t1 = (-half_m - o) * inv;
                let t2 = (half_m - o) * inv;
                (t1.min(t2).max_element(), t1.max(t2).min_element())
            }
            SeenFrom::Cylinder {
                axis,
                y0,
                w0,
                c,
                half_length_m,
            } => {
                let dy = dir.dot(axis);
                let wd = dir - dy * axis;
                let a = wd.length_squared();
                // Radial interval: inside the infinite cylinder.
                let (mut lo, mut hi) = if a < PARALLEL_EPS * PARALLEL_EPS {
                    if c > 0.0 {
                        return None;
                    }
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else {
                    let b = w0.dot(wd);
                    let disc = b * b - a * c;
                    if disc < 0.0 {
                        return None;
                    }
                    let sq = disc.sqrt();
                    // Stable roots of a t^2 + 2 b t + c = 0.
                    let q = -(b + sq.copysign(b));
                    if q == 0.0 {
                        (0.0, 0.0)
                    } else {
                        let (x1, x2) = (q / a, c / q);
                        (x1.min(x2), x1.max(x2))
                    }
                };
                // Axial slab.
                if dy.abs() < PARALLEL_EPS {
                    if y0.abs() > half_length_m {
                        return None;
                    }
                } else {
                    let inv = 1.0 / dy;
                    let t1 = (-half_length_m - y0) * inv;
                    let t2 = (half_length_m - y0) * inv;
                    lo = lo.max(t1.min(t2));
                    hi = hi.min(t1.max(t2));
                }
                (lo, hi)
            }
        };
        if t_out < t_in || t_out < 0.0 {
            return None;
        }
        let t = t_in.max(0.0);
        (t <= max_m).then_some(t)
    }
}
