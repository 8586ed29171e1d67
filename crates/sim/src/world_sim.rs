//! The simulated world around the drone, with no on-board code in it: the
//! obstacles, the GME and its reports, the wind, the vehicle, the lidar, and
//! collision and clearance bookkeeping. [`crate::run`] drives it with the
//! on-board planners; a MAVLink face can drive it with external setpoints.

use escapefield_onboard::follow::follow_point;
use escapefield_onboard::perception::{ExactObstacle, LidarScan};
use escapefield_scenario::{in_windows, Dynamics, Scenario, SensorKind};
use escapefield_sensor::{oracle_obstacles, Lidar};
use escapefield_vehicle::{
    PointMass, PointMassConfig, Quadrotor, QuadrotorConfig, RigidBodyState, VehicleModel,
    VelocityCommand,
};
use escapefield_world::gme::{Gme, ReportChannel, ReportSample};
use escapefield_world::route::RouteSample;
use escapefield_world::wind::Wind;
use escapefield_world::World;
use glam::DVec3;

use crate::log::{Collision, CollisionWith, DivergedQuantity, Divergence, LogRow};

/// The physics step, s (500 Hz: the quadrotor's attitude loop runs every second step).
pub const PHYSICS_DT_S: f64 = 0.002;

/// The climb ends when the drone first comes within this of its minimum
/// altitude, m: the on-board supervisor's own margin, so that the run's
/// metrics and the planner agree.
pub const CLIMB_DONE_MARGIN_M: f64 = escapefield_onboard::planner::CLIMB_DONE_WITHIN_M;

/// A seed for one random stream of a run, derived from the scenario's seed
/// (splitmix64), so that the streams are independent of each other.
pub fn stream_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Physics steps per period of a rate, at least 1.
pub fn steps_per(rate_hz: f64) -> u64 {
    ((1.0 / (rate_hz * PHYSICS_DT_S)).round() as u64).max(1)
}

fn make_vehicle(s: &Scenario) -> Box<dyn VehicleModel> {
    let d = &s.drone;
    match d.dynamics {
        Dynamics::Quadrotor => Box::new(Quadrotor::new(QuadrotorConfig {
            start_m: d.start,
            start_yaw_rad: 0.0,
            max_tilt_rad: d.max_tilt_deg.to_radians(),
            max_speed_mps: d.max_speed_mps,
            climb_speed_mps: d.climb_speed_mps,
            descent_speed_mps: d.descent_speed_mps,
            ..QuadrotorConfig::default()
        })),
        Dynamics::PointMass => Box::new(PointMass::new(PointMassConfig {
            start_m: d.start,
            start_yaw_rad: 0.0,
            max_accel_mps2: d.max_accel_mps2,
            max_speed_mps: d.max_speed_mps,
            climb_speed_mps: d.climb_speed_mps,
            descent_speed_mps: d.descent_speed_mps,
            ..PointMassConfig::default()
        })),
    }
}

/// The first non-finite quantity of a physics step's wind and vehicle state.
fn non_finite(wind_mps: DVec3, state: &RigidBodyState) -> Option<DivergedQuantity> {
    if !wind_mps.is_finite() {
        Some(DivergedQuantity::Wind)
    } else if !state.pos_m.is_finite() {
        Some(DivergedQuantity::Position)
    } else if !state.vel_mps.is_finite() {
        Some(DivergedQuantity::Velocity)
    } else if !state.world_from_body.is_finite() || !state.omega_body_radps.is_finite() {
        Some(DivergedQuantity::Attitude)
    } else {
        None
    }
}

/// The simulated world of one scenario, stepped at [`PHYSICS_DT_S`].
pub struct Simulation {
    scenario: Scenario,
    world: World,
    gme: Gme,
    channel: ReportChannel,
    wind: Wind,
    vehicle: Box<dyn VehicleModel>,
    /// The vehicle's state and yaw (rad) as an outside simulator gives
    /// them ([`Simulation::step_external`]); then the model is not used.
    external: Option<(RigidBodyState, f64)>,
    lidar: Option<Lidar>,
    scan_every: u64,
    moving: bool,
    step: u64,
    climbed: bool,
    min_clearance_m: f64,
    collision: Option<Collision>,
    divergence: Option<Divergence>,
}

impl Simulation {
    /// The world of `scenario` at t = 0, the drone landed at its start.
    pub fn new(scenario: &Scenario) -> Simulation {
        let mut world = World::new(scenario);
        world.set_time(0.0);
        let lidar = match scenario.sensor.kind {
            SensorKind::Lidar | SensorKind::Lidar2d => {
                Some(Lidar::new(&scenario.sensor, stream_seed(scenario.seed, 3)))
            }
            SensorKind::Oracle => None,
        };
        let vehicle = make_vehicle(scenario);
        let start = vehicle.state().pos_m;
        let min_clearance_m = world
            .clearance(start, scenario.drone.radius_m)
            .map_or(f64::INFINITY, |(c, _)| c);
        let moving = (0..world.len()).any(|i| world.obstacle(i).moving);
        Simulation {
            gme: Gme::from_scenario(scenario),
            channel: ReportChannel::new(&scenario.follow, stream_seed(scenario.seed, 1)),
            wind: Wind::new(&scenario.wind, stream_seed(scenario.seed, 2)),
            scan_every: steps_per(scenario.sensor.rate_hz),
            scenario: scenario.clone(),
            world,
            vehicle,
            external: None,
            lidar,
            moving,
            step: 0,
            climbed: false,
            min_clearance_m,
            collision: None,
            divergence: None,
        }
    }

    /// The scenario simulated.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The world's obstacles at the current time.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Simulated time, s.
    pub fn t_s(&self) -> f64 {
        self.step as f64 * PHYSICS_DT_S
    }

    /// Physics steps taken so far.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// The vehicle's true state.
    pub fn truth(&self) -> RigidBodyState {
        self.external
            .map_or_else(|| self.vehicle.state(), |(s, _)| s)
    }

    /// The vehicle's true yaw, rad.
    pub fn yaw_rad(&self) -> f64 {
        self.external
            .map_or_else(|| self.vehicle.yaw_rad(), |(_, y)| y)
    }

    /// The log row of now with the command `cmd_vel_mps` (m/s, ENU) in
    /// force; it takes the clearance minimum since the last row. The
    /// planner's columns are empty (no forces, following, a zero step
    /// time): a planner's loop fills them in.
    pub fn log_row(&mut self, cmd_vel_mps: DVec3) -> LogRow {
        let truth = self.truth();
        let g = self.gme_state();
        LogRow {
            t_s: self.t_s(),
            pos_m: truth.pos_m,
            vel_mps: truth.vel_mps,
            yaw_rad: self.yaw_rad(),
            cmd_vel_mps,
            forces: Default::default(),
            escape_case: Default::default(),
            escape_side: Default::default(),
            status: Default::default(),
            shield: Default::default(),
            gme_pos_m: g.pos_m,
            gme_vel_mps: g.vel_mps,
            gme_heading_rad: g.heading_rad,
            follow_m: follow_point(g.pos_m, g.heading_rad, self.scenario.follow.offset_m),
            clearance_m: self.take_min_clearance(),
            planner_step_us: 0.0,
            planner_cpu_us: 0.0,
        }
    }

    /// The GME's true state now.
    pub fn gme_state(&self) -> RouteSample {
        self.gme.state(self.t_s())
    }

    /// Whether the drone has finished its climb (come within
    /// [`CLIMB_DONE_MARGIN_M`] of its minimum altitude).
    pub fn climbed(&self) -> bool {
        self.climbed
    }

    /// The GME position reports that have arrived by now and not been taken yet.
    pub fn poll_reports(&mut self) -> Vec<ReportSample> {
        let t_s = self.t_s();
        self.channel.poll(t_s, &self.gme)
    }

    /// Whether the lidar takes a scan at this step (never for the oracle).
    pub fn scan_due(&self) -> bool {
        self.lidar.is_some() && self.step.is_multiple_of(self.scan_every)
    }

    /// A scan from the drone's current pose that leaves the lidar's random
    /// stream where it was (what a sensor shows before the scenario starts,
    /// e.g. while a MAVLink autopilot waits to be armed); `None` for the
    /// oracle sensor.
    pub fn preview_scan(&self) -> Option<LidarScan> {
        let t_s = self.t_s();
        let truth = self.truth();
        self.lidar
            .clone()
            .map(|mut l| l.scan(&self.world, t_s, truth.pos_m, truth.world_from_body))
    }

    /// A lidar scan from the drone's current pose; `None` for the oracle
    /// sensor and during a sensor outage (`sensor.outages_s`: the scan is
    /// taken and thrown away, so that its noise stream stays where it
    /// would be without the outage).
    pub fn scan(&mut self) -> Option<LidarScan> {
        let t_s = self.t_s();
        let truth = self.truth();
        let world = &self.world;
        let out = self.sensor_out();
        self.lidar
            .as_mut()
            .map(|l| l.scan(world, t_s, truth.pos_m, truth.world_from_body))
            .filter(|_| !out)
    }

    /// Whether the sensor is in one of its outage windows now (`sensor.outages_s`).
    pub fn sensor_out(&self) -> bool {
        in_windows(&self.scenario.sensor.outages_s, self.t_s())
    }

    /// The exact obstacles within the sensor's range (the `oracle` sensor).
    pub fn oracle(&self) -> Vec<ExactObstacle> {
        oracle_obstacles(
            &self.world,
            self.truth().pos_m,
            self.scenario.sensor.range_m,
        )
    }

    /// The minimum clearance since the last call, m (`f64::INFINITY` with no
    /// obstacle), and starts a new minimum.
    pub fn take_min_clearance(&mut self) -> f64 {
        std::mem::replace(&mut self.min_clearance_m, f64::INFINITY)
    }

    /// The first collision, if there was one (then the simulation does not step any more).
    pub fn collision(&self) -> Option<Collision> {
        self.collision
    }

    /// The first non-finite state, if the simulation diverged (then it does
    /// not step any more).
    pub fn divergence(&self) -> Option<Divergence> {
        self.divergence
    }

    /// Whether the run is over: a collision or a divergence happened.
    pub fn stopped(&self) -> bool {
        self.collision.is_some() || self.divergence.is_some()
    }

    /// One physics step under `command`. Returns the collision if this step
    /// made the first one; after a collision it does nothing. A step whose
    /// wind or vehicle state is NaN or infinite records a [`Divergence`]
    /// (see [`Simulation::divergence`]), returns `None`, and the simulation
    /// does nothing from then on.
    pub fn step(&mut self, command: &VelocityCommand) -> Option<Collision> {
        if self.stopped() {
            return None;
        }
        let wind_mps = self.wind.sample(self.t_s());
        let p0 = self.truth().pos_m;
        self.vehicle.step(PHYSICS_DT_S, command, wind_mps);
        self.after_step(p0, wind_mps)
    }

    /// One physics step in which the vehicle moved, by an outside simulator
    /// (a real autopilot's), to `state` with yaw `yaw_rad` (rad, ENU): the
    /// world moves on and the step is checked for collision as in
    /// [`Simulation::step`]; the vehicle model is not used from then on and
    /// the wind is the outside simulator's business. Returns the collision
    /// if this step made the first one.
    pub fn step_external(&mut self, state: RigidBodyState, yaw_rad: f64) -> Option<Collision> {
        if self.stopped() {
            return None;
        }
        let p0 = self.truth().pos_m;
        self.external = Some((state, yaw_rad));
        self.after_step(p0, DVec3::ZERO)
    }

    /// The bookkeeping after the vehicle moved from `p0` (m) under the wind
    /// `wind_mps`: time, the world's motion, climb, clearance, collision.
    fn after_step(&mut self, p0: DVec3, wind_mps: DVec3) -> Option<Collision> {
        let t_s = self.t_s();
        let radius_m = self.scenario.drone.radius_m;
        self.step += 1;
        let t1 = self.t_s();
        if let Some(quantity) = non_finite(wind_mps, &self.truth()) {
            self.divergence = Some(Divergence {
                t_s: t1,
                quantity,
                last_pos_m: p0,
            });
            return None;
        }
        if self.moving {
            self.world.set_time(t1);
        }
        let p1 = self.truth().pos_m;
        if !self.climbed && p1.z >= self.scenario.drone.min_altitude_m - CLIMB_DONE_MARGIN_M {
            self.climbed = true;
        }
        if let Some((c, _)) = self.world.clearance(p1, radius_m) {
            self.min_clearance_m = self.min_clearance_m.min(c);
        }
        let hit = self
            .world
            .sweep(p0, p1, radius_m)
            .map(|(frac, i)| (frac, CollisionWith::Obstacle(i)));
        let ground = (self.climbed && p1.z <= radius_m).then(|| {
            let dz = p0.z - p1.z;
            let frac = if dz > 0.0 {
                ((p0.z - radius_m) / dz).clamp(0.0, 1.0)
            } else {
                1.0
            };
            (frac, CollisionWith::Ground)
        });
        let first = match (hit, ground) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
            (a, b) => a.or(b),
        };
        let (frac, with) = first?;
        self.min_clearance_m = self.min_clearance_m.min(0.0);
        let c = Collision {
            t_s: t_s + PHYSICS_DT_S * frac,
            pos_m: p0 + (p1 - p0) * frac,
            with,
        };
        self.collision = Some(c);
        Some(c)
    }
}
