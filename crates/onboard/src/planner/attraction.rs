//! Eq. 1, the attractive force toward the follow point, in the split-sign form
//! of method.md:
//! `F_a = sum_i e_i k_i [ sgn(q_i)(1 - exp(-c_qi |q_i|)) + sgn(V_i)(1 - exp(-c_vi |V_i|)) ]`,
//! with the gating of the escape planner (`k_perp = 0` while a horizontal escape
//! acts, `k_z = 0` while a vertical one acts; `k_par` never).

use glam::DVec3;
use serde::Deserialize;

use super::relative::RelativeState;

/// `1 - exp(-c |x|)`: the saturating exponential of the paper's force functions,
/// 0 at `x = 0`, rising toward 1; `c` in 1/(unit of x).
///
/// ```
/// use escapefield_onboard::planner::exp_sat;
/// // 1 - e^-1 = 0.632...
/// assert!((exp_sat(2.0, 0.5) - 0.632_120_558_8).abs() < 1e-9);
/// assert_eq!(exp_sat(0.0, 3.0), 0.0);
/// ```
pub fn exp_sat(x: f64, c: f64) -> f64 {
    1.0 - (-(c * x).abs()).exp()
}

/// The sign of `x`, 0 at 0 (unlike `f64::signum`).
pub(crate) fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// One axis of Eq. 1 without its gain:
/// `sgn(q)(1 - exp(-c_q |q|)) + sgn(v)(1 - exp(-c_v |v|))`, in [-2, 2].
///
/// ```
/// use escapefield_onboard::planner::split_sign_term;
/// // 10 m behind (q = 10, c_q = 0.1): 1 - e^-1 = 0.632; at the same speed (V = 0): + 0.
/// assert!((split_sign_term(10.0, 0.1, 0.0, 0.1) - 0.632_120_558_8).abs() < 1e-9);
/// // Behind but 10 m/s faster: the two terms cancel, where the paper's one-sign form gives 1.26.
/// assert!(split_sign_term(10.0, 0.1, -10.0, 0.1).abs() < 1e-12);
/// ```
pub fn split_sign_term(q: f64, c_q: f64, v: f64, c_v: f64) -> f64 {
    sgn(q) * exp_sat(q, c_q) + sgn(v) * exp_sat(v, c_v)
}

/// The constants of Eq. 1 (the `attraction` sub-table of a planner's `[planner.NAME]` table).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AttractionGains {
    /// k1 = k_par: the largest attraction along the GME heading, m/s. Lets the drone
    /// reach the GME's top speed (20 m/s) with margin.
    pub k_par_mps: f64,
    /// c1: displacement constant along the heading, 1/m.
    pub c_q_par_per_m: f64,
    /// c2: velocity constant along the heading, s/m.
    pub c_v_par_s_per_m: f64,
    /// k2 = k_perp: the largest attraction sideways, m/s.
    pub k_perp_mps: f64,
    /// c3: displacement constant sideways, 1/m.
    pub c_q_perp_per_m: f64,
    /// c4: velocity constant sideways, s/m.
    pub c_v_perp_s_per_m: f64,
    /// k3 = k_z: the largest attraction vertically, m/s.
    pub k_z_mps: f64,
    /// c5: displacement constant vertically, 1/m.
    pub c_q_z_per_m: f64,
    /// c6: velocity constant vertically, s/m.
    pub c_v_z_s_per_m: f64,
    /// Feed-forward of the follow point's velocity (0 = the paper's Eq. 1, 1 = full
    /// feed-forward as PX4 Follow-Me does), dimensionless.
    pub feed_forward: f64,
}

impl Default for AttractionGains {
    /// k_par = 25 m/s, c1 = 0.1/m (method.md: about 16 m behind at 20 m/s), c2 =
    /// 0.03 s/m (catches up at 20.9 m/s behind a 15 m/s GME, where 0.1 gives 18.2); sideways
    /// 5 m/s with c = 0.2 (k c = 1/s: a 1 s rejoin time constant); vertically 3 m/s
    /// (the climb speed) with c = 0.5; no feed-forward (the paper's form).
    fn default() -> Self {
        AttractionGains {
            k_par_mps: 25.0,
            c_q_par_per_m: 0.1,
            c_v_par_s_per_m: 0.03,
            k_perp_mps: 5.0,
            c_q_perp_per_m: 0.2,
            c_v_perp_s_per_m: 0.2,
            k_z_mps: 3.0,
            c_q_z_per_m: 0.5,
            c_v_z_s_per_m: 0.5,
            feed_forward: 0.0,
        }
    }
}

/// Which attraction components are switched off this cycle (Eq. 1's gating).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Gates {
    /// `k_perp = 0`: a horizontal escape acts.
    pub perp: bool,
    /// `k_z = 0`: a vertical escape acts.
    pub z: bool,
}

impl Gates {
    /// No gating (the `follow` and `dapf` planners).
    pub const NONE: Gates = Gates {
        perp: false,
        z: false,
    };
}

/// Eq. 1: the attractive force in the world frame, m/s (plus the optional feed-forward).
///
/// ```
/// use escapefield_onboard::gme::GmeEstimate;
/// use escapefield_onboard::planner::{attraction, AttractionGains, Gates, RelativeState};
/// use escapefield_onboard::types::{FollowConfig, VehicleState};
/// use glam::DVec3;
/// let gme = GmeEstimate { t_s: 0.0, valid: true, pos_m: DVec3::new(10.0, 0.0, 0.0),
///     vel_mps: DVec3::ZERO, heading_rad: 0.0, age_s: 0.0, stale: false };
/// let drone = VehicleState { t_s: 0.0, pos_m: DVec3::new(0.0, 0.0, 10.0),
///     vel_mps: DVec3::ZERO, yaw_rad: 0.0 };
/// let rel = RelativeState::new(&gme, &drone, &FollowConfig::default());
/// let f = attraction(&rel, &AttractionGains::default(), Gates::NONE);
/// // 10 m behind a standing GME: 25 (1 - e^-1) = 15.80 m/s along +x.
/// assert!((f.x - 15.803_013_97).abs() < 1e-6 && f.y == 0.0 && f.z == 0.0);
/// ```
pub fn attraction(rel: &RelativeState, gains: &AttractionGains, gates: Gates) -> DVec3 {
    let g = gains;
    let par =
        g.k_par_mps * split_sign_term(rel.q_m.x, g.c_q_par_per_m, rel.v_mps.x, g.c_v_par_s_per_m);
    let perp = if gates.perp {
        0.0
    } else {
        g.k_perp_mps * split_sign_term(rel.q_m.y, g.c_q_perp_per_m, rel.v_mps.y, g.c_v_perp_s_per_m)
    };
    let up = if gates.z {
        0.0
    } else {
        g.k_z_mps * split_sign_term(rel.q_m.z, g.c_q_z_per_m, rel.v_mps.z, g.c_v_z_s_per_m)
    };
    let mut f = rel.frame.to_world(DVec3::new(par, perp, up));
    if g.feed_forward != 0.0 {
        let ff = rel.frame.to_frame(rel.follow_vel_mps * g.feed_forward);
        let ff = DVec3::new(ff.x, if gates.perp { 0.0 } else { ff.y }, 0.0);
        f += rel.frame.to_world(ff);
    }
    f
}

impl crate::planner::bounds::CheckedParams for AttractionGains {
    /// Gains 0 to 100 m/s, constants 0 to 100, `feed_forward` 0 to 2.
    fn check(&self) -> Result<(), String> {
        use crate::planner::bounds::{constant, speed_gain, within};
        speed_gain("k_par_mps", self.k_par_mps)?;
        constant("c_q_par_per_m", self.c_q_par_per_m)?;
        constant("c_v_par_s_per_m", self.c_v_par_s_per_m)?;
        speed_gain("k_perp_mps", self.k_perp_mps)?;
        constant("c_q_perp_per_m", self.c_q_perp_per_m)?;
        constant("c_v_perp_s_per_m", self.c_v_perp_s_per_m)?;
        speed_gain("k_z_mps", self.k_z_mps)?;
        constant("c_q_z_per_m", self.c_q_z_per_m)?;
        constant("c_v_z_s_per_m", self.c_v_z_s_per_m)?;
        within("feed_forward", self.feed_forward, 0.0, 2.0)
    }
}
