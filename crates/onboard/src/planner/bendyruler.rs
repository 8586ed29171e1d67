//! `bendyruler`: an ArduPilot BendyRuler-style bearing prober, built from its
//! public description: the ArduPilot wiki page "BendyRuler" (Object Avoidance,
//! <https://ardupilot.org/copter/docs/common-oa-bendyruler.html>) and the
//! behaviour of `libraries/AC_Avoidance/AP_OABendyRuler.cpp` (ArduPilot,
//! GPLv3; described here, not copied).
//!
//! What BendyRuler does (horizontal type, `OA_BR_TYPE = 1`, the default):
//! - from the vehicle, it probes bearings in 5-degree steps alternately left and
//!   right of the bearing to the destination, out to 170 degrees either way, each
//!   over a lookahead (`OA_BR_LOOKAHEAD`, 15 m by default, adapted between half
//!   and all of it: grown by 10 % after a clear probe, shrunk by 10 % when no
//!   bearing is clear; and never more than the distance to the destination plus
//!   2 m);
//! - a probe's margin is the smallest distance from the probed segment to any
//!   obstacle; a bearing passes when its margin exceeds `OA_MARGIN_MAX`;
//! - a passing bearing is tested a second time: from the end of its segment,
//!   toward the destination and 45 degrees either side of it, over the same
//!   lookahead (at least 2 m, at most the remaining distance); the first bearing
//!   that also passes this second stage is taken;
//! - it resists large bearing changes: a new bearing more than `OA_BR_CONT_ANGLE`
//!   (75 degrees) from the previous one is taken only if its margin is at least
//!   `OA_BR_CONT_RATIO` (1.5) times the previous bearing's margin;
//! - when no bearing passes both stages it takes the first-stage pass closest to
//!   the current course, and when none passes even the first, the bearing of the
//!   largest margin over a shortened distance;
//! - the vehicle then flies toward a new destination along the chosen bearing.
//!
//! Our reading for a follow drone (each choice written down, none tuned):
//! - the destination is the follow point; the wanted velocity is Eq. 1 as
//!   `follow` has it; while BendyRuler is active the horizontal velocity keeps
//!   that speed, no faster than the vehicle can stop within the new
//!   destination's distance (`sqrt(2 a d)`, as a position controller flying to
//!   it would), but turns to the chosen bearing; the vertical part stays Eq. 1's;
//! - the margin is measured from the drone's centre, as ArduPilot measures it,
//!   against `OA_MARGIN_MAX` = 2 m, the wiki's "typical value" (it is above the
//!   accepted clearance, radius 0.3 m + d0 1 m);
//! - ArduPilot plans at 1 Hz in a background thread; here the probe runs every
//!   `replan_period_s` (0.1 s: each lidar scan), which can only help it;
//! - the follow point moves every cycle; ArduPilot stops resisting a bearing
//!   change when the destination changes, so a move of the follow point of more
//!   than `destination_jump_m` between probes counts as a new destination;
//! - obstacles are the perceived ones as they are now (ArduPilot's object
//!   database holds positions, not velocities).

use glam::{DVec2, DVec3};
use serde::Deserialize;

use super::attraction::{attraction, AttractionGains, Gates};
use super::context::PlannerContext;
use super::kind::PlannerKind;
use super::relative::RelativeState;
use super::supervisor::{Law, LawOutput, Supervised};
use super::{EscapeCase, Forces, PlanInput, Side, Status};
use crate::geometry::closest_on_segment;
use crate::perception::{ObstacleShape, TrackedObstacle};

/// The constants of `bendyruler` (the scenario's `[planner.bendyruler]` table).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BendyRulerParams {
    /// Eq. 1 as `follow` has it (`[planner.bendyruler.attraction]`).
    pub attraction: AttractionGains,
    /// `OA_BR_LOOKAHEAD`: the longest probe, m (ArduPilot default 15).
    pub lookahead_m: f64,
    /// `OA_MARGIN_MAX`: the margin a probe must exceed, m (wiki: "2m is a typical value").
    pub margin_max_m: f64,
    /// `OA_BR_CONT_RATIO`: a large bearing change needs this many times the previous margin (default 1.5).
    pub cont_ratio: f64,
    /// `OA_BR_CONT_ANGLE`: a bearing change larger than this is resisted, rad (default 75 deg).
    pub cont_angle_rad: f64,
    /// Step between probed bearings, rad (ArduPilot: 5 deg).
    pub bearing_step_rad: f64,
    /// Largest probed deviation from the bearing to the destination, rad (ArduPilot: 170 deg).
    pub max_deviation_rad: f64,
    /// The first probe reaches at most this far past the destination, m (ArduPilot: 2).
    pub past_destination_m: f64,
    /// The second stage probes at least this far, m (ArduPilot: 2).
    pub step2_min_m: f64,
    /// Angles of the second stage's probes either side of the bearing to the destination, rad (ArduPilot: 45 deg).
    pub step2_angle_rad: f64,
    /// Time between probes, s (ArduPilot: 1 s; here every lidar scan).
    pub replan_period_s: f64,
    /// A move of the follow point by more than this between probes is a new destination, m.
    pub destination_jump_m: f64,
}

impl Default for BendyRulerParams {
    fn default() -> Self {
        BendyRulerParams {
            attraction: AttractionGains::default(),
            lookahead_m: 15.0,
            margin_max_m: 2.0,
            cont_ratio: 1.5,
            cont_angle_rad: 75f64.to_radians(),
            bearing_step_rad: 5f64.to_radians(),
            max_deviation_rad: 170f64.to_radians(),
            past_destination_m: 2.0,
            step2_min_m: 2.0,
            step2_angle_rad: 45f64.to_radians(),
            replan_period_s: 0.1,
            destination_jump_m: 10.0,
        }
    }
}

/// The horizontal unit vector of a bearing (rad, counter-clockwise from east).
fn unit(bearing_rad: f64) -> DVec3 {
    DVec3::new(bearing_rad.cos(), bearing_rad.sin(), 0.0)
}

/// Wraps an angle to (-pi, pi].
fn wrap_pi(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + std::f64::consts::TAU
    } else {
        w
    }
}

/// Distance from `p` to the segment `a`-`b`, m.
fn point_segment_m(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    p.distance(closest_on_segment(p, a, b).1)
}

/// The smallest distance from the segment `a`-`b` to one obstacle's surface, m:
/// exact over its points, or by golden-section search along the segment on an
/// exact (convex) shape's distance, which is convex along a line.
pub fn segment_distance_m(o: &TrackedObstacle, a: DVec3, b: DVec3) -> f64 {
    match &o.shape {
        ObstacleShape::Points(pts) => pts
            .iter()
            .map(|q| point_segment_m(q.pos_m, a, b))
            .fold(f64::INFINITY, f64::min),
        ObstacleShape::Exact(g) => {
            let f = |t: f64| g.distance(a.lerp(b, t));
            let r = 0.5 * (5f64.sqrt() - 1.0);
            let (mut lo, mut hi) = (0.0, 1.0);
            let (mut x1, mut x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
            let (mut f1, mut f2) = (f(x1), f(x2));
            for _ in 0..40 {
                if f1 < f2 {
                    hi = x2;
                    x2 = x1;
                    f2 = f1;
                    x1 = hi - r * (hi - lo);
                    f1 = f(x1);
                } else {
                    lo = x1;
                    x1 = x2;
                    f1 = f2;
                    x2 = lo + r * (hi - lo);
                    f2 = f(x2);
                }
            }
            f1.min(f2).min(f(0.0)).min(f(1.0)).max(0.0)
        }
    }
}

/// The margin of the segment `a`-`b`: its smallest distance to any obstacle, m
/// (infinite without obstacles).
pub fn segment_margin_m(obstacles: &[TrackedObstacle], a: DVec3, b: DVec3) -> f64 {
    obstacles
        .iter()
        .map(|o| segment_distance_m(o, a, b))
        .fold(f64::INFINITY, f64::min)
}

/// What one probe chose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BendyChoice {
    /// The chosen bearing, rad.
    pub bearing_rad: f64,
    /// How far along it the new destination lies, m (the probe's length, or
    /// less when no bearing is clear).
    pub distance_m: f64,
    /// Whether avoidance is active (the bearing is not the straight way to the destination).
    pub active: bool,
    /// The margin of the chosen bearing, m.
    pub margin_m: f64,
}

/// The state BendyRuler keeps between probes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BendyState {
    /// The adapted lookahead, m (0 = not started).
    pub current_lookahead_m: f64,
    /// The bearing of the last probe that was not resisted, rad.
    pub prev_bearing_rad: Option<f64>,
    /// The destination of the last probe.
    pub prev_destination_m: Option<DVec3>,
}

/// One BendyRuler probe from `pos_m` toward `dest_m` with the vehicle's course
/// `course_rad` (rad), over `obstacles`; updates `state`.
///
/// ```
/// use escapefield_onboard::planner::bendyruler::{probe, BendyRulerParams, BendyState};
/// use glam::DVec3;
/// // No obstacle: straight to the destination, avoidance not active.
/// let mut st = BendyState::default();
/// let c = probe(&BendyRulerParams::default(), &mut st, DVec3::new(0.0, 0.0, 10.0),
///     DVec3::new(30.0, 0.0, 10.0), 0.0, &[]);
/// assert!(!c.active && c.bearing_rad.abs() < 1e-12);
/// ```
pub fn probe(
    p: &BendyRulerParams,
    state: &mut BendyState,
    pos_m: DVec3,
    dest_m: DVec3,
    course_rad: f64,
    obstacles: &[TrackedObstacle],
) -> BendyChoice {
    let flat_dest = DVec3::new(dest_m.x, dest_m.y, pos_m.z);
    let to_dest = flat_dest - pos_m;
    let dist_to_dest = to_dest.length();
    let bearing_to_dest = if dist_to_dest > 1e-6 {
        to_dest.y.atan2(to_dest.x)
    } else {
        course_rad
    };
    let lookahead = p.lookahead_m.max(1.0);
    if state.current_lookahead_m <= 0.0 {
        state.current_lookahead_m = lookahead;
    }
    state.current_lookahead_m = state.current_lookahead_m.clamp(0.5 * lookahead, lookahead);
    let step1 = state
        .current_lookahead_m
        .min(dist_to_dest + p.past_destination_m);
    let step2_len = state.current_lookahead_m;
    let dest_changed = state
        .prev_destination_m
        .is_none_or(|d| d.distance(dest_m) > p.destination_jump_m);
    state.prev_destination_m = Some(dest_m);
    let margin_of = |from: DVec3, to: DVec3| segment_margin_m(obstacles, from, to);

    let steps = (p.max_deviation_rad / p.bearing_step_rad.max(1e-3)).floor() as i64;
    let mut best_margin = f64::NEG_INFINITY;
    let mut best_margin_bearing = bearing_to_dest;
    let mut first_pass: Option<(f64, f64)> = None; // (bearing, margin), closest to the course
    for i in 0..=steps {
        for dir in [-1.0, 1.0] {
            if i == 0 && dir > 0.0 {
                continue;
            }
            let bearing = wrap_pi(bearing_to_dest + dir * i as f64 * p.bearing_step_rad);
            let end = pos_m + unit(bearing) * step1;
            let margin = margin_of(pos_m, end);
            if margin > best_margin {
                best_margin = margin;
                best_margin_bearing = bearing;
            }
            if margin <= p.margin_max_m {
                continue;
            }
            let closer = first_pass.is_none_or(|(b, _)| {
                wrap_pi(course_rad - bearing).abs() < wrap_pi(course_rad - b).abs()
            });
            if closer {
                first_pass = Some((bearing, margin));
            }
            // second stage: from the probe's end toward the destination and either side
            let to_dest2 = flat_dest - end;
            let bearing2 = to_dest2.y.atan2(to_dest2.x);
            let len2 = step2_len
                .max(p.step2_min_m)
                .min(to_dest2.length().max(p.step2_min_m));
            for (j, off) in [0.0, p.step2_angle_rad, -p.step2_angle_rad]
                .into_iter()
                .enumerate()
            {
                let end2 = end + unit(bearing2 + off) * len2;
                if margin_of(end, end2) <= p.margin_max_m {
                    continue;
                }
                let active = i != 0 || j != 0;
                let (bearing, margin) = resist(
                    p,
                    state,
                    active,
                    dest_changed,
                    pos_m,
                    step1,
                    bearing,
                    margin,
                    &margin_of,
                );
                state.current_lookahead_m = (state.current_lookahead_m * 1.1).min(lookahead);
                return BendyChoice {
                    bearing_rad: bearing,
                    distance_m: step1,
                    active,
                    margin_m: margin,
                };
            }
        }
    }
    // The distance is shortened by the margin's shortfall (ArduPilot takes it below
    // zero, its margins being to the obstacles' radii; ours are distances, so below
    // OA_MARGIN_MAX).
    let shortened = |margin: f64| (step1 + (margin - p.margin_max_m).min(0.0)).max(0.0);
    if let Some((bearing, margin)) = first_pass {
        state.current_lookahead_m = (state.current_lookahead_m * 1.05).min(lookahead);
        return BendyChoice {
            bearing_rad: bearing,
            distance_m: shortened(margin),
            active: true,
            margin_m: margin,
        };
    }
    state.current_lookahead_m = (state.current_lookahead_m * 0.9).max(0.5 * lookahead);
    let margin = if best_margin.is_finite() {
        best_margin
    } else {
        0.0
    };
    BendyChoice {
        bearing_rad: best_margin_bearing,
        distance_m: shortened(margin),
        active: true,
        margin_m: margin,
    }
}

/// The resistance to large bearing changes: keeps the previous bearing unless
/// the new one's margin is `cont_ratio` times better; returns the bearing and
/// margin to fly.
#[allow(clippy::too_many_arguments)]
fn resist(
    p: &BendyRulerParams,
    state: &mut BendyState,
    active: bool,
    dest_changed: bool,
    pos_m: DVec3,
    step1: f64,
    bearing: f64,
    margin: f64,
    margin_of: &dyn Fn(DVec3, DVec3) -> f64,
) -> (f64, f64) {
    let mut out = (bearing, margin);
    let mut resisted = false;
    if active && !dest_changed && p.cont_ratio > 0.0 {
        if let Some(prev) = state.prev_bearing_rad {
            if wrap_pi(prev - bearing).abs() > p.cont_angle_rad {
                let prev_margin = margin_of(pos_m, pos_m + unit(prev) * step1);
                if margin < p.cont_ratio * prev_margin {
                    out = (prev, prev_margin);
                    resisted = true;
                }
            }
        }
    } else {
        state.prev_bearing_rad = None;
    }
    if !resisted {
        state.prev_bearing_rad = Some(bearing);
    }
    out
}

/// The control law of `bendyruler`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BendyRulerLaw {
    params: BendyRulerParams,
    state: BendyState,
    last: Option<(f64, BendyChoice)>,
}

impl Law for BendyRulerLaw {
    const KIND: PlannerKind = PlannerKind::BendyRuler;

    fn reset(&mut self) {
        self.state = BendyState::default();
        self.last = None;
    }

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
        let course = if DVec2::new(vel.x, vel.y).length() > 0.2 {
            vel.y.atan2(vel.x)
        } else {
            rel.frame.e_par.y.atan2(rel.frame.e_par.x)
        };
        let due = self.last.is_none_or(|(t, _)| {
            input.t_s - t >= p.replan_period_s - 1e-9 || !input.t_s.is_finite()
        });
        if due {
            let c = probe(
                p,
                &mut self.state,
                pos,
                rel.follow_point_m,
                course,
                input.obstacles,
            );
            self.last = Some((input.t_s, c));
        }
        let Some((_, choice)) = self.last else {
            return follow_output(fa);
        };
        if !choice.active {
            return follow_output(fa);
        }
        // Toward a destination `distance_m` away: no faster than it can stop there.
        let stop_mps = (2.0 * ctx.limits.max_accel_mps2.max(0.0) * choice.distance_m).sqrt();
        let speed = DVec2::new(fa.x, fa.y).length().min(stop_mps);
        let v = unit(choice.bearing_rad) * speed + DVec3::Z * fa.z;
        let left = rel.frame.e_perp.dot(unit(choice.bearing_rad));
        LawOutput {
            vel_mps: v,
            forces: Forces {
                attract_mps: Some(fa),
                repulse_mps: None,
                escape_mps: Some(v - fa),
            },
            escape_case: EscapeCase::None,
            escape_side: if left >= 0.0 { Side::Left } else { Side::Right },
            status: Status::Escaping,
        }
    }
}

/// Eq. 1 unchanged.
fn follow_output(fa: DVec3) -> LawOutput {
    LawOutput {
        vel_mps: fa,
        forces: Forces {
            attract_mps: Some(fa),
            repulse_mps: None,
            escape_mps: None,
        },
        escape_case: EscapeCase::None,
        escape_side: Side::None,
        status: Status::Following,
    }
}

/// The `bendyruler` planner.
pub type BendyRulerPlanner = Supervised<BendyRulerLaw>;

impl BendyRulerPlanner {
    /// A `bendyruler` planner for `ctx` with the constants `params`.
    pub fn new(ctx: &PlannerContext, params: BendyRulerParams) -> Self {
        Supervised::with_law(
            ctx,
            BendyRulerLaw {
                params,
                state: BendyState::default(),
                last: None,
            },
        )
    }
}

impl crate::planner::bounds::CheckedParams for BendyRulerParams {
    /// Distances 0 to 1000 m (the look-ahead above 0), angles 0 to pi (the
    /// bearing step at least 0.001 rad), `cont_ratio` 0 to 100, the replan
    /// period 0 to 60 s.
    fn check(&self) -> Result<(), String> {
        use crate::planner::bounds::{
            angle, constant, distance, nested, positive_up_to, time, within, MAX_DISTANCE_M,
        };
        nested("attraction", self.attraction.check())?;
        positive_up_to("lookahead_m", self.lookahead_m, MAX_DISTANCE_M)?;
        distance("margin_max_m", self.margin_max_m)?;
        constant("cont_ratio", self.cont_ratio)?;
        angle("cont_angle_rad", self.cont_angle_rad)?;
        within(
            "bearing_step_rad",
            self.bearing_step_rad,
            1e-3,
            std::f64::consts::PI,
        )?;
        angle("max_deviation_rad", self.max_deviation_rad)?;
        distance("past_destination_m", self.past_destination_m)?;
        distance("step2_min_m", self.step2_min_m)?;
        angle("step2_angle_rad", self.step2_angle_rad)?;
        time("replan_period_s", self.replan_period_s)?;
        distance("destination_jump_m", self.destination_jump_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;

    fn wall(center: DVec3, half: DVec3) -> TrackedObstacle {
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
    fn segment_distance_of_a_box_beside_the_segment() {
        // A box whose face is 3 m left of a 20 m segment along x.
        let o = wall(DVec3::new(10.0, 4.0, 10.0), DVec3::new(2.0, 1.0, 5.0));
        let d = segment_distance_m(&o, DVec3::new(0.0, 0.0, 10.0), DVec3::new(20.0, 0.0, 10.0));
        assert!((d - 3.0).abs() < 1e-6, "{d}");
    }

    #[test]
    fn a_wall_ahead_turns_the_bearing_by_the_smallest_clear_step() {
        // A wall 10 m ahead spanning y in [-3, 30]: the right side (y < -3) is nearer.
        // The first bearing whose 15 m probe keeps more than 2 m is to the right.
        let obs = [wall(
            DVec3::new(12.0, 13.5, 10.0),
            DVec3::new(1.0, 16.5, 20.0),
        )];
        let mut st = BendyState::default();
        let p = BendyRulerParams::default();
        let pos = DVec3::new(0.0, 0.0, 10.0);
        let c = probe(&p, &mut st, pos, DVec3::new(40.0, 0.0, 10.0), 0.0, &obs);
        assert!(c.active);
        assert!(
            c.bearing_rad < 0.0,
            "turns right: {}",
            c.bearing_rad.to_degrees()
        );
        // The chosen probe keeps more than OA_MARGIN_MAX.
        let end = pos + unit(c.bearing_rad) * 15.0;
        assert!(segment_margin_m(&obs, pos, end) > 2.0);
        // and the one 5 degrees closer to the destination does not
        let closer = c.bearing_rad + 5f64.to_radians();
        assert!(segment_margin_m(&obs, pos, pos + unit(closer) * 15.0) <= 2.0);
    }

    #[test]
    fn a_large_bearing_change_is_resisted_unless_much_better() {
        // Previous bearing 90 degrees left; the new clear bearing is 80 degrees right:
        // a change of 170 deg > 75 deg. With the previous bearing's margin close to the
        // new one's (not 1.5 times), the previous bearing is kept.
        let p = BendyRulerParams::default();
        let mut st = BendyState {
            current_lookahead_m: 15.0,
            prev_bearing_rad: Some(90f64.to_radians()),
            prev_destination_m: Some(DVec3::new(40.0, 0.0, 10.0)),
        };
        let margin_of = |_: DVec3, _: DVec3| 4.0;
        let (b, m) = resist(
            &p,
            &mut st,
            true,
            false,
            DVec3::ZERO,
            15.0,
            -80f64.to_radians(),
            5.0,
            &margin_of,
        );
        assert!((b - 90f64.to_radians()).abs() < 1e-12 && m == 4.0);
        // A margin 1.5 times the previous one's wins.
        let (b, _) = resist(
            &p,
            &mut st,
            true,
            false,
            DVec3::ZERO,
            15.0,
            -80f64.to_radians(),
            6.0,
            &margin_of,
        );
        assert!((b + 80f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn no_clear_bearing_takes_the_largest_margin_at_reduced_speed() {
        // Surrounded by a ring of points 1 m away: nothing passes the 2 m margin.
        let pts = (0..36)
            .map(|k| {
                let a = k as f64 * 10f64.to_radians();
                crate::perception::SurfacePoint {
                    pos_m: DVec3::new(a.cos(), a.sin(), 10.0),
                    cut: false,
                }
            })
            .collect();
        let obs = [TrackedObstacle {
            id: 1,
            t_s: 0.0,
            shape: ObstacleShape::Points(pts),
            vel_mps: DVec3::ZERO,
        }];
        let mut st = BendyState::default();
        let c = probe(
            &BendyRulerParams::default(),
            &mut st,
            DVec3::new(0.0, 0.0, 10.0),
            DVec3::new(30.0, 0.0, 10.0),
            0.0,
            &obs,
        );
        assert!(c.active);
        // the best margin (the gap between two ring points, 0.09 m) falls 1.91 m short
        // of OA_MARGIN_MAX: the new destination lies that much closer than 15 m
        assert!((c.distance_m - (15.0 - (2.0 - c.margin_m))).abs() < 1e-9);
        assert!(c.margin_m < 0.1 && c.margin_m > 0.05, "{}", c.margin_m);
        // the lookahead shrank by 10 %
        assert!((st.current_lookahead_m - 13.5).abs() < 1e-9);
    }

    #[test]
    fn wrap_keeps_angles_in_range() {
        assert!((wrap_pi(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_pi(-0.5) + 0.5).abs() < 1e-12);
    }
}
