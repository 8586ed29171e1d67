//! The project's one geometry kernel for its three primitive shapes (sphere;
//! cylinder upright, lying or oblique; yawed box): signed distance, nearest
//! surface point and normal ([`distance`]), the support function and bounds
//! ([`extent`]), ray casts ([`ray`]), and the closest point of a segment
//! ([`segment`]). All analytic, all in world coordinates (ENU, m).
//!
//! The simulator's world, the oracle sensor, perception, the planners, the
//! scenario checks, the benchmark and the evaluation all query shapes here.

pub mod distance;
pub mod extent;
pub mod ray;
pub mod segment;

pub use distance::Proximity;
pub use ray::SeenFrom;
pub use segment::closest_on_segment;

use glam::DVec3;

/// An exact convex shape in world coordinates (ENU, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// A sphere.
    Sphere {
        /// Centre, m.
        center_m: DVec3,
        /// Radius, m.
        radius_m: f64,
    },
    /// A finite solid cylinder with flat caps, any axis.
    Cylinder {
        /// Geometric centre, m.
        center_m: DVec3,
        /// Unit axis direction.
        axis: DVec3,
        /// Radius, m.
        radius_m: f64,
        /// Half the length along the axis, m.
        half_length_m: f64,
    },
    /// A box rotated by `yaw_rad` about the vertical axis through its centre.
    Box {
        /// Geometric centre, m.
        center_m: DVec3,
        /// Half extents along its own x, y, z before yaw, m.
        half_extents_m: DVec3,
        /// Rotation about +z, rad.
        yaw_rad: f64,
    },
}

/// The unit axis of a cylinder: the stored axis when it is unit already (to
/// rounding: renormalising would only move its last bits), else the stored
/// axis normalised; +z when it is zero or not finite.
fn unit_axis(axis: DVec3) -> DVec3 {
    let n = axis.length();
    if (n - 1.0).abs() <= 1e-12 {
        axis
    } else if n.is_finite() && n > 0.0 {
        axis / n
    } else {
        DVec3::Z
    }
}

/// World offset to a yawed box's own frame (undo the yaw).
#[inline]
fn to_box_frame(v: DVec3, cos_yaw: f64, sin_yaw: f64) -> DVec3 {
    DVec3::new(
        cos_yaw * v.x + sin_yaw * v.y,
        -sin_yaw * v.x + cos_yaw * v.y,
        v.z,
    )
}

/// A yawed box's own frame to a world offset (apply the yaw).
#[inline]
fn from_box_frame(v: DVec3, cos_yaw: f64, sin_yaw: f64) -> DVec3 {
    DVec3::new(
        cos_yaw * v.x - sin_yaw * v.y,
        sin_yaw * v.x + cos_yaw * v.y,
        v.z,
    )
}

/// +1 for x >= 0, -1 otherwise (never 0, so a point on a plane picks a side).
fn side(x: f64) -> f64 {
    if x >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// `x` limited to `[-h, h]`; unlike `f64::clamp` it never panics (a negative
/// or NaN `h`, which only malformed input can give, yields a finite answer or NaN, not a crash).
fn clamp_sym(x: f64, h: f64) -> f64 {
    x.max(-h).min(h)
}

impl Geometry {
    /// The shape's geometric centre, m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::new(1.0, 2.0, 3.0), radius_m: 1.0 };
    /// assert_eq!(s.center(), DVec3::new(1.0, 2.0, 3.0));
    /// ```
    pub fn center(&self) -> DVec3 {
        match *self {
            Geometry::Sphere { center_m, .. }
            | Geometry::Cylinder { center_m, .. }
            | Geometry::Box { center_m, .. } => center_m,
        }
    }

    /// Whether every parameter is finite and every size non-negative (the
    /// other queries give finite answers only for such shapes).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let bad = Geometry::Sphere { center_m: DVec3::new(f64::NAN, 0.0, 0.0), radius_m: 1.0 };
    /// assert!(!bad.is_valid());
    /// ```
    pub fn is_valid(&self) -> bool {
        match *self {
            Geometry::Sphere { center_m, radius_m } => {
                center_m.is_finite() && radius_m.is_finite() && radius_m >= 0.0
            }
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                center_m.is_finite()
                    && axis.is_finite()
                    && radius_m.is_finite()
                    && radius_m >= 0.0
                    && half_length_m.is_finite()
                    && half_length_m >= 0.0
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                center_m.is_finite()
                    && half_extents_m.is_finite()
                    && half_extents_m.min_element() >= 0.0
                    && yaw_rad.is_finite()
            }
        }
    }

    /// The same shape moved by `offset_m`, m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::ZERO, radius_m: 1.0 };
    /// assert_eq!(s.translated(DVec3::X).center(), DVec3::X);
    /// ```
    pub fn translated(&self, offset_m: DVec3) -> Geometry {
        let mut g = *self;
        match &mut g {
            Geometry::Sphere { center_m, .. }
            | Geometry::Cylinder { center_m, .. }
            | Geometry::Box { center_m, .. } => *center_m += offset_m,
        }
        g
    }

    /// The same shape with its centre at `center_m`, m (exactly there, unlike
    /// [`Geometry::translated`] by the difference).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::ZERO, radius_m: 1.0 };
    /// assert_eq!(s.moved_to(DVec3::Y).center(), DVec3::Y);
    /// ```
    pub fn moved_to(&self, center: DVec3) -> Geometry {
        let mut g = *self;
        match &mut g {
            Geometry::Sphere { center_m, .. }
            | Geometry::Cylinder { center_m, .. }
            | Geometry::Box { center_m, .. } => *center_m = center,
        }
        g
    }
}
