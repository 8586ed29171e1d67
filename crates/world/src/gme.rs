//! The GME (the ground vehicle the drone follows): where it truly is, and the
//! position reports of it that reach the drone.
//!
//! The GME drives its ground path (z = 0) as a [`Route`]. Its reports are
//! fixed every `follow.report_period_s` (the first at t = 0), arrive
//! `follow.report_latency_s` later, are each lost with probability
//! `follow.report_loss`, and carry Gaussian noise of std `follow.report_noise_m`
//! on x and y (z stays 0). The randomness of report k depends only on the seed
//! and k, so the same seed gives the same reports whatever the poll times.
//!
//! The faults a real link adds (`follow.report_latency_jitter_s`,
//! `outlier_fraction` and `outlier_m`, `report_outages_s`) draw from a
//! stream of their own, so that a scenario without them gets the very
//! reports it got before they existed.

use escapefield_scenario::{in_windows, FollowCfg, GmeSpeed, Scenario};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::route::{Route, RouteSample, SpeedPlan};

/// A report arriving within this much after a poll time counts as arrived, s
/// (so that a poll at a time accumulated from steps, 0.29999999999999993, still
/// receives the report due at 0.3).
pub const ARRIVAL_TOLERANCE_S: f64 = 1e-9;

/// The GME: its route and how it drives it.
#[derive(Debug, Clone)]
pub struct Gme {
    route: Route,
}

impl Gme {
    /// The GME of a scenario: `gme.path` at z = 0, its speed plan, its
    /// acceleration bound and its corner radius.
    pub fn from_scenario(s: &Scenario) -> Gme {
        let points: Vec<DVec3> = s.gme.path.iter().map(|p| p.extend(0.0)).collect();
        let speed = match &s.gme.speed {
            GmeSpeed::Constant(v) => SpeedPlan::Constant(*v),
            GmeSpeed::Profile(p) => SpeedPlan::Profile(p.clone()),
        };
        Gme {
            route: Route::new(&points, speed, s.gme.max_accel_mps2, s.gme.turn_radius_m),
        }
    }

    /// The GME's true state at `t_s` (position m, velocity m/s, heading rad, ...).
    pub fn state(&self, t_s: f64) -> RouteSample {
        self.route.sample(t_s)
    }

    /// The route the GME drives.
    pub fn route(&self) -> &Route {
        &self.route
    }
}

/// One position report of the GME as the drone receives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportSample {
    /// Time the position was fixed (measured on the GME), s.
    pub t_fix_s: f64,
    /// Reported position, m (noised x and y; z = 0).
    pub pos_m: DVec3,
}

/// The link that carries GME position reports to the drone.
#[derive(Debug, Clone)]
pub struct ReportChannel {
    period_s: f64,
    latency_s: f64,
    loss: f64,
    noise_m: f64,
    jitter_s: f64,
    outlier_fraction: f64,
    outlier_m: f64,
    outages_s: Vec<[f64; 2]>,
    rng: ChaCha8Rng,
    /// The faults' own stream.
    fault_rng: ChaCha8Rng,
    /// Index of the next report not yet delivered (or dropped).
    next_k: u64,
    /// The faults of report `next_k`, once drawn.
    next_faults: Option<ReportFaults>,
    /// Arrival time of the last report delivered or dropped, s.
    last_arrival_s: f64,
}

/// What the link does to one report.
#[derive(Debug, Clone, Copy)]
struct ReportFaults {
    /// When it arrives, s.
    arrival_s: f64,
    /// Whether it is an outlier, and in which direction (rad, ENU).
    outlier_dir_rad: Option<f64>,
}

/// Seeds the faults' stream apart from the reports' own.
const FAULT_STREAM: u64 = 0x6A09_E667_F3BC_C908;

impl ReportChannel {
    /// A channel with the period, latency, loss, noise and faults of `cfg`,
    /// its randomness seeded with `seed`.
    pub fn new(cfg: &FollowCfg, seed: u64) -> ReportChannel {
        ReportChannel {
            period_s: cfg.report_period_s,
            latency_s: cfg.report_latency_s,
            loss: cfg.report_loss.clamp(0.0, 1.0),
            noise_m: cfg.report_noise_m.max(0.0),
            jitter_s: cfg.report_latency_jitter_s.max(0.0),
            outlier_fraction: cfg.outlier_fraction.clamp(0.0, 1.0),
            outlier_m: cfg.outlier_m.max(0.0),
            outages_s: cfg.report_outages_s.clone(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            fault_rng: ChaCha8Rng::seed_from_u64(seed ^ FAULT_STREAM),
            next_k: 0,
            next_faults: None,
            last_arrival_s: f64::NEG_INFINITY,
        }
    }

    /// Fix time of report k, s.
    fn fix_time_s(&self, k: u64) -> f64 {
        k as f64 * self.period_s
    }

    /// The faults of report `next_k` (drawn once, in order of k).
    fn faults_of_next(&mut self) -> ReportFaults {
        if let Some(f) = self.next_faults {
            return f;
        }
        let u_jitter = self.fault_rng.random::<f64>();
        let u_outlier = self.fault_rng.random::<f64>();
        let u_dir = self.fault_rng.random::<f64>();
        let due_s = self.fix_time_s(self.next_k) + self.latency_s + self.jitter_s * u_jitter;
        let f = ReportFaults {
            // In order: a report never overtakes the one before it.
            arrival_s: due_s.max(self.last_arrival_s),
            outlier_dir_rad: (u_outlier < self.outlier_fraction)
                .then_some(u_dir * std::f64::consts::TAU),
        };
        self.next_faults = Some(f);
        f
    }

    /// All reports that arrive in (previous poll, `t_s`], oldest first (lost
    /// ones left out). Polls are expected at non-decreasing times; an earlier
    /// time returns nothing.
    pub fn poll(&mut self, t_s: f64, gme: &Gme) -> Vec<ReportSample> {
        let mut out = Vec::new();
        if self.period_s.is_nan() || self.period_s <= 0.0 || !t_s.is_finite() {
            return out;
        }
        loop {
            let faults = self.faults_of_next();
            if faults.arrival_s > t_s + ARRIVAL_TOLERANCE_S {
                break;
            }
            self.next_faults = None;
            self.last_arrival_s = faults.arrival_s;
            let t_fix_s = self.fix_time_s(self.next_k);
            self.next_k += 1;
            // every report draws the same numbers, lost or not, in order of k
            let lost = self.rng.random::<f64>() < self.loss;
            let nx: f64 = self.rng.sample(StandardNormal);
            let ny: f64 = self.rng.sample(StandardNormal);
            if lost || in_windows(&self.outages_s, faults.arrival_s) {
                continue;
            }
            let p = gme.state(t_fix_s).pos_m;
            let mut pos_m = DVec3::new(p.x + self.noise_m * nx, p.y + self.noise_m * ny, 0.0);
            if let Some(a) = faults.outlier_dir_rad {
                pos_m += DVec3::new(a.cos(), a.sin(), 0.0) * self.outlier_m;
            }
            out.push(ReportSample { t_fix_s, pos_m });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use escapefield_scenario::parse_str;

    fn scenario(follow: &str) -> Scenario {
        let text = format!(
            "name = \"g\"\nseed = 9\n[follow]\n{follow}\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\nspeed_mps = 10.0\n"
        );
        parse_str(&text, "g.toml").unwrap()
    }

    #[test]
    fn gme_drives_its_path_on_the_ground() {
        let s = scenario("");
        let g = Gme::from_scenario(&s);
        let st = g.state(3.0);
        assert!((st.pos_m - DVec3::new(35.0, 0.0, 0.0)).length() < 1e-9);
        assert!((st.vel_mps - DVec3::new(10.0, 0.0, 0.0)).length() < 1e-9);
        assert_eq!(g.state(0.0).pos_m, DVec3::new(5.0, 0.0, 0.0));
        assert!((g.route().length_m() - 795.0).abs() < 1e-9);
    }

    #[test]
    fn reports_every_period_exact_positions_without_noise() {
        let s = scenario("report_period_s = 0.3");
        let g = Gme::from_scenario(&s);
        let mut ch = ReportChannel::new(&s.follow, s.seed);
        let first = ch.poll(0.0, &g);
        assert_eq!(
            first,
            vec![ReportSample {
                t_fix_s: 0.0,
                pos_m: DVec3::new(5.0, 0.0, 0.0)
            }]
        );
        // polled every 0.05 s, summed up as a simulator would: 0.3, 0.6, 0.9 arrive by t = 1.0
        let mut t = 0.0;
        let mut got = Vec::new();
        for _ in 0..20 {
            t += 0.05;
            got.extend(ch.poll(t, &g));
        }
        let fixes: Vec<f64> = got.iter().map(|r| r.t_fix_s).collect();
        assert_eq!(fixes.len(), 3, "{fixes:?}");
        for (r, k) in got.iter().zip(1..) {
            assert!((r.t_fix_s - 0.3 * k as f64).abs() < 1e-12);
            assert!((r.pos_m.x - (5.0 + 10.0 * r.t_fix_s)).abs() < 1e-9);
            assert_eq!(r.pos_m.z, 0.0);
        }
    }

    #[test]
    fn latency_delays_arrival_not_the_fix() {
        let s = scenario("report_period_s = 1.0\nreport_latency_s = 0.5");
        let g = Gme::from_scenario(&s);
        let mut ch = ReportChannel::new(&s.follow, s.seed);
        assert!(ch.poll(0.4, &g).is_empty());
        let r = ch.poll(0.5, &g);
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].t_fix_s, 0.0);
        assert!(ch.poll(1.49, &g).is_empty());
        let r = ch.poll(1.5, &g);
        assert_eq!((r.len(), r[0].t_fix_s), (1, 1.0));
        assert!((r[0].pos_m.x - 15.0).abs() < 1e-9);
    }

    #[test]
    fn same_seed_same_reports_whatever_the_poll_times() {
        let s = scenario("report_loss = 0.3\nreport_noise_m = 0.5");
        let g = Gme::from_scenario(&s);
        let mut coarse = ReportChannel::new(&s.follow, s.seed);
        let mut fine = ReportChannel::new(&s.follow, s.seed);
        let a: Vec<ReportSample> = (1..=60).flat_map(|i| coarse.poll(i as f64, &g)).collect();
        let b: Vec<ReportSample> = (0..=60_000)
            .flat_map(|i| fine.poll(i as f64 * 1e-3, &g))
            .collect();
        assert_eq!(a, b);
        let mut other = ReportChannel::new(&s.follow, s.seed + 1);
        let c: Vec<ReportSample> = (1..=60).flat_map(|i| other.poll(i as f64, &g)).collect();
        assert_ne!(a, c);
    }

    #[test]
    fn loss_and_noise_have_their_statistics() {
        let s = scenario("report_period_s = 0.1\nreport_loss = 0.25\nreport_noise_m = 2.0");
        let g = Gme::from_scenario(&s);
        let mut ch = ReportChannel::new(&s.follow, s.seed);
        let got = ch.poll(2000.0, &g); // 20 001 reports fixed
        let sent = 20_001.0;
        let kept = got.len() as f64 / sent;
        assert!((kept - 0.75).abs() < 0.01, "kept {kept}");
        let (mut sx, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for r in &got {
            let truth = g.state(r.t_fix_s).pos_m;
            let (ex, ey) = (r.pos_m.x - truth.x, r.pos_m.y - truth.y);
            sx += ex;
            sxx += ex * ex;
            syy += ey * ey;
        }
        let n = got.len() as f64;
        assert!((sx / n).abs() < 0.05, "mean {}", sx / n);
        assert!(
            ((sxx / n).sqrt() - 2.0).abs() < 0.05,
            "std x {}",
            (sxx / n).sqrt()
        );
        assert!(
            ((syy / n).sqrt() - 2.0).abs() < 0.05,
            "std y {}",
            (syy / n).sqrt()
        );
    }

    /// Polls at 20 Hz up to `until_s`, returning (arrival time, report).
    fn arrivals(s: &Scenario, until_s: f64) -> Vec<(f64, ReportSample)> {
        let g = Gme::from_scenario(s);
        let mut ch = ReportChannel::new(&s.follow, s.seed);
        let mut out = Vec::new();
        for k in 0..=(until_s * 20.0) as u64 {
            let t = k as f64 * 0.05;
            out.extend(ch.poll(t, &g).into_iter().map(|r| (t, r)));
        }
        out
    }

    #[test]
    fn an_outage_loses_the_reports_due_in_it_and_leaves_the_others_as_they_were() {
        let plain = scenario(
            "report_noise_m = 1.0
report_loss = 0.2",
        );
        let cut = scenario(
            "report_noise_m = 1.0
report_loss = 0.2
report_outages_s = [[2.0, 5.0]]",
        );
        let a = arrivals(&plain, 10.0);
        let b = arrivals(&cut, 10.0);
        assert!(b.iter().all(|(t, _)| !(2.0..=5.0).contains(t)));
        let outside: Vec<_> = a.iter().filter(|(t, _)| !(2.0..=5.0).contains(t)).collect();
        assert_eq!(outside.len(), b.len());
        for (x, y) in outside.iter().zip(&b) {
            assert_eq!(x.1, y.1, "the same report, noise and all");
        }
    }

    #[test]
    fn outliers_lie_outlier_m_off_the_truth() {
        let s = scenario(
            "outlier_fraction = 1.0
outlier_m = 30.0",
        );
        let g = Gme::from_scenario(&s);
        let got = arrivals(&s, 5.0);
        assert!(got.len() > 10);
        for (_, r) in &got {
            let off = (r.pos_m - g.state(r.t_fix_s).pos_m).length();
            assert!((off - 30.0).abs() < 1e-9, "off by {off}");
        }
        let none = scenario(
            "outlier_fraction = 0.0
outlier_m = 30.0",
        );
        assert!(arrivals(&none, 5.0)
            .iter()
            .all(|(_, r)| (r.pos_m - g.state(r.t_fix_s).pos_m).length() < 1e-9));
    }

    #[test]
    fn jitter_delays_each_report_within_its_bound_and_keeps_them_in_order() {
        let s = scenario(
            "report_latency_s = 0.1
report_latency_jitter_s = 0.4",
        );
        let got = arrivals(&s, 20.0);
        let mut late_ones = 0;
        for w in got.windows(2) {
            assert!(w[1].1.t_fix_s > w[0].1.t_fix_s, "in order of their fixes");
        }
        for (t, r) in &got {
            let latency = t - r.t_fix_s;
            // Polled every 0.05 s; a report may wait for the one before it.
            assert!(
                (0.1 - 1e-9..=0.1 + 0.4 + 0.3 + 0.05).contains(&latency),
                "{latency}"
            );
            if latency > 0.3 {
                late_ones += 1;
            }
        }
        assert!(late_ones > 5, "the jitter shows: {late_ones}");
        let same_fixes: Vec<f64> = arrivals(&scenario("report_latency_s = 0.1"), 30.0)
            .iter()
            .map(|(_, r)| r.t_fix_s)
            .take(got.len())
            .collect();
        let fixes: Vec<f64> = got.iter().map(|(_, r)| r.t_fix_s).collect();
        assert_eq!(fixes, same_fixes, "every report still arrives");
    }
}
