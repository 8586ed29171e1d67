//! `dapf`: D-APF as the paper describes its ref. \[20\] (whose text is not at hand):
//! the exponential attraction of Eq. 1 without gating, and an exponential
//! repulsion of Eq. 2's form acting from a larger influence distance, which
//! resolves an obstacle ahead by changing altitude: for an obstacle whose nearest
//! point lies ahead (within `ahead_half_angle_rad` of the travel axis), the part
//! of its repulsion that pushes back along the travel axis is also applied upward.

use glam::DVec3;
use serde::Deserialize;

use super::attraction::{attraction, AttractionGains, Gates};
use super::context::PlannerContext;
use super::kind::PlannerKind;
use super::relative::RelativeState;
use super::repulsion::{away_unit, closing_speed_mps, repulsion_magnitude_mps, RepulsionParams};
use super::supervisor::{Law, LawOutput, Supervised};
use super::views::obstacle_views;
use super::{EscapeCase, Forces, PlanInput, Side, Status};

/// The constants of `dapf` (the scenario's `[planner.dapf]` table).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DapfParams {
    /// Eq. 1, never gated (`[planner.dapf.attraction]`).
    pub attraction: AttractionGains,
    /// Eq. 2's form (`[planner.dapf.repulsion]`).
    pub repulsion: RepulsionParams,
    /// The repulsion acts while the clearance (from the collision sphere) is
    /// below `d0` plus this, m.
    pub influence_beyond_clearance_m: f64,
    /// An obstacle is "ahead" when the direction to its nearest point is within
    /// this angle of the travel axis, rad.
    pub ahead_half_angle_rad: f64,
}

impl Default for DapfParams {
    /// Eq. 1 as `escape` has it; repulsion k4 = 10 m/s (as `escape`), c7 = 0.5/m so
    /// that the exponential has fallen to 5 % at the 6 m influence distance
    /// (exp(-0.5 * 6) = 0.05), k5 = 1, c8 = 0.5 s/m; influence d0 + 5 m; ahead
    /// within 45 degrees.
    fn default() -> Self {
        DapfParams {
            attraction: AttractionGains::default(),
            repulsion: RepulsionParams {
                k4_mps: 56.0,
                c7_per_m: 0.5,
                k5: 1.0,
                c8_s_per_m: 0.5,
            },
            influence_beyond_clearance_m: 5.0,
            ahead_half_angle_rad: std::f64::consts::FRAC_PI_4,
        }
    }
}

/// The control law of `dapf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DapfLaw {
    params: DapfParams,
}

impl Law for DapfLaw {
    const KIND: PlannerKind = PlannerKind::Dapf;

    fn step(
        &mut self,
        ctx: &PlannerContext,
        input: &PlanInput<'_>,
        rel: &RelativeState,
    ) -> LawOutput {
        let p = &self.params;
        let lim = &ctx.limits;
        let pos = input.vehicle.pos_m;
        let vel = input.vehicle.vel_mps;
        let frame = rel.frame;
        let influence = lim.clearance_m + p.influence_beyond_clearance_m;
        let cos_ahead = p.ahead_half_angle_rad.cos();
        let mut fr = DVec3::ZERO;
        for v in obstacle_views(
            input.obstacles,
            pos,
            &frame,
            lim,
            crate::perception::Grouping::default(),
        ) {
            if !v.nearest_m.is_finite() || !v.d1_m.is_finite() {
                continue;
            }
            let toward = away_unit(v.nearest_m, pos, frame.e_par);
            let obs_vel = if v.vel_mps.is_finite() {
                v.vel_mps
            } else {
                DVec3::ZERO
            };
            let closing = closing_speed_mps(vel, obs_vel, toward);
            let m =
                repulsion_magnitude_mps(v.d1_m - lim.radius_m, influence, closing, &p.repulsion);
            if m <= 0.0 {
                continue;
            }
            let push = -toward * m;
            fr += push;
            if toward.dot(frame.e_par) >= cos_ahead {
                // Ahead: resolve by climbing as hard as the obstacle pushes back.
                fr += frame.e_z * (-push.dot(frame.e_par)).max(0.0);
            }
        }
        let fa = attraction(rel, &p.attraction, Gates::NONE);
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

/// The `dapf` planner.
pub type DapfPlanner = Supervised<DapfLaw>;

impl DapfPlanner {
    /// A `dapf` planner for `ctx` with the constants `params`.
    pub fn new(ctx: &PlannerContext, params: DapfParams) -> Self {
        Supervised::with_law(ctx, DapfLaw { params })
    }
}

impl crate::planner::bounds::CheckedParams for DapfParams {
    /// Its attraction and repulsion as theirs; the influence 0 to 1000 m; the half angle 0 to pi.
    fn check(&self) -> Result<(), String> {
        use crate::planner::bounds::{angle, distance, nested};
        nested("attraction", self.attraction.check())?;
        nested("repulsion", self.repulsion.check())?;
        distance(
            "influence_beyond_clearance_m",
            self.influence_beyond_clearance_m,
        )?;
        angle("ahead_half_angle_rad", self.ahead_half_angle_rad)
    }
}
