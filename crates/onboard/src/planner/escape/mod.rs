//! `escape`: the paper's escape-force method (Eqs. 1-3), with the readings of
//! docs/method.md and our braking cap.
//!
//! Each cycle: describe the obstacles in the follow frame; keep or release the
//! escape in force (a view persists across cycles by member-id overlap; it is
//! released once the obstacle is behind); start a head-on escape when the time
//! to reach an obstacle in the corridor falls to the time the side-step needs;
//! add the sideways and abeam cases for the other obstacles and the emergency
//! repulsion inside d0; gate the attraction on the axes the escape uses; cap the
//! closing speed along the travel axis when a side-step cannot finish in time,
//! and toward a face that the drone's own velocity, off that axis, meets.

mod cases;
mod head_on;
mod make_way;
mod middle;
mod next;
mod passage;
mod path_brake;
mod road;
mod side;
mod timing;

pub use cases::{abeam_mps, head_on_mps, sideways_mps};
pub use middle::repulsion_to_the_middle_mps;
pub use side::{
    choose_side, choose_side_seen, edge_of, is_horizontal, side_dir, side_option, side_speed,
    SideChoice, SideOption,
};
pub use timing::{
    lag_time_constant_s, lagged_distance_m, setpoint_to_cover_mps, side_step_time_s, speed_cap_mps,
    stop_speed_mps, time_to_cover_s,
};

use std::borrow::Cow;

use glam::DVec3;
use serde::Deserialize;

use head_on::{head_on_step, HeadOnState};
use make_way::make_way;
use next::{next_on_side, InForce};
use passage::{
    can_thread, in_room, member_repulsion_mps, quickest_round_s, time_to_face_braking_s,
    toward_middle_mps,
};
use path_brake::path_hit_m;
use road::toward_road;

use super::attraction::{attraction, AttractionGains, Gates};
use super::context::PlannerContext;
use super::kind::PlannerKind;
use super::limiter::BRAKE_ACCEL_FACTOR;
use super::relative::RelativeState;
use super::repulsion::{away_unit, closing_speed_mps, repulsion_magnitude_mps, RepulsionParams};
use super::supervisor::{Law, LawOutput, Supervised};
use super::views::obstacle_views;
use super::{EscapeCase, Forces, PlanInput, Side, Status};
use crate::follow::FollowFrame;
use crate::perception::{
    is_mover, swept_while_passing, Edge, Grouping, ObstacleShape, ObstacleView, PassPrediction,
    SideEdges, TrackedObstacle,
};
use crate::planner::num::{below, positive};
use crate::trail::{TrackAhead, TRACK_AHEAD_SPACING_M};

/// When a head-on escape starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActivationRule {
    /// Once the time to reach the obstacle falls to the side-step time with the
    /// acceleration to V_s, plus `activation_margin_s` (our correction).
    #[default]
    Timed,
    /// The paper's literal `d1 <= a_m V_o / V_m` (`a_m` = L at activation).
    Paper,
}

/// The constants of `escape` (the scenario's `[planner.escape]` table).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EscapeParams {
    /// Eq. 1 (`[planner.escape.attraction]`).
    pub attraction: AttractionGains,
    /// Eq. 2, the emergency repulsion inside d0 (`[planner.escape.repulsion]`).
    pub repulsion: RepulsionParams,
    /// c9: distance constant of the head-on case, 1/m.
    pub c9_per_m: f64,
    /// How much farther than `d0 + r_drone` beyond the far edge the virtual goal lies, m
    /// (keeps the drone off the boundary of the emergency repulsion).
    pub goal_margin_m: f64,
    /// When a head-on escape starts.
    pub activation: ActivationRule,
    /// Added to the side-step time before activation (vehicle and setpoint lag), s.
    pub activation_margin_s: f64,
    /// k7: the largest force of the sideways case, m/s.
    pub k7_mps: f64,
    /// c10: distance constant of the sideways case, 1/m.
    pub c10_per_m: f64,
    /// k9: the gain of the abeam case, m/s.
    pub k9_mps: f64,
    /// k8: the extra share of the abeam case for a fast-closing obstacle, dimensionless.
    pub k8: f64,
    /// c11: closing-speed constant of the abeam case, s/m.
    pub c11_s_per_m: f64,
    /// c12: distance constant of the abeam case, 1/m.
    pub c12_per_m: f64,
    /// Cap the closing speed along the travel axis when a side-step cannot finish (our addition).
    pub braking: bool,
    /// The share of `max_accel_mps2` the braking cap counts on, dimensionless.
    pub brake_accel_fraction: f64,
    /// Reaction time the braking cap allows for (vehicle and setpoint lag), s.
    pub brake_lag_s: f64,
    /// A vehicle faster along the travel axis than the braking cap gets a setpoint
    /// this many times its excess below the cap, dimensionless.
    pub brake_excess_gain: f64,
    /// How long an escape is remembered while its obstacle is out of sight, s.
    pub forget_after_s: f64,
    /// The longest a due head-on escape waits for a far edge still unknown
    /// (cut by the sensor's range or field of view) that might give a quicker
    /// side than the best known one, braking meanwhile, s.
    pub decide_within_s: f64,
    /// A horizontal side-step whose time left before the face is too short at V_m
    /// goes as fast as it needs, up to this many times V_m (1 = never faster than V_m).
    pub urgent_speed_factor: f64,
    /// Decide at first sight (our addition): a due side-step whose far edges are
    /// partly unknown starts at once to the best side known when the time to
    /// reach the obstacle is already within the side-step time plus the
    /// activation margin, and switches only if a side seen later is clearly
    /// quicker (false: wait up to `decide_within_s`, braking).
    pub decide_at_first_sight: bool,
    /// Follow the road, not the crow's line (our addition): the attraction and the
    /// escape's frame are measured along the trail of follow points where the
    /// drone is (false: the paper's straight line and the GME's heading).
    pub follow_track: bool,
    /// Lay the follow track from the GME filter's fixes (our addition, on
    /// by default, docs/method.md): its state at each report,
    /// filled in between along the filtered velocities, rather than the
    /// estimate extrapolated to each cycle, which under noisy or lost
    /// reports jumps back and aside at each report and folds the trail
    /// (false: the extrapolated estimate; only matters with `follow_track`).
    pub trail_from_fixes: bool,
    /// A face beside the drone is not ahead of it (our addition, on by
    /// default, docs/method.md): the
    /// braking cap of the head-on escape in force does not count its
    /// obstacle as a face ahead while that obstacle's nearest point lies
    /// abeam of the drone (within r + d0 along the axis), farther across
    /// than along, none of it farther than r + d0 ahead in the corridor, and
    /// the drone closes on it at most [`BESIDE_CLOSING_MPS`]. Such a face,
    /// within the corridor's half-width, is
    /// otherwise "0 m ahead": the cap held the drone still beside it, in a
    /// gap entered too near one side, until the GME was lost (false: the
    /// cap counts it).
    pub beside_is_not_ahead: bool,
    /// Moving obstacles by their predicted path (our addition): the head-on,
    /// sideways and abeam cases and the side choice see each mover swept
    /// across the travel axis over the time the drone is level with it
    /// ([`crate::perception::swept_while_passing`]), so that a crosser is
    /// passed behind; the emergency repulsion keeps to where it is now
    /// (false: the paper's geometry of the instant).
    pub predict_movers: bool,
    /// Wait for the road (our addition): a due head-on escape for a face
    /// that lies beyond the GME (where the road may still turn before it)
    /// does not start while the drone can still stop short of the view's
    /// nearest point with `road_wait_margin_m` to spare (false: it starts
    /// when due).
    pub wait_for_the_road: bool,
    /// The room beyond the stopping distance a wait for the road keeps, m
    /// (the side-step that follows the wait starts this much earlier; 6 m
    /// keeps the paper's 5 m/s box side-step within 4 to 7 m).
    pub road_wait_margin_m: f64,
    /// Slide along the face (our addition): a head-on side-step whose side
    /// direction has a component toward the nearest point of the obstacle it
    /// steps round (a frame turned through a corner, an oblique face) goes
    /// along the face instead, at the same force (false: straight along the
    /// side's direction, as Eq. 3).
    pub slide_along_face: bool,
    /// Pass behind a crosser (our addition, with `predict_movers`): for a
    /// mover whose velocity across the travel axis is at least
    /// [`CROSSER_ACROSS_MPS`], the side it is heading for (in front of it)
    /// is not taken, so a side-step never races it (false: every side of its
    /// swept view, the quickest taken).
    pub pass_behind_crossers: bool,
    /// Brake for a face in the drone's own path (our addition): while the
    /// drone's velocity is more than 20 degrees off the travel axis, a still
    /// obstacle that the line along it meets within `r + d0`, out to the
    /// distance the drone needs to stop, caps the setpoint's component
    /// toward that obstacle's nearest point so that the drone can stop `d0`
    /// short of it, as the braking cap does along the travel axis; not for
    /// the obstacle of the escape in force nor for one the head-on case has
    /// ahead on the road (false: only the travel axis is braked along).
    pub brake_in_path: bool,
    /// Climb over what is in the way (our addition): a group's over and
    /// under edges count only its members that reach across the corridor's
    /// width ([`crate::perception::Grouping::vertical_in_band`]): a tall
    /// block beside the road, grouped with a low wall across it, no longer
    /// makes the wall look too tall to climb, so the side-step round the
    /// whole group (into the block) is not preferred to the climb (false:
    /// every member counts).
    pub climb_what_is_in_the_way: bool,
    /// No side-step into a face beside (our addition): a side of a view is
    /// no way past when a part of it lies beside the drone in the way of a
    /// side-step to that side, nearer than where the view enters the
    /// corridor ([`crate::perception::Grouping::beside_blocks_side`]): the
    /// block beside the road that a wall across it meets, or that hides the
    /// wall's far end, was taken for the wall's edge and stepped into
    /// (false: a side's far edge is that of its farthest part).
    pub beside_blocks_side: bool,
    /// A turn is a swing, not a spike (our addition, docs/method.md): the
    /// GME counts as turning (the track ahead ends at the trail's newest fix)
    /// only while its heading also lies this far from its mean over the last
    /// second (`TURN_MEAN_S`), rad; noisy reports make
    /// the heading's rate spike on a straight road while the heading stays
    /// near its mean (0: the rate alone decides).
    pub turn_swing_rad: f64,
    /// Through a narrow passage as the last resort (our addition): where the
    /// drone can neither stop short of a group nor go round it in time (on
    /// any side, at the urgent side-step speed), and a straight passage
    /// between its members ([`crate::perception::Passage`]) leaves at least
    /// `passage_clearance_m` to either side of the drone's sphere, the
    /// drone steers to the passage's middle and flies through, repelled by
    /// each member (false: the side-step round the group is tried, and the
    /// drone meets the group's face).
    pub thread_narrow_passage: bool,
    /// The least clearance from each wall of such a passage, m (below d0:
    /// a passage at least d0 wide on each side is no narrow one).
    pub passage_clearance_m: f64,
    /// Round toward the road (our addition): a head-on obstacle that the
    /// road ahead passes (no part of it within `d0 + r` of where the GME
    /// drove) is gone round on the road's side when that side's step is
    /// possible in the time left (its side-step time from standing within
    /// the time to reach it), not on the side that clears soonest: a drone
    /// off the road (past a hairpin it could not fly at its speed) took the
    /// far side of the block beside the road and was kept off it, behind
    /// the block, until it lost the GME (false: the side that clears soonest).
    pub round_toward_road: bool,
    /// Clear the next one on the way past (our addition): while a
    /// side-step is in force, a still obstacle beyond its obstacle whose
    /// time has come, and which the side-step's goal line does not clear,
    /// is cleared on the same side (the goal line moved out past it, timed
    /// by its own face) when going the other way round it after the first
    /// would not make it in the time between the two (false: it is left
    /// until the first is passed, then gone round on the side that clears
    /// soonest, often too late).
    pub clear_the_next: bool,
    /// With `clear_the_next`, the next obstacle is also looked for beside the
    /// corridor, in the side-step's sweep (our addition): one off the track
    /// that lies between the drone and the goal line in force, at its
    /// height, met at its nearest point (false: only one whose face enters
    /// the corridor ahead and meets the track, and a pole just beyond the
    /// goal line of the one stepped round is flown into).
    pub clear_the_next_beside: bool,
    /// With `clear_the_next`, the next obstacle cleared on the side in force
    /// keeps that side when its own escape begins, once the first is passed
    /// (our addition; false: its side is chosen afresh from where the drone
    /// then is, often back across toward the gap it was cleared from).
    pub next_keeps_side: bool,
    /// A climb over a view that the road turned away from is kept while
    /// the drone, at its closing speed toward the view's nearest point,
    /// could not stop short of it (our addition, with `follow_track`; false:
    /// only the distance and the closing speed along the travel axis count,
    /// which turns with the road through a corner while the drone still
    /// flies on toward the face, and a climb over a block at the end of a
    /// road is given up below its top).
    pub escape_kept_while_closing: bool,
    /// The emergency repulsion pushes to the middle, not into the other
    /// side (our addition): the summed repulsion of the views not threaded
    /// is no faster than stops the drone half-way between what it pushes
    /// away from and the nearest view the other way
    /// ([`repulsion_to_the_middle_mps`], at the braking cap's
    /// `brake_lag_s` and deceleration). In a gap between two faces the
    /// paper's push from the nearer one, up to 20 m/s, carried the drone
    /// across into the other (false, the default: the paper's sum; on, it
    /// measured no gain on the benchmark, docs/method.md).
    pub repulsion_to_the_middle: bool,
}

/// Below this speed the drone's own path is not looked along (`brake_in_path`), m/s.
const PATH_BRAKE_MIN_SPEED_MPS: f64 = 0.5;

/// The drone's own path is looked along only when its velocity is more than
/// 20 degrees off the travel axis (the cosine of that angle): nearer the
/// axis the head-on case and its braking cap see what is coming, and the
/// line, straightening as the drone rejoins the track, would meet the poles
/// beside it.
const PATH_BRAKE_OFF_AXIS_COS: f64 = 0.94;

/// Caps the component of the setpoint `vel_cmd` along the unit direction
/// `dir` at `cap_mps` (m/s). The cap is on the vehicle's speed: a vehicle
/// above it (its velocity `vel_mps` lags its setpoint) is given a setpoint
/// below the cap by `excess_gain` times its excess, so that it comes down
/// to the cap, not just its setpoint. Returns how much the component was
/// cut, m/s (0 when it was within the limit).
fn cap_along(
    vel_cmd: &mut DVec3,
    dir: DVec3,
    vel_mps: DVec3,
    cap_mps: f64,
    excess_gain: f64,
) -> f64 {
    let excess = (vel_mps.dot(dir) - cap_mps).max(0.0);
    let limit = cap_mps - excess_gain * excess;
    let cut = vel_cmd.dot(dir) - limit;
    if cut > 0.0 {
        *vel_cmd -= dir * cut;
        cut
    } else {
        0.0
    }
}

/// A mover at least this fast across the travel axis is a crosser, m/s.
pub const CROSSER_ACROSS_MPS: f64 = 1.0;

/// ... and at least this share of its speed along the axis, dimensionless:
/// a head-on or overtaken mover whose estimate swings across (a small
/// sphere's silhouette shifts as the drone steps aside; lidar noise) is not
/// one, so that the side-step already begun is not given up for the other
/// side, into its path (`intruders` under `degraded`: 2.6 m/s across at
/// 7.1 m/s along, 20 degrees, for a mover straight down the road).
pub const CROSSER_ACROSS_SHARE: f64 = 0.5;

impl EscapeParams {
    /// How the law's obstacle views group and measure obstacles.
    pub fn grouping(&self) -> Grouping {
        Grouping {
            vertical_in_band: self.climb_what_is_in_the_way,
            beside_blocks_side: self.beside_blocks_side,
        }
    }
}

impl Default for EscapeParams {
    /// See docs/method.md for where each value comes from.
    fn default() -> Self {
        EscapeParams {
            attraction: AttractionGains::default(),
            repulsion: RepulsionParams::default(),
            c9_per_m: 1.0,
            goal_margin_m: 0.1,
            activation: ActivationRule::Timed,
            activation_margin_s: 1.5,
            k7_mps: 2.0,
            c10_per_m: 1.0,
            k9_mps: 2.0,
            k8: 1.0,
            c11_s_per_m: 0.5,
            c12_per_m: 2.0,
            braking: true,
            brake_accel_fraction: 0.6,
            brake_lag_s: 0.5,
            brake_excess_gain: 2.0,
            forget_after_s: 1.0,
            decide_within_s: 1.0,
            urgent_speed_factor: 2.0,
            decide_at_first_sight: false,
            follow_track: true,
            trail_from_fixes: true,
            beside_is_not_ahead: true,
            predict_movers: true,
            wait_for_the_road: true,
            road_wait_margin_m: 6.0,
            slide_along_face: true,
            pass_behind_crossers: true,
            brake_in_path: true,
            climb_what_is_in_the_way: true,
            beside_blocks_side: true,
            turn_swing_rad: 0.1,
            thread_narrow_passage: true,
            passage_clearance_m: 0.4,
            round_toward_road: true,
            clear_the_next: true,
            clear_the_next_beside: true,
            next_keeps_side: true,
            escape_kept_while_closing: true,
            repulsion_to_the_middle: false,
        }
    }
}

/// The escape in force.
#[derive(Debug, Clone, PartialEq)]
struct ActiveEscape {
    /// Member track ids of the obstacle (group) it is for.
    members: Vec<u64>,
    /// The side it takes, kept until the obstacle is passed.
    side: Side,
    /// When the obstacle was last seen, s.
    last_seen_t_s: f64,
    /// A point of the goal line (world, m): the farthest toward the side that
    /// a known far edge has put it so far; `None` until an edge is known.
    goal_point_m: Option<DVec3>,
    /// The nearest point of its view when last seen (world, m).
    last_nearest_m: DVec3,
    /// The unit direction of its side in the world, fixed when it started (a
    /// follow frame that turns meanwhile, through a corner, does not turn it).
    dir_world: DVec3,
    /// Since when the speed along the travel axis has been held for an
    /// overshoot past the goal line, s (`None`: not held).
    hold_since_t_s: Option<f64>,
    /// Through the group's narrow passage (`thread_narrow_passage`): the
    /// goal point is the passage's middle, `dir_world` the follow frame's
    /// left when it began, and `side` the side of the middle then.
    through: bool,
    /// The member ids of the next obstacle on the side-step's path that it
    /// clears too (`clear_the_next`; empty: none).
    next_members: Vec<u64>,
}

/// A view whose side-step is due while a side that might be quicker than the
/// best known one has a far edge not yet known.
#[derive(Debug, Clone, PartialEq)]
struct Waiting {
    /// Member track ids of the view.
    members: Vec<u64>,
    /// Its nearest point when last waited for (world, m).
    nearest_m: DVec3,
    /// When the wait began, s.
    since_t_s: f64,
    /// When the view was last waited for, s.
    last_t_s: f64,
}

/// An obstacle view with what the law needs of it this cycle.
#[derive(Debug, Clone)]
struct Seen<'a> {
    view: &'a ObstacleView,
    /// Nearest point minus drone, follow frame (along, left, up), m.
    rel_m: DVec3,
    /// Clearance from the collision sphere, m.
    clear_m: f64,
    /// Closing speed along the travel axis (relative velocity), m/s.
    closing_par_mps: f64,
    /// Closing speed toward the nearest point, m/s.
    closing_mps: f64,
    /// Unit direction from the drone toward the nearest point, world frame.
    toward: DVec3,
    /// Whether the obstacle is a mover ([`is_mover`]: its view is swept).
    moving: bool,
    /// The obstacle's velocity along the travel axis, m/s.
    obstacle_par_mps: f64,
}

impl<'a> Seen<'a> {
    /// `None` for a view with non-finite essentials (it is ignored).
    fn new(
        view: &'a ObstacleView,
        pos_m: DVec3,
        vel_mps: DVec3,
        frame: &FollowFrame,
        radius_m: f64,
    ) -> Option<Self> {
        if !view.nearest_m.is_finite() || !view.d1_m.is_finite() || view.a_m.is_nan() {
            return None;
        }
        let obs_vel = if view.vel_mps.is_finite() {
            view.vel_mps
        } else {
            DVec3::ZERO
        };
        let rel_world = view.nearest_m - pos_m;
        let toward = away_unit(view.nearest_m, pos_m, frame.e_par);
        Some(Seen {
            view,
            rel_m: frame.to_frame(rel_world),
            clear_m: view.d1_m - radius_m,
            closing_par_mps: closing_speed_mps(vel_mps, obs_vel, frame.e_par),
            closing_mps: closing_speed_mps(vel_mps, obs_vel, toward),
            toward,
            moving: is_mover(obs_vel),
            obstacle_par_mps: obs_vel.dot(frame.e_par),
        })
    }

    /// Whether the obstacle is in the corridor (`a` = 0 when the drone is already
    /// level with a part of it inside the corridor).
    fn in_corridor(&self) -> bool {
        self.view.a_m.is_finite() && self.view.a_m >= 0.0
    }

    /// Whether a still obstacle lies beside the drone rather than ahead of
    /// it: its nearest point within `reach_m` of the drone along the travel
    /// axis and farther across (sideways and vertically) than along, what of
    /// it lies in the corridor no farther ahead than `reach_m` (that face
    /// itself, not another one down the corridor), and the drone closing on
    /// that point at most [`BESIDE_CLOSING_MPS`] (a drone flying at it has it
    /// ahead).
    fn beside(&self, reach_m: f64) -> bool {
        let along = self.rel_m.x.abs();
        !self.moving
            && along <= reach_m
            && along < self.rel_m.y.hypot(self.rel_m.z)
            && self.view.a_m <= reach_m
            && self.closing_mps <= BESIDE_CLOSING_MPS
    }

    /// Whether a part of the obstacle lies in the corridor ahead of the drone.
    fn ahead_in_corridor(&self) -> bool {
        self.view.a_m.is_finite() && self.view.a_m > 0.0
    }

    /// Time until the drone's sphere reaches the near face along the travel axis, s.
    fn time_to_reach_s(&self, radius_m: f64) -> f64 {
        if !self.ahead_in_corridor() || !positive(self.closing_par_mps) {
            return f64::INFINITY;
        }
        (self.view.a_m - radius_m).max(0.0) / self.closing_par_mps
    }

    /// The side away from the obstacle on the axis where it lies most (perp or z),
    /// and the distance of its nearest point from the travel axis, m.
    fn away_side(&self) -> (Side, f64) {
        let (l, u) = (self.rel_m.y, self.rel_m.z);
        let off = l.hypot(u);
        let side = if l.abs() >= u.abs() {
            if l > 0.0 {
                Side::Right
            } else if l < 0.0 {
                Side::Left
            } else {
                Side::None
            }
        } else if u > 0.0 {
            Side::Under
        } else {
            Side::Over
        };
        (side, off)
    }
}

/// A side-step past its goal line still moving away faster than this holds the
/// speed along the travel axis, m/s.
const OVERSHOOT_HOLD_MPS: f64 = 0.5;

/// The longest that hold lasts in a row, s (a 5 m/s sideways speed stops in
/// 1 s at 5 m/s^2).
const OVERSHOOT_HOLD_MAX_S: f64 = 1.5;

/// The side of `frame` a mover's `view` is heading for across the travel
/// axis, when it crosses at least [`CROSSER_ACROSS_MPS`] and at least
/// [`CROSSER_ACROSS_SHARE`] of its speed along the axis (`None` otherwise).
fn crossing_toward(view: &ObstacleView, frame: &FollowFrame) -> Option<Side> {
    let across_mps = view.vel_mps.dot(frame.e_perp);
    let along_mps = view.vel_mps.dot(frame.e_par);
    if !(across_mps.is_finite()
        && across_mps.abs() >= CROSSER_ACROSS_MPS.max(CROSSER_ACROSS_SHARE * along_mps.abs()))
    {
        return None;
    }
    Some(if across_mps > 0.0 {
        Side::Left
    } else {
        Side::Right
    })
}

/// The far edges (known, and seen so far) of a mover's `view` without the
/// side it is heading for ([`crossing_toward`]): that side is then neither an
/// option nor a side still unknown. Its swept view is the path on its
/// estimated velocity, and an estimate short of the truth (a speed still
/// converging, a silhouette's bias) puts that side's edge short of where it
/// will be: a side-step there races it, its goal receding.
fn in_front_removed(view: &ObstacleView, frame: &FollowFrame) -> (SideEdges, SideEdges) {
    let (mut edges, mut seen) = (view.edges, view.seen_edges);
    let closed = Edge {
        offset_m: f64::INFINITY,
        alpha_rad: 0.0,
    };
    match crossing_toward(view, frame) {
        Some(Side::Left) => (edges.left, seen.left) = (closed, closed),
        Some(Side::Right) => (edges.right, seen.right) = (closed, closed),
        _ => {}
    }
    (edges, seen)
}

/// Whether two member lists share an id.
fn overlaps(a: &[u64], b: &[u64]) -> bool {
    a.iter().any(|x| b.contains(x))
}

/// The control law of `escape`.
#[derive(Debug, Clone, PartialEq)]
pub struct EscapeLaw {
    params: EscapeParams,
    active: Option<ActiveEscape>,
    waiting: Vec<Waiting>,
    /// How much faster than V_m the last step's side-step went (1 when not urgent).
    urgency: f64,
    /// The world direction the last step braked along for a face in the
    /// drone's path (`brake_in_path`), if it did.
    path_brake_dir: Option<DVec3>,
    /// The next obstacle a side-step in force cleared too (`clear_the_next`):
    /// its member ids, the side and when last so, s. Its own escape keeps
    /// that side once the first is passed.
    next_side: Option<(Vec<u64>, Side, f64)>,
}

impl EscapeLaw {
    /// The law with the constants `params`.
    pub fn new(params: EscapeParams) -> Self {
        EscapeLaw {
            params,
            active: None,
            waiting: Vec::new(),
            urgency: 1.0,
            path_brake_dir: None,
            next_side: None,
        }
    }

    /// The side of the escape in force, if any.
    pub fn active_side(&self) -> Option<Side> {
        self.active.as_ref().map(|a| a.side)
    }

    /// Whether a wait for the unknown edges of `view` has lasted `decide_within_s`;
    /// starts (or goes on with) the wait if not. A wait is for the view sharing a
    /// member track with it, else for the one whose nearest point lies within
    /// `gate_m` of its own.
    fn wait_over(&mut self, t_s: f64, view: &ObstacleView, gate_m: f64) -> bool {
        let limit = self.params.decide_within_s;
        let found = self
            .waiting
            .iter()
            .position(|w| overlaps(&w.members, &view.members))
            .or_else(|| {
                self.waiting
                    .iter()
                    .position(|w| (w.nearest_m - view.nearest_m).length() <= gate_m)
            });
        match found {
            Some(k) => {
                let w = &mut self.waiting[k];
                w.last_t_s = t_s;
                w.members.clone_from(&view.members);
                w.nearest_m = view.nearest_m;
                !below(t_s - w.since_t_s, limit)
            }
            None => {
                self.waiting.push(Waiting {
                    members: view.members.clone(),
                    nearest_m: view.nearest_m,
                    since_t_s: t_s,
                    last_t_s: t_s,
                });
                !below(0.0, limit)
            }
        }
    }

    /// Keeps or releases the escape in force; returns the index of its view in `seen`.
    ///
    /// Its view is the one sharing a member track with it, else (the lidar's
    /// tracks split and merge up close) the one whose nearest point lies within
    /// `gate_m` of the last one. It is released once that view's nearest point lies
    /// `reach_m` behind the drone, unless a view is still abeam (within `reach_m`
    /// along the axis) on the side back toward the track, less than `reach_m + d0`
    /// from the drone's sphere: the rest of the obstacle, which the rejoin would
    /// fly into; the escape then goes on with it.
    fn update_active(
        &mut self,
        t_s: f64,
        seen: &[Seen<'_>],
        reach_m: f64,
        d0_m: f64,
        gate_m: f64,
    ) -> Option<usize> {
        let act = self.active.as_mut()?;
        let matched = seen
            .iter()
            .position(|s| overlaps(&s.view.members, &act.members))
            .or_else(|| {
                let last = act.last_nearest_m;
                seen.iter()
                    .enumerate()
                    .map(|(i, s)| (i, (s.view.nearest_m - last).length()))
                    .filter(|&(_, d)| d <= gate_m)
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(i, _)| i)
            });
        let passed = matched.is_none_or(|i| seen[i].rel_m.x <= -reach_m);
        let keep = if passed {
            seen.iter()
                .enumerate()
                .filter(|(_, s)| {
                    s.rel_m.x.abs() <= reach_m
                        && toward_track_m(s.rel_m, act.side) > 0.0
                        && s.clear_m < reach_m + d0_m
                })
                .min_by(|a, b| a.1.clear_m.total_cmp(&b.1.clear_m))
                .map(|(i, _)| i)
        } else {
            matched
        };
        match (keep, matched) {
            (Some(i), _) => {
                act.members.clone_from(&seen[i].view.members);
                act.last_seen_t_s = t_s;
                act.last_nearest_m = seen[i].view.nearest_m;
                Some(i)
            }
            (None, Some(_)) => {
                // Passed, and nothing left abeam toward the track.
                self.active = None;
                None
            }
            (None, None) => {
                if !below(t_s - act.last_seen_t_s, self.params.forget_after_s) {
                    self.active = None;
                }
                None
            }
        }
    }
}

/// An escape in force switches to the side that a far edge seen since shows
/// to be clearly quicker (its side-step time, from the drone's sideways speed
/// toward it, below [`SWITCH_FACTOR`] times that of the side in force).
fn switch_if_clearly_quicker(
    act: &mut ActiveEscape,
    view: &ObstacleView,
    pos_m: DVec3,
    vel_mps: DVec3,
    frame: &FollowFrame,
    lim: &crate::types::VehicleLimits,
    p: &EscapeParams,
) {
    let time_on = |side: Side, dir: DVec3, remaining_m: f64| {
        let (v_s, accel) = side_speed(lim, side);
        side_step_time_s(remaining_m, vel_mps.dot(dir), v_s, accel)
    };
    let remaining_now = match act.goal_point_m {
        Some(g) => (g - pos_m).dot(act.dir_world),
        None => edge_of(&view.edges, act.side).map_or(f64::INFINITY, |e| {
            e.offset_m + lim.clearance_m + lim.radius_m + p.goal_margin_m
        }),
    };
    let t_now = time_on(act.side, act.dir_world, remaining_now);
    let Some(best) = choose_side(&view.edges, pos_m.z, lim, p.goal_margin_m) else {
        return;
    };
    if best.side == act.side {
        return;
    }
    let dir = side_dir(frame, best.side);
    let t_other = time_on(best.side, dir, best.dist_m);
    if t_other < SWITCH_FACTOR * t_now {
        act.side = best.side;
        act.dir_world = dir;
        act.goal_point_m = None;
    }
}

/// The side of a left offset: left when positive or zero, else right.
fn left_or_right(offset_m: f64) -> Side {
    if offset_m >= 0.0 {
        Side::Left
    } else {
        Side::Right
    }
}

/// The most a drone may close on a face for the face to count as beside it, m/s.
pub const BESIDE_CLOSING_MPS: f64 = 1.0;

/// A side seen later takes over an escape in force when its side-step time is
/// below this share of the one in force's, dimensionless.
pub const SWITCH_FACTOR: f64 = 0.6;

/// Whether a part of `view` (of its members among `obstacles`) comes within
/// `w_m` of the path ahead along the follow track, in the band of `w_m` about
/// the drone's altitude `drone_z_m`; always true with no track (the straight
/// line: the corridor test alone decides).
fn on_track(
    view: &ObstacleView,
    obstacles: &[TrackedObstacle],
    track: &TrackAhead,
    drone_z_m: f64,
    w_m: f64,
) -> bool {
    if track.is_empty() {
        return true;
    }
    let half_spacing_m = 0.5 * TRACK_AHEAD_SPACING_M;
    obstacles
        .iter()
        .filter(|o| view.members.contains(&o.id))
        .any(|o| match &o.shape {
            ObstacleShape::Points(pts) => pts
                .iter()
                .filter(|p| (p.pos_m.z - drone_z_m).abs() <= w_m)
                .any(|p| track.distance_m(p.pos_m) <= w_m),
            ObstacleShape::Exact(g) => track
                .points_m()
                .iter()
                .any(|q| g.distance(q.extend(drone_z_m)) <= w_m + half_spacing_m),
        })
}

/// How far a point at `rel_m` (follow frame: along, left, up, from the drone)
/// lies back toward the track from a drone that went round an obstacle on `side`, m.
fn toward_track_m(rel_m: DVec3, side: Side) -> f64 {
    match side {
        Side::Right => rel_m.y,
        Side::Left => -rel_m.y,
        Side::Over => -rel_m.z,
        Side::Under => rel_m.z,
        Side::None => 0.0,
    }
}

/// Where the drone is and what a side-step is judged by
/// ([`next::next_on_side`], [`road::toward_road`]).
struct Judge<'a> {
    /// The drone's altitude, m.
    z_m: f64,
    /// The obstacles (for the track test).
    obstacles: &'a [TrackedObstacle],
    /// The path judged against: the track ahead, or the road ahead.
    track: &'a TrackAhead,
    /// `d0 + r`, m.
    reach_m: f64,
    /// The vehicle's limits.
    lim: &'a crate::types::VehicleLimits,
    /// The escape's constants.
    p: &'a EscapeParams,
}

impl Law for EscapeLaw {
    const KIND: PlannerKind = PlannerKind::Escape;

    fn reset(&mut self) {
        self.active = None;
        self.waiting.clear();
        self.urgency = 1.0;
        self.path_brake_dir = None;
        self.next_side = None;
    }

    fn follows_track(&self) -> bool {
        self.params.follow_track
    }

    fn trail_from_fixes(&self) -> bool {
        self.params.trail_from_fixes
    }

    fn turn_swing_rad(&self) -> f64 {
        self.params.turn_swing_rad
    }

    fn limiter_heading_rad(&self) -> Option<f64> {
        self.path_brake_dir.map(|d| d.y.atan2(d.x))
    }

    fn sideways_accel_factor(&self) -> f64 {
        // An urgent side-step reaches its speed in the time V_m takes, up to
        // the vehicle's own limit.
        self.urgency.clamp(1.0, BRAKE_ACCEL_FACTOR)
    }

    fn step(
        &mut self,
        ctx: &PlannerContext,
        input: &PlanInput<'_>,
        rel: &RelativeState,
    ) -> LawOutput {
        let p = self.params;
        let lim = &ctx.limits;
        let (r, d0) = (lim.radius_m, lim.clearance_m);
        let reach = r + d0;
        let pos = input.vehicle.pos_m;
        let vel = input.vehicle.vel_mps;
        let frame = rel.frame;
        // Movers where they will be while the drone passes them; the
        // emergency repulsion below keeps to where they are now.
        let obstacles = if p.predict_movers {
            swept_while_passing(
                input.obstacles,
                input.t_s,
                pos,
                vel,
                &frame,
                reach,
                &PassPrediction::default(),
            )
        } else {
            Cow::Borrowed(input.obstacles)
        };
        let views = obstacle_views(&obstacles, pos, &frame, lim, p.grouping());
        let seen: Vec<Seen<'_>> = views
            .iter()
            .filter_map(|v| Seen::new(v, pos, vel, &frame, r))
            .collect();
        let views_now = match &obstacles {
            Cow::Owned(_) => obstacle_views(input.obstacles, pos, &frame, lim, p.grouping()),
            Cow::Borrowed(_) => Vec::new(),
        };
        let seen_now: Vec<Seen<'_>> = views_now
            .iter()
            .filter_map(|v| Seen::new(v, pos, vel, &frame, r))
            .collect();

        // 1. The escape in force: keep it or release it.
        let speed_mps = if vel.is_finite() { vel.length() } else { 0.0 };
        let gate_m = 2.0 * reach + speed_mps / lim.control_rate_hz.max(1.0);
        let mut active_idx = self.update_active(input.t_s, &seen, reach, d0, gate_m);

        let decel = p.brake_accel_fraction * lim.max_accel_mps2;
        // Within the distance the drone needs to stop (and d0), a view ahead in
        // the corridor is in the way whatever the road does.
        // How far the drone goes along the axis before it can stop, m.
        // How far the drone goes closing at `c` m/s before it can stop, m.
        let stop_run_m = |c: f64| c * p.brake_lag_s + c * c / (2.0 * decel.max(1e-3));
        let committed_m = |s: &Seen<'_>| stop_run_m(s.closing_par_mps);
        let within_stop = |s: &Seen<'_>| s.view.a_m - r <= committed_m(s) + d0;
        // The last resort: no stop short of it and no way round it in time,
        // but a passage through it: the middle of that passage (left offset, m).
        // Stopping and the time to the face are judged at the vehicle's whole
        // acceleration and no lag, going round at the urgent side-step speed
        // (the most in their favour), before the passage is taken.
        let last_resort = |s: &Seen<'_>, edges: &SideEdges, seen_edges: &SideEdges| {
            if !p.thread_narrow_passage || s.moving || !s.ahead_in_corridor() {
                return None;
            }
            let pass = s.view.passage?;
            let t_face =
                time_to_face_braking_s(s.view.a_m - r, s.closing_par_mps, lim.max_accel_mps2);
            if !t_face.is_finite()
                || quickest_round_s(edges, seen_edges, pos.z, vel, &frame, lim, &p) <= t_face
            {
                return None;
            }
            can_thread(&pass, vel, &frame, t_face, lim, &p).then(|| pass.middle_m())
        };
        // A climb is not given up short of the face it climbs over, closing
        // on it at the speed toward it (`escape_kept_while_closing`): through
        // a turn the travel axis turns with the road while the drone still
        // flies on toward the face, and below its top it cannot turn away.
        let climbing = self.active.as_ref().is_some_and(|a| a.side == Side::Over);
        let within_stop_toward = |s: &Seen<'_>| {
            p.escape_kept_while_closing
                && climbing
                && s.clear_m <= stop_run_m(s.closing_mps.max(0.0)) + d0
        };
        // An escape for a view that the road turned away from (it no longer meets
        // the track ahead, and it is not within the stopping distance) is over.
        if let Some(i) = active_idx {
            let s = &seen[i];
            if p.follow_track
                && s.ahead_in_corridor()
                && !within_stop(s)
                && !within_stop_toward(s)
                && !on_track(s.view, &obstacles, &rel.track_ahead, pos.z, reach)
            {
                self.active = None;
                active_idx = None;
            }
        }
        // A side-step in front of a crosser (its velocity known only since the
        // side was taken) is given up: the side is chosen again, behind it.
        if let (true, Some(i), Some(a)) = (p.pass_behind_crossers, active_idx, &self.active) {
            let s = &seen[i];
            let in_front = crossing_toward(s.view, &frame) == Some(a.side)
                && edge_of(&s.view.edges, a.side).is_some_and(|e| e.offset_m.is_finite());
            if s.moving && in_front {
                self.active = None;
                active_idx = None;
            }
        }
        // 2. A head-on escape whose time has come (the nearest in time).
        let active_t = active_idx.map_or(f64::INFINITY, |i| seen[i].time_to_reach_s(r));
        // (view, side, time to reach it, the middle of its passage if through it)
        let mut due: Option<(usize, Side, f64, Option<f64>)> = None;
        let mut no_side_stop: Vec<usize> = Vec::new();
        // Due, but reached no sooner than the escape in force, which keeps
        // it, and too soon after it to be stepped round once it is over.
        let mut due_behind: Vec<usize> = Vec::new();
        let t_now = input.t_s;
        // The road ahead, as a side-step toward it is judged (`round_toward_road`).
        let road = Judge {
            z_m: pos.z,
            obstacles: &obstacles,
            track: &rel.road_ahead,
            reach_m: reach,
            lim,
            p: &p,
        };
        for (i, s) in seen.iter().enumerate() {
            if Some(i) == active_idx || !s.ahead_in_corridor() || !positive(s.closing_par_mps) {
                continue;
            }
            // Within the distance the drone needs to stop, it is in the way whatever
            // the road does; beyond it, only where the road ahead meets it (one in
            // the tangent's corridor only because the road turns away is not).
            if !on_track(s.view, &obstacles, &rel.track_ahead, pos.z, reach) {
                // Off the road ahead: no side-step, but within the distance the
                // drone needs to stop it is braked for (the turn is then flown).
                if within_stop(s) {
                    no_side_stop.push(i);
                }
                continue;
            }
            let t_reach = s.time_to_reach_s(r);
            let (edges, seen_edges) = if p.pass_behind_crossers && s.moving {
                in_front_removed(s.view, &frame)
            } else {
                (s.view.edges, s.view.seen_edges)
            };
            if let Some(mid) = last_resort(s, &edges, &seen_edges) {
                if t_reach < active_t && due.is_none_or(|d| t_reach < d.2) {
                    due = Some((i, left_or_right(mid), t_reach, Some(mid)));
                }
                continue;
            }
            let mut choice = choose_side_seen(&edges, &seen_edges, pos.z, lim, p.goal_margin_m);
            if p.round_toward_road {
                if let Some(o) = toward_road(s, &edges, pos, vel, &frame, &road) {
                    choice = SideChoice {
                        best: Some(o),
                        unknown_lower_bound_s: f64::INFINITY,
                    };
                }
            }
            // The next one a side-step cleared too keeps that side.
            if let Some((_, side, _)) = self.next_side.as_ref().filter(|(m, _, t)| {
                p.next_keeps_side
                    && overlaps(m, &s.view.members)
                    && below(t_now - t, p.forget_after_s)
            }) {
                if let Some(o) = side_option(&edges, *side, pos.z, lim, p.goal_margin_m) {
                    choice = SideChoice {
                        best: Some(o),
                        unknown_lower_bound_s: f64::INFINITY,
                    };
                }
            }
            let Some(opt) = choice.best else {
                no_side_stop.push(i);
                continue;
            };
            let is_due = match p.activation {
                ActivationRule::Timed => t_reach <= opt.time_s + p.activation_margin_s,
                ActivationRule::Paper => {
                    lim.sideways_speed_mps > 0.0
                        && s.view.d1_m <= opt.dist_m * s.closing_par_mps / lim.sideways_speed_mps
                }
            };
            if !is_due {
                continue;
            }
            // Beyond the GME the road is not known yet (it may turn before the
            // face): wait while the drone can still stop short of the view's
            // nearest point with `road_wait_margin_m` to spare.
            if p.wait_for_the_road
                && p.follow_track
                && rel.q_m.x + reach < s.view.a_m
                && s.clear_m > committed_m(s) + d0 + p.road_wait_margin_m
            {
                no_side_stop.push(i);
                continue;
            }
            // Already late at first sight: step at once to the best side known
            // (a side seen later may take over, step 2b) rather than wait.
            let late = p.decide_at_first_sight && t_reach <= opt.time_s + p.activation_margin_s;
            if !choice.is_decided() && !late && !self.wait_over(t_now, s.view, gate_m) {
                // A side still unknown may be quicker: wait for it, braking meanwhile.
                no_side_stop.push(i);
                continue;
            }
            if t_reach < active_t && due.is_none_or(|d| t_reach < d.2) {
                due = Some((i, opt.side, t_reach, None));
            } else if t_reach >= active_t && opt.time_s > t_reach - active_t {
                // Not to be stepped round in the time left after the
                // escape in force.
                due_behind.push(i);
            }
        }
        self.waiting
            .retain(|w| below(t_now - w.last_t_s, p.forget_after_s));
        if let Some((i, side, _, mid)) = due {
            self.waiting
                .retain(|w| !overlaps(&w.members, &seen[i].view.members));
            self.active = Some(ActiveEscape {
                members: seen[i].view.members.clone(),
                side,
                last_seen_t_s: input.t_s,
                goal_point_m: mid.map(|m| pos + frame.e_perp * m),
                last_nearest_m: seen[i].view.nearest_m,
                dir_world: if mid.is_some() {
                    frame.e_perp
                } else {
                    side_dir(&frame, side)
                },
                hold_since_t_s: None,
                through: mid.is_some(),
                next_members: Vec::new(),
            });
            active_idx = Some(i);
        } else if let (Some(act), Some(i)) = (self.active.as_mut(), active_idx) {
            // A side-step in force that can no longer make it goes through.
            let sv = &seen[i];
            if !act.through {
                if let Some(mid) = last_resort(sv, &sv.view.edges, &sv.view.seen_edges) {
                    act.through = true;
                    act.side = left_or_right(mid);
                    act.dir_world = frame.e_perp;
                    act.goal_point_m = Some(pos + frame.e_perp * mid);
                    act.hold_since_t_s = None;
                }
            }
        }

        // 2b. A side newly seen to be clearly quicker than the one in force takes over.
        if p.decide_at_first_sight {
            if let (Some(act), Some(i)) = (self.active.as_mut(), active_idx) {
                let sv = &seen[i];
                if sv.ahead_in_corridor() && !act.through {
                    switch_if_clearly_quicker(act, sv.view, pos, vel, &frame, lim, &p);
                }
            }
        }

        // 3. Eq. 3.
        let mut gates = Gates::default();
        let mut fs = DVec3::ZERO;
        let mut case = EscapeCase::None;
        let mut case_side = Side::None;
        let mut cap_mps = f64::INFINITY;
        let mut cap_obstacle_par_mps = 0.0;
        let mut set_cap = |cap: f64, obstacle_par: f64| {
            if cap < cap_mps {
                cap_mps = cap;
                cap_obstacle_par_mps = obstacle_par;
            }
        };
        self.urgency = 1.0;
        let mut hold_along_mps: Option<f64> = None;

        if let Some(act) = self.active.as_mut().filter(|a| a.through) {
            // Through the passage: to its middle, two-sided, no braking for it.
            let passage = active_idx.and_then(|i| seen[i].view.passage);
            if let Some(pass) = passage {
                act.goal_point_m = Some(pos + frame.e_perp * pass.middle_m());
            }
            let offset_m = act
                .goal_point_m
                .map_or(0.0, |g| (g - pos).dot(act.dir_world));
            fs += act.dir_world * toward_middle_mps(offset_m, lim, &p);
            // Not speeding up along the axis while still outside the room:
            // the tilt goes to the sideways move.
            if passage.is_some_and(|pass| !in_room(&pass, lim, &p)) {
                hold_along_mps = Some(vel.dot(frame.e_par));
            }
            gates.perp = true;
            case = EscapeCase::HeadOn;
            case_side = act.side;
        } else if let Some(act) = self.active.as_mut() {
            let s = active_idx.map(|i| &seen[i]);
            let side = act.side;
            // Along the track the side keeps its world direction; on the
            // paper's straight line it turns with the GME's heading.
            let dir = if p.follow_track {
                act.dir_world
            } else {
                side_dir(&frame, side)
            };
            // The goal line lies beyond the far edge on the side; where the edge is
            // known it is measured anew each cycle (the lidar's estimate improves as
            // the drone closes in), and it never moves back toward the obstacle
            // (fragments of a surface seen up close may give a shorter extent).
            // While the view is out of sight, the goal line remembered is kept.
            if let Some(e) = s
                .and_then(|s| edge_of(&s.view.edges, side))
                .filter(|e| e.offset_m.is_finite())
            {
                let new = pos + dir * (e.offset_m + reach + p.goal_margin_m);
                let farther = act
                    .goal_point_m
                    .is_none_or(|g| (new - pos).dot(dir) > (g - pos).dot(dir));
                if farther {
                    act.goal_point_m = Some(new);
                }
            }
            let remaining = act
                .goal_point_m
                .map_or(f64::INFINITY, |g| (g - pos).dot(dir));
            let (v_s, _) = side_speed(lim, side);
            let mut step = head_on_step(
                &p,
                lim,
                &HeadOnState {
                    side,
                    remaining_m: remaining,
                    side_speed_mps: vel.dot(dir),
                    face_m: s
                        .filter(|s| {
                            s.ahead_in_corridor() && !(p.beside_is_not_ahead && s.beside(reach))
                        })
                        .map_or(f64::INFINITY, |s| s.view.a_m),
                    closing_mps: s.map_or(0.0, |s| s.closing_par_mps),
                },
                decel,
            );
            // The next obstacle on the way past, cleared on the same side:
            // its own side-step, timed by its own face; the stronger force
            // and the lower cap of the two.
            let next = match (p.clear_the_next && remaining.is_finite(), active_idx) {
                (true, Some(i)) => next_on_side(
                    &InForce {
                        side,
                        remaining_m: remaining,
                        t_reach_s: seen[i].time_to_reach_s(r),
                        members: &act.members,
                        next_members: &act.next_members,
                    },
                    &seen,
                    &Judge {
                        z_m: pos.z,
                        obstacles: &obstacles,
                        track: &rel.track_ahead,
                        reach_m: reach,
                        lim,
                        p: &p,
                    },
                ),
                _ => None,
            };
            // The rest of what is due behind it is braked for until the
            // escape in force is over (its own side-step cannot start yet).
            if p.clear_the_next {
                no_side_stop.extend(
                    due_behind
                        .iter()
                        .copied()
                        .filter(|&i| next.is_none_or(|n| n.index != i)),
                );
            }
            match next {
                Some(n) => {
                    act.next_members.clone_from(&seen[n.index].view.members);
                    match &mut self.next_side {
                        Some((m, kept, t)) if *m == act.next_members => {
                            (*kept, *t) = (side, input.t_s);
                        }
                        _ => self.next_side = Some((act.next_members.clone(), side, input.t_s)),
                    }
                    let b = &seen[n.index];
                    let step_b = head_on_step(
                        &p,
                        lim,
                        &HeadOnState {
                            side,
                            remaining_m: n.need_m,
                            side_speed_mps: vel.dot(dir),
                            face_m: n.face_m,
                            closing_mps: b.closing_par_mps,
                        },
                        decel,
                    );
                    if step_b.force_mps > step.force_mps {
                        step.force_mps = step_b.force_mps;
                        step.speed_mps = step_b.speed_mps;
                    }
                    step.cap_mps = match (step.cap_mps, step_b.cap_mps) {
                        (Some(a), Some(b)) => Some(a.min(b)),
                        (a, b) => a.or(b),
                    };
                }
                None => act.next_members.clear(),
            }
            if positive(v_s) {
                self.urgency = step.speed_mps / v_s;
            }
            // Never toward the still face it steps round (a frame that
            // turned through a corner can put the side's direction into it):
            // along the face instead. A mover's swept view has no face to
            // slide along.
            let dir = match s {
                Some(s) if p.slide_along_face && !s.moving && dir.dot(s.toward) > 0.0 => {
                    (dir - s.toward * dir.dot(s.toward)).normalize_or_zero()
                }
                _ => dir,
            };
            fs += dir * step.force_mps;
            // Past the goal line and still moving away sideways: no speeding up along
            // the axis until that has stopped (the vehicle's tilt would be shared, and
            // the sideways stop, starved, would overshoot). Not while that drift
            // is back toward the follow track (an escape begun in the overshoot
            // of a turn, its side toward the new road): the road is where the
            // drone is to go. For at most `OVERSHOOT_HOLD_MAX_S` in a row: the
            // attraction's sideways pull is gated meanwhile, and where the
            // side's direction is not across the road (its side along the new
            // road) what is left of it can keep the drone drifting that way, the
            // hold in force for good.
            let toward_track = p.follow_track && (frame.e_perp * rel.q_m.y).dot(dir) > 0.0;
            let overshooting = is_horizontal(side)
                && step.force_mps <= 0.0
                && vel.dot(dir) > OVERSHOOT_HOLD_MPS
                && !toward_track;
            if overshooting {
                let since = *act.hold_since_t_s.get_or_insert(input.t_s);
                if input.t_s - since <= OVERSHOOT_HOLD_MAX_S {
                    hold_along_mps = Some(vel.dot(frame.e_par));
                }
            } else {
                act.hold_since_t_s = None;
            }
            if is_horizontal(side) {
                gates.perp = true;
            } else {
                gates.z = true;
            }
            case = EscapeCase::HeadOn;
            case_side = side;
            if let (Some(cap), Some(s)) = (step.cap_mps, s) {
                set_cap(cap, s.obstacle_par_mps);
            }
        }
        // Out of the way of a mover gaining from behind.
        if p.predict_movers {
            if let Some(m) = make_way(&obstacles, pos, vel, &frame, lim, &p) {
                fs += m.dir_world * m.force_mps;
                if is_horizontal(m.side) {
                    gates.perp = true;
                } else {
                    gates.z = true;
                }
                if case == EscapeCase::None {
                    case = EscapeCase::HeadOn;
                    case_side = m.side;
                }
            }
        }
        if p.braking {
            for &i in &no_side_stop {
                let s = &seen[i];
                let face = s.view.a_m - r;
                set_cap(
                    stop_speed_mps(face - d0, decel, p.brake_lag_s),
                    s.obstacle_par_mps,
                );
            }
        }
        for (i, s) in seen.iter().enumerate() {
            if Some(i) == active_idx {
                continue;
            }
            let (away, off) = s.away_side();
            if away == Side::None {
                continue;
            }
            let abeam = s.rel_m.x.abs() <= reach;
            let (this_case, mag) = if abeam {
                let m = abeam_mps(
                    s.clear_m,
                    d0,
                    s.closing_mps,
                    p.k9_mps,
                    p.k8,
                    p.c11_s_per_m,
                    p.c12_per_m,
                );
                (EscapeCase::Abeam, m)
            } else if s.rel_m.x > reach && !s.in_corridor() {
                (
                    EscapeCase::Sideways,
                    sideways_mps(off, reach, p.k7_mps, p.c10_per_m),
                )
            } else {
                (EscapeCase::None, 0.0)
            };
            if mag > 0.0 {
                fs += side_dir(&frame, away) * mag;
                if is_horizontal(away) {
                    gates.perp = true;
                } else {
                    gates.z = true;
                }
                if case == EscapeCase::None {
                    case = this_case;
                    case_side = away;
                }
            }
        }

        // Eq. 2: the emergency repulsion inside d0.
        let mut fr = DVec3::ZERO;
        let repelled = match &obstacles {
            Cow::Owned(_) => &seen_now,
            Cow::Borrowed(_) => &seen,
        };
        let through = self.active.as_ref().filter(|a| a.through);
        let threaded =
            |s: &Seen<'_>| through.is_some_and(|a| overlaps(&a.members, &s.view.members));
        // With `repulsion_to_the_middle` the views' repulsion is summed apart
        // and capped; without it, summed with the passage's as the paper does.
        let mut fr_views = DVec3::ZERO;
        for s in repelled {
            if threaded(s) {
                fr += member_repulsion_mps(s.view, input.obstacles, pos, vel, frame.e_par, lim, &p);
                continue;
            }
            let m = repulsion_magnitude_mps(s.clear_m, d0, s.closing_mps, &p.repulsion);
            if m > 0.0 {
                let push = away_unit(pos, s.view.nearest_m, -frame.e_par) * m;
                if p.repulsion_to_the_middle {
                    fr_views += push;
                } else {
                    fr += push;
                }
            }
        }
        if p.repulsion_to_the_middle {
            let surfaces = repelled
                .iter()
                .filter(|s| !threaded(s))
                .map(|s| (s.toward, s.clear_m));
            fr += repulsion_to_the_middle_mps(fr_views, surfaces, p.brake_lag_s, decel);
        }

        // Eq. 1, gated.
        let fa = attraction(rel, &p.attraction, gates);
        let mut vel_cmd = fa + fr + fs;
        if let Some(hold) = hold_along_mps {
            let along = vel_cmd.dot(frame.e_par);
            if along > hold {
                vel_cmd -= frame.e_par * (along - hold);
            }
        }

        // The braking cap along the travel axis.
        let mut braking = false;
        if cap_mps.is_finite() {
            // The cap is on the vehicle's speed: a vehicle above it (its velocity lags
            // its setpoint) is given a setpoint below the cap by `brake_excess_gain`
            // times its excess, so that it comes down to the cap, not just its setpoint.
            let cap_speed = cap_obstacle_par_mps + cap_mps.max(0.0);
            let cut = cap_along(
                &mut vel_cmd,
                frame.e_par,
                vel,
                cap_speed,
                p.brake_excess_gain,
            );
            braking |= cut > 0.0;
        }

        // A still face in the drone's own path, off the travel axis's handling.
        self.path_brake_dir = None;
        let mut path_cut_mps = 0.0;
        let u = if speed_mps > PATH_BRAKE_MIN_SPEED_MPS {
            vel / speed_mps
        } else {
            frame.e_par
        };
        if p.brake_in_path && u.dot(frame.e_par) < PATH_BRAKE_OFF_AXIS_COS {
            let max_m = speed_mps * p.brake_lag_s
                + speed_mps * speed_mps / (2.0 * decel.max(1e-3))
                + reach
                + d0;
            for (i, s) in seen.iter().enumerate() {
                if Some(i) == active_idx || s.moving {
                    continue;
                }
                if path_hit_m(&s.view.members, &obstacles, pos, u, reach, max_m).is_none() {
                    continue;
                }
                if s.ahead_in_corridor()
                    && on_track(s.view, &obstacles, &rel.track_ahead, pos.z, reach)
                {
                    continue;
                }
                // Toward the face's nearest point (its normal, for a wall).
                let cap = stop_speed_mps(s.clear_m - d0, decel, p.brake_lag_s);
                let cut = cap_along(&mut vel_cmd, s.toward, vel, cap, p.brake_excess_gain);
                braking |= cut > 0.0;
                if cut > path_cut_mps {
                    path_cut_mps = cut;
                    self.path_brake_dir = Some(s.toward);
                }
            }
        }

        let status = if fr != DVec3::ZERO {
            Status::Emergency
        } else if braking {
            Status::Braking
        } else if case != EscapeCase::None {
            Status::Escaping
        } else {
            Status::Following
        };
        LawOutput {
            vel_mps: vel_cmd,
            forces: Forces {
                attract_mps: Some(fa),
                repulse_mps: Some(fr),
                escape_mps: Some(fs),
            },
            escape_case: case,
            escape_side: case_side,
            status,
        }
    }
}

/// The `escape` planner.
pub type EscapePlanner = Supervised<EscapeLaw>;

impl EscapePlanner {
    /// An `escape` planner for `ctx` with the constants `params`.
    pub fn new(ctx: &PlannerContext, params: EscapeParams) -> Self {
        Supervised::with_law(ctx, EscapeLaw::new(params))
    }
}

impl crate::planner::bounds::CheckedParams for EscapeParams {
    /// Its attraction and repulsion as theirs; gains 0 to 100 m/s, constants
    /// 0 to 100, times 0 to 60 s (the lag at most 5 s, margins at most 10 s),
    /// distances 0 to 1000 m, `brake_accel_fraction` above 0 to 1,
    /// `urgent_speed_factor` 1 to 10.
    fn check(&self) -> Result<(), String> {
        use crate::planner::bounds::{
            angle, constant, distance, nested, positive_up_to, speed_gain, time, within,
        };
        nested("attraction", self.attraction.check())?;
        nested("repulsion", self.repulsion.check())?;
        constant("c9_per_m", self.c9_per_m)?;
        distance("goal_margin_m", self.goal_margin_m)?;
        within("activation_margin_s", self.activation_margin_s, 0.0, 10.0)?;
        speed_gain("k7_mps", self.k7_mps)?;
        constant("c10_per_m", self.c10_per_m)?;
        speed_gain("k9_mps", self.k9_mps)?;
        constant("k8", self.k8)?;
        constant("c11_s_per_m", self.c11_s_per_m)?;
        constant("c12_per_m", self.c12_per_m)?;
        positive_up_to("brake_accel_fraction", self.brake_accel_fraction, 1.0)?;
        within("brake_lag_s", self.brake_lag_s, 0.0, 5.0)?;
        constant("brake_excess_gain", self.brake_excess_gain)?;
        time("forget_after_s", self.forget_after_s)?;
        within("decide_within_s", self.decide_within_s, 0.0, 10.0)?;
        within("urgent_speed_factor", self.urgent_speed_factor, 1.0, 10.0)?;
        distance("road_wait_margin_m", self.road_wait_margin_m)?;
        angle("turn_swing_rad", self.turn_swing_rad)?;
        distance("passage_clearance_m", self.passage_clearance_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view_moving(vel_mps: DVec3) -> ObstacleView {
        let e = |o: f64| Edge {
            offset_m: o,
            alpha_rad: 0.0,
        };
        let edges = SideEdges {
            left: e(0.5),
            right: e(7.0),
            over: e(2.0),
            under: e(2.0),
        };
        ObstacleView {
            members: vec![1],
            nearest_m: DVec3::new(20.0, 0.0, 10.0),
            d1_m: 20.0,
            beta1_rad: 0.0,
            a_m: 20.0,
            edges,
            seen_edges: edges,
            vel_mps,
            passage: None,
        }
    }

    #[test]
    fn the_side_a_crosser_heads_for_is_no_option_and_a_slow_drift_changes_nothing() {
        // Heading east: left is north (+y).
        let frame = FollowFrame::from_heading(0.0);
        // Crossing toward the left (north) at 5 m/s: left is closed, known and seen.
        let (e, s) = in_front_removed(&view_moving(DVec3::new(-1.0, 5.0, 0.0)), &frame);
        assert_eq!(
            (e.left.offset_m, s.left.offset_m),
            (f64::INFINITY, f64::INFINITY)
        );
        assert_eq!((e.right.offset_m, e.over.offset_m), (7.0, 2.0));
        // So the side chosen is over (2 m at 3 m/s beats 7 m right), not left.
        let lim = crate::types::VehicleLimits::default();
        let c = choose_side_seen(&e, &s, 10.0, &lim, 0.1);
        assert!(c.is_decided());
        assert_eq!(c.best.map(|b| b.side), Some(Side::Over));
        // Toward the right: right is closed.
        let (e, _) = in_front_removed(&view_moving(DVec3::new(0.0, -3.0, 0.0)), &frame);
        assert_eq!((e.left.offset_m, e.right.offset_m), (0.5, f64::INFINITY));
        // Along the road with a drift under CROSSER_ACROSS_MPS: every side stays.
        let v = view_moving(DVec3::new(-8.0, 0.9, 0.0));
        assert_eq!(in_front_removed(&v, &frame).0, v.edges);
    }

    #[test]
    fn a_head_on_mover_whose_estimate_swings_across_is_no_crosser() {
        let frame = FollowFrame::from_heading(0.0);
        // `intruders` seed 4 at 15 m/s under `degraded`: a sphere coming
        // head-on at 8.8 m/s, its estimate (-7.1, -2.6) m/s from a silhouette
        // that shifts as the drone steps right: under half its speed along
        // the axis across, so not a crosser, and its right stays an option.
        let v = view_moving(DVec3::new(-7.15, -2.59, 0.0));
        assert_eq!(crossing_toward(&v, &frame), None);
        assert_eq!(in_front_removed(&v, &frame).0, v.edges);
        // A crosser at 45 degrees is one.
        let v = view_moving(DVec3::new(-4.0, -4.0, 0.0));
        assert_eq!(crossing_toward(&v, &frame), Some(Side::Right));
    }
}
