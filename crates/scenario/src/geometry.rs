//! A scenario shape as the project's one geometry kernel
//! ([`escapefield_onboard::geometry`]) describes it, and the distance used
//! to refuse an obstacle that holds the drone's start.

use escapefield_onboard::geometry::Geometry;
use glam::DVec3;

use crate::types::ShapeCfg;

impl ShapeCfg {
    /// The shape at t = 0 as the geometry kernel takes it: half sizes, the yaw
    /// in rad, the cylinder's axis made unit (+z when it is zero). Lengths in m.
    ///
    /// ```
    /// use escapefield_scenario::ShapeCfg;
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let cfg = ShapeCfg::Cylinder { center: DVec3::ZERO, radius_m: 1.0, length_m: 4.0, axis: 2.0 * DVec3::Y };
    /// assert_eq!(
    ///     cfg.geometry(),
    ///     Geometry::Cylinder { center_m: DVec3::ZERO, axis: DVec3::Y, radius_m: 1.0, half_length_m: 2.0 },
    /// );
    /// ```
    pub fn geometry(&self) -> Geometry {
        match *self {
            ShapeCfg::Sphere { center, radius_m } => Geometry::Sphere {
                center_m: center,
                radius_m,
            },
            ShapeCfg::Box {
                center,
                size_m,
                yaw_deg,
            } => Geometry::Box {
                center_m: center,
                half_extents_m: 0.5 * size_m,
                yaw_rad: yaw_deg.to_radians(),
            },
            ShapeCfg::Cylinder {
                center,
                radius_m,
                length_m,
                axis,
            } => Geometry::Cylinder {
                center_m: center,
                axis: axis.try_normalize().unwrap_or(DVec3::Z),
                radius_m,
                half_length_m: 0.5 * length_m,
            },
        }
    }
}

/// Distance from `p` to the solid `shape` at t = 0, m: 0 inside, else to the nearest surface point.
pub(crate) fn distance_to_shape_m(shape: &ShapeCfg, p: DVec3) -> f64 {
    shape.geometry().distance(p).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_to_each_shape() {
        let sphere = ShapeCfg::Sphere {
            center: DVec3::new(1.0, 0.0, 0.0),
            radius_m: 0.5,
        };
        assert!((distance_to_shape_m(&sphere, DVec3::new(3.0, 0.0, 0.0)) - 1.5).abs() < 1e-12);
        assert_eq!(distance_to_shape_m(&sphere, DVec3::new(1.2, 0.0, 0.0)), 0.0);

        // lying cylinder along y, radius 5, length 24, centre (250, 0, 10)
        let cyl = ShapeCfg::Cylinder {
            center: DVec3::new(250.0, 0.0, 10.0),
            radius_m: 5.0,
            length_m: 24.0,
            axis: DVec3::Y,
        };
        assert!((distance_to_shape_m(&cyl, DVec3::new(250.0, 0.0, 0.0)) - 5.0).abs() < 1e-12);
        // beyond the end cap by 3 and outside the rim by 4: sqrt(9 + 16) = 5
        assert!((distance_to_shape_m(&cyl, DVec3::new(259.0, 15.0, 10.0)) - 5.0).abs() < 1e-12);

        // box 2 x 4 x 2 yawed 90 deg: its long side now lies along x
        let b = ShapeCfg::Box {
            center: DVec3::ZERO,
            size_m: DVec3::new(2.0, 4.0, 2.0),
            yaw_deg: 90.0,
        };
        assert!(distance_to_shape_m(&b, DVec3::new(1.9, 0.0, 0.0)) < 1e-12);
        assert!((distance_to_shape_m(&b, DVec3::new(0.0, 1.9, 0.0)) - 0.9).abs() < 1e-12);
    }
}
