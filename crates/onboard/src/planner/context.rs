//! What every planner is built with (the vehicle and the follow set-up).

use crate::types::{FollowConfig, VehicleLimits};

/// What every planner is built with: the vehicle's limits and the follow set-up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlannerContext {
    /// The vehicle's limits and the clearance (the scenario's `[drone]` table).
    pub limits: VehicleLimits,
    /// How to follow the GME (the scenario's `[follow]` table, on-board part).
    pub follow: FollowConfig,
}
