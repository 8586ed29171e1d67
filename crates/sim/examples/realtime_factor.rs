//! The simulator's real-time factor: a 60 s flight of the paper's experiment-1
//! scene (the escape planner) with the 360 x 31 beam lidar at 10 Hz and with
//! the oracle sensor, for the Iris-like quadrotor and the point mass, on one core.
//!
//! `cargo run --release -p escapefield-sim --example realtime_factor`
//!
//! It measures and prints; it passes or fails nothing.

use std::path::Path;
use std::time::Instant;

use escapefield_onboard::planner::PlannerKind;
use escapefield_scenario::{Dynamics, SensorKind};

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper/exp1-shapes.toml");
    let mut scenario = match escapefield_scenario::load(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    scenario.duration_s = 60.0;
    println!(
        "60 s flight of {} with the escape planner, one core:",
        scenario.name
    );
    for (label, kind, dynamics) in [
        (
            "quadrotor, lidar 360 x 31 at 10 Hz",
            SensorKind::Lidar,
            Dynamics::Quadrotor,
        ),
        ("quadrotor, oracle", SensorKind::Oracle, Dynamics::Quadrotor),
        (
            "point mass, lidar 360 x 31 at 10 Hz",
            SensorKind::Lidar,
            Dynamics::PointMass,
        ),
        (
            "point mass, oracle",
            SensorKind::Oracle,
            Dynamics::PointMass,
        ),
    ] {
        scenario.sensor.kind = kind;
        scenario.drone.dynamics = dynamics;
        let mut walls_s = Vec::new();
        let mut simulated_s = 0.0;
        for _ in 0..7 {
            let started = Instant::now();
            match escapefield_sim::run(&scenario, PlannerKind::Escape) {
                Ok(log) => simulated_s = log.end_s,
                Err(e) => {
                    eprintln!("{e}");
                    std::process::exit(1);
                }
            }
            walls_s.push(started.elapsed().as_secs_f64());
        }
        walls_s.sort_by(f64::total_cmp);
        let median_s = walls_s[walls_s.len() / 2];
        println!(
            "  {label:<36} {simulated_s:.1} s simulated in {:.1} ms (median of 7): {:.0}x real time",
            median_s * 1e3,
            simulated_s / median_s
        );
    }
}
