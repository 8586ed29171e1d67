//! The pilot: the whole companion-computer task as one type.
//!
//! In: timestamped GME reports ([`Pilot::push_gme`]), range data (a 3-D
//! lidar scan, a 2-D ring or MAVLink OBSTACLE_DISTANCE sectors as a
//! [`LidarScan`] with [`Pilot::push_scan`]; the simulator's exact geometry
//! with [`Pilot::push_exact`]; an upward or downward rangefinder with
//! [`Pilot::push_vertical`]), the vehicle's state and the clock
//! ([`Pilot::step`]). Out: the velocity and yaw setpoint and one
//! [`PilotStatus`] that covers every state, failsafes included.
//!
//! The pilot owns the GME estimator, perception, the planner (with its
//! shared supervisor: climb, altitude band, setpoint limiter) and every
//! failsafe, each with its threshold in [`FailsafeConfig`]. The simulator's
//! runner and `fly` both drive this one type; they only supply the sources
//! and the clock.

mod shield;
mod status;
mod vertical;

use serde::Deserialize;

use crate::gme::{GmeEstimate, GmeEstimator, GmeEstimatorConfig, GmeReport};
use crate::perception::{ExactObstacle, LidarScan, Perception, PerceptionConfig, TrackedObstacle};
use crate::planner::{Directive, PlanInput, PlanOutput, Planner};
use crate::types::{FollowConfig, Setpoint, VehicleLimits, VehicleState};

pub use shield::{range_speed_limited, Shield, ShieldAction, ShieldConfig};
pub use status::PilotStatus;
pub use vertical::{Facing, VerticalReading, DOWN_GROUND_BAND_M, DOWN_OBSTACLE_ID, UP_OBSTACLE_ID};

/// Every failsafe's threshold and action constants, in one place (`fly`'s
/// `[failsafe]` table; the simulator runs with the defaults).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FailsafeConfig {
    /// No GME report for this long: hold position at altitude, s.
    pub gme_stale_s: f64,
    /// No range data (scan, ring, sectors, exact geometry) for this long:
    /// brake to zero horizontal velocity and hold the altitude, s.
    pub obstacle_stale_s: f64,
    /// No autopilot HEARTBEAT for this long (wall clock): the link is lost,
    /// `fly` stops, s.
    pub link_lost_s: f64,
    /// No vehicle state for this long (wall clock): zero velocity is sent, s.
    pub state_stale_s: f64,
    /// Gain of the position and altitude holds, 1/s.
    pub hold_gain_per_s: f64,
    /// Horizontal speed limit of the position hold, m/s.
    pub hold_max_speed_mps: f64,
    /// The vehicle has a range sensor: without range data the pilot brakes
    /// (and `fly` does not engage). `false` for a vehicle without one: it
    /// then follows and avoids nothing.
    pub require_range_data: bool,
}

impl Default for FailsafeConfig {
    /// GME stale after 3 s (ten missed reports at 0.3 s), range data after
    /// 0.5 s (five missed scans at 10 Hz), link after 3 s, state after 0.5 s;
    /// holds at 1/s and at most 3 m/s.
    fn default() -> Self {
        FailsafeConfig {
            gme_stale_s: 3.0,
            obstacle_stale_s: 0.5,
            link_lost_s: 3.0,
            state_stale_s: 0.5,
            hold_gain_per_s: 1.0,
            hold_max_speed_mps: 3.0,
            require_range_data: true,
        }
    }
}

/// What a pilot is built with.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PilotConfig {
    /// The vehicle's limits and the clearance (`[drone]`).
    pub limits: VehicleLimits,
    /// How to follow the GME (`[follow]`, on-board part).
    pub follow: FollowConfig,
    /// The failsafes (`[failsafe]`).
    pub failsafe: FailsafeConfig,
    /// The braking guarantee (`[shield]`).
    pub shield: ShieldConfig,
}

impl PilotConfig {
    /// This configuration as the planner `choice` flies it: the braking
    /// guarantee off when the choice is bare (`NAME:bare`), else as it is.
    ///
    /// ```
    /// use escapefield_onboard::pilot::PilotConfig;
    /// use escapefield_onboard::planner::{PlannerChoice, PlannerKind};
    /// let mut cfg = PilotConfig::default();
    /// cfg.shield.enabled = true;
    /// let bare = PlannerChoice { kind: PlannerKind::Apf, bare: true };
    /// assert!(!cfg.flown_as(bare).shield.enabled);
    /// assert!(cfg.flown_as(PlannerKind::Apf.into()).shield.enabled);
    /// ```
    pub fn flown_as(mut self, choice: crate::planner::PlannerChoice) -> Self {
        if choice.bare {
            self.shield.enabled = false;
            self.shield.range_speed = false;
        }
        self
    }
}

/// Inputs the pilot refused, by cause.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct PilotCounters {
    /// GME reports with a non-finite time or position.
    pub gme_rejected: u64,
    /// GME reports set aside by the estimator's outlier gate
    /// ([`crate::gme::GmeEstimator::outliers`]).
    pub gme_outliers: u64,
    /// Range data with a non-finite time or origin.
    pub range_rejected: u64,
    /// Beams of accepted scans with a non-finite direction or a NaN or
    /// negative range (used as no return; `+inf` is a no return, not counted).
    pub beams_rejected: u64,
    /// Steps at a non-finite time or given a vehicle state with a non-finite
    /// time, position or velocity (answered as [`Pilot::step_without_state`]).
    pub state_rejected: u64,
}

/// One pilot step's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PilotOutput {
    /// The setpoint to send: finite and within the vehicle's limits.
    pub setpoint: Setpoint,
    /// What the pilot is doing.
    pub status: PilotStatus,
    /// The planner's output (its forces, case and side), `None` when no
    /// planner step made the setpoint (vehicle state lost, stopped).
    pub plan: Option<PlanOutput>,
    /// The GME estimate the step used.
    pub gme: GmeEstimate,
    /// Obstacles handed to the planner.
    pub obstacles: usize,
    /// What the braking guarantee did to the planner's setpoint.
    pub shield: ShieldAction,
}

/// The companion-computer task: see the module documentation.
pub struct Pilot {
    cfg: PilotConfig,
    planner: Box<dyn Planner>,
    shield: Shield,
    perception: Perception,
    estimator: GmeEstimator,
    vertical: [Option<VerticalReading>; 2],
    last_range_s: Option<f64>,
    last_setpoint: Setpoint,
    range_stale: bool,
    gme_stale: bool,
    reactivate: bool,
    stopped: bool,
    counters: PilotCounters,
    events: Vec<(f64, String)>,
    /// Perception's obstacles and the fresh vertical readings' points; empty
    /// when there are no fresh readings, and perception's own list is handed
    /// over as it is (no copy of its point clouds each step).
    combined: Vec<TrackedObstacle>,
}

impl std::fmt::Debug for Pilot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pilot")
            .field("planner", &self.planner.name())
            .field("cfg", &self.cfg)
            .finish_non_exhaustive()
    }
}

impl Pilot {
    /// A pilot flying `planner` (built for the same limits and follow set-up).
    pub fn new(cfg: PilotConfig, planner: Box<dyn Planner>) -> Self {
        Pilot {
            perception: Perception::new(PerceptionConfig::from_limits(&cfg.limits)),
            estimator: GmeEstimator::new(Self::estimator_config(&cfg)),
            shield: Shield::new(cfg.shield),
            cfg,
            planner,
            vertical: [None, None],
            last_range_s: None,
            last_setpoint: Setpoint::HOLD,
            range_stale: false,
            gme_stale: false,
            reactivate: false,
            stopped: false,
            counters: PilotCounters::default(),
            events: Vec::new(),
            combined: Vec::new(),
        }
    }

    fn estimator_config(cfg: &PilotConfig) -> GmeEstimatorConfig {
        GmeEstimatorConfig {
            stale_after_s: cfg.failsafe.gme_stale_s,
            ..GmeEstimatorConfig::default()
        }
    }

    /// The configuration it was built with.
    pub fn config(&self) -> &PilotConfig {
        &self.cfg
    }

    /// The planner's name (`escape`, `follow`, ...).
    pub fn planner_name(&self) -> &'static str {
        self.planner.name()
    }

    /// Refused inputs so far.
    pub fn counters(&self) -> PilotCounters {
        self.counters
    }

    /// The failsafe transitions since the last call, with their times (s)
    /// and a sentence each, for the flight log.
    pub fn take_events(&mut self) -> Vec<(f64, String)> {
        std::mem::take(&mut self.events)
    }

    /// Takes over from the setpoint in force at `t_s`: the next setpoint
    /// starts from `last_setpoint` (no step).
    pub fn activate(&mut self, t_s: f64, last_setpoint: &Setpoint, vehicle: &VehicleState) {
        self.last_setpoint = *last_setpoint;
        self.stopped = false;
        self.planner.activate(t_s, last_setpoint, vehicle);
    }

    /// Forgets every obstacle, GME report and range time (the autopilot
    /// rebooted: its clock and frame start again); the next step hands over
    /// from the last setpoint.
    pub fn reset(&mut self) {
        self.perception = Perception::new(*self.perception.config());
        self.estimator = GmeEstimator::new(Self::estimator_config(&self.cfg));
        self.vertical = [None, None];
        self.last_range_s = None;
        self.reactivate = true;
    }

    /// A GME position report (fix time on the pilot's clock).
    pub fn push_gme(&mut self, report: GmeReport) {
        if !(report.t_s.is_finite() && report.pos_m.is_finite()) {
            self.counters.gme_rejected += 1;
            return;
        }
        self.estimator.push(report);
        self.counters.gme_outliers = self.estimator.outliers();
    }

    /// A lidar scan, 2-D ring or sector set, taken at `scan.t_s`, with the
    /// vehicle's state now.
    pub fn push_scan(&mut self, scan: &LidarScan, vehicle: &VehicleState) {
        if !(scan.t_s.is_finite() && scan.origin_m.is_finite()) {
            self.counters.range_rejected += 1;
            return;
        }
        self.counters.beams_rejected += self.perception.update_scan(scan, vehicle);
        self.range_seen(scan.t_s);
    }

    /// The simulator's exact obstacles at `t_s` (the `oracle` sensor).
    pub fn push_exact(&mut self, t_s: f64, obstacles: &[ExactObstacle]) {
        if !t_s.is_finite() {
            self.counters.range_rejected += 1;
            return;
        }
        self.perception.update_exact(t_s, obstacles);
        self.range_seen(t_s);
    }

    /// An upward or downward rangefinder reading. It adds a point straight
    /// above or below while it is fresh; it does not count as range data for
    /// the range-stale failsafe (it sees one direction only).
    pub fn push_vertical(&mut self, reading: VerticalReading) {
        if !(reading.t_s.is_finite() && reading.origin_m.is_finite()) {
            self.counters.range_rejected += 1;
            return;
        }
        let i = usize::from(reading.facing == Facing::Down);
        self.vertical[i] = Some(reading);
    }

    fn range_seen(&mut self, t_s: f64) {
        self.last_range_s = Some(self.last_range_s.map_or(t_s, |t| t.max(t_s)));
    }

    /// Age of the newest range data at `t_s`, s (infinite before any).
    pub fn range_age_s(&self, t_s: f64) -> f64 {
        self.last_range_s.map_or(f64::INFINITY, |t| t_s - t)
    }

    /// The GME estimate at `t_s`.
    pub fn gme_estimate(&self, t_s: f64) -> GmeEstimate {
        self.estimator.estimate(t_s)
    }

    /// The obstacles the last step handed to the planner.
    pub fn obstacles(&self) -> &[TrackedObstacle] {
        if self.combined.is_empty() {
            self.perception.obstacles()
        } else {
            &self.combined
        }
    }

    /// One cycle at `t_s` with the vehicle's state: failsafes first, then
    /// the planner. A non-finite `t_s` or state is counted
    /// ([`PilotCounters::state_rejected`]) and the step is one without state.
    pub fn step(&mut self, t_s: f64, vehicle: &VehicleState) -> PilotOutput {
        let gme = self.estimator.estimate(t_s);
        if self.stopped {
            return self.output_without_plan(PilotStatus::Stopped, gme);
        }
        if !(t_s.is_finite()
            && vehicle.t_s.is_finite()
            && vehicle.pos_m.is_finite()
            && vehicle.vel_mps.is_finite())
        {
            // Nothing can be planned from it: as no state at all.
            self.counters.state_rejected += 1;
            return self.step_without_state(t_s);
        }
        self.collect_obstacles(t_s);
        let fs = self.cfg.failsafe;
        let range_age_s = self.range_age_s(t_s);
        let range_fresh = range_age_s <= fs.obstacle_stale_s || !fs.require_range_data;
        let gme_stale = gme.stale || !gme.valid;
        self.transition(t_s, !range_fresh, gme_stale, range_age_s, &gme, vehicle);
        if self.reactivate {
            self.reactivate = false;
            let last = self.last_setpoint;
            self.planner.activate(t_s, &last, vehicle);
        }
        // The brake before the hold: without range data nothing may move.
        let directive = if !range_fresh {
            Directive::Brake {
                gain_per_s: fs.hold_gain_per_s,
            }
        } else if gme_stale {
            Directive::HoldPosition {
                gain_per_s: fs.hold_gain_per_s,
                max_speed_mps: fs.hold_max_speed_mps,
            }
        } else {
            Directive::Follow
        };
        let obstacles = if self.combined.is_empty() {
            self.perception.obstacles()
        } else {
            &self.combined[..]
        };
        let n_obstacles = obstacles.len();
        let mut plan = self.planner.plan_directed(
            &PlanInput {
                t_s,
                vehicle,
                gme: &gme,
                obstacles,
            },
            directive,
        );
        let dt_s = self.cfg.limits.control_period_s();
        let (vel_mps, shield) = self.shield.apply(
            plan.setpoint.vel_mps,
            vehicle.pos_m,
            vehicle.vel_mps,
            obstacles,
            &self.cfg.limits,
            dt_s,
        );
        plan.setpoint.vel_mps = self.cfg.limits.clamp_velocity(vel_mps);
        self.last_setpoint = plan.setpoint;
        PilotOutput {
            setpoint: plan.setpoint,
            status: PilotStatus::of_plan(&plan),
            plan: Some(plan),
            gme,
            obstacles: n_obstacles,
            shield,
        }
    }

    /// A cycle at `t_s` with no vehicle state for longer than
    /// [`FailsafeConfig::state_stale_s`]: zero velocity, status
    /// [`PilotStatus::StateLost`]; the next step with a state hands over
    /// from it.
    pub fn step_without_state(&mut self, t_s: f64) -> PilotOutput {
        let gme = self.estimator.estimate(t_s);
        if self.stopped {
            return self.output_without_plan(PilotStatus::Stopped, gme);
        }
        self.last_setpoint = Setpoint::HOLD;
        self.reactivate = true;
        self.output_without_plan(PilotStatus::StateLost, gme)
    }

    /// Stops: every later step returns a zero-velocity setpoint with status
    /// [`PilotStatus::Stopped`] until [`Pilot::activate`].
    pub fn stop(&mut self) {
        self.stopped = true;
    }

    fn output_without_plan(&self, status: PilotStatus, gme: GmeEstimate) -> PilotOutput {
        PilotOutput {
            setpoint: Setpoint::HOLD,
            status,
            plan: None,
            gme,
            obstacles: self.obstacles().len(),
            shield: ShieldAction::Passed,
        }
    }

    /// Perception's obstacles and the fresh vertical readings' points.
    fn collect_obstacles(&mut self, t_s: f64) {
        let stale_s = self.cfg.failsafe.obstacle_stale_s;
        self.combined.clear();
        for r in self.vertical.iter().flatten() {
            if t_s - r.t_s > stale_s {
                continue;
            }
            if let Some(o) = r.obstacle() {
                if self.combined.is_empty() {
                    self.combined.extend_from_slice(self.perception.obstacles());
                }
                self.combined.push(o);
            }
        }
    }

    /// Logs entering and leaving each failsafe (both when both are due,
    /// though the brake acts); leaving the range-data brake hands the planner
    /// over from the setpoint in force (the GME hold runs in the planner's
    /// supervisor, which hands back smoothly itself).
    fn transition(
        &mut self,
        t_s: f64,
        range_stale: bool,
        gme_stale: bool,
        range_age_s: f64,
        gme: &GmeEstimate,
        vehicle: &VehicleState,
    ) {
        let fs = self.cfg.failsafe;
        let was_range_stale = self.range_stale;
        if range_stale && !was_range_stale {
            let age = if range_age_s.is_finite() {
                format!("{range_age_s:.2} s old")
            } else {
                "none yet".into()
            };
            self.events.push((
                t_s,
                format!(
                    "failsafe: range data stale ({age}, limit {:.2} s): braking to zero horizontal velocity, holding {:.1} m",
                    fs.obstacle_stale_s, vehicle.pos_m.z
                ),
            ));
        } else if was_range_stale && !range_stale {
            self.events.push((t_s, "range data back: resuming".into()));
            self.reactivate = true;
        }
        if gme_stale && !self.gme_stale {
            let age = if gme.valid {
                format!("newest {:.2} s old", gme.age_s)
            } else {
                "none yet".into()
            };
            let p = vehicle.pos_m;
            self.events.push((
                t_s,
                format!(
                    "failsafe: GME reports stale ({age}, limit {:.2} s): holding position near ({:.1}, {:.1}, {:.1}) m{}",
                    fs.gme_stale_s,
                    p.x,
                    p.y,
                    p.z,
                    if range_stale { " once range data is back" } else { "" }
                ),
            ));
        } else if self.gme_stale && !gme_stale {
            self.events
                .push((t_s, "GME reports back: following".into()));
        }
        self.gme_stale = gme_stale;
        self.range_stale = range_stale;
    }
}
