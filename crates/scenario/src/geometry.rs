//! Point-to-shape distances, for refusing an obstacle that holds the drone's start.

use glam::{DVec2, DVec3};

use crate::types::ShapeCfg;

/// Distance from `p` to the solid `shape` at t = 0, m: 0 inside, else to the nearest surface point.
pub(crate) fn distance_to_shape_m(shape: &ShapeCfg, p: DVec3) -> f64 {
    match *shape {
        ShapeCfg::Sphere { center, radius_m } => (p.distance(center) - radius_m).max(0.0),
        ShapeCfg::Cylinder {
            center,
            radius_m,
            length_m,
            axis,
        } => {
            let d = p - center;
            let along_m = d.dot(axis);
            let radial_m = (d - along_m * axis).length();
            DVec2::new(
                (along_m.abs() - 0.5 * length_m).max(0.0),
                (radial_m - radius_m).max(0.0),
            )
            .length()
        }
        ShapeCfg::Box {
            center,
            size_m,
            yaw_deg,
        } => {
            let d = p - center;
            let (s, c) = yaw_deg.to_radians().sin_cos();
            // into the box frame: rotate by -yaw about z
            let local = DVec3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z);
            (local.abs() - 0.5 * size_m).max(DVec3::ZERO).length()
        }
    }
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
