//! The pilot's one status: every state it can be in, failsafes included.

use crate::planner::{EscapeCase, PlanOutput, Side, Status};

/// What the pilot is doing this cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PilotStatus {
    /// Climbing to the minimum altitude before following.
    Climbing,
    /// Following, nothing to avoid.
    #[default]
    Following,
    /// An escape force acts, with the case of Eq. 3 and the side taken.
    Escaping {
        /// The case of Eq. 3 that acts.
        case: EscapeCase,
        /// The side the escape takes.
        side: Side,
    },
    /// The emergency repulsion (Eq. 2) acts.
    Emergency,
    /// Slowing down along the travel axis: a side-step cannot finish in time.
    Braking,
    /// Failsafe: no GME report for too long; holding position at altitude.
    GmeStale,
    /// Failsafe: no range data for too long; braking to zero horizontal
    /// velocity at the altitude held.
    RangeStale,
    /// Failsafe: no vehicle state for too long; zero velocity sent.
    StateLost,
    /// Stopped (the autopilot left the commanded mode, disarmed, or the
    /// flight ended): nothing more is planned.
    Stopped,
}

impl PilotStatus {
    /// The status of a planner step.
    pub fn of_plan(plan: &PlanOutput) -> Self {
        match plan.status {
            Status::Climbing => PilotStatus::Climbing,
            Status::Following => PilotStatus::Following,
            Status::Escaping => PilotStatus::Escaping {
                case: plan.escape_case,
                side: plan.escape_side,
            },
            Status::Emergency => PilotStatus::Emergency,
            Status::Braking => PilotStatus::Braking,
            Status::GmeStale => PilotStatus::GmeStale,
            Status::RangeStale => PilotStatus::RangeStale,
        }
    }

    /// The lower-case name used in logs and files (`escaping` for every case
    /// and side: they have their own columns).
    ///
    /// ```
    /// use escapefield_onboard::pilot::PilotStatus;
    /// use escapefield_onboard::planner::{EscapeCase, Side};
    /// let s = PilotStatus::Escaping { case: EscapeCase::HeadOn, side: Side::Right };
    /// assert_eq!(s.as_str(), "escaping");
    /// assert_eq!(PilotStatus::RangeStale.as_str(), "range-stale");
    /// ```
    pub fn as_str(&self) -> &'static str {
        match self {
            PilotStatus::Climbing => "climbing",
            PilotStatus::Following => "following",
            PilotStatus::Escaping { .. } => "escaping",
            PilotStatus::Emergency => "emergency",
            PilotStatus::Braking => "braking",
            PilotStatus::GmeStale => "gme-stale",
            PilotStatus::RangeStale => "range-stale",
            PilotStatus::StateLost => "state-lost",
            PilotStatus::Stopped => "stopped",
        }
    }

    /// Whether a failsafe acts.
    pub fn is_failsafe(&self) -> bool {
        matches!(
            self,
            PilotStatus::GmeStale | PilotStatus::RangeStale | PilotStatus::StateLost
        )
    }
}

impl std::fmt::Display for PilotStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PilotStatus::Escaping { case, side } => write!(f, "escaping ({case}, {side})"),
            other => f.write_str(other.as_str()),
        }
    }
}
