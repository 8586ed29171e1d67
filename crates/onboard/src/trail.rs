//! The follow track: the trail of follow points the GME has laid down (the
//! road it drove, known from its reports), and where the drone stands on it.
//!
//! Through a turn the drone follows this trail rather than the straight line
//! to the follow point across the corner, and its obstacles are judged in the
//! frame of the trail where the drone is (docs/method.md, "Follow the road").

use std::collections::VecDeque;

use glam::{DVec2, DVec3};

use crate::geometry::closest_on_segment;

/// A new trail point is laid once the follow point has moved this far from
/// the last one, m.
pub const TRAIL_SPACING_M: f64 = 1.0;

/// The trail's direction at a point is taken over this far either side of it
/// (a chord, which smooths the GME estimate's noise), m.
pub const DIRECTION_BASELINE_M: f64 = 3.0;

/// The drone's place on the trail is searched this far behind its last one, m.
const SEARCH_BEHIND_M: f64 = 5.0;

/// The drone's place on the trail is searched this far ahead of its last one
/// (a hairpin's other leg, farther along, is not mistaken for this one), m.
const SEARCH_AHEAD_M: f64 = 40.0;

/// Trail more than this far behind the drone's place is dropped, m.
const KEEP_BEHIND_M: f64 = 50.0;

/// The most trail points kept (20 km at the spacing): a GME that the drone
/// never catches up with cannot grow the trail without end.
const MAX_POINTS: usize = 20_000;

/// Fixes farther apart in time than this are joined by a straight line, s
/// (a report outage: the filter's velocities say little of the road between).
pub const FIX_FILL_MAX_S: f64 = 2.0;

/// Two fixes are filled in along a curve only while they lie within this
/// many times the faster of their speeds (plus [`FIX_FILL_SLACK_MPS`]) times
/// their time apart of each other, dimensionless.
const FIX_FILL_SPEED_FACTOR: f64 = 1.5;

/// Speed added to the fill's reach, m/s.
const FIX_FILL_SLACK_MPS: f64 = 2.0;

/// A fix or a point filled in before it is laid once this far from the last
/// trail point, m (half the spacing: the fill's points come at about the
/// spacing, a slow GME's fixes closer).
pub const FIX_MIN_SPACING_M: f64 = 0.5;

/// The most points laid between two fixes.
const MAX_FILL_PIECES: f64 = 200.0;

/// Points of [`TrackAhead`].
pub const TRACK_AHEAD_POINTS: usize = 33;

/// Spacing of the points of [`TrackAhead`], m (64 m in all: beyond a 40 m lidar).
pub const TRACK_AHEAD_SPACING_M: f64 = 2.0;

/// The path the drone will fly along the follow track from where it is: the
/// trail ahead of its place, shifted by its offset from the trail, the shift
/// fading out over the rejoin distance; beyond the trail's end, on along the
/// GME's heading. Horizontal, world frame, m. Empty: no track (the
/// straight line to the follow point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackAhead {
    points_m: [DVec2; TRACK_AHEAD_POINTS],
    len: usize,
}

impl Default for TrackAhead {
    fn default() -> Self {
        TrackAhead {
            points_m: [DVec2::ZERO; TRACK_AHEAD_POINTS],
            len: 0,
        }
    }
}

impl TrackAhead {
    /// No track.
    pub const NONE: TrackAhead = TrackAhead {
        points_m: [DVec2::ZERO; TRACK_AHEAD_POINTS],
        len: 0,
    };

    /// The points, from the drone on, horizontal, world, m.
    pub fn points_m(&self) -> &[DVec2] {
        &self.points_m[..self.len]
    }

    /// Whether there is no track.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The horizontal distance from `p_m` (world, m) to the path, m
    /// (`f64::INFINITY` with no track).
    ///
    /// ```
    /// use escapefield_onboard::trail::{Trail, TrackAhead};
    /// use glam::{DVec2, DVec3};
    /// let mut t = Trail::new();
    /// for k in 0..=100 { t.push(DVec3::new(k as f64, 0.0, 10.0)); }
    /// let place = t.locate(DVec3::new(10.0, 0.0, 10.0), 3.0).unwrap();
    /// let ahead = t.ahead(&place, DVec2::new(10.0, 0.0), DVec2::X, 20.0, f64::INFINITY);
    /// assert!((ahead.distance_m(DVec3::new(30.0, 4.0, 3.0)) - 4.0).abs() < 1e-9);
    /// ```
    pub fn distance_m(&self, p_m: DVec3) -> f64 {
        self.nearest_point_m(p_m)
            .map_or(f64::INFINITY, |q| p_m.truncate().distance(q))
    }

    /// The path's point nearest `p_m` (world, m), horizontal, world, m
    /// (`None` with no track).
    ///
    /// ```
    /// use escapefield_onboard::trail::Trail;
    /// use glam::{DVec2, DVec3};
    /// let mut t = Trail::new();
    /// for k in 0..=100 { t.push(DVec3::new(k as f64, 0.0, 10.0)); }
    /// let place = t.locate(DVec3::new(10.0, 0.0, 10.0), 3.0).unwrap();
    /// let ahead = t.ahead(&place, DVec2::new(10.0, 0.0), DVec2::X, 20.0, f64::INFINITY);
    /// let q = ahead.nearest_point_m(DVec3::new(30.5, -7.0, 3.0)).unwrap();
    /// assert!((q - DVec2::new(30.5, 0.0)).length() < 1e-9);
    /// ```
    pub fn nearest_point_m(&self, p_m: DVec3) -> Option<DVec2> {
        let p = p_m.truncate().extend(0.0);
        match self.points_m() {
            [] => None,
            [only] => Some(*only),
            pts => pts
                .windows(2)
                .map(|w| {
                    let q = closest_on_segment(p, w[0].extend(0.0), w[1].extend(0.0)).1;
                    (p.distance_squared(q), q.truncate())
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, q)| q),
        }
    }
}

/// Where the drone stands on the trail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPlace {
    /// Arc length of the drone's nearest trail point, m (from the trail's first point ever laid).
    pub s_m: f64,
    /// Arc length of the trail's end (its newest point), m.
    pub end_s_m: f64,
    /// The trail's newest point, horizontal, world frame, m.
    pub end_m: DVec2,
    /// The nearest trail point, horizontal, world frame, m.
    pub point_m: DVec2,
    /// Unit direction of the trail there, horizontal, world frame.
    pub dir: DVec2,
    /// Horizontal distance of the drone from that point, m.
    pub off_track_m: f64,
}

/// The trail of follow points and the drone's progress along it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trail {
    /// Trail points (horizontal, world, m) with their arc lengths, m.
    points: VecDeque<(DVec2, f64)>,
    /// The drone's arc length at the last [`Trail::locate`], m.
    drone_s_m: Option<f64>,
    /// The last fix laid by [`Trail::push_fix`]: (time s, point m, velocity m/s).
    last_fix: Option<(f64, DVec2, DVec2)>,
}

impl Trail {
    /// An empty trail.
    pub fn new() -> Self {
        Trail::default()
    }

    /// Forgets the trail and the drone's place on it.
    pub fn clear(&mut self) {
        self.points.clear();
        self.drone_s_m = None;
        self.last_fix = None;
    }

    /// The number of trail points kept.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether no point has been laid.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Lays the follow point `follow_m` (world, m; its height ignored) if it
    /// lies at least [`TRAIL_SPACING_M`] from the last trail point. Non-finite
    /// points are ignored.
    ///
    /// ```
    /// use escapefield_onboard::trail::Trail;
    /// use glam::DVec3;
    /// let mut t = Trail::new();
    /// for k in 0..=10 {
    ///     t.push(DVec3::new(0.5 * k as f64, 0.0, 10.0));
    /// }
    /// assert_eq!(t.len(), 6); // every 1 m
    /// ```
    pub fn push(&mut self, follow_m: DVec3) {
        let p = follow_m.truncate();
        if !p.is_finite() {
            return;
        }
        self.lay(p, TRAIL_SPACING_M);
    }

    /// Lays the filtered follow point of a GME fix (`follow_m` at fix time
    /// `t_s`, s; world, m, its height ignored) moving at `vel_mps` (world,
    /// m/s): the trail from the last fix to it is filled in along the cubic
    /// Hermite curve through both points with both velocities, one point every
    /// [`TRAIL_SPACING_M`] or so (a fix is laid once [`FIX_MIN_SPACING_M`]
    /// from the last point), so that the trail is the filter's road, not
    /// the estimate extrapolated between reports (which jumps back and aside
    /// at each noisy report and folds the trail). A fix no newer than the last
    /// is ignored; one too far from the last for the time between them (a
    /// filter restart) or more than [`FIX_FILL_MAX_S`] after it is joined by a
    /// straight line. Non-finite input is ignored.
    ///
    /// ```
    /// use escapefield_onboard::trail::Trail;
    /// use glam::DVec3;
    /// let mut t = Trail::new();
    /// let v = DVec3::new(10.0, 0.0, 0.0);
    /// t.push_fix(0.0, DVec3::new(0.0, 0.0, 10.0), v);
    /// t.push_fix(0.3, DVec3::new(3.0, 0.0, 10.0), v);
    /// t.push_fix(0.3, DVec3::new(9.0, 0.0, 10.0), v); // the same fix again: ignored
    /// assert_eq!(t.len(), 4); // 0, 1, 2 and 3 m
    /// ```
    pub fn push_fix(&mut self, t_s: f64, follow_m: DVec3, vel_mps: DVec3) {
        let (p1, v1) = (follow_m.truncate(), vel_mps.truncate());
        if !(t_s.is_finite() && p1.is_finite() && v1.is_finite()) {
            return;
        }
        let Some((t0, p0, v0)) = self.last_fix else {
            self.last_fix = Some((t_s, p1, v1));
            self.lay(p1, FIX_MIN_SPACING_M);
            return;
        };
        let dt = t_s - t0;
        if dt <= 0.0 {
            return;
        }
        self.last_fix = Some((t_s, p1, v1));
        let chord_m = p0.distance(p1);
        let reach_m =
            (v0.length().max(v1.length()) * FIX_FILL_SPEED_FACTOR + FIX_FILL_SLACK_MPS) * dt;
        if dt <= FIX_FILL_MAX_S && chord_m <= reach_m {
            // Hermite basis on u in [0, 1], the tangents scaled by the interval.
            let (m0, m1) = (v0 * dt, v1 * dt);
            let pieces = (chord_m / TRAIL_SPACING_M)
                .floor()
                .clamp(1.0, MAX_FILL_PIECES);
            for k in 1..pieces as usize {
                let u = k as f64 / pieces;
                let (u2, u3) = (u * u, u * u * u);
                let q = p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + m0 * (u3 - 2.0 * u2 + u)
                    + p1 * (-2.0 * u3 + 3.0 * u2)
                    + m1 * (u3 - u2);
                self.lay(q, FIX_MIN_SPACING_M);
            }
        }
        self.lay(p1, FIX_MIN_SPACING_M);
    }

    /// Lays `p` (horizontal, world, m) if it lies at least `min_m` from the
    /// last trail point.
    fn lay(&mut self, p: DVec2, min_m: f64) {
        let s = match self.points.back() {
            None => 0.0,
            Some(&(last, s_last)) => {
                let d = p.distance(last);
                if d < min_m {
                    return;
                }
                s_last + d
            }
        };
        self.points.push_back((p, s));
        while self.points.len() > MAX_POINTS {
            self.points.pop_front();
        }
    }

    /// The path ahead of the drone at `drone_m` (horizontal, world, m) from
    /// its place `place` ([`TrackAhead`]): its offset from the trail fades out
    /// over `rejoin_m`; beyond the trail's end the path goes on along the unit
    /// `heading` (the GME's) for at most `extension_m`.
    pub fn ahead(
        &self,
        place: &TrackPlace,
        drone_m: DVec2,
        heading: DVec2,
        rejoin_m: f64,
        extension_m: f64,
    ) -> TrackAhead {
        self.ahead_and_road(place, drone_m, heading, rejoin_m, extension_m)
            .0
    }

    /// [`Trail::ahead`], and the road ahead: the same path not shifted by the
    /// drone's offset (where the GME drove), in one pass over the trail.
    pub fn ahead_and_road(
        &self,
        place: &TrackPlace,
        drone_m: DVec2,
        heading: DVec2,
        rejoin_m: f64,
        extension_m: f64,
    ) -> (TrackAhead, TrackAhead) {
        let (mut out, mut road) = (TrackAhead::default(), TrackAhead::default());
        if self.points.is_empty() || !drone_m.is_finite() {
            return (out, road);
        }
        let offset = drone_m - place.point_m;
        let rejoin = if rejoin_m.is_finite() && rejoin_m > 0.0 {
            rejoin_m
        } else {
            TRACK_AHEAD_SPACING_M
        };
        let heading = heading.try_normalize().unwrap_or(place.dir);
        let end_s = place.end_s_m.max(place.s_m) + extension_m.max(0.0);
        for k in 0..TRACK_AHEAD_POINTS {
            let d = k as f64 * TRACK_AHEAD_SPACING_M;
            let s = place.s_m + d;
            if k > 0 && s > end_s {
                break;
            }
            out.len = k + 1;
            road.len = k + 1;
            let on_trail = if s <= place.end_s_m {
                self.point_at(s)
            } else if place.s_m > place.end_s_m {
                place.point_m + heading * d
            } else {
                place.end_m + heading * (s - place.end_s_m)
            };
            let fade = (1.0 - d / rejoin).max(0.0);
            out.points_m[k] = on_trail + offset * fade;
            road.points_m[k] = on_trail;
        }
        (out, road)
    }

    /// The point at arc length `s_m`, clamped to the trail (non-empty).
    fn point_at(&self, s_m: f64) -> DVec2 {
        let n = self.points.len();
        let k = self.points.partition_point(|&(_, s)| s <= s_m);
        if k == 0 {
            return self.points[0].0;
        }
        if k >= n {
            return self.points[n - 1].0;
        }
        let (a, sa) = self.points[k - 1];
        let (b, sb) = self.points[k];
        let u = if sb > sa { (s_m - sa) / (sb - sa) } else { 0.0 };
        a.lerp(b, u.clamp(0.0, 1.0))
    }

    /// Where `drone_m` (world, m; height ignored) stands on the trail: its
    /// nearest point within a window around its last place (so that its place
    /// only moves along the trail, and a hairpin's other leg is not taken for
    /// this one), the trail's direction there (the chord from
    /// [`DIRECTION_BASELINE_M`] behind it to `lookahead_m` ahead, at least the
    /// baseline: a turn ahead turns the direction before the drone reaches it),
    /// and how far off it is.
    /// `None` with fewer than two trail points or a non-finite position.
    ///
    /// ```
    /// use escapefield_onboard::trail::Trail;
    /// use glam::DVec3;
    /// let mut t = Trail::new();
    /// for k in 0..=20 { t.push(DVec3::new(k as f64, 0.0, 10.0)); }      // east 20 m,
    /// for k in 1..=20 { t.push(DVec3::new(20.0, k as f64, 10.0)); }     // then north 20 m
    /// let at = t.locate(DVec3::new(10.0, -1.0, 10.0), 3.0).unwrap();
    /// assert!((at.s_m - 10.0).abs() < 1e-9 && (at.off_track_m - 1.0).abs() < 1e-9);
    /// assert!((at.dir.x - 1.0).abs() < 1e-9); // east, before the corner
    /// assert_eq!(at.end_s_m, 40.0);
    /// ```
    pub fn locate(&mut self, drone_m: DVec3, lookahead_m: f64) -> Option<TrackPlace> {
        self.locate_toward(drone_m, lookahead_m, DVec2::ZERO)
    }

    /// [`Trail::locate`], with the trail taken on beyond its end along
    /// `beyond_dir` (horizontal, world; the GME's heading; zero: not taken
    /// on) for the direction: where the look ahead reaches past the trail's
    /// end, the chord runs from the drone's place to that far along the
    /// extension, so that a drone at the end of a trail laid from fixes
    /// (which ends at the newest fix, behind the GME) gets the filter's
    /// heading there rather than the chord of the last few noisy fixes.
    ///
    /// ```
    /// use escapefield_onboard::trail::Trail;
    /// use glam::{DVec2, DVec3};
    /// let mut t = Trail::new();
    /// for k in 0..=10 { t.push(DVec3::new(k as f64, 0.0, 10.0)); }
    /// t.push(DVec3::new(11.0, 1.0, 10.0)); // a noisy last point, 45 degrees off
    /// let east = DVec2::X; // the GME's heading
    /// let at = t.locate_toward(DVec3::new(10.5, 0.0, 10.0), 5.0, east).unwrap();
    /// assert!(at.dir.y.atan2(at.dir.x).to_degrees() < 15.0);
    /// let old = t.locate(DVec3::new(10.5, 0.0, 10.0), 5.0).unwrap();
    /// assert!(old.dir.y.atan2(old.dir.x).to_degrees() > 15.0);
    /// ```
    pub fn locate_toward(
        &mut self,
        drone_m: DVec3,
        lookahead_m: f64,
        beyond_dir: DVec2,
    ) -> Option<TrackPlace> {
        let p = drone_m.truncate();
        let n = self.points.len();
        if n < 2 || !p.is_finite() {
            return None;
        }
        // Drop what lies far behind the drone.
        if let Some(s_last) = self.drone_s_m {
            while self.points.len() > 2 && self.points[1].1 < s_last - KEEP_BEHIND_M {
                self.points.pop_front();
            }
        }
        let n = self.points.len();
        let window = match self.drone_s_m {
            Some(s) => (s - SEARCH_BEHIND_M, s + SEARCH_AHEAD_M),
            None => (f64::NEG_INFINITY, f64::INFINITY),
        };
        // Within the window, else (the drone lost its place) anywhere.
        let (d2, s, q) = self
            .nearest(p, window)
            .or_else(|| self.nearest(p, (f64::NEG_INFINITY, f64::INFINITY)))?;
        let off_track_m = d2.sqrt();
        let end_s = self.points[n - 1].1;
        // At least as far ahead as the drone is off the trail: a drone far
        // off a corner heads down the new road, not along the corner's own
        // short stretch of trail.
        let look = if lookahead_m.is_finite() {
            lookahead_m.max(DIRECTION_BASELINE_M)
        } else {
            DIRECTION_BASELINE_M
        }
        .max(off_track_m);
        // From the drone's place forward (a chord that starts behind it would
        // cut the corner and, for a drone outside a turn, point away from the
        // new road); it reaches behind only as far as the trail ahead is
        // shorter than the baseline.
        let ahead_s = (s + look).min(end_s);
        let past_end_m = s + look - end_s;
        let beyond = beyond_dir.try_normalize().filter(|_| past_end_m > 0.0);
        let chord = if let Some(u) = beyond {
            self.points[n - 1].0 + u * past_end_m - self.point_at(s.min(end_s))
        } else if s > end_s {
            self.points[n - 1].0 - self.points[n - 2].0
        } else {
            let ahead = self.point_at(ahead_s);
            ahead - self.point_at(s.min(ahead_s - DIRECTION_BASELINE_M))
        };
        let dir = chord.try_normalize()?;
        self.drone_s_m = Some(s);
        Some(TrackPlace {
            s_m: s,
            end_s_m: end_s,
            end_m: self.points[n - 1].0,
            point_m: q,
            dir,
            off_track_m,
        })
    }

    /// The trail point nearest to `p` among the segments that reach into the
    /// arc-length window `(lo_s, hi_s)`: (distance^2, arc length, point).
    fn nearest(&self, p: DVec2, (lo_s, hi_s): (f64, f64)) -> Option<(f64, f64, DVec2)> {
        let n = self.points.len();
        let mut best: Option<(f64, f64, DVec2)> = None;
        for k in 0..n - 1 {
            let (a, sa) = self.points[k];
            let (b, sb) = self.points[k + 1];
            if sb < lo_s || sa > hi_s {
                continue;
            }
            let ab = b - a;
            let len2 = ab.length_squared();
            let mut u = if len2 > 0.0 {
                (p - a).dot(ab) / len2
            } else {
                0.0
            };
            // Only the last segment reaches on beyond the trail's end (a drone
            // ahead of the follow point); none reaches back before its start.
            u = if k + 2 == n {
                u.max(0.0)
            } else {
                u.clamp(0.0, 1.0)
            };
            let q = a + ab * u;
            let d2 = p.distance_squared(q);
            if best.is_none_or(|(bd, _, _)| d2 < bd) {
                best = Some((d2, sa + (sb - sa) * u, q));
            }
        }
        best
    }
}
