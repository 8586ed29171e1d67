//! The planners by name, and how one is built with a scenario's overrides.

use serde::{Deserialize, Deserializer};

use super::apf::{ApfParams, ApfPlanner};
use super::bendyruler::{BendyRulerParams, BendyRulerPlanner};
use super::cp::{CpParams, CpPlanner};
use super::dapf::{DapfParams, DapfPlanner};
use super::escape::{EscapeParams, EscapePlanner};
use super::follow::{FollowParams, FollowPlanner};
use super::Planner;
use crate::types::{FollowConfig, VehicleLimits};

/// What every planner is built with: the vehicle's limits and the follow set-up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlannerContext {
    /// The vehicle's limits and the clearance (the scenario's `[drone]` table).
    pub limits: VehicleLimits,
    /// How to follow the GME (the scenario's `[follow]` table, on-board part).
    pub follow: FollowConfig,
}

/// The planners the command line knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// The paper's escape-force method (the default).
    Escape,
    /// Eq. 1 alone: follows the GME, avoids nothing (the reference).
    Follow,
    /// D-APF as the paper describes its ref. \[20\].
    Dapf,
    /// Khatib's general artificial potential field.
    Apf,
    /// An ArduPilot BendyRuler-style bearing prober.
    BendyRuler,
    /// A PX4 Collision-Prevention-style velocity limiter.
    Cp,
}

impl PlannerKind {
    /// Every planner, in the order `escapefield planners` lists them.
    pub const ALL: &'static [PlannerKind] = &[
        PlannerKind::Escape,
        PlannerKind::Follow,
        PlannerKind::Dapf,
        PlannerKind::Apf,
        PlannerKind::BendyRuler,
        PlannerKind::Cp,
    ];

    /// The name the command line and the scenario's `[planner.NAME]` table use.
    pub fn name(&self) -> &'static str {
        match self {
            PlannerKind::Escape => "escape",
            PlannerKind::Follow => "follow",
            PlannerKind::Dapf => "dapf",
            PlannerKind::Apf => "apf",
            PlannerKind::BendyRuler => "bendyruler",
            PlannerKind::Cp => "cp",
        }
    }

    /// One line on what it is.
    pub fn description(&self) -> &'static str {
        match self {
            PlannerKind::Escape => {
                "the paper's escape-force method: Eq. 1-3 with gating, side choice and a braking cap (default)"
            }
            PlannerKind::Follow => "Eq. 1 alone: follows the GME, avoids nothing (reference)",
            PlannerKind::Dapf => {
                "D-APF (the paper's ref. [20]): exponential attraction and repulsion, climbs over obstacles ahead"
            }
            PlannerKind::Apf => "general APF (Khatib 1986): linear attraction, 1/rho repulsion within rho0",
            PlannerKind::BendyRuler => {
                "ArduPilot BendyRuler-style: probes bearings left and right over a lookahead, keeps the first clear one"
            }
            PlannerKind::Cp => {
                "PX4 Collision-Prevention-style: caps the velocity toward obstacles, never routes around"
            }
        }
    }

    /// The planner of a name, if there is one.
    ///
    /// ```
    /// use escapefield_onboard::planner::PlannerKind;
    /// assert_eq!(PlannerKind::from_name("dapf"), Some(PlannerKind::Dapf));
    /// assert_eq!(PlannerKind::from_name("Escape"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.name() == name)
    }
}

impl std::fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Deserializes a planner's constants from its `[planner.NAME]` table, or takes the defaults.
fn params<'de, P, D>(overrides: Option<D>) -> Result<P, D::Error>
where
    P: Deserialize<'de> + Default,
    D: Deserializer<'de>,
{
    match overrides {
        Some(d) => P::deserialize(d),
        None => Ok(P::default()),
    }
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
