//! How an obstacle's centre moves with time.

use escapefield_scenario::MotionCfg;
use glam::DVec3;

use crate::route::{Route, SpeedPlan};

/// The motion of one obstacle's centre.
#[derive(Debug, Clone)]
pub(crate) enum Motion {
    /// It never moves.
    Still,
    /// `center(t) = start + vel t` for every t.
    Velocity {
        /// Centre at t = 0, m.
        start_m: DVec3,
        /// Constant velocity, m/s.
        vel_mps: DVec3,
    },
    /// Driven along a route like the GME, in 3-D: constant speed from t = 0,
    /// sharp corners, instant speed changes, resting at the last point.
    Path(Route),
}

impl Motion {
    /// The motion a scenario gives an obstacle whose centre is `center_m` at t = 0.
    pub fn from_cfg(cfg: &MotionCfg, center_m: DVec3) -> Motion {
        match cfg {
            MotionCfg::Still => Motion::Still,
            MotionCfg::Velocity(v) => Motion::Velocity {
                start_m: center_m,
                vel_mps: *v,
            },
            // A path never driven (no speed, or fewer than two points) is no motion.
            MotionCfg::Path { points, speed_mps } if *speed_mps > 0.0 && points.len() >= 2 => {
                Motion::Path(Route::new(
                    points,
                    SpeedPlan::Constant(*speed_mps),
                    f64::INFINITY,
                    0.0,
                ))
            }
            MotionCfg::Path { .. } => Motion::Still,
        }
    }

    /// Whether the obstacle ever moves.
    pub fn is_moving(&self) -> bool {
        match self {
            Motion::Still => false,
            Motion::Velocity { vel_mps, .. } => *vel_mps != DVec3::ZERO,
            Motion::Path(route) => route.length_m() > 0.0 && route.finish_time_s() > 0.0,
        }
    }

    /// Centre (m) and velocity (m/s) at `t_s`; `None` for a still obstacle.
    pub fn state_at(&self, t_s: f64) -> Option<(DVec3, DVec3)> {
        match self {
            Motion::Still => None,
            Motion::Velocity { start_m, vel_mps } => Some((*start_m + *vel_mps * t_s, *vel_mps)),
            Motion::Path(route) => {
                let s = route.sample(t_s);
                Some((s.pos_m, s.vel_mps))
            }
        }
    }
}
