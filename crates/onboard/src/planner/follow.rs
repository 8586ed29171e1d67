//! `follow`: Eq. 1 alone (split-sign form), no avoidance. The reference planner.

use serde::Deserialize;

use super::attraction::{attraction, AttractionGains, Gates};
use super::context::PlannerContext;
use super::kind::PlannerKind;
use super::relative::RelativeState;
use super::supervisor::{Law, LawOutput, Supervised};
use super::{EscapeCase, Forces, PlanInput, Side, Status};

/// The constants of `follow` (the scenario's `[planner.follow]` table).
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FollowParams {
    /// Eq. 1's constants (`[planner.follow.attraction]`).
    pub attraction: AttractionGains,
}

/// The control law of `follow`: `v = F_a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowLaw {
    params: FollowParams,
}

impl Law for FollowLaw {
    const KIND: PlannerKind = PlannerKind::Follow;

    fn step(
        &mut self,
        _ctx: &PlannerContext,
        _input: &PlanInput<'_>,
        rel: &RelativeState,
    ) -> LawOutput {
        let fa = attraction(rel, &self.params.attraction, Gates::NONE);
        LawOutput {
            vel_mps: fa,
            forces: Forces {
                attract_mps: Some(fa),
                repulse_mps: None,
                escape_mps: None,
            },
            escape_case: EscapeCase::None,
            escape_side: Side::None,
            status: Status::Following,
        }
    }
}

/// The `follow` planner.
pub type FollowPlanner = Supervised<FollowLaw>;

impl FollowPlanner {
    /// A `follow` planner for `ctx` with the constants `params`.
    pub fn new(ctx: &PlannerContext, params: FollowParams) -> Self {
        Supervised::with_law(ctx, FollowLaw { params })
    }
}

impl crate::planner::bounds::CheckedParams for FollowParams {
    /// Its attraction as [`AttractionGains`]'.
    fn check(&self) -> Result<(), String> {
        use crate::planner::bounds::nested;
        nested("attraction", self.attraction.check())
    }
}
