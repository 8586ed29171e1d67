//! Property tests of the pilot's edge: for random worlds (exact obstacles,
//! lidar scans with random beams), random sensor garbage (NaN, inf, negative
//! ranges, empty scans, zero beams, huge origins), random GME reports (NaN,
//! inf, jumps, out of order, duplicate times) and random vehicle states
//! (NaN, inf, huge), every planner's setpoint is finite and within the
//! vehicle's limits, its yaw finite when present, and the pilot's counters
//! are exactly the non-finite inputs it was given.

use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::gme::GmeReport;
use escapefield_onboard::perception::{ExactObstacle, LidarBeam, LidarScan};
use escapefield_onboard::pilot::{
    Facing, Pilot, PilotConfig, PilotCounters, PilotOutput, VerticalReading,
};
use escapefield_onboard::planner::{build_planner, PlannerContext, PlannerKind};
use escapefield_onboard::types::{VehicleLimits, VehicleState};
use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

type NoOverrides = serde::de::value::UnitDeserializer<serde::de::value::Error>;

/// Numbers that break naive code, and ordinary ones.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -200.0..200.0f64,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-1e300),
        1 => Just(1e-300),
    ]
}

fn wild_vec() -> impl Strategy<Value = DVec3> {
    (wild(), wild(), wild()).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// Mostly near the scene, sometimes wild.
fn pos() -> impl Strategy<Value = DVec3> {
    prop_oneof![
        6 => (-50.0..150.0f64, -30.0..30.0f64, 0.0..40.0f64)
            .prop_map(|(x, y, z)| DVec3::new(x, y, z)),
        1 => wild_vec(),
        1 => Just(DVec3::splat(1e300)),
    ]
}

fn vel() -> impl Strategy<Value = DVec3> {
    prop_oneof![
        6 => (-20.0..20.0f64, -20.0..20.0f64, -5.0..5.0f64)
            .prop_map(|(x, y, z)| DVec3::new(x, y, z)),
        1 => wild_vec(),
    ]
}

/// A time offset from the sequence's clock, s: mostly small (late, early,
/// duplicate), sometimes a jump or not finite.
fn time_offset() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -0.3..0.05f64,
        2 => Just(0.0),
        1 => -30.0..30.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
    ]
}

fn vehicle() -> impl Strategy<Value = (f64, DVec3, DVec3, f64)> {
    (time_offset(), pos(), vel(), wild())
}

fn geometry() -> impl Strategy<Value = Geometry> {
    prop_oneof![
        (pos(), prop_oneof![3 => 0.1..10.0f64, 1 => wild()])
            .prop_map(|(center_m, radius_m)| Geometry::Sphere { center_m, radius_m }),
        (
            pos(),
            wild_vec(),
            prop_oneof![3 => 0.1..5.0f64, 1 => wild()],
            wild()
        )
            .prop_map(
                |(center_m, axis, radius_m, half_length_m)| Geometry::Cylinder {
                    center_m,
                    axis,
                    radius_m,
                    half_length_m,
                }
            ),
        (
            pos(),
            prop_oneof![3 => (0.1..10.0f64, 0.1..10.0f64, 0.1..20.0f64)
            .prop_map(|(x, y, z)| DVec3::new(x, y, z)), 1 => wild_vec()],
            wild()
        )
            .prop_map(|(center_m, half_extents_m, yaw_rad)| Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            }),
    ]
}

fn range() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => 0.0..60.0f64,
        2 => Just(f64::INFINITY),
        1 => Just(f64::NAN),
        1 => Just(f64::NEG_INFINITY),
        1 => -10.0..0.0f64,
        1 => Just(1e300),
    ]
}

fn beam() -> impl Strategy<Value = LidarBeam> {
    let dir = prop_oneof![
        8 => (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
            .prop_map(|(x, y, z)| DVec3::new(x, y, z).normalize_or(DVec3::X)),
        1 => wild_vec(),
        1 => Just(DVec3::ZERO),
    ];
    (dir, range()).prop_map(|(dir_world, range_m)| LidarBeam { dir_world, range_m })
}

/// A scan's header and beams; the counts need not match the beams.
fn scan() -> impl Strategy<Value = (f64, DVec3, f64, usize, usize, bool, Vec<LidarBeam>)> {
    (
        time_offset(),
        pos(),
        prop_oneof![3 => Just(40.0), 1 => wild()],
        0usize..12,
        0usize..4,
        any::<bool>(),
        prop::collection::vec(beam(), 0..40),
    )
}

/// One input to the pilot.
#[derive(Debug, Clone)]
enum Event {
    Gme(f64, DVec3),
    Scan(
        (f64, DVec3, f64, usize, usize, bool, Vec<LidarBeam>),
        (f64, DVec3, DVec3, f64),
    ),
    Exact(f64, Vec<(Geometry, DVec3)>),
    Vertical(f64, bool, f64, DVec3, DVec3),
    Step(f64, (f64, DVec3, DVec3, f64)),
    StepWithoutState(f64),
}

fn event() -> impl Strategy<Value = Event> {
    prop_oneof![
        3 => (time_offset(), pos()).prop_map(|(t, p)| Event::Gme(t, p)),
        2 => (scan(), vehicle()).prop_map(|(s, v)| Event::Scan(s, v)),
        2 => (time_offset(), prop::collection::vec((geometry(), vel()), 0..5))
            .prop_map(|(t, o)| Event::Exact(t, o)),
        1 => (time_offset(), any::<bool>(), range(), pos(), wild_vec())
            .prop_map(|(t, up, r, o, d)| Event::Vertical(t, up, r, o, d)),
        4 => (time_offset(), vehicle()).prop_map(|(t, v)| Event::Step(t, v)),
        1 => time_offset().prop_map(Event::StepWithoutState),
    ]
}

fn state(clock: f64, (dt, pos_m, vel_mps, yaw_rad): (f64, DVec3, DVec3, f64)) -> VehicleState {
    VehicleState {
        t_s: clock + dt,
        pos_m,
        vel_mps,
        yaw_rad,
    }
}

fn finite_state(v: &VehicleState) -> bool {
    v.t_s.is_finite() && v.pos_m.is_finite() && v.vel_mps.is_finite()
}

/// The setpoint a step gave is finite and within the vehicle's limits
/// (`VehicleLimits::clamp_velocity`'s bounds), its yaw finite when present.
fn check_output(out: &PilotOutput, limits: &VehicleLimits) -> Result<(), TestCaseError> {
    let v = out.setpoint.vel_mps;
    prop_assert!(v.is_finite(), "setpoint not finite: {out:?}");
    let h = v.truncate().length();
    prop_assert!(
        h <= limits.max_speed_mps * (1.0 + 1e-12),
        "horizontal {h} over {}: {out:?}",
        limits.max_speed_mps
    );
    prop_assert!(
        v.z <= limits.climb_speed_mps && v.z >= -limits.descent_speed_mps,
        "vertical {} outside [-{}, {}]: {out:?}",
        v.z,
        limits.descent_speed_mps,
        limits.climb_speed_mps
    );
    prop_assert!(
        out.setpoint.yaw_rad.is_none_or(f64::is_finite),
        "yaw not finite: {out:?}"
    );
    Ok(())
}

/// Runs `events` through a pilot flying `kind`: checks every step's output
/// and returns the counters the pilot reports and those the inputs call for.
fn run(
    kind: PlannerKind,
    events: &[Event],
) -> Result<(PilotCounters, PilotCounters), TestCaseError> {
    let cfg = PilotConfig::default();
    let ctx = PlannerContext {
        limits: cfg.limits,
        follow: cfg.follow,
    };
    let planner = build_planner(kind, &ctx, None::<NoOverrides>)
        .map_err(|e| TestCaseError::fail(format!("{kind}: {e}")))?;
    let mut pilot = Pilot::new(cfg, planner);
    let mut expected = PilotCounters::default();
    let mut clock = 0.0f64;
    for e in events {
        clock += 0.05;
        match e {
            Event::Gme(dt, pos_m) => {
                let r = GmeReport {
                    t_s: clock + dt,
                    pos_m: *pos_m,
                };
                if !(r.t_s.is_finite() && r.pos_m.is_finite()) {
                    expected.gme_rejected += 1;
                }
                pilot.push_gme(r);
            }
            Event::Scan((dt, origin_m, max_range_m, az, rings, wraps, beams), v) => {
                let scan = LidarScan {
                    t_s: clock + dt,
                    origin_m: *origin_m,
                    max_range_m: *max_range_m,
                    azimuth_count: *az,
                    ring_count: *rings,
                    azimuth_wraps: *wraps,
                    beams: beams.clone(),
                };
                if !(scan.t_s.is_finite() && scan.origin_m.is_finite()) {
                    expected.range_rejected += 1;
                } else {
                    expected.beams_rejected += scan
                        .beams
                        .iter()
                        .filter(|b| {
                            !b.dir_world.is_finite() || b.range_m.is_nan() || b.range_m < 0.0
                        })
                        .count() as u64;
                }
                pilot.push_scan(&scan, &state(clock, *v));
            }
            Event::Exact(dt, obstacles) => {
                let t = clock + dt;
                if !t.is_finite() {
                    expected.range_rejected += 1;
                }
                let obstacles: Vec<ExactObstacle> = obstacles
                    .iter()
                    .enumerate()
                    .map(|(i, (geometry, vel_mps))| ExactObstacle {
                        id: i as u64,
                        geometry: *geometry,
                        vel_mps: *vel_mps,
                    })
                    .collect();
                pilot.push_exact(t, &obstacles);
            }
            Event::Vertical(dt, up, range_m, origin_m, dir_world) => {
                let r = VerticalReading {
                    t_s: clock + dt,
                    facing: if *up { Facing::Up } else { Facing::Down },
                    range_m: *range_m,
                    origin_m: *origin_m,
                    dir_world: *dir_world,
                    ground_z_m: 0.0,
                };
                if !(r.t_s.is_finite() && r.origin_m.is_finite()) {
                    expected.range_rejected += 1;
                }
                pilot.push_vertical(r);
            }
            Event::Step(dt, v) => {
                let t = clock + dt;
                let s = state(clock, *v);
                if !(t.is_finite() && finite_state(&s)) {
                    expected.state_rejected += 1;
                }
                let out = pilot.step(t, &s);
                check_output(&out, &cfg.limits)?;
            }
            Event::StepWithoutState(dt) => {
                let out = pilot.step_without_state(clock + dt);
                check_output(&out, &cfg.limits)?;
            }
        }
    }
    let got = pilot.counters();
    // Valid reports that the estimator's outlier gate set aside are not
    // garbage: counted apart (tests/gme.rs checks the gate).
    expected.gme_outliers = got.gme_outliers;
    Ok((got, expected))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 192,
        rng_seed: RngSeed::Fixed(0x5eed_0012),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Every planner behind the pilot: finite setpoints within the limits,
    /// and the counters count exactly the non-finite inputs.
    #[test]
    fn pilot_setpoints_stay_finite_within_limits_and_garbage_is_counted(
        events in prop::collection::vec(event(), 1..40)
    ) {
        for &kind in PlannerKind::ALL {
            let (got, expected) = run(kind, &events)?;
            prop_assert_eq!(got, expected, "{} counters", kind);
        }
    }

    /// A long, mostly sane flight with garbage sprinkled in: the same.
    #[test]
    fn pilot_long_sequences_stay_finite_within_limits_and_garbage_is_counted(
        events in prop::collection::vec(event(), 100..200)
    ) {
        let kind = PlannerKind::ALL[events.len() % PlannerKind::ALL.len()];
        let (got, expected) = run(kind, &events)?;
        prop_assert_eq!(got, expected, "{} counters", kind);
    }
}

fn escape_pilot() -> Pilot {
    let cfg = PilotConfig::default();
    let ctx = PlannerContext {
        limits: cfg.limits,
        follow: cfg.follow,
    };
    let planner = build_planner(PlannerKind::Escape, &ctx, None::<NoOverrides>)
        .unwrap_or_else(|e| panic!("escape: {e}"));
    Pilot::new(cfg, planner)
}

fn hover(t_s: f64) -> VehicleState {
    VehicleState {
        t_s,
        pos_m: DVec3::new(0.0, 0.0, 12.0),
        vel_mps: DVec3::new(3.0, 0.0, 0.0),
        yaw_rad: 0.0,
    }
}

/// Found by the property above: a step at a NaN clock with a finite state
/// was neither counted nor refused (it planned at a NaN time).
#[test]
fn step_at_a_non_finite_time_is_counted_and_answered_without_state() {
    use escapefield_onboard::pilot::PilotStatus;
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut pilot = escape_pilot();
        pilot.push_gme(GmeReport {
            t_s: 0.0,
            pos_m: DVec3::ZERO,
        });
        let out = pilot.step(t, &hover(0.0));
        assert_eq!(pilot.counters().state_rejected, 1, "t = {t}");
        assert_eq!(out.status, PilotStatus::StateLost, "t = {t}");
        assert!(out.plan.is_none(), "t = {t}");
        assert_eq!(out.setpoint.vel_mps, DVec3::ZERO, "t = {t}");
    }
}

/// A step given a non-finite vehicle state was counted but still planned
/// on; it is now answered as a step without state.
#[test]
fn step_with_a_non_finite_state_is_counted_and_not_planned_on() {
    use escapefield_onboard::pilot::PilotStatus;
    let mut pilot = escape_pilot();
    let mut s = hover(0.0);
    s.pos_m.x = f64::NAN;
    let out = pilot.step(0.0, &s);
    assert_eq!(pilot.counters().state_rejected, 1);
    assert_eq!(out.status, PilotStatus::StateLost);
    assert!(out.plan.is_none());
    // The next finite state is planned on again.
    let out = pilot.step(0.05, &hover(0.05));
    assert!(out.plan.is_some());
    assert_eq!(pilot.counters().state_rejected, 1);
}

/// Beams with a NaN or negative range or a non-finite direction went
/// uncounted; they are counted (and used as no return).
#[test]
fn non_finite_scan_beams_are_counted() {
    let beam = |dir_world: DVec3, range_m: f64| LidarBeam { dir_world, range_m };
    let scan = LidarScan {
        t_s: 0.0,
        origin_m: DVec3::new(0.0, 0.0, 12.0),
        max_range_m: 40.0,
        azimuth_count: 6,
        ring_count: 1,
        azimuth_wraps: false,
        beams: vec![
            beam(DVec3::X, 10.0),
            beam(DVec3::X, f64::INFINITY),
            beam(DVec3::X, f64::NAN),
            beam(DVec3::X, -1.0),
            beam(DVec3::new(f64::NAN, 0.0, 0.0), 10.0),
            beam(DVec3::new(f64::INFINITY, 0.0, 0.0), f64::INFINITY),
        ],
    };
    let mut pilot = escape_pilot();
    pilot.push_scan(&scan, &hover(0.0));
    assert_eq!(pilot.counters().beams_rejected, 4);
    assert_eq!(pilot.counters().range_rejected, 0);
    assert!(pilot.range_age_s(0.1).is_finite());
}
