//! How far a shape reaches: its support function and support point, its
//! axis-aligned bounds and a bounding sphere. Lengths in m.

use glam::DVec3;

use super::{clamp_sym, side, unit_axis, Geometry};

/// Below this, a direction component counts as zero when picking among the
/// points that tie for the support (a face or an edge faces the direction).
const TIE_EPS: f64 = 1e-9;

impl Geometry {
    /// The support function: the largest `dir · x` over the shape's points
    /// `x`, m times the length of `dir` (for a unit `dir`: how far the shape
    /// reaches along it, measured from the world origin).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// // The box of experiment 1: y from -4 to 10, top at z = 15.
    /// let b = Geometry::Box {
    ///     center_m: DVec3::new(137.5, 3.0, 7.5), half_extents_m: DVec3::new(12.5, 7.0, 7.5), yaw_rad: 0.0,
    /// };
    /// assert!((b.support(DVec3::Y) - 10.0).abs() < 1e-12);
    /// assert!((b.support(-DVec3::Y) - 4.0).abs() < 1e-12);
    /// assert!((b.support(DVec3::Z) - 15.0).abs() < 1e-12);
    /// ```
    pub fn support(&self, dir: DVec3) -> f64 {
        match *self {
            Geometry::Sphere { center_m, radius_m } => center_m.dot(dir) + radius_m * dir.length(),
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let a = unit_axis(axis);
                let s = dir.dot(a);
                center_m.dot(dir) + half_length_m * s.abs() + radius_m * (dir - a * s).length()
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let u = box_axes(yaw_rad);
                center_m.dot(dir)
                    + half_extents_m.x * dir.dot(u[0]).abs()
                    + half_extents_m.y * dir.dot(u[1]).abs()
                    + half_extents_m.z * dir.z.abs()
            }
        }
    }

    /// A point of the shape where the support along `dir` is reached, m; when a
    /// whole face or edge reaches it, the one of those points nearest to `near_m`.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let b = Geometry::Box { center_m: DVec3::ZERO, half_extents_m: DVec3::new(1.0, 2.0, 3.0), yaw_rad: 0.0 };
    /// // The whole +y face reaches y = 2; the point of it nearest (0, 9, 1) is (0, 2, 1).
    /// assert_eq!(b.support_point(DVec3::Y, DVec3::new(0.0, 9.0, 1.0)), DVec3::new(0.0, 2.0, 1.0));
    /// ```
    pub fn support_point(&self, dir: DVec3, near_m: DVec3) -> DVec3 {
        let dir_len = dir.length();
        if !(dir_len > 0.0 && dir_len.is_finite()) {
            return self.nearest_point(near_m);
        }
        let dir = dir / dir_len;
        match *self {
            Geometry::Sphere { center_m, radius_m } => center_m + dir * radius_m,
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let a = unit_axis(axis);
                let s = dir.dot(a);
                let d_perp = dir - a * s;
                let rel = near_m - center_m;
                let h_ref = rel.dot(a);
                let h = if s.abs() > TIE_EPS {
                    side(s) * half_length_m
                } else {
                    clamp_sym(h_ref, half_length_m)
                };
                let n_perp = d_perp.length();
                let radial = if n_perp > TIE_EPS {
                    d_perp / n_perp * radius_m
                } else {
                    let r_ref = rel - a * h_ref;
                    let n = r_ref.length();
                    if n > radius_m {
                        r_ref / n * radius_m
                    } else {
                        r_ref
                    }
                };
                center_m + a * h + radial
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let u = box_axes(yaw_rad);
                let rel = near_m - center_m;
                let h = half_extents_m.to_array();
                let mut p = center_m;
                for k in 0..3 {
                    let s = dir.dot(u[k]);
                    let q = if s.abs() > TIE_EPS {
                        side(s) * h[k]
                    } else {
                        clamp_sym(rel.dot(u[k]), h[k])
                    };
                    p += u[k] * q;
                }
                p
            }
        }
    }

    /// The axis-aligned bounding box, (min, max), m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// // A unit-half-extent box yawed 90 degrees swaps its x and y extents.
    /// let b = Geometry::Box {
    ///     center_m: DVec3::ZERO, half_extents_m: DVec3::new(2.0, 1.0, 1.0),
    ///     yaw_rad: std::f64::consts::FRAC_PI_2,
    /// };
    /// let (lo, hi) = b.aabb();
    /// assert!((hi.x - 1.0).abs() < 1e-12 && (hi.y - 2.0).abs() < 1e-12 && (lo.z + 1.0).abs() < 1e-12);
    /// ```
    pub fn aabb(&self) -> (DVec3, DVec3) {
        let (c, half) = match *self {
            Geometry::Sphere { center_m, radius_m } => (center_m, DVec3::splat(radius_m)),
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let a = unit_axis(axis);
                let sin = |x: f64| (1.0 - x * x).max(0.0).sqrt();
                let half = DVec3::new(
                    half_length_m * a.x.abs() + radius_m * sin(a.x),
                    half_length_m * a.y.abs() + radius_m * sin(a.y),
                    half_length_m * a.z.abs() + radius_m * sin(a.z),
                );
                (center_m, half)
            }
            Geometry::Box {
                center_m,
                half_extents_m: h,
                yaw_rad,
            } => {
                let (s, co) = yaw_rad.sin_cos();
                let half = DVec3::new(
                    co.abs() * h.x + s.abs() * h.y,
                    s.abs() * h.x + co.abs() * h.y,
                    h.z,
                );
                (center_m, half)
            }
        };
        (c - half, c + half)
    }

    /// Radius of a sphere about [`Geometry::center`] that contains the shape, m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let c = Geometry::Cylinder { center_m: DVec3::ZERO, axis: DVec3::Z, radius_m: 3.0, half_length_m: 4.0 };
    /// assert_eq!(c.bounding_radius_m(), 5.0);
    /// ```
    pub fn bounding_radius_m(&self) -> f64 {
        match *self {
            Geometry::Sphere { radius_m, .. } => radius_m,
            Geometry::Box { half_extents_m, .. } => half_extents_m.length(),
            Geometry::Cylinder {
                radius_m,
                half_length_m,
                ..
            } => radius_m.hypot(half_length_m),
        }
    }
}

/// The box's own unit axes (x, y after yaw; z up).
fn box_axes(yaw_rad: f64) -> [DVec3; 3] {
    let (s, c) = yaw_rad.sin_cos();
    [DVec3::new(c, s, 0.0), DVec3::new(-s, c, 0.0), DVec3::Z]
}
