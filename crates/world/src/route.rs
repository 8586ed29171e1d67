//! Driving a polyline: where a vehicle is at time t when it follows waypoints
//! at a planned speed with bounded acceleration.
//!
//! Used for the GME (a ground path, z = 0) and for path-driven moving
//! obstacles (3-D). The semantics are those of the scenario file:
//! - the vehicle moves at the plan's speed from t = 0 (no ramp at the start);
//! - after t = 0 its speed follows the plan with |acceleration| <= `max_accel_mps2`
//!   (`f64::INFINITY` = instant speed changes);
//! - corners are sharp turns on the corner point (`turn_radius_m` = 0) or arcs
//!   tangent to both segments inside the corner, the radius shrunk where the
//!   arc would not fit (each arc may use at most half of a shared segment);
//! - at the last waypoint it stops and stays: it brakes at `max_accel_mps2` so as
//!   to stop exactly on the end point, and if it cannot (too fast too close at
//!   t = 0) it is clamped to the end point.
//!
//! The motion is precomputed as pieces of constant acceleration, so
//! [`Route::sample`] is a cheap, pure function of t for any t (hours included).

use glam::DVec3;

/// Points closer than this are one point, m.
const SAME_POINT_M: f64 = 1e-9;
/// Corners turning by less than this are straight, rad.
const STRAIGHT_RAD: f64 = 1e-9;
/// Speed differences below this are equal speeds, m/s.
const SAME_SPEED_MPS: f64 = 1e-9;
/// Time steps below this are no step, s.
const TINY_S: f64 = 1e-12;

/// The planned speed of a vehicle over time.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedPlan {
    /// A constant speed, m/s.
    Constant(f64),
    /// (t_s, speed_mps) points, increasing in time: linear between them, held
    /// before the first and after the last.
    Profile(Vec<(f64, f64)>),
}

impl SpeedPlan {
    /// Planned speed at `t_s`, m/s.
    pub fn speed_mps(&self, t_s: f64) -> f64 {
        match self {
            SpeedPlan::Constant(v) => *v,
            SpeedPlan::Profile(p) => {
                let Some(&(t0, v0)) = p.first() else {
                    return 0.0;
                };
                if t_s <= t0 {
                    return v0;
                }
                for w in p.windows(2) {
                    let ((ta, va), (tb, vb)) = (w[0], w[1]);
                    if t_s <= tb {
                        return if tb > ta {
                            va + (vb - va) * (t_s - ta) / (tb - ta)
                        } else {
                            vb
                        };
                    }
                }
                p.last().map_or(0.0, |&(_, v)| v)
            }
        }
    }

    /// Slope of the plan on the interval starting at `t_s` (right derivative), m/s²,
    /// and the next time the slope changes after `t_s` (infinite when never).
    fn slope_and_next_knot(&self, t_s: f64) -> (f64, f64) {
        let SpeedPlan::Profile(p) = self else {
            return (0.0, f64::INFINITY);
        };
        let Some(&(t0, _)) = p.first() else {
            return (0.0, f64::INFINITY);
        };
        if t_s < t0 {
            return (0.0, t0);
        }
        for w in p.windows(2) {
            let ((ta, va), (tb, vb)) = (w[0], w[1]);
            if t_s < tb {
                let slope = if tb > ta { (vb - va) / (tb - ta) } else { 0.0 };
                return (slope, tb);
            }
        }
        (0.0, f64::INFINITY)
    }
}

/// Where the vehicle is at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteSample {
    /// Position, m.
    pub pos_m: DVec3,
    /// Velocity, m/s.
    pub vel_mps: DVec3,
    /// Speed along the route, m/s (>= 0).
    pub speed_mps: f64,
    /// Heading of the horizontal velocity (ENU: 0 = east, counter-clockwise), rad;
    /// the route's direction where the vehicle stands still.
    pub heading_rad: f64,
    /// Distance driven along the route, m.
    pub dist_m: f64,
    /// Whether it has stopped at the end point for good.
    pub finished: bool,
}

/// One geometric piece of the route.
#[derive(Debug, Clone, Copy)]
enum Shape {
    /// A straight segment from `start` along the unit vector `dir`.
    Line { start: DVec3, dir: DVec3 },
    /// A circular arc: `center + radius (cos(s/r) u + sin(s/r) w)`, u and w orthonormal.
    Arc {
        center: DVec3,
        radius_m: f64,
        u: DVec3,
        w: DVec3,
    },
}

#[derive(Debug, Clone, Copy)]
struct Piece {
    /// Distance along the route where the piece starts, m.
    s0_m: f64,
    /// Length of the piece, m.
    len_m: f64,
    shape: Shape,
}

impl Piece {
    /// Position and unit tangent at `ds` metres into the piece.
    fn at(&self, ds_m: f64) -> (DVec3, DVec3) {
        let ds_m = ds_m.clamp(0.0, self.len_m);
        match self.shape {
            Shape::Line { start, dir } => (start + dir * ds_m, dir),
            Shape::Arc {
                center,
                radius_m,
                u,
                w,
            } => {
                let (sin, cos) = (ds_m / radius_m).sin_cos();
                (center + radius_m * (cos * u + sin * w), -sin * u + cos * w)
            }
        }
    }
}

/// One piece of the motion in time: constant acceleration from (t0, s0, v0).
#[derive(Debug, Clone, Copy)]
struct Motion {
    t0_s: f64,
    s0_m: f64,
    v0_mps: f64,
    accel_mps2: f64,
}

/// A vehicle driving a polyline: geometry plus precomputed motion.
#[derive(Debug, Clone)]
pub struct Route {
    pieces: Vec<Piece>,
    length_m: f64,
    /// Start point (used when the route has no length).
    origin: DVec3,
    /// Motion pieces, increasing in `t0_s`; the last one lasts forever.
    motion: Vec<Motion>,
    /// Time at which the vehicle stops at the end for good (infinite if never), s.
    finish_s: f64,
}

impl Route {
    /// A route through `points` (m), driven with `speed` from t = 0, speed changes
    /// bounded by `max_accel_mps2` (m/s², may be infinite), corners rounded with
    /// `turn_radius_m` (m, 0 = sharp).
    ///
    /// Repeated points are merged; fewer than two distinct points give a route
    /// of no length on which the vehicle stands at `points[0]` (or the origin).
    pub fn new(
        points: &[DVec3],
        speed: SpeedPlan,
        max_accel_mps2: f64,
        turn_radius_m: f64,
    ) -> Route {
        let mut pts: Vec<DVec3> = Vec::with_capacity(points.len());
        for &p in points {
            if pts
                .last()
                .is_none_or(|q: &DVec3| q.distance(p) > SAME_POINT_M)
            {
                pts.push(p);
            }
        }
        let origin = pts.first().copied().unwrap_or(DVec3::ZERO);
        let pieces = build_pieces(&pts, turn_radius_m.max(0.0));
        let length_m = pieces.last().map_or(0.0, |p| p.s0_m + p.len_m);
        let accel = if max_accel_mps2 > 0.0 {
            max_accel_mps2
        } else {
            f64::INFINITY
        };
        let (motion, finish_s) = plan_motion(&speed, accel, length_m);
        Route {
            pieces,
            length_m,
            origin,
            motion,
            finish_s,
        }
    }

    /// Length of the route along its (rounded) path, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Time at which the vehicle has stopped at the end point for good, s
    /// (infinite if it never gets there).
    pub fn finish_time_s(&self) -> f64 {
        self.finish_s
    }

    /// Where the vehicle is at `t_s` (times before 0 give the start).
    pub fn sample(&self, t_s: f64) -> RouteSample {
        let t_s = if t_s.is_nan() { 0.0 } else { t_s.max(0.0) };
        let finished = t_s >= self.finish_s;
        let (dist_m, speed_mps) = if finished {
            (self.length_m, 0.0)
        } else {
            let i = self
                .motion
                .partition_point(|m| m.t0_s <= t_s)
                .saturating_sub(1);
            match self.motion.get(i) {
                Some(m) => {
                    let dt = t_s - m.t0_s;
                    let v = (m.v0_mps + m.accel_mps2 * dt).max(0.0);
                    let s = m.s0_m + m.v0_mps * dt + 0.5 * m.accel_mps2 * dt * dt;
                    (s.clamp(0.0, self.length_m), v)
                }
                None => (0.0, 0.0),
            }
        };
        let (pos_m, dir) = self.at_distance(dist_m);
        let vel_mps = dir * speed_mps;
        let heading_from = if vel_mps.truncate().length() > 0.0 {
            vel_mps
        } else {
            dir
        };
        RouteSample {
            pos_m,
            vel_mps,
            speed_mps,
            heading_rad: heading_from.y.atan2(heading_from.x),
            dist_m,
            finished,
        }
    }

    /// Position and unit tangent at `dist_m` along the route.
    fn at_distance(&self, dist_m: f64) -> (DVec3, DVec3) {
        if self.pieces.is_empty() {
            return (self.origin, DVec3::X);
        }
        let i = self
            .pieces
            .partition_point(|p| p.s0_m <= dist_m)
            .saturating_sub(1);
        let p = &self.pieces[i];
        p.at(dist_m - p.s0_m)
    }
}

/// Lines and corner arcs through distinct points.
fn build_pieces(pts: &[DVec3], turn_radius_m: f64) -> Vec<Piece> {
    let n = pts.len();
    if n < 2 {
        return Vec::new();
    }
    let seg_len: Vec<f64> = pts.windows(2).map(|w| w[0].distance(w[1])).collect();
    let seg_dir: Vec<DVec3> = pts
        .windows(2)
        .map(|w| (w[1] - w[0]) / w[0].distance(w[1]))
        .collect();
    // corner k (1..n-1) at pts[k]: tangent length and arc, if any
    struct Corner {
        tangent_m: f64,
        arc: Option<(DVec3, f64, DVec3, DVec3, f64)>, // center, radius, u, w, angle
    }
    let mut corners: Vec<Corner> = Vec::with_capacity(n);
    corners.push(Corner {
        tangent_m: 0.0,
        arc: None,
    });
    for k in 1..n - 1 {
        let (d1, d2) = (seg_dir[k - 1], seg_dir[k]);
        let angle = d1.dot(d2).clamp(-1.0, 1.0).acos();
        let mut c = Corner {
            tangent_m: 0.0,
            arc: None,
        };
        if turn_radius_m > 0.0 && angle > STRAIGHT_RAD && angle < std::f64::consts::PI - 1e-6 {
            // room on each side: a whole end segment, half of a shared one
            let room_in = if k == 1 {
                seg_len[0]
            } else {
                0.5 * seg_len[k - 1]
            };
            let room_out = if k == n - 2 {
                seg_len[k]
            } else {
                0.5 * seg_len[k]
            };
            let half_tan = (0.5 * angle).tan();
            let tangent_m = (turn_radius_m * half_tan).min(room_in).min(room_out);
            let radius_m = tangent_m / half_tan;
            if radius_m > SAME_POINT_M {
                let a = pts[k] - d1 * tangent_m;
                let bis = (d2 - d1).normalize();
                let center = pts[k] + bis * (radius_m * radius_m + tangent_m * tangent_m).sqrt();
                let u = (a - center) / radius_m;
                // w: the direction of motion at the arc's start, made exactly orthogonal to u
                let w = (d1 - u * d1.dot(u)).normalize();
                c = Corner {
                    tangent_m,
                    arc: Some((center, radius_m, u, w, angle)),
                };
            }
        }
        corners.push(c);
    }
    corners.push(Corner {
        tangent_m: 0.0,
        arc: None,
    });

    let mut pieces = Vec::with_capacity(2 * n);
    let mut s = 0.0;
    for i in 0..n - 1 {
        let cut_start = corners[i].tangent_m;
        let cut_end = corners[i + 1].tangent_m;
        let len = (seg_len[i] - cut_start - cut_end).max(0.0);
        if len > 0.0 {
            pieces.push(Piece {
                s0_m: s,
                len_m: len,
                shape: Shape::Line {
                    start: pts[i] + seg_dir[i] * cut_start,
                    dir: seg_dir[i],
                },
            });
            s += len;
        }
        if let Some((center, radius_m, u, w, angle)) = corners[i + 1].arc {
            let len = radius_m * angle;
            pieces.push(Piece {
                s0_m: s,
                len_m: len,
                shape: Shape::Arc {
                    center,
                    radius_m,
                    u,
                    w,
                },
            });
            s += len;
        }
    }
    pieces
}

/// Smallest root in (0, horizon] of `a τ² + b τ + c = 0`, if any.
fn first_root(a: f64, b: f64, c: f64, horizon: f64) -> Option<f64> {
    let roots: Vec<f64> = if a.abs() < 1e-15 {
        if b.abs() < 1e-15 {
            vec![]
        } else {
            vec![-c / b]
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            vec![]
        } else {
            let sq = disc.sqrt();
            // numerically stable pair
            let q = -0.5 * (b + b.signum() * sq);
            if q == 0.0 {
                vec![0.0]
            } else {
                vec![q / a, c / q]
            }
        }
    };
    roots
        .into_iter()
        .filter(|&r| r > TINY_S && r <= horizon)
        .fold(None, |best: Option<f64>, r| {
            Some(best.map_or(r, |b| b.min(r)))
        })
}

/// Pieces of constant acceleration for driving `length_m` metres with `plan`,
/// and the time of the final stop (infinite if never).
fn plan_motion(plan: &SpeedPlan, accel: f64, length_m: f64) -> (Vec<Motion>, f64) {
    let mut motion = Vec::new();
    let (mut t, mut s, mut v) = (0.0_f64, 0.0_f64, plan.speed_mps(0.0).max(0.0));
    if length_m <= 0.0 {
        return (
            vec![Motion {
                t0_s: 0.0,
                s0_m: 0.0,
                v0_mps: 0.0,
                accel_mps2: 0.0,
            }],
            0.0,
        );
    }
    let instant = accel.is_infinite();
    // pieces per knot are few; this bounds the loop whatever rounding does
    let knots = match plan {
        SpeedPlan::Profile(p) => p.len(),
        SpeedPlan::Constant(_) => 0,
    };
    let max_pieces = 8 * knots + 64;
    for _ in 0..max_pieces {
        let (slope, next_knot) = plan.slope_and_next_knot(t);
        let vp = plan.speed_mps(t).max(0.0);
        if instant {
            v = vp;
        }
        // the acceleration the tracking asks for, and when that stops holding
        let (a, mode_end) = if instant || (v - vp).abs() <= SAME_SPEED_MPS {
            v = vp;
            if !instant && slope > accel {
                (accel, next_knot)
            } else if !instant && slope < -accel {
                (-accel, next_knot)
            } else {
                (slope, next_knot)
            }
        } else if v < vp {
            let catch = if accel > slope {
                (vp - v) / (accel - slope)
            } else {
                f64::INFINITY
            };
            (accel, (t + catch).min(next_knot))
        } else {
            let catch = if accel > -slope {
                (v - vp) / (accel + slope)
            } else {
                f64::INFINITY
            };
            (-accel, (t + catch).min(next_knot))
        };
        // the plan's speed may reach 0 while tracking: the vehicle then stands
        let (a, mode_end) = if a < 0.0 && v + a * (mode_end - t) < 0.0 {
            (a, t + v / -a)
        } else {
            (a, mode_end)
        };
        let horizon = mode_end - t;
        // braking point: s + v²/(2A) reaches the end (A infinite: s reaches it)
        let stop_m = |sv: f64, vv: f64| {
            if instant {
                sv
            } else {
                sv + vv * vv / (2.0 * accel)
            }
        };
        if stop_m(s, v) >= length_m - SAME_POINT_M {
            // brake now (or, if too late, brake and clamp at the end)
            return finish_braking(motion, t, s, v, accel, length_m);
        }
        let (qa, qb, qc) = if instant {
            (0.5 * a, v, s - length_m)
        } else {
            (
                0.5 * a + a * a / (2.0 * accel),
                v + a * v / accel,
                s + v * v / (2.0 * accel) - length_m,
            )
        };
        motion.push(Motion {
            t0_s: t,
            s0_m: s,
            v0_mps: v,
            accel_mps2: a,
        });
        if let Some(tau) = first_root(qa, qb, qc, horizon) {
            let (s1, v1) = (s + v * tau + 0.5 * a * tau * tau, (v + a * tau).max(0.0));
            return finish_braking(motion, t + tau, s1, v1, accel, length_m);
        }
        if horizon.is_infinite() {
            // a steady state that never reaches the end (standing still)
            return (motion, f64::INFINITY);
        }
        let tau = horizon.max(TINY_S);
        s += v * tau + 0.5 * a * tau * tau;
        v = (v + a * tau).max(0.0);
        t += tau;
    }
    // rounding kept the loop from settling: hold the last state
    motion.push(Motion {
        t0_s: t,
        s0_m: s,
        v0_mps: 0.0,
        accel_mps2: 0.0,
    });
    (motion, f64::INFINITY)
}

/// Appends braking from (t, s, v) at `accel` to a stop on the end point; where
/// the stop would overshoot, the vehicle is clamped to the end when it gets there.
fn finish_braking(
    mut motion: Vec<Motion>,
    t: f64,
    s: f64,
    v: f64,
    accel: f64,
    length_m: f64,
) -> (Vec<Motion>, f64) {
    let remaining_m = (length_m - s).max(0.0);
    if accel.is_infinite() || v <= 0.0 {
        return (motion, t);
    }
    let stop_m = v * v / (2.0 * accel);
    let tau = if stop_m <= remaining_m + SAME_POINT_M {
        v / accel
    } else {
        // cannot stop in time: brake anyway, reach the end with speed left, clamp there
        first_root(-0.5 * accel, v, -remaining_m, f64::INFINITY).unwrap_or(0.0)
    };
    if remaining_m > 0.0 {
        motion.push(Motion {
            t0_s: t,
            s0_m: s,
            v0_mps: v,
            accel_mps2: -accel,
        });
    }
    (motion, t + tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-9;

    fn straight() -> Vec<DVec3> {
        vec![DVec3::new(5.0, 0.0, 0.0), DVec3::new(105.0, 0.0, 0.0)]
    }

    #[test]
    fn straight_route_at_constant_speed() {
        let r = Route::new(&straight(), SpeedPlan::Constant(10.0), 3.0, 0.0);
        assert!((r.length_m() - 100.0).abs() < EPS);
        let s = r.sample(0.0);
        assert_eq!(s.pos_m, DVec3::new(5.0, 0.0, 0.0));
        assert_eq!(s.speed_mps, 10.0);
        // 10 m/s for 2.5 s: 25 m from the start
        let s = r.sample(2.5);
        assert!((s.pos_m - DVec3::new(30.0, 0.0, 0.0)).length() < EPS);
        assert!((s.vel_mps - DVec3::new(10.0, 0.0, 0.0)).length() < EPS);
        assert_eq!(s.heading_rad, 0.0);
        assert!(!s.finished);
    }

    #[test]
    fn stops_exactly_at_the_end_and_stays() {
        // braking from 10 m/s at 3 m/s² takes 10²/(2·3) = 16.67 m and 3.33 s:
        // it starts at s = 83.33 m, at t = 8.333 s, and stops at t = 11.667 s
        let r = Route::new(&straight(), SpeedPlan::Constant(10.0), 3.0, 0.0);
        let brake_start_s = (100.0 - 100.0 / 6.0) / 10.0;
        assert!((r.finish_time_s() - (brake_start_s + 10.0 / 3.0)).abs() < 1e-9);
        let mid = r.sample(brake_start_s + 1.0);
        assert!((mid.speed_mps - 7.0).abs() < 1e-9);
        for t in [11.7, 20.0, 3600.0, 36_000.0] {
            let s = r.sample(t);
            assert!(s.finished);
            assert_eq!(s.speed_mps, 0.0);
            assert!((s.pos_m - DVec3::new(105.0, 0.0, 0.0)).length() < 1e-9);
            assert_eq!(s.dist_m, 100.0);
        }
        // never beyond the end on the way
        let mut t = 0.0;
        while t < 20.0 {
            assert!(r.sample(t).pos_m.x <= 105.0 + 1e-9);
            t += 0.001;
        }
    }

    #[test]
    fn l_route_with_a_sharp_corner() {
        let pts = [
            DVec3::ZERO,
            DVec3::new(50.0, 0.0, 0.0),
            DVec3::new(50.0, 50.0, 0.0),
        ];
        let r = Route::new(&pts, SpeedPlan::Constant(10.0), 3.0, 0.0);
        assert!((r.length_m() - 100.0).abs() < EPS);
        assert!((r.sample(4.0).pos_m - DVec3::new(40.0, 0.0, 0.0)).length() < EPS);
        // the corner at t = 5 s, then north at the same speed
        let s = r.sample(6.0);
        assert!((s.pos_m - DVec3::new(50.0, 10.0, 0.0)).length() < EPS);
        assert!((s.vel_mps - DVec3::new(0.0, 10.0, 0.0)).length() < EPS);
        assert!((s.heading_rad - std::f64::consts::FRAC_PI_2).abs() < EPS);
    }

    #[test]
    fn arc_keeps_its_radius_and_the_speed() {
        let pts = [
            DVec3::ZERO,
            DVec3::new(100.0, 0.0, 0.0),
            DVec3::new(100.0, 100.0, 0.0),
        ];
        let r = Route::new(&pts, SpeedPlan::Constant(10.0), 3.0, 20.0);
        // a quarter circle of radius 20 replaces 2 × 20 m of corner: 160 + 10π
        let arc_len = 20.0 * std::f64::consts::FRAC_PI_2;
        assert!((r.length_m() - (160.0 + arc_len)).abs() < 1e-9);
        let center = DVec3::new(80.0, 20.0, 0.0);
        let (t_in, t_out) = (8.0, 8.0 + arc_len / 10.0);
        let mut t = t_in;
        while t <= t_out {
            let s = r.sample(t);
            assert!((s.pos_m.distance(center) - 20.0).abs() < 1e-9, "t {t}");
            assert!((s.speed_mps - 10.0).abs() < 1e-12);
            // velocity tangent to the circle
            assert!((s.vel_mps.dot(s.pos_m - center)).abs() < 1e-6);
            t += 0.01;
        }
        // half way round, heading 45°
        let s = r.sample(0.5 * (t_in + t_out));
        assert!((s.heading_rad - std::f64::consts::FRAC_PI_4).abs() < 1e-9);
    }

    #[test]
    fn arc_radius_shrinks_to_fit_short_segments() {
        // a 10 m middle leg: each corner may use 5 m, so the radius is 5 m, not 50
        let pts = [
            DVec3::ZERO,
            DVec3::new(100.0, 0.0, 0.0),
            DVec3::new(100.0, 10.0, 0.0),
            DVec3::new(200.0, 10.0, 0.0),
        ];
        let r = Route::new(&pts, SpeedPlan::Constant(5.0), 3.0, 50.0);
        let expected = 95.0 + 2.0 * 5.0 * std::f64::consts::FRAC_PI_2 + 95.0;
        assert!((r.length_m() - expected).abs() < 1e-9);
        let s = r.sample(19.0 + 5.0 * std::f64::consts::FRAC_PI_2 / 5.0);
        // at the end of the first arc it heads north at x = 100
        assert!((s.pos_m - DVec3::new(100.0, 5.0, 0.0)).length() < 1e-9);
    }

    #[test]
    fn speed_profile_is_followed_within_the_acceleration_bound() {
        // the plan asks for 5 → 20 m/s in 2 s (7.5 m/s²); the bound is 3 m/s²
        let plan = SpeedPlan::Profile(vec![
            (0.0, 5.0),
            (10.0, 5.0),
            (12.0, 20.0),
            (40.0, 20.0),
            (41.0, 8.0),
        ]);
        let pts = [
            DVec3::ZERO,
            DVec3::new(300.0, 0.0, 0.0),
            DVec3::new(300.0, 300.0, 0.0),
            DVec3::new(600.0, 300.0, 0.0),
        ];
        let r = Route::new(&pts, plan.clone(), 3.0, 30.0);
        assert_eq!(r.sample(0.0).speed_mps, 5.0);
        let dt = 0.005;
        let mut prev = r.sample(0.0);
        let mut t = dt;
        let (mut max_accel, mut max_speed) = (0.0_f64, 0.0_f64);
        while t < r.finish_time_s() + 5.0 {
            let s = r.sample(t);
            max_accel = max_accel.max((s.speed_mps - prev.speed_mps).abs() / dt);
            max_speed = max_speed.max(s.speed_mps);
            // distance grows by speed × time
            let ds = s.dist_m - prev.dist_m;
            assert!(ds >= -1e-12 && ds <= 20.0 * dt + 1e-9, "t {t}: ds {ds}");
            prev = s;
            t += dt;
        }
        assert!(max_accel <= 3.0 + 1e-6, "max accel {max_accel}");
        assert!(max_speed <= 20.0 + 1e-12, "max speed {max_speed}");
        assert!(max_speed > 19.99, "reaches 20 m/s: {max_speed}");
        // catching up from 5 m/s at 3 m/s² starting at t = 10: at t = 12 it is at 11 m/s
        assert!((r.sample(12.0).speed_mps - 11.0).abs() < 1e-9);
        assert!(r.sample(r.finish_time_s()).finished);
        assert!((r.sample(1e5).dist_m - r.length_m()).abs() < 1e-12);
    }

    #[test]
    fn infinite_acceleration_changes_speed_at_once() {
        let plan = SpeedPlan::Profile(vec![(0.0, 2.0), (1.0, 2.0), (1.0 + 1e-9, 4.0)]);
        let r = Route::new(&straight(), plan, f64::INFINITY, 0.0);
        assert!((r.sample(2.0).dist_m - (2.0 + 4.0)).abs() < 1e-6);
        // stops at the end without braking: 100 m reached at t = 1 + 98/4 = 25.5 s
        assert!((r.finish_time_s() - 25.5).abs() < 1e-6);
        let s = r.sample(25.4);
        assert_eq!(s.speed_mps, 4.0);
        assert!(r.sample(25.6).finished);
    }

    #[test]
    fn too_fast_too_close_is_clamped_to_the_end() {
        // 20 m/s on a 10 m route cannot stop in time at 3 m/s² (needs 66.7 m)
        let pts = [DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0)];
        let r = Route::new(&pts, SpeedPlan::Constant(20.0), 3.0, 0.0);
        for i in 0..200 {
            assert!(r.sample(i as f64 * 0.01).pos_m.x <= 10.0 + 1e-12);
        }
        assert!(r.sample(1.0).finished);
        assert_eq!(r.sample(1.0).pos_m, DVec3::new(10.0, 0.0, 0.0));
    }

    #[test]
    fn three_dimensional_path_and_degenerate_routes() {
        let pts = [
            DVec3::new(0.0, 0.0, 10.0),
            DVec3::new(0.0, 0.0, 20.0),
            DVec3::new(0.0, 0.0, 20.0),
        ];
        let r = Route::new(&pts, SpeedPlan::Constant(2.0), f64::INFINITY, 0.0);
        assert!((r.length_m() - 10.0).abs() < EPS);
        let s = r.sample(2.0);
        assert!((s.pos_m - DVec3::new(0.0, 0.0, 14.0)).length() < EPS);
        assert!(s.heading_rad.is_finite());
        let single = Route::new(
            &[DVec3::new(1.0, 2.0, 3.0)],
            SpeedPlan::Constant(2.0),
            3.0,
            0.0,
        );
        let s = single.sample(5.0);
        assert_eq!(s.pos_m, DVec3::new(1.0, 2.0, 3.0));
        assert!(s.finished);
        let empty = Route::new(&[], SpeedPlan::Constant(2.0), 3.0, 0.0);
        assert_eq!(empty.sample(1.0).pos_m, DVec3::ZERO);
    }

    /// Samples taken close together in time agree with each other: the
    /// distance driven grows by the mean sampled speed times the step, the
    /// position moves by that distance (the chord of an arc a hair less), and
    /// the sampled velocity is the rate of change of the sampled position.
    #[test]
    fn samples_close_in_time_agree_on_distance_position_and_velocity() {
        let pts = [
            DVec3::ZERO,
            DVec3::new(100.0, 0.0, 0.0),
            DVec3::new(100.0, 100.0, 0.0),
        ];
        let r = Route::new(
            &pts,
            SpeedPlan::Profile(vec![(0.0, 3.0), (20.0, 12.0)]),
            1.0,
            10.0,
        );
        let dt = 0.01;
        let end = r.finish_time_s() + 1.0;
        let steps = (end / dt).ceil() as usize;
        let mut prev = r.sample(0.0);
        for k in 1..=steps {
            let t = k as f64 * dt;
            let s = r.sample(t);
            let ds = s.dist_m - prev.dist_m;
            assert!(ds >= 0.0, "t = {t:.2}: drove back {ds} m");
            let expected = 0.5 * (s.speed_mps + prev.speed_mps) * dt;
            // exact for a speed linear over the step; the speed's slope (at
            // most the 1 m/s² limit either way) may change within it
            assert!(
                (ds - expected).abs() <= 0.5 * dt * dt + 1e-9,
                "t = {t:.2}: drove {ds} m, mean speed times step {expected} m"
            );
            let moved = (s.pos_m - prev.pos_m).length();
            assert!(
                moved <= ds + 1e-9 && moved >= 0.999 * ds - 1e-9,
                "t = {t:.2}: moved {moved} m for {ds} m along the route"
            );
            if k < steps {
                let next = r.sample(t + dt);
                let rate = (next.pos_m - prev.pos_m) / (2.0 * dt);
                // the velocity changes at most at the centripetal plus the
                // tangential acceleration, which bounds the central difference's error
                let accel = s.speed_mps * s.speed_mps / 10.0 + 1.0;
                assert!(
                    (rate - s.vel_mps).length() <= 0.5 * accel * dt + 1e-6,
                    "t = {t:.2}: velocity {} m/s, position changes at {rate} m/s",
                    s.vel_mps
                );
            }
            prev = s;
        }
        assert!(prev.finished && (prev.dist_m - r.length_m()).abs() < 1e-9);
    }

    /// Brute-force reference: speed rate-limited toward the plan and below the
    /// braking envelope, integrated with a small step.
    fn reference(
        plan: &SpeedPlan,
        accel: f64,
        length_m: f64,
        t_end: f64,
        dt: f64,
    ) -> Vec<(f64, f64, f64)> {
        let (mut t, mut s, mut v) = (0.0, 0.0, plan.speed_mps(0.0));
        let mut out = vec![(t, s, v)];
        while t < t_end {
            t += dt;
            let v_old = v;
            v += (plan.speed_mps(t) - v).clamp(-accel * dt, accel * dt);
            v = v.min((2.0 * accel * (length_m - s).max(0.0)).sqrt());
            s = (s + 0.5 * (v + v_old) * dt).min(length_m);
            out.push((t, s, v));
        }
        out
    }

    #[test]
    fn random_plans_match_a_brute_force_integration() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut checked = 0;
        for case in 0..100 {
            let accel = rng.random_range(0.5..6.0);
            let mut t = 0.0;
            let plan = SpeedPlan::Profile(
                (0..rng.random_range(1..6))
                    .map(|_| {
                        let p = (t, rng.random_range(0.5..30.0));
                        t += rng.random_range(0.5..15.0);
                        p
                    })
                    .collect(),
            );
            let length_m = rng.random_range(20.0..600.0);
            if plan.speed_mps(0.0).powi(2) / (2.0 * accel) >= length_m {
                continue; // cannot stop in time: clamped, see too_fast_too_close_is_clamped_to_the_end
            }
            let pts = [DVec3::ZERO, DVec3::new(length_m, 0.0, 0.0)];
            let r = Route::new(&pts, plan.clone(), accel, 0.0);
            let t_end = r.finish_time_s().min(200.0) + 2.0;
            checked += 1;
            let dt = 1e-4;
            for (k, &(t, s_ref, v_ref)) in reference(&plan, accel, length_m, t_end, dt)
                .iter()
                .enumerate()
            {
                if k % 500 != 0 {
                    continue;
                }
                let got = r.sample(t);
                assert!(
                    (got.speed_mps - v_ref).abs() < 0.05,
                    "case {case} t {t}: v {} vs {v_ref}",
                    got.speed_mps
                );
                assert!(
                    (got.dist_m - s_ref).abs() < 0.05,
                    "case {case} t {t}: s {} vs {s_ref}",
                    got.dist_m
                );
            }
        }
        assert!(checked >= 70, "only {checked} cases could stop in time");
    }
}
