//! Where a point is relative to a shape: signed distance to the surface, the
//! nearest surface point and the outward normal of the distance field.
//! Lengths in m.

use glam::DVec3;

use super::{from_box_frame, to_box_frame, unit_axis, Geometry};

/// A point's signed distance to a shape, with the nearest surface point and
/// the direction of steepest ascent of the distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// Signed distance to the surface, m (positive outside, negative inside).
    pub dist_m: f64,
    /// Nearest point on the surface, m (for a point inside: on the nearest face).
    pub surface_m: DVec3,
    /// Unit outward normal of the distance field at the query point.
    pub normal: DVec3,
}

impl Geometry {
    /// Signed distance from `p_m` to the surface, m: positive outside,
    /// negative inside (minus the depth to the nearest face).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// // Upright cylinder r 10 at (60, 11.5): the x axis passes 1.5 m from it.
    /// let c = Geometry::Cylinder {
    ///     center_m: DVec3::new(60.0, 11.5, 7.5), axis: DVec3::Z,
    ///     radius_m: 10.0, half_length_m: 7.5,
    /// };
    /// assert!((c.distance(DVec3::new(60.0, 0.0, 10.0)) - 1.5).abs() < 1e-12);
    /// // A unit box: 0.5 m deep at its centre.
    /// let b = Geometry::Box { center_m: DVec3::ZERO, half_extents_m: DVec3::splat(0.5), yaw_rad: 0.3 };
    /// assert!((b.distance(DVec3::ZERO) + 0.5).abs() < 1e-12);
    /// ```
    pub fn distance(&self, p_m: DVec3) -> f64 {
        match *self {
            Geometry::Sphere { center_m, radius_m } => (p_m - center_m).length() - radius_m,
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let (sin_yaw, cos_yaw) = yaw_rad.sin_cos();
                let q = to_box_frame(p_m - center_m, cos_yaw, sin_yaw);
                let e = q.abs() - half_extents_m;
                let outside = e.max(DVec3::ZERO).length();
                if outside > 0.0 {
                    outside
                } else {
                    e.max_element()
                }
            }
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let axis = unit_axis(axis);
                let v = p_m - center_m;
                let y = v.dot(axis);
                let rho = (v - y * axis).length();
                let dr = rho - radius_m;
                let dy = y.abs() - half_length_m;
                if dr > 0.0 && dy > 0.0 {
                    dr.hypot(dy)
                } else {
                    dr.max(dy)
                }
            }
        }
    }

    /// The surface point nearest to `p_m`, m (for a point inside: on the nearest face).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::ZERO, radius_m: 2.0 };
    /// assert!((s.nearest_point(DVec3::new(0.0, 5.0, 0.0)) - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12);
    /// let b = Geometry::Box { center_m: DVec3::ZERO, half_extents_m: DVec3::new(1.0, 2.0, 3.0), yaw_rad: 0.0 };
    /// assert_eq!(b.nearest_point(DVec3::new(5.0, 5.0, 0.0)), DVec3::new(1.0, 2.0, 0.0));
    /// ```
    pub fn nearest_point(&self, p_m: DVec3) -> DVec3 {
        self.proximity(p_m).surface_m
    }

    /// Signed distance (m), nearest surface point (m) and unit outward normal at `p_m`.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let b = Geometry::Box { center_m: DVec3::ZERO, half_extents_m: DVec3::ONE, yaw_rad: 0.0 };
    /// let p = b.proximity(DVec3::new(0.2, 0.0, 0.5));
    /// assert_eq!((p.dist_m, p.surface_m, p.normal), (-0.5, DVec3::new(0.2, 0.0, 1.0), DVec3::Z));
    /// ```
    pub fn proximity(&self, p_m: DVec3) -> Proximity {
        match *self {
            Geometry::Sphere { center_m, radius_m } => {
                let v = p_m - center_m;
                let rho = v.length();
                let normal = if rho > 0.0 && rho.is_finite() {
                    v / rho
                } else {
                    DVec3::Z
                };
                Proximity {
                    dist_m: rho - radius_m,
                    surface_m: center_m + radius_m * normal,
                    normal,
                }
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let (sin_yaw, cos_yaw) = yaw_rad.sin_cos();
                let q = to_box_frame(p_m - center_m, cos_yaw, sin_yaw);
                let (dist_m, surface, normal) = box_proximity_local(q, half_extents_m);
                Proximity {
                    dist_m,
                    surface_m: center_m + from_box_frame(surface, cos_yaw, sin_yaw),
                    normal: from_box_frame(normal, cos_yaw, sin_yaw),
                }
            }
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let (dist_m, local, normal) = cylinder_proximity_local(
                    p_m - center_m,
                    unit_axis(axis),
                    radius_m,
                    half_length_m,
                );
                Proximity {
                    dist_m,
                    surface_m: center_m + local,
                    normal,
                }
            }
        }
    }
}

/// Signed distance, nearest surface point and normal for an axis-aligned box
/// of half extents `half` centred at the origin; `q` is the query point.
fn box_proximity_local(q: DVec3, half: DVec3) -> (f64, DVec3, DVec3) {
    let clamped = q.max(-half).min(half);
    let out = q - clamped;
    let outside = out.length();
    if outside > 0.0 {
        return (outside, clamped, out / outside);
    }
    let e = q.abs() - half;
    let k = if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    };
    let sign = if q[k] >= 0.0 { 1.0 } else { -1.0 };
    let mut surface = q;
    surface[k] = sign * half[k];
    let mut normal = DVec3::ZERO;
    normal[k] = sign;
    (e[k], surface, normal)
}

/// Signed distance, nearest surface point (relative to the centre) and normal
/// for a cylinder of unit `axis`; `v` is the query point relative to the centre.
fn cylinder_proximity_local(
    v: DVec3,
    axis: DVec3,
    radius_m: f64,
    half_length_m: f64,
) -> (f64, DVec3, DVec3) {
    let y = v.dot(axis);
    let w = v - y * axis;
    let rho = w.length();
    let radial = if rho > 0.0 {
        w / rho
    } else {
        axis.any_orthonormal_vector()
    };
    let sign = if y >= 0.0 { 1.0 } else { -1.0 };
    let dr = rho - radius_m;
    let dy = y.abs() - half_length_m;
    if dr > 0.0 && dy > 0.0 {
        let rim = sign * half_length_m * axis + radius_m * radial;
        let d = dr.hypot(dy);
        (d, rim, (v - rim) / d)
    } else if dr > 0.0 || (dy <= 0.0 && dr >= dy) {
        (dr, y * axis + radius_m * radial, radial)
    } else {
        (dy, sign * half_length_m * axis + w, sign * axis)
    }
}
