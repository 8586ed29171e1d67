//! `cp`: a PX4 Collision-Prevention-style limiter, built from its public
//! description: the PX4 user guide, "Collision Prevention"
//! (<https://docs.px4.io/main/en/computer_vision/collision_prevention.html>),
//! the parameter reference of `CP_DIST`, `CP_DELAY`, `CP_GUIDE_ANG` and
//! `CP_GO_NO_DATA`, and the behaviour of
//! `src/lib/collision_prevention/CollisionPrevention.cpp` (PX4, BSD-3;
//! described here, not copied).
//!
//! What Collision Prevention does (multicopter Position mode):
//! - it keeps a horizontal obstacle map: the distance to the nearest obstacle in
//!   each of 72 bins of 5 degrees around the vehicle;
//! - it caps the velocity setpoint toward obstacles: for every bin in the half
//!   plane of the setpoint direction, the speed along the bin is at most what
//!   lets the vehicle stop `CP_DIST` short of the obstacle, after the distance
//!   covered during `CP_DELAY` (sensor and tracking delay, default 0.4 s): the
//!   smaller of the position controller's `MPC_XY_P` (0.95 1/s) times the stop
//!   distance and the speed from which a jerk-limited stop (`MPC_JERK_MAX`,
//!   `MPC_ACC_HOR`) ends within it; the setpoint's speed is reduced until its
//!   component along every such bin respects that bin's cap;
//! - "the algorithm will make minor adjustments to the setpoint direction if it
//!   is determined that a better setpoint exists within a fixed margin on
//!   either side of the requested setpoint" (`CP_GUIDE_ANG`, default 30 deg);
//! - it never plans a way around: a wall ahead stops the vehicle `CP_DIST`
//!   short of it; the user must fly away or along it.
//!
//! Our reading for a follow drone (each choice written down, none tuned):
//! - the requested setpoint is Eq. 1 as `follow` has it; CP acts on its
//!   horizontal part, the vertical part passes unchanged (CP is horizontal);
//! - `CP_DIST` is measured from the sensor (the drone's centre), so it is set to
//!   the collision radius plus d0 (1.3 m), the clearance the others keep;
//! - the map holds the perceived obstacle surface within `slab_half_height_m`
//!   (2 m) of the drone's altitude, as a planar range sensor at that height would
//!   see it; the 360-degree lidar covers every bin, so `CP_GO_NO_DATA` never acts;
//! - the jerk-limited stop uses PX4's default `MPC_JERK_MAX` (8 m/s^3) and the
//!   vehicle's horizontal acceleration (`max_accel_mps2`);
//! - the direction adjustment, as PX4's guidance weighs it: among the bins
//!   within `CP_GUIDE_ANG` of the setpoint's bin, the one of least cost
//!   `deviation - mean distance of it and its two neighbours - its distance`,
//!   with a deviation of `CP_DIST / 2` per bin; the setpoint's own bin wins ties;
//!   a change of bin turns the setpoint to that bin's centre, keeping its speed.

use glam::{DVec2, DVec3};
use serde::Deserialize;

use super::attraction::{attraction, AttractionGains, Gates};
use super::context::PlannerContext;
use super::kind::PlannerKind;
use super::relative::RelativeState;
use super::supervisor::{Law, LawOutput, Supervised};
use super::{EscapeCase, Forces, PlanInput, Side, Status};
use crate::perception::{ObstacleShape, TrackedObstacle};

/// Bins of the obstacle map (5 degrees each, as PX4's `obstacle_distance`).
pub const CP_BINS: usize = 72;

/// The constants of `cp` (the scenario's `[planner.cp]` table).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CpParams {
    /// Eq. 1 as `follow` has it (`[planner.cp.attraction]`).
    pub attraction: AttractionGains,
    /// `CP_DIST`: the closest the vehicle's centre may come to an obstacle, m.
    pub cp_dist_m: f64,
    /// `CP_DELAY`: sensor and tracking delay, s (PX4 default 0.4).
    pub cp_delay_s: f64,
    /// `CP_GUIDE_ANG`: how far the setpoint direction may be turned, rad (PX4 default 30 deg).
    pub cp_guide_ang_rad: f64,
    /// `MPC_XY_P`: the position controller's gain, 1/s (PX4 default 0.95).
    pub xy_p_per_s: f64,
    /// `MPC_JERK_MAX`: jerk limit of the stop, m/s^3 (PX4 default 8).
    pub jerk_max_mps3: f64,
    /// Obstacle surface within this of the drone's altitude enters the map, m.
    pub slab_half_height_m: f64,
    /// Farthest distance the map holds, m (the lidar's default range).
    pub max_range_m: f64,
}

impl Default for CpParams {
    fn default() -> Self {
        CpParams {
            attraction: AttractionGains::default(),
            cp_dist_m: 1.3,
            cp_delay_s: 0.4,
            cp_guide_ang_rad: 30f64.to_radians(),
            xy_p_per_s: 0.95,
            jerk_max_mps3: 8.0,
            slab_half_height_m: 2.0,
            max_range_m: 40.0,
        }
    }
}

/// The highest speed from which a stop with jerk `jerk` and deceleration
/// `accel` ends within `dist_m` (PX4's trajectory math), m/s.
///
/// ```
/// use escapefield_onboard::planner::cp::max_speed_from_distance;
/// // a = 5 m/s^2, j = 8 m/s^3: b = 4 a^2 / j = 12.5; from 10 m: (-12.5 + sqrt(12.5^2 + 8*5*10)) / 2
/// let v = max_speed_from_distance(8.0, 5.0, 10.0);
/// assert!((v - 0.5 * (-12.5 + (156.25f64 + 400.0).sqrt())).abs() < 1e-12);
/// assert_eq!(max_speed_from_distance(8.0, 5.0, 0.0), 0.0);
/// ```
pub fn max_speed_from_distance(jerk: f64, accel: f64, dist_m: f64) -> f64 {
    if !(jerk > 0.0 && accel > 0.0) {
        return 0.0;
    }
    let b = 4.0 * accel * accel / jerk;
    let c = -2.0 * accel * dist_m.max(0.0);
    (0.5 * (-b + (b * b - 4.0 * c).sqrt())).max(0.0)
}

/// The direction (unit, horizontal) of the centre of bin `i`.
fn bin_dir(i: usize) -> DVec2 {
    let a = (i as f64 + 0.5) * std::f64::consts::TAU / CP_BINS as f64;
    DVec2::new(a.cos(), a.sin())
}

/// The bin of a horizontal direction.
fn bin_of(d: DVec2) -> usize {
    let a = d.y.atan2(d.x).rem_euclid(std::f64::consts::TAU);
    ((a / std::f64::consts::TAU * CP_BINS as f64) as usize).min(CP_BINS - 1)
}

/// The obstacle map around `pos_m`: per bin, the horizontal distance to the
/// nearest obstacle surface within the altitude slab, m (`max_range_m` where free).
pub fn obstacle_map(p: &CpParams, pos_m: DVec3, obstacles: &[TrackedObstacle]) -> [f64; CP_BINS] {
    let mut map = [p.max_range_m; CP_BINS];
    for o in obstacles {
        match &o.shape {
            ObstacleShape::Points(pts) => {
                for q in pts {
                    let d = q.pos_m - pos_m;
                    if d.z.abs() > p.slab_half_height_m {
                        continue;
                    }
                    let h = DVec2::new(d.x, d.y);
                    let r = h.length();
                    if r < 1e-9 || r >= p.max_range_m {
                        continue;
                    }
                    let b = bin_of(h);
                    map[b] = map[b].min(r);
                }
            }
            ObstacleShape::Exact(g) => {
                for (i, cell) in map.iter_mut().enumerate() {
                    let d = bin_dir(i);
                    for dz in [-p.slab_half_height_m, 0.0, p.slab_half_height_m] {
                        let origin = pos_m + DVec3::Z * dz;
                        if let Some(t) = g.ray_cast(origin, DVec3::new(d.x, d.y, 0.0)) {
                            if t < *cell {
                                *cell = t.max(0.0);
                            }
                        }
                    }
                }
            }
        }
    }
    map
}

/// The speed allowed along the unit direction `u` given the map, the
/// vehicle's horizontal velocity `vel` and acceleration `accel`, starting from
/// the wanted `speed`, m/s.
pub fn capped_speed(
    p: &CpParams,
    map: &[f64; CP_BINS],
    u: DVec2,
    vel: DVec2,
    accel: f64,
    speed: f64,
) -> f64 {
    let mut vmax = speed;
    for (i, &dist) in map.iter().enumerate() {
        if dist >= p.max_range_m {
            continue;
        }
        let b = bin_dir(i);
        let proj = b.dot(u);
        if proj <= 0.01 {
            continue;
        }
        let v_par = vel.dot(b).max(0.0);
        let stop = (dist - p.cp_dist_m - v_par * p.cp_delay_s).max(0.0);
        let v_bin =
            (p.xy_p_per_s * stop).min(max_speed_from_distance(p.jerk_max_mps3, accel, stop));
        vmax = vmax.min(v_bin / proj);
    }
    vmax.max(0.0)
}

/// The CP-limited horizontal setpoint for the wanted horizontal velocity `sp`.
///
/// ```
/// use escapefield_onboard::planner::cp::{limit_setpoint, CpParams, CP_BINS};
/// use glam::DVec2;
/// // A wall 11.3 m straight ahead (all bins within 5 degrees of +x), standing still:
/// // stop distance 11.3 - 1.3 = 10 m, cap min(0.95 * 10, jerk-limited 5.55) = 5.55 m/s.
/// let p = CpParams { cp_guide_ang_rad: 0.0, ..CpParams::default() };
/// let mut map = [40.0; CP_BINS];
/// map[0] = 11.3;
/// map[CP_BINS - 1] = 11.3;
/// let v = limit_setpoint(&p, &map, DVec2::new(20.0, 0.0), DVec2::ZERO, 5.0);
/// // bins centred at +-2.5 deg: the cap divided by cos(2.5 deg)
/// let expected = 0.5 * (-12.5 + (156.25f64 + 400.0).sqrt()) / 2.5f64.to_radians().cos();
/// assert!((v.x - expected).abs() < 1e-9 && v.y.abs() < 1e-12);
/// ```
pub fn limit_setpoint(
    p: &CpParams,
    map: &[f64; CP_BINS],
    sp: DVec2,
    vel: DVec2,
    accel: f64,
) -> DVec2 {
    let speed = sp.length();
    if speed < 1e-3 {
        return sp;
    }
    let u = guided_direction(p, map, sp / speed);
    u * capped_speed(p, map, u, vel, accel, speed)
}

/// The setpoint direction after the guidance: the unit `u0`, or the centre of
/// a bin within `CP_GUIDE_ANG` of its bin of lower cost.
///
/// ```
/// use escapefield_onboard::planner::cp::{guided_direction, CpParams, CP_BINS};
/// use glam::DVec2;
/// // Nothing in view: the direction stays.
/// let u = guided_direction(&CpParams::default(), &[40.0; CP_BINS], DVec2::X);
/// assert_eq!(u, DVec2::X);
/// ```
pub fn guided_direction(p: &CpParams, map: &[f64; CP_BINS], u0: DVec2) -> DVec2 {
    let n = CP_BINS as i64;
    let step = std::f64::consts::TAU / CP_BINS as f64;
    let guide = (p.cp_guide_ang_rad.max(0.0) / step + 1e-9).floor() as i64;
    let i0 = bin_of(u0) as i64;
    let at = |i: i64| map[i.rem_euclid(n) as usize].min(p.max_range_m);
    let cost = |i: i64| {
        let mean = (at(i - 1) + at(i) + at(i + 1)) / 3.0;
        0.5 * p.cp_dist_m * (i - i0).abs() as f64 - mean - at(i)
    };
    let mut best = (cost(i0), i0);
    for i in i0 - guide..=i0 + guide {
        let c = cost(i);
        if c < best.0 - 1e-9 {
            best = (c, i);
        }
    }
    if best.1 == i0 {
        u0
    } else {
        bin_dir(best.1.rem_euclid(n) as usize)
    }
}

/// The control law of `cp`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CpLaw {
    params: CpParams,
}

impl Law for CpLaw {
    const KIND: PlannerKind = PlannerKind::Cp;

    fn step(
        &mut self,
        ctx: &PlannerContext,
        input: &PlanInput<'_>,
        rel: &RelativeState,
    ) -> LawOutput {
        let p = &self.params;
        let fa = attraction(rel, &p.attraction, Gates::NONE);
        let pos = input.vehicle.pos_m;
        let vel = input.vehicle.vel_mps;
        let map = obstacle_map(p, pos, input.obstacles);
        let sp = DVec2::new(fa.x, fa.y);
        let limited = limit_setpoint(
            p,
            &map,
            sp,
            DVec2::new(vel.x, vel.y),
            ctx.limits.max_accel_mps2,
        );
        let v = DVec3::new(limited.x, limited.y, fa.z);
        let acting = (limited - sp).length() > 0.05 * sp.length().max(0.1);
        LawOutput {
            vel_mps: v,
            forces: Forces {
                attract_mps: Some(fa),
                repulse_mps: Some(v - fa),
                escape_mps: None,
            },
            escape_case: EscapeCase::None,
            escape_side: Side::None,
            status: if acting {
                Status::Braking
            } else {
                Status::Following
            },
        }
    }
}

/// The `cp` planner.
pub type CpPlanner = Supervised<CpLaw>;

impl CpPlanner {
    /// A `cp` planner for `ctx` with the constants `params`.
    pub fn new(ctx: &PlannerContext, params: CpParams) -> Self {
        Supervised::with_law(ctx, CpLaw { params })
    }
}

impl crate::planner::bounds::CheckedParams for CpParams {
    /// Distances 0 to 1000 m (the range above 0), the delay 0 to 60 s, the
    /// guide angle 0 to pi, the gain 0 to 100 1/s, the jerk above 0 to 1000 m/s^3.
    fn check(&self) -> Result<(), String> {
        use crate::planner::bounds::{
            angle, constant, distance, nested, positive_up_to, time, MAX_DISTANCE_M,
        };
        nested("attraction", self.attraction.check())?;
        distance("cp_dist_m", self.cp_dist_m)?;
        time("cp_delay_s", self.cp_delay_s)?;
        angle("cp_guide_ang_rad", self.cp_guide_ang_rad)?;
        constant("xy_p_per_s", self.xy_p_per_s)?;
        positive_up_to("jerk_max_mps3", self.jerk_max_mps3, 1000.0)?;
        distance("slab_half_height_m", self.slab_half_height_m)?;
        positive_up_to("max_range_m", self.max_range_m, MAX_DISTANCE_M)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;

    fn boxed(center: DVec3, half: DVec3) -> TrackedObstacle {
        TrackedObstacle {
            id: 1,
            t_s: 0.0,
            shape: ObstacleShape::Exact(Geometry::Box {
                center_m: center,
                half_extents_m: half,
                yaw_rad: 0.0,
            }),
            vel_mps: DVec3::ZERO,
        }
    }

    #[test]
    fn the_map_holds_the_horizontal_distance_within_the_slab() {
        let p = CpParams::default();
        // face 10 m ahead, from z 0 to 20
        let wall = boxed(DVec3::new(11.0, 0.0, 10.0), DVec3::new(1.0, 20.0, 10.0));
        let map = obstacle_map(&p, DVec3::new(0.0, 0.0, 10.0), &[wall]);
        // the bin centred 2.5 deg left: 10 / cos(2.5 deg)
        assert!(
            (map[0] - 10.0 / 2.5f64.to_radians().cos()).abs() < 1e-6,
            "{}",
            map[0]
        );
        // behind: free
        assert_eq!(map[CP_BINS / 2], 40.0);
        // a wall whose top is 3 m below the drone is not in the map
        let low = boxed(DVec3::new(11.0, 0.0, 3.5), DVec3::new(1.0, 20.0, 3.5));
        let map = obstacle_map(&p, DVec3::new(0.0, 0.0, 10.0), &[low]);
        assert!(map.iter().all(|&d| d == 40.0));
    }

    #[test]
    fn a_wall_ahead_stops_the_drone_cp_dist_short_and_never_routes_around() {
        // At the wall's CP_DIST (1.3 m) the allowed speed toward it is 0, and the
        // guidance (30 deg) cannot find a way: the wall spans +-60 deg.
        let p = CpParams::default();
        let wall = boxed(DVec3::new(2.3, 0.0, 10.0), DVec3::new(1.0, 5.0, 10.0));
        let map = obstacle_map(&p, DVec3::new(0.0, 0.0, 10.0), &[wall]);
        let v = limit_setpoint(&p, &map, DVec2::new(10.0, 0.0), DVec2::ZERO, 5.0);
        assert!(v.length() < 0.05, "{v}");
    }

    #[test]
    fn moving_along_a_wall_is_not_slowed() {
        // An obstacle 5 m straight left (the bin centred at 92.5 deg): outside the
        // setpoint's half plane, it does not cap the speed.
        let p = CpParams {
            cp_guide_ang_rad: 0.0,
            ..CpParams::default()
        };
        let mut map = [40.0; CP_BINS];
        map[CP_BINS / 4] = 5.0; // straight left (bin centred at 92.5 deg)
        let v = limit_setpoint(&p, &map, DVec2::new(8.0, 0.0), DVec2::new(8.0, 0.0), 5.0);
        assert!((v.x - 8.0).abs() < 1e-9 && v.y.abs() < 1e-12);
    }

    #[test]
    fn the_setpoint_bends_toward_free_space_within_the_guide_angle() {
        // Obstacle 6 m ahead in the bins within 10 deg of +x, free beyond. The
        // setpoint's bin (centred at 2.5 deg) costs -(6 + 6) = -12 m; the bin three
        // to the left (17.5 deg), all free, costs 3 x 0.65 - 40 - 40 = -78.05 m, the
        // least (four to the right, -17.5 deg, costs 2.6 - 80 = -77.4 m).
        let p = CpParams::default();
        let mut map = [40.0; CP_BINS];
        for b in [0, 1, CP_BINS - 1, CP_BINS - 2] {
            map[b] = 6.0;
        }
        let u = guided_direction(&p, &map, DVec2::X);
        assert!((u.y.atan2(u.x).to_degrees() - 17.5).abs() < 1e-9);
        // A wall filling +-60 deg leaves nothing better within 30 deg: no bend.
        let mut wall = [40.0; CP_BINS];
        for k in -12..12i64 {
            wall[k.rem_euclid(CP_BINS as i64) as usize] = 6.0;
        }
        assert_eq!(guided_direction(&p, &wall, DVec2::X), DVec2::X);
    }
}
