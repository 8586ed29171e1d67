//! The follow frame of the GME heading, and the follow point.

use glam::DVec3;

/// The follow frame: `e_par` along the GME heading (horizontal), `e_perp = z x e_par`
/// to its left (horizontal), `e_z` up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowFrame {
    /// Unit vector along the GME heading.
    pub e_par: DVec3,
    /// Unit vector to the left of the heading.
    pub e_perp: DVec3,
    /// Unit vector up.
    pub e_z: DVec3,
}

impl FollowFrame {
    /// The frame of a heading `heading_rad` (counter-clockwise from east).
    ///
    /// ```
    /// use escapefield_onboard::follow::FollowFrame;
    /// let f = FollowFrame::from_heading(0.0);
    /// assert!((f.e_perp.y - 1.0).abs() < 1e-12); // heading east: left is north
    /// ```
    pub fn from_heading(heading_rad: f64) -> Self {
        let (s, c) = heading_rad.sin_cos();
        FollowFrame {
            e_par: DVec3::new(c, s, 0.0),
            e_perp: DVec3::new(-s, c, 0.0),
            e_z: DVec3::Z,
        }
    }

    /// Components of a world vector in this frame: (along, left, up).
    pub fn to_frame(&self, v_world: DVec3) -> DVec3 {
        DVec3::new(
            v_world.dot(self.e_par),
            v_world.dot(self.e_perp),
            v_world.dot(self.e_z),
        )
    }

    /// The world vector of frame components (along, left, up).
    pub fn to_world(&self, v_frame: DVec3) -> DVec3 {
        self.e_par * v_frame.x + self.e_perp * v_frame.y + self.e_z * v_frame.z
    }
}

/// The follow point `p* = p_gme + e_par*o_along + e_perp*o_left + e_z*o_up`, m.
///
/// The GME's own height is ignored: the offset's up part is an altitude above the ground.
///
/// ```
/// use escapefield_onboard::follow::follow_point;
/// use glam::DVec3;
/// let p = follow_point(DVec3::new(5.0, 0.0, 0.0), 0.0, DVec3::new(0.0, 0.0, 10.0));
/// assert_eq!(p, DVec3::new(5.0, 0.0, 10.0));
/// ```
pub fn follow_point(gme_pos_m: DVec3, heading_rad: f64, offset_m: DVec3) -> DVec3 {
    let f = FollowFrame::from_heading(heading_rad);
    let ground = DVec3::new(gme_pos_m.x, gme_pos_m.y, 0.0);
    ground + f.to_world(offset_m)
}
