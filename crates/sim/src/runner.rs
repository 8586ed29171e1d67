//! The simulation loop.
//!
//! Physics steps every [`PHYSICS_DT_S`]; the lidar scans at its own rate, the
//! GME reports arrive as the channel delivers them, and the planner runs at
//! `drone.control_rate_hz` on the latest scan and the latest GME estimate.
//! Every planner step is logged. The run stops at the first collision.

use std::time::Instant;

use escapefield_onboard::follow::follow_point;
use escapefield_onboard::gme::{GmeEstimator, GmeEstimatorConfig, GmeReport};
use escapefield_onboard::perception::{Perception, PerceptionConfig};
use escapefield_onboard::planner::{build_planner, PlanInput, PlannerContext, PlannerKind};
use escapefield_onboard::types::{FollowConfig, Setpoint, VehicleLimits, VehicleState, YawMode};
use escapefield_scenario::{Dynamics, Scenario, SensorKind, YawCfg};
use escapefield_sensor::{oracle_obstacles, Lidar};
use escapefield_vehicle::{
    PointMass, PointMassConfig, Quadrotor, QuadrotorConfig, VehicleModel, VelocityCommand,
};
use escapefield_world::gme::{Gme, ReportChannel};
use escapefield_world::obstacles::World;
use escapefield_world::wind::Wind;

use crate::log::{Collision, CollisionWith, LogRow, RunLog};

/// The physics step, s (500 Hz: the quadrotor's attitude loop runs every second step).
pub const PHYSICS_DT_S: f64 = 0.002;

/// Height below which the drone counts as having climbed, m: the climb ends
/// within this distance of the minimum altitude (interfaces.md).
const CLIMB_DONE_MARGIN_M: f64 = 0.5;

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario's `[planner.NAME]` table does not fit the planner's constants.
    #[error("{file}: table `planner.{planner}`: {message}")]
    PlannerParams {
        /// The scenario's name.
        file: String,
        /// The planner's name.
        planner: String,
        /// What is wrong.
        message: String,
    },
}

/// The on-board limits of a scenario's `[drone]` table.
pub fn vehicle_limits(s: &Scenario) -> VehicleLimits {
    let d = &s.drone;
    VehicleLimits {
        radius_m: d.radius_m,
        clearance_m: d.clearance_m,
        min_altitude_m: d.min_altitude_m,
        max_altitude_m: d.max_altitude_m,
        sideways_speed_mps: d.sideways_speed_mps,
        max_speed_mps: d.max_speed_mps,
        climb_speed_mps: d.climb_speed_mps,
        descent_speed_mps: d.descent_speed_mps,
        max_accel_mps2: d.max_accel_mps2,
        control_rate_hz: d.control_rate_hz,
    }
}

/// The on-board follow configuration of a scenario's `[follow]` table.
pub fn follow_config(s: &Scenario) -> FollowConfig {
    FollowConfig {
        offset_m: s.follow.offset_m,
        climb_first: s.follow.climb_first,
        yaw: match s.follow.yaw {
            YawCfg::FaceGme => YawMode::FaceGme,
            YawCfg::Keep => YawMode::Keep,
        },
    }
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

/// A seed for one random stream of a run, derived from the scenario's seed
/// (splitmix64), so that the streams are independent of each other.
fn stream_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Steps of `PHYSICS_DT_S` per period of a rate, at least 1.
fn steps_per(rate_hz: f64) -> u64 {
    ((1.0 / (rate_hz * PHYSICS_DT_S)).round() as u64).max(1)
}

/// Runs `scenario` with the planner `kind` and returns the log.
///
/// Deterministic: the same scenario (and seed) gives the same log, apart from
/// the wall-clock `planner_step_us` column.
pub fn run(scenario: &Scenario, kind: PlannerKind) -> Result<RunLog, SimError> {
    let limits = vehicle_limits(scenario);
    let ctx = PlannerContext {
        limits,
        follow: follow_config(scenario),
    };
    let overrides = scenario
        .planner
        .get(kind.name())
        .map(|t| toml::Value::Table(t.clone()));
    let mut planner =
        build_planner(kind, &ctx, overrides).map_err(|e| SimError::PlannerParams {
            file: scenario.name.clone(),
            planner: kind.name().to_string(),
            message: e.to_string(),
        })?;

    let mut world = World::new(scenario);
    let gme = Gme::from_scenario(scenario);
    let mut channel = ReportChannel::new(&scenario.follow, stream_seed(scenario.seed, 1));
    let mut wind = Wind::new(&scenario.wind, stream_seed(scenario.seed, 2));
    let mut vehicle = make_vehicle(scenario);
    let mut lidar = match scenario.sensor.kind {
        SensorKind::Lidar | SensorKind::Lidar2d => Some(Lidar::new(
            &scenario.sensor,
            stream_seed(scenario.seed, 3),
        )),
        SensorKind::Oracle => None,
    };
    let mut perception = Perception::new(PerceptionConfig::from_limits(&limits));
    let mut estimator = GmeEstimator::new(GmeEstimatorConfig::default());

    let radius_m = scenario.drone.radius_m;
    let plan_every = steps_per(scenario.drone.control_rate_hz);
    let scan_every = steps_per(scenario.sensor.rate_hz);
    let total_steps = (scenario.duration_s / PHYSICS_DT_S).round() as u64;
    let moving = (0..world.len()).any(|i| world.obstacle(i).moving);

    let first = vehicle.state();
    let mut setpoint = Setpoint::HOLD;
    planner.activate(
        0.0,
        &setpoint,
        &VehicleState {
            t_s: 0.0,
            pos_m: first.pos_m,
            vel_mps: first.vel_mps,
            yaw_rad: vehicle.yaw_rad(),
        },
    );

    let mut rows = Vec::with_capacity((total_steps / plan_every + 2) as usize);
    let mut pending_scan = None;
    let mut min_clearance_m = f64::INFINITY;
    let mut climbed = false;
    let mut collision = None;
    let mut end_s = scenario.duration_s;

    world.set_time(0.0);
    if let Some((c, _)) = world.clearance(first.pos_m, radius_m) {
        min_clearance_m = c;
    }

    for step in 0..=total_steps {
        let t_s = step as f64 * PHYSICS_DT_S;
        if moving {
            world.set_time(t_s);
        }
        let truth = vehicle.state();
        if let Some(lidar) = lidar.as_mut() {
            if step % scan_every == 0 {
                pending_scan = Some(lidar.scan(&world, t_s, truth.pos_m, truth.world_from_body));
            }
        }
        if step % plan_every == 0 {
            for r in channel.poll(t_s, &gme) {
                estimator.push(GmeReport {
                    t_s: r.t_fix_s,
                    pos_m: r.pos_m,
                });
            }
            let state = VehicleState {
                t_s,
                pos_m: truth.pos_m,
                vel_mps: truth.vel_mps,
                yaw_rad: vehicle.yaw_rad(),
            };
            let started = Instant::now();
            match pending_scan.take() {
                Some(scan) => perception.update_scan(&scan, &state),
                None if lidar.is_none() => perception.update_exact(
                    t_s,
                    &oracle_obstacles(&world, truth.pos_m, scenario.sensor.range_m),
                ),
                None => {}
            }
            let estimate = estimator.estimate(t_s);
            let out = planner.plan(&PlanInput {
                t_s,
                vehicle: &state,
                gme: &estimate,
                obstacles: perception.obstacles(),
            });
            let planner_step_us = started.elapsed().as_secs_f64() * 1e6;
            setpoint = out.setpoint;

            let g = gme.state(t_s);
            rows.push(LogRow {
                t_s,
                pos_m: truth.pos_m,
                vel_mps: truth.vel_mps,
                yaw_rad: state.yaw_rad,
                cmd_vel_mps: setpoint.vel_mps,
                forces: out.forces,
                escape_case: out.escape_case,
                escape_side: out.escape_side,
                status: out.status,
                gme_pos_m: g.pos_m,
                gme_vel_mps: g.vel_mps,
                gme_heading_rad: g.heading_rad,
                follow_m: follow_point(g.pos_m, g.heading_rad, scenario.follow.offset_m),
                clearance_m: min_clearance_m,
                planner_step_us,
            });
            min_clearance_m = f64::INFINITY;
        }
        if step == total_steps {
            break;
        }

        let wind_mps = wind.sample(t_s);
        let command = VelocityCommand {
            vel_mps: setpoint.vel_mps,
            yaw_rad: setpoint.yaw_rad,
        };
        let p0 = truth.pos_m;
        vehicle.step(PHYSICS_DT_S, &command, wind_mps);
        let p1 = vehicle.state().pos_m;
        let t1 = t_s + PHYSICS_DT_S;
        if !climbed && p1.z >= scenario.drone.min_altitude_m - CLIMB_DONE_MARGIN_M {
            climbed = true;
        }
        if let Some((c, _)) = world.clearance(p1, radius_m) {
            min_clearance_m = min_clearance_m.min(c);
        }
        let hit = world
            .sweep(p0, p1, radius_m)
            .map(|(frac, i)| (frac, CollisionWith::Obstacle(i)));
        let ground = (climbed && p1.z <= radius_m).then(|| {
            let dz = p0.z - p1.z;
            let frac = if dz > 0.0 {
                ((p0.z - radius_m) / dz).clamp(0.0, 1.0)
            } else {
                1.0
            };
            (frac, CollisionWith::Ground)
        });
        let first_hit = match (hit, ground) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
            (a, b) => a.or(b),
        };
        if let Some((frac, with)) = first_hit {
            let pos_m = p0 + (p1 - p0) * frac;
            let t_hit = t_s + PHYSICS_DT_S * frac;
            collision = Some(Collision {
                t_s: t_hit,
                pos_m,
                with,
            });
            min_clearance_m = min_clearance_m.min(0.0);
            let s = vehicle.state();
            let g = gme.state(t_hit);
            let last = rows.last().cloned();
            if let Some(mut row) = last {
                row.t_s = t1;
                row.pos_m = s.pos_m;
                row.vel_mps = s.vel_mps;
                row.yaw_rad = vehicle.yaw_rad();
                row.gme_pos_m = g.pos_m;
                row.gme_vel_mps = g.vel_mps;
                row.gme_heading_rad = g.heading_rad;
                row.follow_m = follow_point(g.pos_m, g.heading_rad, scenario.follow.offset_m);
                row.clearance_m = min_clearance_m;
                row.planner_step_us = 0.0;
                rows.push(row);
            }
            end_s = t1;
            break;
        }
    }

    Ok(RunLog {
        scenario: scenario.clone(),
        planner: kind.name().to_string(),
        rows,
        collision,
        end_s,
    })
}
