//! The GME estimate from its sampled position reports.
//!
//! [`GmeEstimator`] runs a constant-velocity Kalman filter (one per world
//! axis, sharing one covariance because every axis sees the same report
//! times) on the reports, in order of their fix times. Reports may arrive
//! late, out of order, twice, or with NaN/inf coordinates: invalid and
//! duplicate ones are ignored, a late one is slotted in and the filter is
//! re-run over the short history it keeps. [`GmeEstimator::estimate`]
//! extrapolates the filtered state to the time asked for with the velocity
//! estimate.
//!
//! Outliers (a GNSS fix some tens of metres off) are gated: a report
//! farther from the one taken nearest it in time than the GME can have
//! driven in between, by more than `outlier_gate_min_m`, is set aside; when
//! [`REACQUIRE_REPORTS`] set-aside reports in a row agree with each other
//! (the GME really is elsewhere), the filter restarts on them.

use std::collections::VecDeque;

use glam::DVec3;

/// A position report of the GME, as it reaches the drone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmeReport {
    /// Time of the position fix, s (on the drone's clock).
    pub t_s: f64,
    /// Reported ground position, m (z is the ground, normally 0).
    pub pos_m: DVec3,
}

/// The GME state estimated at some time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmeEstimate {
    /// Time the estimate is for, s.
    pub t_s: f64,
    /// Whether any report has arrived yet.
    pub valid: bool,
    /// Estimated position at `t_s` (extrapolated from the last report), m.
    pub pos_m: DVec3,
    /// Estimated velocity, m/s.
    pub vel_mps: DVec3,
    /// Heading: direction of the velocity, counter-clockwise from east, rad;
    /// kept from before while the GME is slower than about 0.5 m/s.
    pub heading_rad: f64,
    /// Age of the newest report, s.
    pub age_s: f64,
    /// The newest report is older than the stale limit (3 s): hold position.
    pub stale: bool,
}

/// Settings of [`GmeEstimator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmeEstimatorConfig {
    /// The estimate is stale once the newest fix is older than this, s
    /// (default 3.0: ten missed reports at the paper's 0.3 s period).
    pub stale_after_s: f64,
    /// Standard deviation of a reported coordinate the filter assumes, m
    /// (default 0.5: a consumer GNSS fix).
    pub meas_noise_m: f64,
    /// Standard deviation of the GME's acceleration the filter allows, m/s^2
    /// (default 2.0: below the GME's 3 m/s^2 limit, a vehicle mostly drives steadily; 3.0 lets 0.5 m noise swing the heading by 11 deg at 10 m/s).
    pub accel_noise_mps2: f64,
    /// Standard deviation of the velocity before any report, m/s (default
    /// 30.0: anything a ground vehicle does, so the second report sets it).
    pub initial_speed_std_mps: f64,
    /// Below this speed the heading is kept from before, m/s (default 0.5).
    pub min_heading_speed_mps: f64,
    /// Heading before any report was fast enough to give one, rad (default 0: east).
    pub initial_heading_rad: f64,
    /// How many reports the filter keeps to re-run over when one arrives
    /// late (default 32: about 10 s at 0.3 s).
    pub history_len: usize,
    /// The outlier gate allows a report this far beyond the GME's reach
    /// from the report taken nearest it in time, m (default 8: several
    /// times a consumer GNSS fix's noise); 0 turns the gate off (every
    /// valid report is taken, as before the gate existed).
    pub outlier_gate_min_m: f64,
    /// The GME's reach between two reports is this times its estimated
    /// speed (plus 2 m/s) times their time apart (default 1.25: the filter's
    /// speed lags an accelerating GME).
    pub outlier_gate_speed_factor: f64,
    /// Within this long of the report taken nearest in time the gate's reach
    /// is the speed's alone, s (default 1); beyond it the reach also allows
    /// the GME to have accelerated at `outlier_gate_accel_mps2` for the
    /// time past it, so that a gap (a report outage) widens the gate
    /// without opening it.
    pub outlier_gate_fresh_s: f64,
    /// The acceleration the gate allows the GME beyond `outlier_gate_fresh_s`,
    /// m/s^2 (default 5: above a road vehicle's 3 to 4 m/s^2 of braking or
    /// acceleration); infinite opens the gate after a gap, as before it was
    /// kept closed.
    pub outlier_gate_accel_mps2: f64,
}

/// The gate applies once the filter holds this many reports (its speed is known).
const GATE_AFTER_REPORTS: usize = 3;
/// Speed added to the scaled estimate in the outlier gate's reach, m/s.
const GATE_SPEED_SLACK_MPS: f64 = 2.0;
/// Set-aside reports in a row that, agreeing with each other, restart the filter.
pub const REACQUIRE_REPORTS: usize = 3;
/// Set-aside reports agree when within this of each other plus the GME's
/// top speed times their time apart, m.
const REACQUIRE_AGREE_M: f64 = 8.0;
/// The top speed of a ground vehicle the agreement allows for, m/s.
const REACQUIRE_SPEED_MPS: f64 = 60.0;

impl Default for GmeEstimatorConfig {
    /// The defaults given on each field.
    fn default() -> Self {
        GmeEstimatorConfig {
            stale_after_s: 3.0,
            meas_noise_m: 0.5,
            accel_noise_mps2: 2.0,
            initial_speed_std_mps: 30.0,
            min_heading_speed_mps: 0.5,
            initial_heading_rad: 0.0,
            history_len: 32,
            outlier_gate_min_m: 8.0,
            outlier_gate_speed_factor: 1.25,
            outlier_gate_fresh_s: 1.0,
            outlier_gate_accel_mps2: 5.0,
        }
    }
}

/// The filter's state after the reports up to `t_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FilterState {
    /// Time of the newest fix folded in, s.
    t_s: f64,
    /// Position, m.
    pos_m: DVec3,
    /// Velocity, m/s.
    vel_mps: DVec3,
    /// Covariance of one axis [[pp, pv], [pv, vv]] (m^2, m^2/s, m^2/s^2).
    cov: [f64; 3],
    /// Heading of the last update fast enough to give one, rad.
    heading_rad: f64,
}

/// Estimates the GME's position, velocity and heading from its position reports.
#[derive(Debug, Clone)]
pub struct GmeEstimator {
    cfg: GmeEstimatorConfig,
    history: VecDeque<GmeReport>,
    state: Option<FilterState>,
    /// The newest (at most [`REACQUIRE_REPORTS`]) reports set aside by the
    /// outlier gate since the last one taken.
    set_aside: Vec<GmeReport>,
    outliers: u64,
}

impl GmeEstimator {
    /// A new estimator with no report yet.
    ///
    /// ```
    /// use escapefield_onboard::gme::{GmeEstimator, GmeEstimatorConfig};
    /// let est = GmeEstimator::new(GmeEstimatorConfig::default());
    /// assert!(!est.estimate(0.0).valid);
    /// ```
    pub fn new(cfg: GmeEstimatorConfig) -> Self {
        GmeEstimator {
            cfg,
            history: VecDeque::new(),
            state: None,
            set_aside: Vec::new(),
            outliers: 0,
        }
    }

    /// The settings in use.
    ///
    /// ```
    /// use escapefield_onboard::gme::{GmeEstimator, GmeEstimatorConfig};
    /// let est = GmeEstimator::new(GmeEstimatorConfig::default());
    /// assert_eq!(est.config().stale_after_s, 3.0);
    /// ```
    pub fn config(&self) -> &GmeEstimatorConfig {
        &self.cfg
    }

    /// Folds in one report. Reports with a non-finite time or coordinate and
    /// repeats of a fix time already held are ignored; a report older than
    /// the newest one is slotted into the history and the filter re-run.
    ///
    /// ```
    /// use escapefield_onboard::gme::{GmeEstimator, GmeEstimatorConfig, GmeReport};
    /// use glam::DVec3;
    /// let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    /// est.push(GmeReport { t_s: 0.0, pos_m: DVec3::ZERO });
    /// est.push(GmeReport { t_s: 0.3, pos_m: DVec3::new(3.0, 0.0, 0.0) });
    /// est.push(GmeReport { t_s: 0.6, pos_m: DVec3::new(6.0, 0.0, 0.0) });
    /// let e = est.estimate(0.6);
    /// assert!((e.vel_mps.x - 10.0).abs() < 0.5); // 3 m every 0.3 s
    /// ```
    pub fn push(&mut self, report: GmeReport) {
        if !(report.t_s.is_finite() && report.pos_m.is_finite()) {
            return;
        }
        if self
            .history
            .iter()
            .any(|r| (r.t_s - report.t_s).abs() < 1e-9)
        {
            return;
        }
        if self.is_outlier(&report) {
            self.outliers += 1;
            self.set_aside.push(report);
            if self.set_aside.len() > REACQUIRE_REPORTS {
                // Only the newest few can restart the filter: a flood is not kept.
                self.set_aside.remove(0);
            }
            let n = self.set_aside.len();
            if n >= REACQUIRE_REPORTS && agree(&self.set_aside[n - REACQUIRE_REPORTS..]) {
                // The GME really is elsewhere: restart on the reports that say so.
                let again = self.set_aside.split_off(n - REACQUIRE_REPORTS);
                self.set_aside.clear();
                self.history = again.into();
                self.rerun();
            }
            return;
        }
        self.set_aside.clear();
        let newest = self.history.back().map(|r| r.t_s);
        match newest {
            Some(t_newest) if report.t_s < t_newest => {
                let idx = self.history.partition_point(|r| r.t_s < report.t_s);
                self.history.insert(idx, report);
                self.trim();
                self.rerun();
            }
            _ => {
                self.history.push_back(report);
                self.trim();
                self.state = Some(self.step(self.state, &report));
            }
        }
    }

    /// The estimate at `t_s`: the filtered position extrapolated with the
    /// filtered velocity (for at most `stale_after_s`), the heading of that
    /// velocity (the last one while slower than `min_heading_speed_mps`).
    /// Before any report `valid` is false and `stale` true. Always finite.
    ///
    /// ```
    /// use escapefield_onboard::gme::{GmeEstimator, GmeEstimatorConfig, GmeReport};
    /// use glam::DVec3;
    /// let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    /// for k in 0..10 {
    ///     let t = 0.3 * k as f64;
    ///     est.push(GmeReport { t_s: t, pos_m: DVec3::new(0.0, 5.0 * t, 0.0) });
    /// }
    /// let e = est.estimate(2.7 + 1.0); // 1 s after the last fix at y = 13.5
    /// assert!((e.pos_m.y - 18.5).abs() < 0.1);
    /// assert!((e.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 0.01); // north
    /// assert!(!e.stale);
    /// ```
    pub fn estimate(&self, t_s: f64) -> GmeEstimate {
        let Some(s) = self.state else {
            return GmeEstimate {
                t_s: if t_s.is_finite() { t_s } else { 0.0 },
                valid: false,
                pos_m: DVec3::ZERO,
                vel_mps: DVec3::ZERO,
                heading_rad: self.cfg.initial_heading_rad,
                age_s: 0.0,
                stale: true,
            };
        };
        let newest_t = self.history.back().map_or(s.t_s, |r| r.t_s);
        let t = if t_s.is_finite() { t_s } else { newest_t };
        let horizon = finite_or(self.cfg.stale_after_s, 3.0).max(0.0);
        let dt = (t - s.t_s).clamp(-horizon, horizon);
        let pos_m = s.pos_m + s.vel_mps * dt;
        let age_s = (t - newest_t).max(0.0);
        GmeEstimate {
            t_s: t,
            valid: true,
            pos_m,
            vel_mps: s.vel_mps,
            heading_rad: s.heading_rad,
            age_s,
            stale: age_s > self.cfg.stale_after_s,
        }
    }

    /// Reports the outlier gate has set aside so far.
    pub fn outliers(&self) -> u64 {
        self.outliers
    }

    /// Whether `r` falls outside the outlier gate (once the filter holds
    /// [`GATE_AFTER_REPORTS`] reports): farther from the report
    /// taken nearest it in time than the GME can have driven in between
    /// (`outlier_gate_speed_factor` times the estimated speed plus 2 m/s,
    /// over their time apart, and beyond `outlier_gate_fresh_s` the distance
    /// gained accelerating at `outlier_gate_accel_mps2` for the time past it)
    /// plus `outlier_gate_min_m`. A chord is never longer than its arc, so a
    /// turn, however sharp, stays inside.
    fn is_outlier(&self, r: &GmeReport) -> bool {
        let min_m = finite_or(self.cfg.outlier_gate_min_m, 0.0);
        // Only once the speed is known: after the first reports the
        // filter has none yet.
        let (Some(p), true) = (
            self.state,
            min_m > 0.0 && self.history.len() >= GATE_AFTER_REPORTS,
        ) else {
            return false;
        };
        let Some(near) = self
            .history
            .iter()
            .min_by(|a, b| (a.t_s - r.t_s).abs().total_cmp(&(b.t_s - r.t_s).abs()))
        else {
            return false;
        };
        let dt = (r.t_s - near.t_s).abs();
        let past_fresh_s = (dt - finite_or(self.cfg.outlier_gate_fresh_s, 0.0).max(0.0)).max(0.0);
        let accel_m = if past_fresh_s > 0.0 {
            let accel = self.cfg.outlier_gate_accel_mps2;
            if !(accel >= 0.0 && accel.is_finite()) {
                // No bound on the acceleration: after a gap the gate is open.
                return false;
            }
            0.5 * accel * past_fresh_s * past_fresh_s
        } else {
            0.0
        };
        let speed_mps = p.vel_mps.truncate().length();
        let reach_mps = finite_or(self.cfg.outlier_gate_speed_factor, 1.25).max(1.0) * speed_mps
            + GATE_SPEED_SLACK_MPS;
        let reach_m = reach_mps * dt + accel_m + min_m;
        (r.pos_m - near.pos_m).truncate().length() > reach_m
    }

    fn trim(&mut self) {
        let cap = self.cfg.history_len.max(2);
        while self.history.len() > cap {
            self.history.pop_front();
        }
    }

    /// Re-runs the filter over the history, keeping the heading held so far
    /// as the starting one.
    fn rerun(&mut self) {
        let held = self.state.map(|s| s.heading_rad);
        let mut state: Option<FilterState> = None;
        for r in &self.history {
            let seeded = state.or_else(|| {
                held.map(|h| FilterState {
                    t_s: f64::NAN,
                    pos_m: DVec3::ZERO,
                    vel_mps: DVec3::ZERO,
                    cov: [0.0; 3],
                    heading_rad: h,
                })
            });
            state = Some(self.step(seeded, r));
        }
        self.state = state;
    }

    /// One filter step: `prev` (a state with a NaN time only carries a held heading).
    fn step(&self, prev: Option<FilterState>, r: &GmeReport) -> FilterState {
        let var_m = finite_or(self.cfg.meas_noise_m, 0.5).powi(2).max(1e-6);
        let held_heading = prev.map_or(self.cfg.initial_heading_rad, |p| p.heading_rad);
        let init = |heading_rad| FilterState {
            t_s: r.t_s,
            pos_m: r.pos_m,
            vel_mps: DVec3::ZERO,
            cov: [
                var_m,
                0.0,
                finite_or(self.cfg.initial_speed_std_mps, 30.0).powi(2),
            ],
            heading_rad,
        };
        let Some(p) = prev.filter(|p| p.t_s.is_finite()) else {
            return init(held_heading);
        };
        let dt = r.t_s - p.t_s;
        if dt.is_nan() || dt <= 0.0 {
            return p;
        }
        // Predict with a piecewise-constant acceleration of std accel_noise_mps2.
        let qa = finite_or(self.cfg.accel_noise_mps2, 3.0).powi(2);
        let [pp, pv, vv] = p.cov;
        let pp1 = pp + 2.0 * dt * pv + dt * dt * vv + qa * dt.powi(4) / 4.0;
        let pv1 = pv + dt * vv + qa * dt.powi(3) / 2.0;
        let vv1 = vv + qa * dt * dt;
        let pos_pred = p.pos_m + p.vel_mps * dt;
        // Update with the position.
        let s = pp1 + var_m;
        let (k0, k1) = (pp1 / s, pv1 / s);
        let innov = r.pos_m - pos_pred;
        let pos_m = pos_pred + innov * k0;
        let vel_mps = p.vel_mps + innov * k1;
        let cov = [(1.0 - k0) * pp1, (1.0 - k0) * pv1, vv1 - k1 * pv1];
        if !(pos_m.is_finite() && vel_mps.is_finite() && cov.iter().all(|c| c.is_finite())) {
            return init(held_heading);
        }
        let speed = vel_mps.truncate().length();
        let heading_rad = if speed >= self.cfg.min_heading_speed_mps && speed > 0.0 {
            vel_mps.y.atan2(vel_mps.x)
        } else {
            held_heading
        };
        FilterState {
            t_s: r.t_s,
            pos_m,
            vel_mps,
            cov,
            heading_rad,
        }
    }
}

/// Whether consecutive reports lie within [`REACQUIRE_AGREE_M`] plus the
/// top speed's reach of each other.
fn agree(reports: &[GmeReport]) -> bool {
    reports.windows(2).all(|w| {
        let reach_m = REACQUIRE_AGREE_M + REACQUIRE_SPEED_MPS * (w[1].t_s - w[0].t_s).abs();
        (w[1].pos_m - w[0].pos_m).truncate().length() <= reach_m
    })
}

/// `x` if finite, else `fallback`.
fn finite_or(x: f64, fallback: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        fallback
    }
}
