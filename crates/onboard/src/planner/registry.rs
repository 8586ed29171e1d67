//! How a planner is built by kind, with a scenario's `[planner.NAME]` overrides.

use serde::{Deserialize, Deserializer};

use super::apf::{ApfParams, ApfPlanner};
use super::bendyruler::{BendyRulerParams, BendyRulerPlanner};
use super::bounds::CheckedParams;
use super::context::PlannerContext;
use super::cp::{CpParams, CpPlanner};
use super::dapf::{DapfParams, DapfPlanner};
use super::escape::{EscapeParams, EscapePlanner};
use super::follow::{FollowParams, FollowPlanner};
use super::kind::PlannerKind;
use super::Planner;

/// Deserializes a planner's constants from its `[planner.NAME]` table, or
/// takes the defaults; a constant outside its range ([`CheckedParams`]) is an
/// error naming it.
fn params<'de, P, D>(overrides: Option<D>) -> Result<P, D::Error>
where
    P: Deserialize<'de> + Default + CheckedParams,
    D: Deserializer<'de>,
{
    let p = match overrides {
        Some(d) => P::deserialize(d)?,
        None => P::default(),
    };
    p.check().map_err(serde::de::Error::custom)?;
    Ok(p)
}

/// Builds the planner `kind` for `ctx`, with the scenario's `[planner.NAME]`
/// table (if any) deserialized into its constants: any constant can be
/// overridden; an unknown key or a wrong type is an error.
///
/// ```
/// use escapefield_onboard::planner::{build_planner, PlannerContext, PlannerKind};
/// use serde::de::value::{Error, UnitDeserializer};
/// let p = build_planner(PlannerKind::Follow, &PlannerContext::default(), None::<UnitDeserializer<Error>>);
/// assert_eq!(p.unwrap().name(), "follow");
/// ```
pub fn build_planner<'de, D: Deserializer<'de>>(
    kind: PlannerKind,
    ctx: &PlannerContext,
    overrides: Option<D>,
) -> Result<Box<dyn Planner>, D::Error> {
    match kind {
        PlannerKind::Escape => {
            let p: EscapeParams = params(overrides)?;
            Ok(Box::new(EscapePlanner::new(ctx, p)))
        }
        PlannerKind::Follow => {
            let p: FollowParams = params(overrides)?;
            Ok(Box::new(FollowPlanner::new(ctx, p)))
        }
        PlannerKind::Dapf => {
            let p: DapfParams = params(overrides)?;
            Ok(Box::new(DapfPlanner::new(ctx, p)))
        }
        PlannerKind::Apf => {
            let p: ApfParams = params(overrides)?;
            Ok(Box::new(ApfPlanner::new(ctx, p)))
        }
        PlannerKind::BendyRuler => {
            let p: BendyRulerParams = params(overrides)?;
            Ok(Box::new(BendyRulerPlanner::new(ctx, p)))
        }
        PlannerKind::Cp => {
            let p: CpParams = params(overrides)?;
            Ok(Box::new(CpPlanner::new(ctx, p)))
        }
    }
}
