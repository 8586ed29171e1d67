//! Planner names, building with a scenario's `[planner.NAME]` overrides.

use escapefield_onboard::planner::{build_planner, PlannerContext, PlannerKind};
use serde::de::value::{Error, MapDeserializer, UnitDeserializer};
use serde::de::IntoDeserializer;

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

#[test]
fn a_known_constant_can_be_overridden() {
    let table = vec![("c9_per_m", 0.3f64.into_deserializer())];
    let d = MapDeserializer::<_, Error>::new(table.into_iter());
    let p = build_planner(PlannerKind::Escape, &PlannerContext::default(), Some(d));
    assert!(p.is_ok());
    let table = vec![
        ("eta_m3ps", 12.0f64.into_deserializer()),
        ("rho0_m", 4.0f64.into_deserializer()),
    ];
    let d = MapDeserializer::<_, Error>::new(table.into_iter());
    assert!(build_planner(PlannerKind::Apf, &PlannerContext::default(), Some(d)).is_ok());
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
