//! Types shared by the on-board modules: vehicle state, setpoints, limits.

use glam::DVec3;

/// The vehicle's state as the on-board code knows it (world ENU).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleState {
    /// Time of this state, s.
    pub t_s: f64,
    /// Position, m.
    pub pos_m: DVec3,
    /// Velocity, m/s.
    pub vel_mps: DVec3,
    /// Yaw: heading of the body x axis, counter-clockwise from east, rad.
    pub yaw_rad: f64,
}

/// A velocity setpoint as PX4 offboard mode takes it (world ENU).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Commanded velocity, m/s.
    pub vel_mps: DVec3,
    /// Commanded yaw, rad (counter-clockwise from east); `None` keeps the current yaw.
    pub yaw_rad: Option<f64>,
}

impl Setpoint {
    /// A zero-velocity setpoint that keeps the current yaw.
    pub const HOLD: Setpoint = Setpoint {
        vel_mps: DVec3::ZERO,
        yaw_rad: None,
    };
}

/// The vehicle's limits and the clearance the planners keep (the scenario's `[drone]` table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleLimits {
    /// Radius of the collision sphere, m.
    pub radius_m: f64,
    /// Accepted clearance d0, measured from the collision sphere, m.
    pub clearance_m: f64,
    /// Lowest altitude the drone may fly at after its climb, m.
    pub min_altitude_m: f64,
    /// Highest altitude the drone may fly at, m.
    pub max_altitude_m: f64,
    /// Average sideways speed V_m the escape counts on, m/s.
    pub sideways_speed_mps: f64,
    /// Horizontal speed limit, m/s.
    pub max_speed_mps: f64,
    /// Climb speed limit, m/s (PX4 MPC_Z_VEL_MAX_UP).
    pub climb_speed_mps: f64,
    /// Descent speed limit, m/s (PX4 MPC_Z_VEL_MAX_DN).
    pub descent_speed_mps: f64,
    /// Horizontal acceleration the planner counts on when it times a side-step or a stop, m/s^2.
    pub max_accel_mps2: f64,
    /// Planner steps per second, Hz.
    pub control_rate_hz: f64,
}

impl Default for VehicleLimits {
    /// The defaults of the scenario file (see `docs/interfaces.md`).
    fn default() -> Self {
        VehicleLimits {
            radius_m: 0.3,
            clearance_m: 1.0,
            min_altitude_m: 10.0,
            max_altitude_m: 120.0,
            sideways_speed_mps: 5.0,
            max_speed_mps: 25.0,
            climb_speed_mps: 3.0,
            descent_speed_mps: 1.5,
            max_accel_mps2: 5.0,
            control_rate_hz: 20.0,
        }
    }
}

impl VehicleLimits {
    /// The time between planner steps, s (`1 / control_rate_hz`, the rate
    /// taken as at least 1e-3 Hz).
    pub fn control_period_s(&self) -> f64 {
        1.0 / self.control_rate_hz.max(1e-3)
    }

    /// Clamps a velocity to these limits: horizontal norm to `max_speed_mps`,
    /// vertical to `[-descent_speed_mps, climb_speed_mps]`; any non-finite
    /// component becomes 0. The result is always finite.
    pub fn clamp_velocity(&self, vel_mps: DVec3) -> DVec3 {
        let fin = |x: f64| if x.is_finite() { x } else { 0.0 };
        let (mut vx, mut vy, vz) = (fin(vel_mps.x), fin(vel_mps.y), fin(vel_mps.z));
        let h = (vx * vx + vy * vy).sqrt();
        let max_h = self.max_speed_mps.max(0.0);
        if h > max_h && h > 0.0 {
            vx *= max_h / h;
            vy *= max_h / h;
        }
        let vz = vz.clamp(
            -self.descent_speed_mps.max(0.0),
            self.climb_speed_mps.max(0.0),
        );
        DVec3::new(vx, vy, vz)
    }
}

/// How the drone points its nose while following.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum YawMode {
    /// Face the GME, as PX4 Follow-Me does.
    #[default]
    FaceGme,
    /// Keep the current yaw.
    Keep,
}

/// How the drone follows the GME (the scenario's `[follow]` table, on-board part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowConfig {
    /// Follow-point offset in the follow frame: along the GME heading, to its left, up; m.
    pub offset_m: DVec3,
    /// Reach the minimum altitude before moving horizontally.
    pub climb_first: bool,
    /// Yaw behaviour.
    pub yaw: YawMode,
}

impl Default for FollowConfig {
    /// Straight above the GME at 10 m, climb first, face the GME (the paper's set-up).
    fn default() -> Self {
        FollowConfig {
            offset_m: DVec3::new(0.0, 0.0, 10.0),
            climb_first: true,
            yaw: YawMode::FaceGme,
        }
    }
}
