//! `apf`: Khatib's general artificial potential field (O. Khatib, "Real-time
//! obstacle avoidance for manipulators and mobile robots", IJRR 5(1), 1986), in
//! velocity form as Khatib's own velocity-limited scheme has it: the wanted
//! velocity is `k_att (p* - p)` (his `kp/kv (x_d - x)`, saturated at the speed
//! limit by the shared clamp), plus for each obstacle within `rho0` the
//! repulsion `eta (1/rho - 1/rho0) / rho^2` along the surface normal (the
//! negative gradient of `U_rep = eta/2 (1/rho - 1/rho0)^2`; Choset et al.,
//! "Principles of Robot Motion", 2005, sec. 4.2; Siegwart and Nourbakhsh,
//! "Introduction to Autonomous Mobile Robots", sec. 6.2). `rho` is the
//! clearance from the collision sphere. Khatib's field is for a fixed goal: no
//! velocity feed-forward of the moving goal (that is the later "velocity
//! potential" of the paper's ref. \[19\], not the general APF).

use glam::DVec3;
use serde::Deserialize;

use super::context::PlannerContext;
use super::kind::PlannerKind;
use super::num::{below, positive};
use super::relative::RelativeState;
use super::repulsion::away_unit;
use super::supervisor::{Law, LawOutput, Supervised};
use super::views::obstacle_views;
use super::{EscapeCase, Forces, PlanInput, Side, Status};

/// The smallest `rho` the repulsion is evaluated at, m (keeps it finite at contact).
pub const APF_MIN_RHO_M: f64 = 0.05;

/// The constants of `apf` (the scenario's `[planner.apf]` table).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ApfParams {
    /// k_att = kp/kv: attraction gain, 1/s.
    pub k_att_per_s: f64,
    /// eta: repulsion gain, m^3/s.
    pub eta_m3ps: f64,
    /// rho0: influence distance (clearance from the collision sphere), m.
    pub rho0_m: f64,
}

impl Default for ApfParams {
    /// The textbooks give the forms, not values; these follow stated rules, not
    /// tuning: k_att = 1/s (a 1 s time constant toward the goal); rho0 = 6 m, the
    /// same reach as `dapf` (d0 + 5 m); eta = 6 m^3/s, so that at the accepted
    /// clearance rho = d0 = 1 m the repulsion equals V_m = 5 m/s
    /// (6 (1 - 1/6) / 1 = 5).
    fn default() -> Self {
        ApfParams {
            k_att_per_s: 1.0,
            eta_m3ps: 30.0,
            rho0_m: 6.0,
        }
    }
}

/// Khatib's repulsion magnitude `eta (1/rho - 1/rho0) / rho^2` for `rho < rho0`, else 0, m/s.
///
/// ```
/// use escapefield_onboard::planner::apf::khatib_repulsion_mps;
/// // rho = 1 m, rho0 = 6 m, eta = 6 m^3/s: 6 (1 - 1/6) / 1 = 5 m/s.
/// assert!((khatib_repulsion_mps(1.0, 6.0, 6.0) - 5.0).abs() < 1e-12);
/// // rho = 2 m: 6 (0.5 - 1/6) / 4 = 0.5 m/s.
/// assert!((khatib_repulsion_mps(2.0, 6.0, 6.0) - 0.5).abs() < 1e-12);
/// assert_eq!(khatib_repulsion_mps(7.0, 6.0, 6.0), 0.0);
/// ```
pub fn khatib_repulsion_mps(rho_m: f64, rho0_m: f64, eta_m3ps: f64) -> f64 {
    if !below(rho_m, rho0_m) || !positive(rho0_m) {
        return 0.0;
    }
    let rho = rho_m.max(APF_MIN_RHO_M);
    let f = eta_m3ps * (1.0 / rho - 1.0 / rho0_m) / (rho * rho);
    if f.is_finite() {
        f.max(0.0)
    } else {
        0.0
    }
}

/// The control law of `apf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfLaw {
    params: ApfParams,
}

impl Law for ApfLaw {
    const KIND: PlannerKind = PlannerKind::Apf;

    fn step(
        &mut self,
        ctx: &PlannerContext,
        input: &PlanInput<'_>,
        rel: &RelativeState,
    ) -> LawOutput {
        let p = &self.params;
        let lim = &ctx.limits;
        let pos = input.vehicle.pos_m;
        let fa = (rel.follow_point_m - pos) * p.k_att_per_s;
        let mut fr = DVec3::ZERO;
        for v in obstacle_views(
            input.obstacles,
            pos,
            &rel.frame,
            lim,
            crate::perception::Grouping::default(),
        ) {
            if !v.nearest_m.is_finite() || !v.d1_m.is_finite() {
                continue;
            }
            let m = khatib_repulsion_mps(v.d1_m - lim.radius_m, p.rho0_m, p.eta_m3ps);
            if m > 0.0 {
                fr += away_unit(pos, v.nearest_m, -rel.frame.e_par) * m;
            }
        }
        LawOutput {
            vel_mps: fa + fr,
            forces: Forces {
                attract_mps: Some(fa),
                repulse_mps: Some(fr),
                escape_mps: None,
            },
            escape_case: EscapeCase::None,
            escape_side: Side::None,
            status: Status::Following,
        }
    }
}

/// The `apf` planner.
pub type ApfPlanner = Supervised<ApfLaw>;

impl ApfPlanner {
    /// An `apf` planner for `ctx` with the constants `params`.
    pub fn new(ctx: &PlannerContext, params: ApfParams) -> Self {
        Supervised::with_law(ctx, ApfLaw { params })
    }
}

impl crate::planner::bounds::CheckedParams for ApfParams {
    /// `k_att_per_s` 0 to 100, `eta_m3ps` 0 to 10^4, `rho0_m` above 0 to 1000 m.
    fn check(&self) -> Result<(), String> {
        use crate::planner::bounds::{constant, positive_up_to, within, MAX_DISTANCE_M};
        constant("k_att_per_s", self.k_att_per_s)?;
        within("eta_m3ps", self.eta_m3ps, 0.0, 1e4)?;
        positive_up_to("rho0_m", self.rho0_m, MAX_DISTANCE_M)
    }
}
