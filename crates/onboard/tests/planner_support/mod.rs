//! Shared by the planner tests: the paper's shapes as exact tracked obstacles,
//! and a small kinematic closed loop (no simulator): a first-order velocity
//! response with an acceleration limit at 500 Hz, the planner at 20 Hz, the GME
//! driving +x and reporting its position every 0.3 s.
#![allow(dead_code)]

use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::gme::{GmeEstimate, GmeEstimator, GmeEstimatorConfig, GmeReport};
use escapefield_onboard::perception::{ObstacleShape, TrackedObstacle};
use escapefield_onboard::planner::{
    build_planner, EscapeCase, PlanInput, Planner, PlannerContext, PlannerKind, Side, Status,
};
use escapefield_onboard::types::{Setpoint, VehicleState};
use glam::DVec3;

/// An upright cylinder standing on the ground at (x, y): radius, height, m.
pub fn upright_cylinder(x: f64, y: f64, radius_m: f64, height_m: f64) -> Geometry {
    Geometry::Cylinder {
        center_m: DVec3::new(x, y, height_m / 2.0),
        axis: DVec3::Z,
        radius_m,
        half_length_m: height_m / 2.0,
    }
}

/// A box of full size `size_m` (x, y, z) standing on the ground, centred at (x, y).
pub fn ground_box(x: f64, y: f64, size_m: DVec3) -> Geometry {
    Geometry::Box {
        center_m: DVec3::new(x, y, size_m.z / 2.0),
        half_extents_m: size_m / 2.0,
        yaw_rad: 0.0,
    }
}

/// The exp-1 box: 25 x 14 x 15 m at (137.5, 3, 0): y from -4 to 10, top 15 m.
pub fn exp1_box() -> Geometry {
    ground_box(137.5, 3.0, DVec3::new(25.0, 14.0, 15.0))
}

/// The exp-1 lying cylinder: r 5, length 24, axis along y, centre (250, 0, 10).
pub fn exp1_lying_cylinder() -> Geometry {
    Geometry::Cylinder {
        center_m: DVec3::new(250.0, 0.0, 10.0),
        axis: DVec3::Y,
        radius_m: 5.0,
        half_length_m: 12.0,
    }
}

/// The whole exp-1 scene, in the order of the paper's table.
pub fn exp1_scene() -> Vec<Geometry> {
    vec![
        upright_cylinder(60.0, 11.5, 10.0, 15.0),
        exp1_box(),
        exp1_lying_cylinder(),
        upright_cylinder(350.0, -11.5, 10.0, 20.0),
        upright_cylinder(350.0, 11.5, 10.0, 20.0),
    ]
}

/// A tracked obstacle with exact geometry.
pub fn tracked(id: u64, g: Geometry, vel_mps: DVec3) -> TrackedObstacle {
    TrackedObstacle {
        id,
        t_s: 0.0,
        shape: ObstacleShape::Exact(g),
        vel_mps,
    }
}

/// A GME estimate at `pos_m` moving at `vel_mps` (heading from it).
pub fn gme_at(t_s: f64, pos_m: DVec3, vel_mps: DVec3) -> GmeEstimate {
    GmeEstimate {
        t_s,
        valid: true,
        pos_m,
        vel_mps,
        heading_rad: vel_mps.y.atan2(vel_mps.x),
        age_s: 0.0,
        stale: false,
    }
}

/// A vehicle state.
pub fn state(t_s: f64, pos_m: DVec3, vel_mps: DVec3) -> VehicleState {
    VehicleState {
        t_s,
        pos_m,
        vel_mps,
        yaw_rad: 0.0,
    }
}

/// A planner of `kind` with default constants.
pub fn planner(kind: PlannerKind, ctx: &PlannerContext) -> Box<dyn Planner> {
    let none: Option<serde::de::value::UnitDeserializer<serde::de::value::Error>> = None;
    match build_planner(kind, ctx, none) {
        Ok(p) => p,
        Err(e) => panic!("building {kind}: {e}"),
    }
}

/// An obstacle in the closed loop: shape at t = 0 and constant velocity.
#[derive(Debug, Clone, Copy)]
pub struct MovingObstacle {
    /// Shape at t = 0.
    pub geometry: Geometry,
    /// Velocity, m/s.
    pub vel_mps: DVec3,
}

impl MovingObstacle {
    /// A still obstacle.
    pub fn still(geometry: Geometry) -> Self {
        MovingObstacle {
            geometry,
            vel_mps: DVec3::ZERO,
        }
    }

    /// Its shape at `t_s`.
    pub fn at(&self, t_s: f64) -> Geometry {
        self.geometry.translated(self.vel_mps * t_s)
    }
}

/// The closed loop's set-up.
#[derive(Debug, Clone)]
pub struct LoopSetup {
    /// Planner context.
    pub ctx: PlannerContext,
    /// GME speed along +x from (5, 0, 0), m/s.
    pub gme_speed_mps: f64,
    /// How long to run, s.
    pub duration_s: f64,
    /// Only obstacles within this distance are given to the planner, m.
    pub sensing_range_m: f64,
    /// Time constant of the velocity response, s.
    pub tau_s: f64,
    /// Horizontal acceleration limit of the vehicle, m/s^2.
    pub accel_h_mps2: f64,
    /// Vertical acceleration limit of the vehicle, m/s^2.
    pub accel_z_mps2: f64,
    /// The obstacles.
    pub obstacles: Vec<MovingObstacle>,
}

impl LoopSetup {
    /// Defaults: the paper's set-up at `gme_speed_mps`, 40 m sensing range,
    /// tau 0.25 s, 5 m/s^2 horizontally (the planner's own `max_accel_mps2`), 4 m/s^2 vertically.
    pub fn new(gme_speed_mps: f64, duration_s: f64, obstacles: Vec<MovingObstacle>) -> Self {
        LoopSetup {
            ctx: PlannerContext::default(),
            gme_speed_mps,
            duration_s,
            sensing_range_m: 40.0,
            tau_s: 0.25,
            accel_h_mps2: 5.0,
            accel_z_mps2: 4.0,
            obstacles,
        }
    }
}

/// One planner step of the loop.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Drone position, m.
    pub pos_m: DVec3,
    /// Drone velocity, m/s.
    pub vel_mps: DVec3,
    /// Commanded velocity, m/s.
    pub cmd_mps: DVec3,
    /// Planner status.
    pub status: Status,
    /// Escape case.
    pub case: EscapeCase,
    /// Escape side.
    pub side: Side,
    /// Smallest clearance (from the collision sphere) to any obstacle since the last step, m.
    pub clearance_m: f64,
    /// GME x, m.
    pub gme_x_m: f64,
}

/// What a closed-loop run gives.
#[derive(Debug, Clone)]
pub struct LoopRun {
    /// One sample per planner step.
    pub samples: Vec<Sample>,
    /// Smallest clearance over every physics step, m.
    pub min_clearance_m: f64,
    /// Whether the collision sphere touched an obstacle or the ground after the climb.
    pub collided: bool,
}

impl LoopRun {
    /// Samples with the drone's x in `[x0, x1]`.
    pub fn between(&self, x0: f64, x1: f64) -> impl Iterator<Item = &Sample> {
        self.samples
            .iter()
            .filter(move |s| s.pos_m.x >= x0 && s.pos_m.x <= x1)
    }

    /// The smallest clearance over samples with x in `[x0, x1]`, m.
    pub fn min_clearance_between(&self, x0: f64, x1: f64) -> f64 {
        self.between(x0, x1)
            .map(|s| s.clearance_m)
            .fold(f64::INFINITY, f64::min)
    }

    /// The first sample whose escape case is not `None`, with x in `[x0, x1]`.
    pub fn first_escape_between(&self, x0: f64, x1: f64) -> Option<&Sample> {
        self.between(x0, x1).find(|s| s.case != EscapeCase::None)
    }
}

/// Clearance of the collision sphere at `pos_m` to the obstacles at `t_s`, m.
fn clearance(obstacles: &[MovingObstacle], t_s: f64, pos_m: DVec3, radius_m: f64) -> f64 {
    obstacles
        .iter()
        .map(|o| o.at(t_s).distance(pos_m) - radius_m)
        .fold(f64::INFINITY, f64::min)
}

/// Runs `planner` in the kinematic loop of `setup`.
pub fn run_loop(planner: &mut dyn Planner, setup: &LoopSetup) -> LoopRun {
    const DT_S: f64 = 0.002;
    let plan_every = (1.0 / (setup.ctx.limits.control_rate_hz * DT_S)).round() as u64;
    let report_every = (0.3 / DT_S).round() as u64;
    let steps = (setup.duration_s / DT_S).round() as u64;
    let r = setup.ctx.limits.radius_m;
    let gme_start = DVec3::new(5.0, 0.0, 0.0);
    let gme_vel = DVec3::new(setup.gme_speed_mps, 0.0, 0.0);
    let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    let mut pos = DVec3::ZERO;
    let mut vel = DVec3::ZERO;
    let mut cmd = Setpoint::HOLD;
    planner.activate(0.0, &cmd, &state(0.0, pos, vel));
    let mut samples = Vec::new();
    let mut min_clear = f64::INFINITY;
    let mut since_last = f64::INFINITY;
    let mut collided = false;
    let mut climbed = false;
    for step in 0..=steps {
        let t = step as f64 * DT_S;
        if step % report_every == 0 {
            est.push(GmeReport {
                t_s: t,
                pos_m: gme_start + gme_vel * t,
            });
        }
        if step % plan_every == 0 {
            let visible: Vec<TrackedObstacle> = setup
                .obstacles
                .iter()
                .enumerate()
                .filter_map(|(i, o)| {
                    let g = o.at(t);
                    (g.distance(pos) <= setup.sensing_range_m).then_some(TrackedObstacle {
                        id: i as u64,
                        t_s: t,
                        shape: ObstacleShape::Exact(g),
                        vel_mps: o.vel_mps,
                    })
                })
                .collect();
            let g = est.estimate(t);
            let out = planner.plan(&PlanInput {
                t_s: t,
                vehicle: &state(t, pos, vel),
                gme: &g,
                obstacles: &visible,
            });
            cmd = out.setpoint;
            samples.push(Sample {
                t_s: t,
                pos_m: pos,
                vel_mps: vel,
                cmd_mps: cmd.vel_mps,
                status: out.status,
                case: out.escape_case,
                side: out.escape_side,
                clearance_m: since_last.min(clearance(&setup.obstacles, t, pos, r)),
                gme_x_m: (gme_start + gme_vel * t).x,
            });
            since_last = f64::INFINITY;
        }
        // First-order velocity response with acceleration limits.
        let mut acc = (cmd.vel_mps - vel) / setup.tau_s;
        let ah = acc.truncate().length();
        if ah > setup.accel_h_mps2 {
            let k = setup.accel_h_mps2 / ah;
            acc.x *= k;
            acc.y *= k;
        }
        acc.z = acc.z.clamp(-setup.accel_z_mps2, setup.accel_z_mps2);
        vel += acc * DT_S;
        pos += vel * DT_S;
        if pos.z < 0.0 {
            pos.z = 0.0;
            vel.z = vel.z.max(0.0);
        }
        if pos.z >= setup.ctx.limits.min_altitude_m - 0.5 {
            climbed = true;
        }
        let c = clearance(&setup.obstacles, t + DT_S, pos, r);
        min_clear = min_clear.min(c);
        since_last = since_last.min(c);
        if c < 0.0 || (climbed && pos.z - r <= 0.0) {
            collided = true;
            break;
        }
    }
    LoopRun {
        samples,
        min_clearance_m: min_clear,
        collided,
    }
}
