//! Exact convex solids in world coordinates with the closed-form queries the
//! world needs: signed distance, nearest surface point, outward normal, ray
//! cast and bounding box. All lengths in m.

use glam::DVec3;
use parry3d_f64::bounding_volume::Aabb;

/// Ray direction components below this magnitude count as parallel to a slab.
const PARALLEL_EPS: f64 = 1e-15;

/// A convex solid ready for queries (trigonometry and axis precomputed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Solid {
    /// A ball.
    Sphere {
        /// Centre, m.
        center_m: DVec3,
        /// Radius, m.
        radius_m: f64,
    },
    /// A box yawed about the vertical through its centre.
    Box {
        /// Centre, m.
        center_m: DVec3,
        /// Half extents along its own axes, m.
        half_m: DVec3,
        /// Cosine of the yaw.
        cos_yaw: f64,
        /// Sine of the yaw.
        sin_yaw: f64,
    },
    /// A solid cylinder with flat caps.
    Cylinder {
        /// Centre of the axis segment, m.
        center_m: DVec3,
        /// Unit axis.
        axis: DVec3,
        /// Radius, m.
        radius_m: f64,
        /// Half length along the axis, m.
        half_length_m: f64,
    },
}

/// Distance of a point to a solid with the direction of steepest ascent.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Proximity {
    /// Signed distance to the surface, m (negative inside).
    pub dist_m: f64,
    /// Nearest point on the surface, m.
    pub surface_m: DVec3,
    /// Unit outward normal of the distance field at the query point.
    pub normal: DVec3,
}

impl Solid {
    /// The solid's centre, m.
    pub fn center_m(&self) -> DVec3 {
        match *self {
            Solid::Sphere { center_m, .. }
            | Solid::Box { center_m, .. }
            | Solid::Cylinder { center_m, .. } => center_m,
        }
    }

    /// Moves the solid so that its centre is `center_m`.
    pub fn set_center(&mut self, c: DVec3) {
        match self {
            Solid::Sphere { center_m, .. }
            | Solid::Box { center_m, .. }
            | Solid::Cylinder { center_m, .. } => *center_m = c,
        }
    }

    /// Half extents of the world-axis-aligned bounding box, m.
    pub fn aabb_half_m(&self) -> DVec3 {
        match *self {
            Solid::Sphere { radius_m, .. } => DVec3::splat(radius_m),
            Solid::Box {
                half_m,
                cos_yaw,
                sin_yaw,
                ..
            } => {
                let (c, s) = (cos_yaw.abs(), sin_yaw.abs());
                DVec3::new(
                    c * half_m.x + s * half_m.y,
                    s * half_m.x + c * half_m.y,
                    half_m.z,
                )
            }
            Solid::Cylinder {
                axis,
                radius_m,
                half_length_m,
                ..
            } => {
                let radial = (DVec3::ONE - axis * axis).max(DVec3::ZERO);
                half_length_m * axis.abs()
                    + radius_m * DVec3::new(radial.x.sqrt(), radial.y.sqrt(), radial.z.sqrt())
            }
        }
    }

    /// The world-axis-aligned bounding box.
    pub fn aabb(&self) -> Aabb {
        let c = self.center_m();
        let h = self.aabb_half_m();
        Aabb::new(c - h, c + h)
    }

    /// Radius of a sphere about the centre that contains the solid, m.
    pub fn bounding_radius_m(&self) -> f64 {
        match *self {
            Solid::Sphere { radius_m, .. } => radius_m,
            Solid::Box { half_m, .. } => half_m.length(),
            Solid::Cylinder {
                radius_m,
                half_length_m,
                ..
            } => radius_m.hypot(half_length_m),
        }
    }

    /// Signed distance, nearest surface point and outward normal at `p_m`.
    pub fn proximity(&self, p_m: DVec3) -> Proximity {
        match *self {
            Solid::Sphere { center_m, radius_m } => {
                let v = p_m - center_m;
                let rho = v.length();
                let normal = if rho > 0.0 { v / rho } else { DVec3::Z };
                Proximity {
                    dist_m: rho - radius_m,
                    surface_m: center_m + radius_m * normal,
                    normal,
                }
            }
            Solid::Box {
                center_m,
                half_m,
                cos_yaw,
                sin_yaw,
            } => {
                let q = to_box_frame(p_m - center_m, cos_yaw, sin_yaw);
                let (dist_m, surface, normal) = box_proximity_local(q, half_m);
                Proximity {
                    dist_m,
                    surface_m: center_m + from_box_frame(surface, cos_yaw, sin_yaw),
                    normal: from_box_frame(normal, cos_yaw, sin_yaw),
                }
            }
            Solid::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => cylinder_proximity(p_m - center_m, axis, radius_m, half_length_m, center_m),
        }
    }

    /// Signed distance from `p_m` to the surface, m (negative inside).
    pub fn signed_distance_m(&self, p_m: DVec3) -> f64 {
        match *self {
            Solid::Sphere { center_m, radius_m } => (p_m - center_m).length() - radius_m,
            Solid::Box {
                center_m,
                half_m,
                cos_yaw,
                sin_yaw,
            } => {
                let q = to_box_frame(p_m - center_m, cos_yaw, sin_yaw);
                let e = q.abs() - half_m;
                let outside = e.max(DVec3::ZERO).length();
                if outside > 0.0 {
                    outside
                } else {
                    e.max_element()
                }
            }
            Solid::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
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

    /// Distance along the unit direction `dir` from `origin_m` to the first
    /// point of the solid, if it is at most `max_m`; 0 when the origin is inside.
    pub fn cast_ray(&self, origin_m: DVec3, dir: DVec3, max_m: f64) -> Option<f64> {
        self.seen_from(origin_m).cast(dir, max_m)
    }

    /// The solid as seen from `origin_m`: what every ray cast from there shares.
    pub fn seen_from(&self, origin_m: DVec3) -> SeenFrom {
        match *self {
            Solid::Sphere { center_m, radius_m } => {
                let oc = origin_m - center_m;
                SeenFrom::Sphere {
                    oc,
                    radius_sq: radius_m * radius_m,
                    c: oc.length_squared() - radius_m * radius_m,
                }
            }
            Solid::Box {
                center_m,
                half_m,
                cos_yaw,
                sin_yaw,
            } => SeenFrom::Box {
                o: to_box_frame(origin_m - center_m, cos_yaw, sin_yaw),
                half_m,
                cos_yaw,
                sin_yaw,
            },
            Solid::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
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

/// A solid relative to a fixed ray origin, with the origin-dependent terms
/// of its ray cast precomputed (for the many beams of one lidar scan).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SeenFrom {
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
    /// solid, if it is at most `max_m`; 0 when the origin is inside.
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

/// World offset to the box's own frame (undo the yaw).
#[inline]
fn to_box_frame(v: DVec3, cos_yaw: f64, sin_yaw: f64) -> DVec3 {
    DVec3::new(
        cos_yaw * v.x + sin_yaw * v.y,
        -sin_yaw * v.x + cos_yaw * v.y,
        v.z,
    )
}

/// The box's own frame to a world offset (apply the yaw).
#[inline]
fn from_box_frame(v: DVec3, cos_yaw: f64, sin_yaw: f64) -> DVec3 {
    DVec3::new(
        cos_yaw * v.x - sin_yaw * v.y,
        sin_yaw * v.x + cos_yaw * v.y,
        v.z,
    )
}

/// Signed distance, nearest surface point and normal for an axis-aligned box
/// of half extents `half` centred at the origin.
fn box_proximity_local(q: DVec3, half: DVec3) -> (f64, DVec3, DVec3) {
    let clamped = q.clamp(-half, half);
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

/// Signed distance, nearest surface point and normal for a cylinder; `v` is
/// the query point relative to the centre `center_m`.
fn cylinder_proximity(
    v: DVec3,
    axis: DVec3,
    radius_m: f64,
    half_length_m: f64,
    center_m: DVec3,
) -> Proximity {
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
    let (dist_m, local, normal) = if dr > 0.0 && dy > 0.0 {
        let rim = sign * half_length_m * axis + radius_m * radial;
        let d = dr.hypot(dy);
        (d, rim, (v - rim) / d)
    } else if dr > 0.0 || (dy <= 0.0 && dr >= dy) {
        (dr, y * axis + radius_m * radial, radial)
    } else {
        (dy, sign * half_length_m * axis + w, sign * axis)
    };
    Proximity {
        dist_m,
        surface_m: center_m + local,
        normal,
    }
}
