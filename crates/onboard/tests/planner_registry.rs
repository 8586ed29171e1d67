//! Planner names, building with a scenario's `[planner.NAME]` overrides.

use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::planner::apf::{khatib_repulsion_mps, ApfParams};
use escapefield_onboard::planner::{
    build_planner, PlanInput, PlanOutput, PlannerContext, PlannerKind,
};
use escapefield_onboard::types::Setpoint;
use glam::DVec3;
use serde::de::value::{Error, MapDeserializer, UnitDeserializer};
use serde::de::IntoDeserializer;

mod planner_support;

use planner_support::{exp1_box, run_loop, LoopSetup, MovingObstacle};

fn none() -> Option<UnitDeserializer<Error>> {
    None
}

#[test]
fn names_round_trip_and_are_the_command_line_names() {
    let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(
        names,
        ["escape", "follow", "dapf", "apf", "bendyruler", "cp"]
    );
    for &k in PlannerKind::ALL {
        assert_eq!(PlannerKind::from_name(k.name()), Some(k));
        assert!(!k.description().is_empty() && !k.description().contains('\n'));
        let p = build_planner(k, &PlannerContext::default(), none()).unwrap();
        assert_eq!(p.name(), k.name());
    }
    assert_eq!(PlannerKind::from_name("vfh"), None);
}

/// One `plan` step of `kind` built with `overrides`, the drone hovering at its
/// follow point 10 m above the GME (which drives +x at 5 m/s), a sphere of
/// radius 1 m beside it with `clearance_m` between it and the collision sphere.
fn one_step<'de, D: serde::Deserializer<'de>>(
    kind: PlannerKind,
    overrides: Option<D>,
    clearance_m: f64,
) -> PlanOutput
where
    D::Error: std::fmt::Display,
{
    let ctx = PlannerContext::default();
    let mut p = match build_planner(kind, &ctx, overrides) {
        Ok(p) => p,
        Err(e) => panic!("building {kind}: {e}"),
    };
    let here = DVec3::new(100.0, 0.0, 10.0);
    let vehicle = planner_support::state(10.0, here, DVec3::ZERO);
    p.activate(10.0, &Setpoint::HOLD, &vehicle);
    let gme = planner_support::gme_at(10.0, DVec3::new(100.0, 0.0, 0.0), DVec3::new(5.0, 0.0, 0.0));
    let y = 1.0 + ctx.limits.radius_m + clearance_m;
    let sphere = planner_support::tracked(
        1,
        Geometry::Sphere {
            center_m: here + DVec3::new(0.0, y, 0.0),
            radius_m: 1.0,
        },
        DVec3::ZERO,
    );
    p.plan(&PlanInput {
        t_s: 10.0,
        vehicle: &vehicle,
        gme: &gme,
        obstacles: &[sphere],
    })
}

fn repulsion_mps(out: &PlanOutput) -> f64 {
    out.forces
        .repulse_mps
        .expect("apf reports its repulsion")
        .length()
}

#[test]
fn a_known_constant_can_be_overridden_and_takes_effect() {
    // apf: eta and rho0 overridden; the repulsion is Khatib's with the new
    // constants, not the defaults
    let apf = |clearance_m: f64, overridden: bool| {
        let table = vec![
            ("eta_m3ps", 12.0f64.into_deserializer()),
            ("rho0_m", 4.0f64.into_deserializer()),
        ];
        let d = overridden.then(|| MapDeserializer::<_, Error>::new(table.into_iter()));
        repulsion_mps(&one_step(PlannerKind::Apf, d, clearance_m))
    };
    let defaults = ApfParams::default();
    assert_ne!((defaults.eta_m3ps, defaults.rho0_m), (12.0, 4.0));
    let (near_default, near_overridden) = (apf(2.0, false), apf(2.0, true));
    let near_expected = khatib_repulsion_mps(2.0, 4.0, 12.0);
    assert!(
        (near_overridden - near_expected).abs() < 1e-9,
        "repulsion {near_overridden} m/s at 2 m with eta 12, rho0 4: Khatib gives {near_expected}"
    );
    assert!(
        (near_default - khatib_repulsion_mps(2.0, defaults.rho0_m, defaults.eta_m3ps)).abs() < 1e-9,
        "repulsion {near_default} m/s at 2 m with the defaults"
    );
    // 5 m away: inside the default rho0 (6 m), outside the overridden 4 m
    assert!(apf(5.0, false) > 0.0);
    assert_eq!(apf(5.0, true), 0.0);

    // escape: c9 (how fast the head-on escape force fades toward its goal)
    // changes the side-step past the exp-1 box
    let setup = LoopSetup::new(10.0, 20.0, vec![MovingObstacle::still(exp1_box())]);
    let side_step = |c9: Option<f64>| {
        let table = c9.map(|c9| vec![("c9_per_m", c9.into_deserializer())]);
        let d = table.map(|t| MapDeserializer::<_, Error>::new(t.into_iter()));
        let mut p = match build_planner(PlannerKind::Escape, &setup.ctx, d) {
            Ok(p) => p,
            Err(e) => panic!("building escape: {e}"),
        };
        let run = run_loop(p.as_mut(), &setup);
        run.between(100.0, 160.0)
            .map(|s| s.cmd_mps.y)
            .collect::<Vec<f64>>()
    };
    let (default, overridden) = (side_step(None), side_step(Some(0.3)));
    let most = default
        .iter()
        .zip(&overridden)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        most > 0.5,
        "the sideways setpoints past the box differ by at most {most:.3} m/s with c9 = 0.3 1/m"
    );
}

#[test]
fn an_unknown_key_is_an_error_naming_it() {
    for kind in [
        PlannerKind::Escape,
        PlannerKind::Follow,
        PlannerKind::Dapf,
        PlannerKind::Apf,
    ] {
        let table = vec![("k_magic", 1.0f64.into_deserializer())];
        let d = MapDeserializer::<_, Error>::new(table.into_iter());
        let err = build_planner(kind, &PlannerContext::default(), Some(d))
            .err()
            .map(|e| e.to_string());
        let msg = err.unwrap_or_default();
        assert!(msg.contains("k_magic"), "{kind}: {msg}");
    }
}

#[test]
fn a_wrong_type_is_an_error() {
    let table = vec![("braking", 3.0f64.into_deserializer())];
    let d = MapDeserializer::<_, Error>::new(table.into_iter());
    assert!(build_planner(PlannerKind::Escape, &PlannerContext::default(), Some(d)).is_err());
    let table = vec![("activation", "sometimes".into_deserializer())];
    let d = MapDeserializer::<_, Error>::new(table.into_iter());
    assert!(build_planner(PlannerKind::Escape, &PlannerContext::default(), Some(d)).is_err());
    let table = vec![("activation", "paper".into_deserializer())];
    let d = MapDeserializer::<_, Error>::new(table.into_iter());
    assert!(build_planner(PlannerKind::Escape, &PlannerContext::default(), Some(d)).is_ok());
}
