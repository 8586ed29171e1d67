//! Planners and the interface they share.
//!
//! A planner runs at the scenario's `control_rate_hz`. It is handed over to
//! with [`Planner::activate`] (no step in the setpoint), then called once per
//! cycle with [`Planner::plan`], which returns the velocity setpoint and what
//! produced it ([`PlanOutput`]).

use glam::DVec3;

use crate::gme::GmeEstimate;
use crate::perception::TrackedObstacle;
use crate::types::{Setpoint, VehicleState};

/// What a planner is given each cycle. Time and sensor data come in as arguments.
#[derive(Debug, Clone, Copy)]
pub struct PlanInput<'a> {
    /// Time of this cycle, s.
    pub t_s: f64,
    /// The vehicle's state.
    pub vehicle: &'a VehicleState,
    /// The GME estimate at `t_s`.
    pub gme: &'a GmeEstimate,
    /// The perceived obstacles.
    pub obstacles: &'a [TrackedObstacle],
}

/// The forces that summed to the setpoint, each in m/s; `None` where a planner has no such force.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Forces {
    /// Attraction toward the follow point (Eq. 1), m/s.
    pub attract_mps: Option<DVec3>,
    /// Repulsion (Eq. 2 for `escape`; the baselines' repulsion), m/s.
    pub repulse_mps: Option<DVec3>,
    /// Escape force (Eq. 3), m/s.
    pub escape_mps: Option<DVec3>,
}

/// Which case of Eq. 3 acted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EscapeCase {
    /// No escape force.
    #[default]
    None,
    /// Case 1: the obstacle blocks the corridor ahead.
    HeadOn,
    /// Case 2: the path passes the obstacle closer than d0.
    Sideways,
    /// Case 3: the obstacle is abeam within d0.
    Abeam,
}

/// The side an escape takes, in the follow frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Side {
    /// No side.
    #[default]
    None,
    /// Toward +e_perp.
    Left,
    /// Toward -e_perp.
    Right,
    /// Up.
    Over,
    /// Down.
    Under,
}

/// What the planner is doing this cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Status {
    /// Climbing to the minimum altitude before following.
    Climbing,
    /// Following, nothing to avoid.
    #[default]
    Following,
    /// An escape force acts.
    Escaping,
    /// The emergency repulsion acts.
    Emergency,
    /// Slowing down along the travel axis because a side-step cannot finish in time.
    Braking,
    /// No GME report for too long: holding position at altitude.
    GmeStale,
    /// No range data for too long: braking to zero horizontal velocity.
    RangeStale,
}

macro_rules! names {
    ($t:ty { $($v:ident => $s:literal),* $(,)? }) => {
        impl $t {
            /// The lower-case name used in logs and files.
            pub fn as_str(&self) -> &'static str {
                match self { $(Self::$v => $s),* }
            }
        }
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}
names!(EscapeCase { None => "none", HeadOn => "head-on", Sideways => "sideways", Abeam => "abeam" });
names!(Side { None => "none", Left => "left", Right => "right", Over => "over", Under => "under" });
names!(Status {
    Climbing => "climbing",
    Following => "following",
    Escaping => "escaping",
    Emergency => "emergency",
    Braking => "braking",
    GmeStale => "gme-stale",
    RangeStale => "range-stale",
});

/// One planner cycle's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOutput {
    /// The velocity setpoint, finite and within the vehicle's limits.
    pub setpoint: Setpoint,
    /// The forces that summed to it.
    pub forces: Forces,
    /// The escape case that acted.
    pub escape_case: EscapeCase,
    /// The side the escape takes.
    pub escape_side: Side,
    /// What the planner is doing.
    pub status: Status,
}

/// A velocity planner.
pub trait Planner: Send {
    /// The planner's name as the command line takes it (`escape`, `follow`, ...).
    fn name(&self) -> &'static str;
    /// Takes over from `last_setpoint` (the setpoint in force) at `t_s`, so that
    /// the first planned setpoint does not step.
    fn activate(&mut self, t_s: f64, last_setpoint: &Setpoint, vehicle: &VehicleState);
    /// One cycle: the setpoint and what acted (the planner's own law, after
    /// the climb; a hold when the GME estimate cannot be followed).
    fn plan(&mut self, input: &PlanInput<'_>) -> PlanOutput {
        self.plan_directed(input, Directive::Follow)
    }
    /// One cycle under a failsafe `directive` of the pilot
    /// ([`crate::pilot::Pilot`] decides when; the planner's shared supervisor
    /// shapes the setpoint, so that a hold and a brake go through the same
    /// altitude band and limits as the law does).
    fn plan_directed(&mut self, input: &PlanInput<'_>, directive: Directive) -> PlanOutput;
}

/// What the pilot asks of a planner this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Directive {
    /// Climb first (when the follow set-up says so), then the planner's law.
    Follow,
    /// GME reports stale: hold the position captured on entering, at the
    /// minimum altitude or above once the climb is done. P-control with
    /// `gain_per_s` (1/s), horizontal speed at most `max_speed_mps` (m/s).
    HoldPosition {
        /// Gain of the position hold, 1/s.
        gain_per_s: f64,
        /// Horizontal speed limit of the hold, m/s.
        max_speed_mps: f64,
    },
    /// Range data stale: zero horizontal velocity at once (the autopilot
    /// brakes at its own limits), the altitude captured on entering held
    /// with `gain_per_s` (1/s).
    Brake {
        /// Gain of the altitude hold, 1/s.
        gain_per_s: f64,
    },
}

pub mod apf;
mod attraction;
pub mod bendyruler;
pub mod bounds;
pub mod climb;
mod context;
pub mod cp;
pub mod dapf;
pub mod escape;
mod follow;
mod kind;
mod limiter;
mod num;
mod registry;
mod relative;
mod repulsion;
mod supervisor;
mod views;
mod yaw;

pub use apf::{ApfParams, ApfPlanner};
pub use attraction::{attraction, exp_sat, split_sign_term, AttractionGains, Gates};
pub use bendyruler::{BendyRulerParams, BendyRulerPlanner};
pub use context::PlannerContext;
pub use cp::{CpParams, CpPlanner};
pub use dapf::{DapfParams, DapfPlanner};
pub use escape::{EscapeLaw, EscapeParams, EscapePlanner};
pub use follow::{FollowLaw, FollowParams, FollowPlanner};
pub use kind::{PlannerChoice, PlannerKind, BARE_SUFFIX};
pub use limiter::{SetpointLimiter, BRAKE_ACCEL_FACTOR, VERTICAL_ACCEL_MPS2};
pub use registry::build_planner;
pub use relative::RelativeState;
pub use repulsion::{away_unit, closing_speed_mps, repulsion_magnitude_mps, RepulsionParams};
pub use supervisor::{
    Law, LawOutput, Supervised, Supervisor, ALTITUDE_BOUND_GAIN_PER_S, CLIMB_DONE_WITHIN_M,
    HOLD_GAIN_PER_S, HOLD_MAX_SPEED_MPS, MAX_LEAD_S,
};
pub use views::obstacle_views;
pub use yaw::{face_gme_yaw, FACE_GME_MIN_DIST_M};
