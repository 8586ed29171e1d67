//! The three views of a path figure and how each maps the world onto the figure's plane.

use glam::DVec3;

use super::geom2d::P2;

/// Smallest depth in front of a perspective camera that is drawn, m.
const NEAR_M: f64 = 0.5;

/// A perspective camera (ENU, m): where it is, what it looks at, its vertical field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Position of the eye, m.
    pub eye_m: DVec3,
    /// The point looked at, m.
    pub target_m: DVec3,
    /// Field of view, deg (only the perspective's strength: the figure is fitted to the content).
    pub fov_deg: f64,
}

impl Camera {
    /// A camera that sees the box [lo_m, hi_m] from behind and to the right of
    /// `heading_rad` (the main direction of travel), 30° above the horizon.
    pub fn looking_at(lo_m: DVec3, hi_m: DVec3, heading_rad: f64) -> Camera {
        let target_m = 0.5 * (lo_m + hi_m);
        let radius_m = (0.5 * (hi_m - lo_m).length()).max(5.0);
        let fov_deg: f64 = 35.0;
        let dist_m = 1.15 * radius_m / (0.5 * fov_deg.to_radians()).sin();
        let az = heading_rad + std::f64::consts::PI + 55f64.to_radians();
        let el = 30f64.to_radians();
        let dir = DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
        Camera {
            eye_m: target_m + dir * dist_m,
            target_m,
            fov_deg,
        }
    }
}

/// Which view a figure shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// Seen from above: x (east) to the right, y (north) up; equal aspect.
    Top,
    /// Seen from the south: x (east) to the right, z (up) up; equal aspect.
    Side,
    /// A perspective view; `None` places the camera automatically.
    Perspective(Option<Camera>),
}

impl View {
    /// A short file-name-like name: `top`, `side` or `3d`.
    pub fn name(&self) -> &'static str {
        match self {
            View::Top => "top",
            View::Side => "side",
            View::Perspective(_) => "3d",
        }
    }
}

/// A view's map from world points to the plane (and a depth, larger = farther).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Projector {
    /// (x, y), depth -z.
    Top,
    /// (x, z), depth y.
    Side,
    /// Perspective: normalised image coordinates, depth along the view axis.
    Perspective {
        eye: DVec3,
        fwd: DVec3,
        right: DVec3,
        up: DVec3,
    },
}

impl Projector {
    /// The projector of a perspective camera.
    pub fn perspective(cam: &Camera) -> Projector {
        let fwd = (cam.target_m - cam.eye_m).normalize_or(DVec3::X);
        let right = fwd.cross(DVec3::Z).normalize_or(DVec3::Y);
        let up = right.cross(fwd);
        Projector::Perspective {
            eye: cam.eye_m,
            fwd,
            right,
            up,
        }
    }

    /// The eye of a perspective projector.
    pub fn eye(&self) -> Option<DVec3> {
        match *self {
            Projector::Perspective { eye, .. } => Some(eye),
            _ => None,
        }
    }

    /// Whether this is a perspective projector.
    pub fn is_perspective(&self) -> bool {
        matches!(self, Projector::Perspective { .. })
    }

    /// Depth of a point, m (larger = farther from the viewer).
    pub fn depth(&self, p: DVec3) -> f64 {
        match *self {
            Projector::Top => -p.z,
            Projector::Side => p.y,
            Projector::Perspective { eye, fwd, .. } => (p - eye).dot(fwd),
        }
    }

    /// The plane point of `p`; `None` behind a perspective camera.
    pub fn project(&self, p: DVec3) -> Option<P2> {
        match *self {
            Projector::Top => Some((p.x, p.y)),
            Projector::Side => Some((p.x, p.z)),
            Projector::Perspective { eye, right, up, .. } => {
                let z = self.depth(p);
                if z < NEAR_M {
                    return None;
                }
                let d = p - eye;
                Some((d.dot(right) / z, d.dot(up) / z))
            }
        }
    }

    /// The plane segment of a-b, cut at the near plane of a perspective camera.
    pub fn project_segment(&self, a: DVec3, b: DVec3) -> Option<(P2, P2)> {
        if !self.is_perspective() {
            return Some((self.project(a)?, self.project(b)?));
        }
        let (za, zb) = (self.depth(a), self.depth(b));
        if za < NEAR_M && zb < NEAR_M {
            return None;
        }
        let cut = |p: DVec3, q: DVec3, zp: f64, zq: f64| p + (q - p) * ((NEAR_M - zp) / (zq - zp));
        let a2 = if za < NEAR_M { cut(a, b, za, zb) } else { a };
        let b2 = if zb < NEAR_M { cut(b, a, zb, za) } else { b };
        Some((self.project(a2)?, self.project(b2)?))
    }

    /// Whether a face with outward normal `n` at point `c` faces the viewer.
    pub fn faces_viewer(&self, c: DVec3, n: DVec3) -> bool {
        match *self {
            Projector::Top => n.z > 1e-9,
            Projector::Side => n.y < -1e-9,
            Projector::Perspective { eye, .. } => n.dot(eye - c) > 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_camera_target_projects_to_the_image_centre() {
        let cam = Camera::looking_at(DVec3::ZERO, DVec3::new(100.0, 20.0, 15.0), 0.0);
        let p = Projector::perspective(&cam).project(cam.target_m).unwrap();
        assert!(p.0.abs() < 1e-12 && p.1.abs() < 1e-12);
        // heading east, the camera is behind (west of) and right of (south of) the target, above it
        assert!(cam.eye_m.x < cam.target_m.x && cam.eye_m.y < cam.target_m.y);
        assert!(cam.eye_m.z > cam.target_m.z);
    }

    #[test]
    fn a_point_behind_the_camera_is_not_drawn() {
        let cam = Camera {
            eye_m: DVec3::ZERO,
            target_m: DVec3::X,
            fov_deg: 40.0,
        };
        let pr = Projector::perspective(&cam);
        assert!(pr.project(DVec3::new(-1.0, 0.0, 0.0)).is_none());
        let (a, _) = pr
            .project_segment(DVec3::new(-10.0, 1.0, 0.0), DVec3::new(10.0, 1.0, 0.0))
            .unwrap();
        assert!(a.0.is_finite());
    }
}
