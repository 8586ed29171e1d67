//! What every planner shares around its own control law: climb-first, the
//! GME-stale hold, the yaw, the altitude band, the final clamp and the setpoint
//! rate limiter. A planner is a [`Law`] (one required method, [`Law::step`]);
//! [`Supervised`] wraps it into a [`Planner`].

use glam::{DVec2, DVec3};

use super::climb::{
    capped_climb_mps, movers_over_climb, room_above_m, MoverClimb, MoverMemory,
    CLIMB_BLOCKED_GAP_M, CLIMB_SIDESTEP_MPS, MOVER_MARGIN_S,
};
use super::context::PlannerContext;
use super::kind::PlannerKind;
use super::limiter::{SetpointLimiter, VERTICAL_ACCEL_MPS2};
use super::relative::RelativeState;
use super::yaw::face_gme_yaw;
use super::{Directive, EscapeCase, Forces, PlanInput, PlanOutput, Planner, Side, Status};
use crate::follow::follow_point;
use crate::gme::GmeEstimate;
use crate::trail::Trail;
use crate::types::{Setpoint, VehicleLimits, VehicleState, YawMode};

/// The climb ends when the drone first comes within this of its minimum altitude, m
/// (the same rule as the run's metrics).
pub const CLIMB_DONE_WITHIN_M: f64 = 0.5;

/// The horizontal setpoint leads the vehicle's velocity by at most what
/// `max_accel_mps2` gives in this time, per axis, s.
pub const MAX_LEAD_S: f64 = 1.0;

/// Gain of the position hold (climb and GME-stale), 1/s.
pub const HOLD_GAIN_PER_S: f64 = 1.0;

/// Horizontal speed limit of the GME-stale hold when no pilot sets one, m/s.
pub const HOLD_MAX_SPEED_MPS: f64 = 3.0;

/// Farther than this from the follow track, the drone flies the straight line
/// to the follow point (it has yet to join the track), m.
pub const TRACK_JOIN_M: f64 = 30.0;

/// A drone off the follow track is taken to rejoin it within this many
/// seconds of flight at its speed, s.
pub const REJOIN_S: f64 = 3.0;

/// The follow track's direction is taken toward where the drone will be this
/// long ahead at its speed (a turn ahead is begun before the corner), s.
pub const LOOKAHEAD_S: f64 = 1.0;

/// ... and within no less than this distance, m.
pub const REJOIN_MIN_M: f64 = 20.0;

/// A GME turning faster than this is turning: the track ahead goes on beyond
/// its trail only [`TURNING_EXTENSION_M`], rad/s.
pub const TURNING_RAD_S: f64 = 0.15;

/// How far the track ahead goes on beyond the trail's end along the heading
/// of a turning GME, m.
pub const TURNING_EXTENSION_M: f64 = 0.0;

/// The GME's turn rate is smoothed over this long, s.
const TURN_SMOOTHING_S: f64 = 0.5;

/// The GME's mean heading, against which its swing is measured
/// ([`Law::turn_swing_rad`]), is smoothed over this long, s: a steady turn
/// at [`TURNING_RAD_S`] swings the heading by 0.15 rad from it.
pub const TURN_MEAN_S: f64 = 1.0;

/// Below this speed the GME's heading gives no turn rate, m/s.
const TURN_MIN_SPEED_MPS: f64 = 2.0;

/// Gain of the altitude band: the vertical speed toward a bound is at most this
/// times the distance to it, 1/s.
pub const ALTITUDE_BOUND_GAIN_PER_S: f64 = 1.0;

/// What a control law returns for one cycle, before the shared clamp and limiter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawOutput {
    /// The wanted velocity, world frame, m/s.
    pub vel_mps: DVec3,
    /// The forces that summed to it.
    pub forces: Forces,
    /// The escape case that acted.
    pub escape_case: EscapeCase,
    /// The side the escape takes.
    pub escape_side: Side,
    /// What the law is doing.
    pub status: Status,
}

/// A planner's own control law. [`Supervised`] calls [`step`](Law::step) only after
/// the climb, with a valid, fresh GME estimate and a finite vehicle state.
pub trait Law: Send {
    /// Which planner this is the law of (its name is [`PlannerKind::name`]).
    const KIND: PlannerKind;
    /// Forgets any state kept between cycles (on a hand-over).
    fn reset(&mut self) {}
    /// How many times the usual rate (`max_accel_mps2`) the sideways setpoint
    /// may speed up after the last [`step`](Law::step) (1 to
    /// [`super::BRAKE_ACCEL_FACTOR`]; an urgent side-step asks for more).
    fn sideways_accel_factor(&self) -> f64 {
        1.0
    }

    /// Whether the law is handed the relative state along the follow track
    /// (the trail of follow points, [`RelativeState::on_track`]) instead of
    /// the straight line to the follow point. Default: no (the paper's).
    fn follows_track(&self) -> bool {
        false
    }
    /// Whether the trail is laid from the GME filter's fixes (the state at
    /// each report, filled in between along its velocities,
    /// [`Trail::push_fix`]) rather than from the estimate extrapolated to
    /// each cycle. Default: no.
    fn trail_from_fixes(&self) -> bool {
        false
    }
    /// The heading (rad, counter-clockwise from east) along which the setpoint
    /// limiter should take its axes after the last [`step`](Law::step), where the
    /// law brakes along another direction than the travel axis (the limiter then
    /// brakes that component at its braking rate, whatever the other one does).
    /// Default: none (the travel axis).
    fn limiter_heading_rad(&self) -> Option<f64> {
        None
    }
    /// How far the GME's heading must also have swung from its mean over
    /// [`TURN_MEAN_S`] before a turn rate above [`TURNING_RAD_S`] counts as
    /// turning, rad (a noisy heading's rate spikes while the heading itself
    /// stays near its mean). Default: 0 (the rate alone decides).
    fn turn_swing_rad(&self) -> f64 {
        0.0
    }
    /// One cycle of the law.
    fn step(
        &mut self,
        ctx: &PlannerContext,
        input: &PlanInput<'_>,
        rel: &RelativeState,
    ) -> LawOutput;
}

/// The shared state machine around a [`Law`].
#[derive(Debug, Clone, PartialEq)]
pub struct Supervisor {
    ctx: PlannerContext,
    climb_done: bool,
    climb_hold_m: Option<DVec3>,
    /// The movers the climb has seen (kept a while after they stop being seen moving).
    climb_movers: MoverMemory,
    stale_hold_m: Option<DVec3>,
    brake_hold_z_m: Option<f64>,
    limiter: SetpointLimiter,
    last_yaw_rad: Option<f64>,
    /// The trail of follow points (laid whatever the law, used where it asks).
    trail: Trail,
    /// The GME's turn rate, smoothed, rad/s, and the time and heading it was last updated from.
    turn: TurnRate,
}

/// The GME's turn rate from its successive heading estimates, smoothed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct TurnRate {
    rate_rad_s: f64,
    /// The mean heading over [`TURN_MEAN_S`], rad.
    mean_heading_rad: f64,
    last: Option<(f64, f64)>,
}

/// `a - b` wrapped into [-pi, pi), rad.
fn heading_diff_rad(a: f64, b: f64) -> f64 {
    (a - b + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

impl TurnRate {
    /// Folds in the heading `heading_rad` at `t_s` (GME speed `speed_mps`);
    /// returns the smoothed turn rate (rad/s) and how far the heading lies
    /// from its mean (rad, at least 0).
    fn update(&mut self, t_s: f64, heading_rad: f64, speed_mps: f64) -> (f64, f64) {
        if !(t_s.is_finite() && heading_rad.is_finite()) || speed_mps < TURN_MIN_SPEED_MPS {
            self.last = None;
            self.rate_rad_s = 0.0;
            return (0.0, 0.0);
        }
        match self.last {
            Some((t0, h0)) => {
                let dt = t_s - t0;
                if dt > 0.0 && dt < 1.0 {
                    let a = (dt / TURN_SMOOTHING_S).min(1.0);
                    self.rate_rad_s +=
                        a * (heading_diff_rad(heading_rad, h0) / dt - self.rate_rad_s);
                    let m = (dt / TURN_MEAN_S).min(1.0);
                    self.mean_heading_rad +=
                        m * heading_diff_rad(heading_rad, self.mean_heading_rad);
                } else if dt != 0.0 {
                    self.mean_heading_rad = heading_rad;
                }
            }
            None => self.mean_heading_rad = heading_rad,
        }
        self.last = Some((t_s, heading_rad));
        (
            self.rate_rad_s,
            heading_diff_rad(heading_rad, self.mean_heading_rad).abs(),
        )
    }
}

/// Why the law is not asked this cycle.
enum Override {
    Climb,
    Hold,
}

impl Supervisor {
    /// A supervisor for the vehicle and follow set-up of `ctx`.
    pub fn new(ctx: &PlannerContext) -> Self {
        Supervisor {
            ctx: *ctx,
            climb_done: false,
            climb_hold_m: None,
            climb_movers: MoverMemory::default(),
            stale_hold_m: None,
            brake_hold_z_m: None,
            limiter: SetpointLimiter::new(ctx.limits.max_accel_mps2, ctx.limits.control_rate_hz),
            last_yaw_rad: None,
            trail: Trail::new(),
            turn: TurnRate::default(),
        }
    }

    /// The context it was built with.
    pub fn context(&self) -> &PlannerContext {
        &self.ctx
    }

    /// Whether the climb has ended (the drone came within 0.5 m of its minimum altitude).
    pub fn climb_done(&self) -> bool {
        self.climb_done
    }

    /// Takes over from `last_setpoint`: the next setpoint starts from it.
    pub fn activate(&mut self, last_setpoint: &Setpoint, vehicle: &VehicleState) {
        self.limiter.reset(last_setpoint.vel_mps);
        self.last_yaw_rad = last_setpoint.yaw_rad.filter(|y| y.is_finite());
        self.climb_hold_m = vehicle.pos_m.is_finite().then_some(vehicle.pos_m);
        self.climb_movers.clear();
        self.stale_hold_m = None;
        self.brake_hold_z_m = None;
    }

    /// One cycle around `law` under the pilot's `directive`.
    pub fn plan<L: Law + ?Sized>(
        &mut self,
        law: &mut L,
        input: &PlanInput<'_>,
        directive: Directive,
    ) -> PlanOutput {
        let v = sanitized(input.vehicle);
        if !self.limiter.is_started() {
            self.limiter.reset(v.vel_mps);
        }
        if let Directive::Brake { gain_per_s } = directive {
            return self.brake(&v, gain_per_s);
        }
        self.brake_hold_z_m = None;
        let (hold_gain, hold_max) = match directive {
            Directive::HoldPosition {
                gain_per_s,
                max_speed_mps,
            } => (gain_per_s, max_speed_mps),
            _ => (HOLD_GAIN_PER_S, HOLD_MAX_SPEED_MPS),
        };
        let Some(pos) = v.pos_m.is_finite().then_some(v.pos_m) else {
            // No position: nothing to steer by; come to rest.
            return self.finish(
                &v,
                input.gme,
                hold_output(DVec3::ZERO, Status::GmeStale),
                1.0,
                input.gme.heading_rad,
            );
        };
        let min_alt = self.ctx.limits.min_altitude_m;
        if pos.z >= min_alt - CLIMB_DONE_WITHIN_M {
            self.climb_done = true;
        }
        let gme_ok = gme_usable(input.gme) && directive == Directive::Follow;
        let mode = if self.ctx.follow.climb_first && !self.climb_done {
            Some(Override::Climb)
        } else if !gme_ok {
            Some(Override::Hold)
        } else {
            None
        };
        let mut side_factor = 1.0;
        let mut heading = input.gme.heading_rad;
        let out = match mode {
            Some(Override::Climb) => {
                self.stale_hold_m = None;
                self.climb(pos, input)
            }
            Some(Override::Hold) => self.stale_hold(pos, hold_gain, hold_max),
            None => {
                let rel = self.relative_state(
                    law.follows_track(),
                    law.trail_from_fixes(),
                    law.turn_swing_rad(),
                    input.gme,
                    &v,
                );
                heading = rel.frame.e_par.y.atan2(rel.frame.e_par.x);
                if rel.is_finite() {
                    self.stale_hold_m = None;
                    let inner = PlanInput {
                        t_s: input.t_s,
                        vehicle: &v,
                        gme: input.gme,
                        obstacles: input.obstacles,
                    };
                    let out = law.step(&self.ctx, &inner, &rel);
                    side_factor = law.sideways_accel_factor();
                    if let Some(h) = law.limiter_heading_rad().filter(|h| h.is_finite()) {
                        heading = h;
                    }
                    out
                } else {
                    self.stale_hold(pos, hold_gain, hold_max)
                }
            }
        };
        self.finish(&v, input.gme, out, side_factor, heading)
    }

    /// The relative state to the follow point: along the follow track where
    /// `on_track` and the drone is within [`TRACK_JOIN_M`] of the trail,
    /// else along the straight line. The follow point is laid on the trail first.
    fn relative_state(
        &mut self,
        on_track: bool,
        from_fixes: bool,
        turn_swing_rad: f64,
        gme: &GmeEstimate,
        v: &VehicleState,
    ) -> RelativeState {
        let straight = RelativeState::new(gme, v, &self.ctx.follow);
        if from_fixes && gme.valid && !gme.stale {
            // The filter's state at its newest fix, not extrapolated (fresh:
            // the estimate's extrapolation is not clamped).
            let age_s = gme.age_s.max(0.0);
            let fix_m = gme.pos_m - gme.vel_mps * age_s;
            let follow_m = follow_point(fix_m, gme.heading_rad, self.ctx.follow.offset_m);
            self.trail.push_fix(gme.t_s - age_s, follow_m, gme.vel_mps);
        } else if straight.follow_point_m.is_finite() {
            self.trail.push(straight.follow_point_m);
        }
        if !on_track {
            return straight;
        }
        let speed_mps = v.vel_mps.truncate().length();
        // Far enough ahead that the turn can be flown: the reaction time's
        // distance plus the distance to turn the velocity at the acceleration limit.
        let turn_m = speed_mps * speed_mps / (2.0 * self.ctx.limits.max_accel_mps2.max(0.1));
        // A trail laid from fixes ends at the newest one, behind the GME: on
        // beyond it along the filter's heading.
        let beyond_dir = if from_fixes {
            DVec2::from_angle(gme.heading_rad)
        } else {
            DVec2::ZERO
        };
        match self
            .trail
            .locate_toward(v.pos_m, LOOKAHEAD_S * speed_mps + turn_m, beyond_dir)
        {
            Some(place) if place.off_track_m <= TRACK_JOIN_M => {
                let mut rel = RelativeState::on_track(gme, v, &self.ctx.follow, &place);
                let heading = DVec2::from_angle(gme.heading_rad);
                let speed = v.vel_mps.truncate().length();
                let rejoin_m = (REJOIN_S * speed).max(REJOIN_MIN_M);
                // While the GME turns, its heading says little of where it goes next.
                let (rate_rad_s, swing_rad) =
                    self.turn
                        .update(gme.t_s, gme.heading_rad, gme.vel_mps.truncate().length());
                let turning = rate_rad_s.abs() > TURNING_RAD_S && swing_rad >= turn_swing_rad;
                let extension_m = if turning {
                    TURNING_EXTENSION_M
                } else {
                    f64::INFINITY
                };
                (rel.track_ahead, rel.road_ahead) = self.trail.ahead_and_road(
                    &place,
                    v.pos_m.truncate(),
                    heading,
                    rejoin_m,
                    extension_m,
                );
                if rel.is_finite() {
                    rel
                } else {
                    straight
                }
            }
            _ => straight,
        }
    }

    /// The GME-stale hold: P-control with `gain_per_s` to the point captured
    /// on entering, at least at the minimum altitude once the climb is done,
    /// horizontal speed at most `max_speed_mps`.
    fn stale_hold(&mut self, pos: DVec3, gain_per_s: f64, max_speed_mps: f64) -> LawOutput {
        let floor = if self.climb_done {
            self.ctx.limits.min_altitude_m
        } else {
            f64::NEG_INFINITY
        };
        let hold = *self
            .stale_hold_m
            .get_or_insert(DVec3::new(pos.x, pos.y, pos.z.max(floor)));
        let vel = (hold - pos) * finite_or_zero(gain_per_s);
        let cap = finite_or_zero(max_speed_mps).max(0.0);
        let h = vel.truncate().clamp_length_max(cap);
        hold_output(DVec3::new(h.x, h.y, vel.z), Status::GmeStale)
    }

    /// The range-data-stale brake: zero horizontal velocity at once (the
    /// autopilot brakes at its own limits), the altitude captured on entering
    /// held with `gain_per_s`; the limiter restarts from it.
    fn brake(&mut self, v: &VehicleState, gain_per_s: f64) -> PlanOutput {
        let z = v.pos_m.z;
        let hold_z = *self
            .brake_hold_z_m
            .get_or_insert(if z.is_finite() { z } else { 0.0 });
        let vz = if z.is_finite() {
            (hold_z - z) * finite_or_zero(gain_per_s)
        } else {
            0.0
        };
        let vel = self.ctx.limits.clamp_velocity(DVec3::new(0.0, 0.0, vz));
        self.limiter.reset(vel);
        PlanOutput {
            // The yaw is left to the autopilot (type_mask 3527): it holds it.
            setpoint: Setpoint {
                vel_mps: vel,
                yaw_rad: None,
            },
            forces: Forces::default(),
            escape_case: EscapeCase::None,
            escape_side: Side::None,
            status: Status::RangeStale,
        }
    }

    /// Altitude band, clamp, rate limiter, yaw.
    fn finish(
        &mut self,
        v: &VehicleState,
        gme: &GmeEstimate,
        out: LawOutput,
        side_factor: f64,
        heading_rad: f64,
    ) -> PlanOutput {
        let lim = &self.ctx.limits;
        let mut vel = lim.clamp_velocity(out.vel_mps);
        if v.pos_m.z.is_finite() {
            let hi = ALTITUDE_BOUND_GAIN_PER_S * (lim.max_altitude_m - v.pos_m.z);
            let lo = if self.climb_done {
                ALTITUDE_BOUND_GAIN_PER_S * (lim.min_altitude_m - v.pos_m.z)
            } else {
                f64::NEG_INFINITY
            };
            if hi.is_finite() && vel.z > hi {
                vel.z = hi;
            }
            // A band with its floor above its ceiling (a bad set-up) keeps only the ceiling.
            if lo.is_finite() && lo <= hi && vel.z < lo {
                vel.z = lo;
            }
        }
        let heading = if heading_rad.is_finite() {
            heading_rad
        } else if gme.heading_rad.is_finite() {
            gme.heading_rad
        } else {
            0.0
        };
        self.limiter
            .follow_vehicle(v.vel_mps, heading, lim.max_accel_mps2 * MAX_LEAD_S);
        let vel = lim.clamp_velocity(vel);
        self.limiter.relax_toward(v.vel_mps, heading, vel);
        let vel = lim.clamp_velocity(self.limiter.step_shaped(vel, heading, side_factor));
        let yaw_rad = match self.ctx.follow.yaw {
            YawMode::Keep => None,
            YawMode::FaceGme => {
                if gme_usable(gme) {
                    // Straight above the GME the bearing is ill-defined:
                    // face its direction of travel instead (PX4 Follow-Me
                    // points the nose along the target's course too).
                    let y = face_gme_yaw(v.pos_m, gme.pos_m).unwrap_or(gme.heading_rad);
                    self.last_yaw_rad = Some(y);
                }
                self.last_yaw_rad
            }
        };
        PlanOutput {
            setpoint: Setpoint {
                vel_mps: vel,
                yaw_rad,
            },
            forces: out.forces,
            escape_case: out.escape_case,
            escape_side: out.escape_side,
            status: out.status,
        }
    }
}

impl Supervisor {
    /// The climb-first phase at `pos`: straight up over where it began,
    /// slowing to stop below a perceived obstacle in the column above; with
    /// no room left, out from under it toward the GME at this altitude
    /// (holding that new place), then up again.
    fn climb(&mut self, pos: DVec3, input: &PlanInput<'_>) -> LawOutput {
        let limits = &self.ctx.limits;
        let radius_m = limits.radius_m.max(0.0) + limits.clearance_m.max(0.0);
        let to_go_m = (limits.min_altitude_m - pos.z).max(0.0) + CLIMB_DONE_WITHIN_M;
        let room_m = room_above_m(input.obstacles, pos, radius_m, to_go_m);
        let climb_mps = climb_speed_mps(limits, pos.z);
        // Movers where they will be while the climb goes on: it stops below
        // one that will cross the column and waits there for it to pass; one
        // that will come through where the drone is, it steps out of the way of.
        let horizon_s = to_go_m / climb_mps.max(0.1) + MOVER_MARGIN_S;
        let movers = self.climb_movers.update(input.t_s, input.obstacles);
        let room_m = match movers_over_climb(movers, input.t_s, pos, radius_m, to_go_m, horizon_s) {
            MoverClimb::Free => room_m,
            MoverClimb::InPath(away) => {
                self.climb_hold_m = Some(pos);
                let v = away * limits.sideways_speed_mps.max(0.0);
                return hold_output(DVec3::new(v.x, v.y, 0.0), Status::Climbing);
            }
            MoverClimb::Below(r) if r <= CLIMB_BLOCKED_GAP_M => {
                let hold = *self.climb_hold_m.get_or_insert(pos);
                let mut vel = (hold - pos) * HOLD_GAIN_PER_S;
                vel.z = 0.0;
                return hold_output(vel, Status::Climbing);
            }
            MoverClimb::Below(r) => Some(room_m.map_or(r, |x| x.min(r))),
        };
        match capped_climb_mps(climb_mps, room_m, VERTICAL_ACCEL_MPS2) {
            Some(vz) => {
                let hold = *self.climb_hold_m.get_or_insert(pos);
                let mut vel = (hold - pos) * HOLD_GAIN_PER_S;
                vel.z = vz;
                hold_output(vel, Status::Climbing)
            }
            None => {
                let gme = input.gme;
                let toward = if gme.valid && gme.pos_m.is_finite() {
                    (gme.pos_m - pos).truncate()
                } else {
                    glam::DVec2::ZERO
                };
                let dir = toward.try_normalize().unwrap_or_else(|| {
                    glam::DVec2::from_angle(if gme.heading_rad.is_finite() {
                        gme.heading_rad
                    } else {
                        0.0
                    })
                });
                self.climb_hold_m = Some(pos);
                let v = dir * CLIMB_SIDESTEP_MPS;
                hold_output(DVec3::new(v.x, v.y, 0.0), Status::Climbing)
            }
        }
    }
}

/// The climb's vertical speed at altitude `z_m`: the climb speed, slowing at the
/// end (at half of [`VERTICAL_ACCEL_MPS2`]) so that it arrives at the minimum
/// altitude without overshoot, m/s.
fn climb_speed_mps(limits: &VehicleLimits, z_m: f64) -> f64 {
    let to_go = (limits.min_altitude_m - z_m).max(0.0);
    let arrive = (VERTICAL_ACCEL_MPS2 * to_go).sqrt();
    limits.climb_speed_mps.min(arrive.max(0.5))
}

/// A law output that is only a velocity with a status (hold, climb).
fn hold_output(vel_mps: DVec3, status: Status) -> LawOutput {
    LawOutput {
        vel_mps,
        forces: Forces::default(),
        escape_case: EscapeCase::None,
        escape_side: Side::None,
        status,
    }
}

/// Whether the estimate can be followed: valid, fresh and finite.
fn gme_usable(gme: &GmeEstimate) -> bool {
    gme.valid
        && !gme.stale
        && gme.pos_m.is_finite()
        && gme.vel_mps.is_finite()
        && gme.heading_rad.is_finite()
}

/// `x`, or 0 when it is not finite.
fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// The vehicle state with a non-finite velocity replaced by zero (a non-finite
/// position is left for the caller to see).
fn sanitized(v: &VehicleState) -> VehicleState {
    VehicleState {
        vel_mps: if v.vel_mps.is_finite() {
            v.vel_mps
        } else {
            DVec3::ZERO
        },
        ..*v
    }
}

/// A [`Law`] with the shared [`Supervisor`] around it: a complete [`Planner`].
#[derive(Debug, Clone, PartialEq)]
pub struct Supervised<L> {
    supervisor: Supervisor,
    law: L,
}

impl<L: Law> Supervised<L> {
    /// Wraps `law` for the set-up of `ctx`.
    pub fn with_law(ctx: &PlannerContext, law: L) -> Self {
        Supervised {
            supervisor: Supervisor::new(ctx),
            law,
        }
    }

    /// The control law.
    pub fn law(&self) -> &L {
        &self.law
    }
}

impl<L: Law> Planner for Supervised<L> {
    fn name(&self) -> &'static str {
        L::KIND.name()
    }

    fn activate(&mut self, _t_s: f64, last_setpoint: &Setpoint, vehicle: &VehicleState) {
        self.law.reset();
        self.supervisor.activate(last_setpoint, vehicle);
    }

    fn plan_directed(&mut self, input: &PlanInput<'_>, directive: Directive) -> PlanOutput {
        self.supervisor.plan(&mut self.law, input, directive)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Turning as the supervisor decides it, with the swing `swing_rad`
    /// asked for, over headings `h(t)` fed at 50 Hz for `dur_s`; the share
    /// of the steps (after the first second) that count as turning.
    fn turning_share(swing_rad: f64, dur_s: f64, h: impl Fn(f64) -> f64) -> f64 {
        let mut turn = TurnRate::default();
        let (mut n, mut on) = (0, 0);
        for i in 0..(dur_s * 50.0) as usize {
            let t = i as f64 * 0.02;
            let (rate, swing) = turn.update(t, h(t), 5.0);
            if t >= 1.0 {
                n += 1;
                on += usize::from(rate.abs() > TURNING_RAD_S && swing >= swing_rad);
            }
        }
        on as f64 / n as f64
    }

    #[test]
    fn a_noisy_heading_on_a_straight_road_spikes_the_rate_but_is_no_turn_and_a_real_turn_is() {
        // A filter's heading on a straight road with noisy reports: it jumps
        // by up to 0.13 rad at each report (every 0.3 s), within 0.07 rad of 0.
        let noisy = |t: f64| {
            let k = (t / 0.3).floor() as i64;
            0.07 * [0.0, 1.0, -0.5, 0.8, -1.0, 0.3][k.rem_euclid(6) as usize]
        };
        assert!(
            turning_share(0.0, 10.0, noisy) > 0.05,
            "the rate alone takes the noise for a turn"
        );
        assert_eq!(turning_share(0.1, 10.0, noisy), 0.0);
        // A 90-degree turn at 1 rad/s from t = 1 s on: turning within 0.2 s.
        let turn = |t: f64| (t - 1.0).clamp(0.0, std::f64::consts::FRAC_PI_2);
        let mut tr = TurnRate::default();
        let first = (0..150)
            .map(|i| i as f64 * 0.02)
            .find(|&t| {
                let (rate, swing) = tr.update(t, turn(t), 5.0);
                rate.abs() > TURNING_RAD_S && swing >= 0.1
            })
            .unwrap_or(f64::INFINITY);
        assert!((1.0..1.2).contains(&first), "turning from {first} s");
    }
}
