//! The benchmark's fault profiles (`bench --faults nominal,degraded,harsh`):
//! what a real flight adds to a generated scene, set through the scenario's
//! own keys, and how a run's collision is put down to a cause.
//!
//! | profile | lidar noise | beam dropout | report loss | report latency | report noise | outliers | wind (gusts) | outages |
//! |---|---|---|---|---|---|---|---|---|
//! | `nominal` | 0 | 0 | 0 | 0 | 0 | none | none | none |
//! | `degraded` | 5 cm | 15 % | 30 % | 0.1 s | 0.5 m | none | 4 m/s (2 m/s) | none |
//! | `harsh` | 10 cm | 30 % | 50 % | 0.3 s | 1 m | 1 %, 30 m off | 8 m/s (3 m/s) | one 1 s sensor outage, one 3 s GME outage |
//!
//! The wind blows from a direction, and the outages start at times, drawn
//! from the scenario's seed and name (the same scene gets the same faults
//! under every planner).

use escapefield_onboard::pilot::FailsafeConfig;
use escapefield_onboard::planner::Status;
use escapefield_scenario::{MotionCfg, Scenario};
use escapefield_sim::log::{CollisionWith, RunLog};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A fault profile of the benchmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FaultProfile {
    /// The generated scene as it is: exact sensor, every report on time.
    Nominal,
    /// A poor day: noisy lidar, lossy late reports, a steady wind.
    Degraded,
    /// A bad day: worse, with outliers and one outage of each link.
    Harsh,
}

/// The sensor outage of `harsh`, s.
pub const HARSH_SENSOR_OUTAGE_S: f64 = 1.0;
/// The GME report outage of `harsh`, s.
pub const HARSH_REPORT_OUTAGE_S: f64 = 3.0;
/// Outages start no earlier than this, s (after the climb).
const OUTAGE_EARLIEST_S: f64 = 8.0;
/// Outages end at least this long before the scenario does, s.
const OUTAGE_BEFORE_END_S: f64 = 5.0;
/// A collision up to this long after a fault window ends is put down to it, s.
const AFTER_WINDOW_S: f64 = 3.0;
/// A failsafe is expected to act from its threshold plus this, s (a control period and a bit).
const FAILSAFE_SLACK_S: f64 = 0.1;

impl FaultProfile {
    /// Every profile, mildest first.
    pub const ALL: [FaultProfile; 3] = [
        FaultProfile::Nominal,
        FaultProfile::Degraded,
        FaultProfile::Harsh,
    ];

    /// The profile's name in `--faults`, the summary and `runs.csv`.
    pub fn name(&self) -> &'static str {
        match self {
            FaultProfile::Nominal => "nominal",
            FaultProfile::Degraded => "degraded",
            FaultProfile::Harsh => "harsh",
        }
    }

    /// The profile named `name`.
    pub fn from_name(name: &str) -> Option<FaultProfile> {
        FaultProfile::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Puts the profile's faults into `s` (nothing for `nominal`); the
    /// scenario's name gets the profile's as a suffix.
    pub fn apply(&self, s: &mut Scenario) {
        let (noise_m, dropout, loss, latency_s, report_noise_m, wind_mps, gust_mps) = match self {
            FaultProfile::Nominal => return,
            FaultProfile::Degraded => (0.05, 0.15, 0.30, 0.1, 0.5, 4.0, 2.0),
            FaultProfile::Harsh => (0.10, 0.30, 0.50, 0.3, 1.0, 8.0, 3.0),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed ^ fnv1a(s.name.as_bytes()));
        s.sensor.noise_std_m = noise_m;
        s.sensor.dropout = dropout;
        s.follow.report_loss = loss;
        s.follow.report_latency_s = latency_s;
        s.follow.report_noise_m = report_noise_m;
        let dir_rad = rng.random::<f64>() * std::f64::consts::TAU;
        s.wind.mean_mps = DVec3::new(dir_rad.cos(), dir_rad.sin(), 0.0) * wind_mps;
        s.wind.gust_std_mps = gust_mps;
        if *self == FaultProfile::Harsh {
            s.follow.outlier_fraction = 0.01;
            s.follow.outlier_m = 30.0;
            let mut window = |len_s: f64| {
                let latest = (s.duration_s - OUTAGE_BEFORE_END_S - len_s).max(OUTAGE_EARLIEST_S);
                let t0 = OUTAGE_EARLIEST_S + rng.random::<f64>() * (latest - OUTAGE_EARLIEST_S);
                [t0, t0 + len_s]
            };
            s.sensor.outages_s = vec![window(HARSH_SENSOR_OUTAGE_S)];
            s.follow.report_outages_s = vec![window(HARSH_REPORT_OUTAGE_S)];
        }
        s.name = format!("{}-{}", s.name, self.name());
        s.description = format!("{} Faults: {}.", s.description, self.name());
    }
}

/// 64-bit FNV-1a of `bytes`.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xCBF2_9CE4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// The planner steps at which a failsafe should have acted and did not:
/// rows well inside a sensor outage (from `obstacle_stale_s` on) that are
/// not braking for stale range data, and rows well inside a GME report
/// outage (from `gme_stale_s` on) that are not holding, with the times of
/// the first of each, s. Either failsafe acting counts (one status is
/// logged when both are due).
pub fn failsafe_misses(log: &RunLog) -> (u32, Option<f64>) {
    let f = FailsafeConfig::default();
    let sc = &log.scenario;
    let acting = |st: Status| matches!(st, Status::RangeStale | Status::GmeStale);
    let mut misses = 0;
    let mut first = None;
    for r in &log.rows {
        let due = |windows: &[[f64; 2]], after_s: f64| {
            windows
                .iter()
                .any(|w| r.t_s >= w[0] + after_s + FAILSAFE_SLACK_S && r.t_s <= w[1])
        };
        let sensor_due = due(&sc.sensor.outages_s, f.obstacle_stale_s);
        let gme_due = due(&sc.follow.report_outages_s, f.gme_stale_s);
        if (sensor_due || gme_due) && !acting(r.status) && r.status != Status::Climbing {
            misses += 1;
            first.get_or_insert(r.t_s);
        }
    }
    (misses, first)
}

/// What a collision is put down to, in this order: a failsafe that did not
/// act before it (`failsafe-missed`), a sensor outage (`sensor-outage`,
/// during one or up to 3 s after), a GME report outage (`gme-outage`), a
/// moving obstacle (`mover`), the ground (`ground`), else a still obstacle
/// under the run's noise and wind (`still-obstacle`). `None` without a
/// collision. `first_miss_s` is the time of the run's first missed
/// failsafe step ([`failsafe_misses`]).
pub fn collision_cause(log: &RunLog, first_miss_s: Option<f64>) -> Option<&'static str> {
    let c = log.collision?;
    if first_miss_s.is_some_and(|t| t <= c.t_s) {
        return Some("failsafe-missed");
    }
    let near = |windows: &[[f64; 2]]| {
        windows
            .iter()
            .any(|w| c.t_s >= w[0] && c.t_s <= w[1] + AFTER_WINDOW_S)
    };
    let sc = &log.scenario;
    if near(&sc.sensor.outages_s) {
        return Some("sensor-outage");
    }
    if near(&sc.follow.report_outages_s) {
        return Some("gme-outage");
    }
    match c.with {
        CollisionWith::Ground => Some("ground"),
        CollisionWith::Obstacle(i) => match sc.obstacles.get(i).map(|o| &o.motion) {
            Some(MotionCfg::Still) | None => Some("still-obstacle"),
            Some(_) => Some("mover"),
        },
    }
}
