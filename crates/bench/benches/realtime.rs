//! The simulator's speed: a 60 s flight of `escape` among the obstacles of the
//! paper's experiment 1 (five shapes, GME at 10 m/s), with the default 3-D
//! lidar (360 x 31 beams at 10 Hz) and with the exact-geometry oracle. The
//! real-time factor is 60 s divided by the time per iteration.
//!
//! `cargo bench -p escapefield-bench --bench realtime`

use criterion::{criterion_group, criterion_main, Criterion};
use escapefield_onboard::planner::PlannerKind;
use escapefield_scenario::{parse_str, Scenario, SensorKind};

const EXP1: &str = include_str!("../../../scenarios/paper/exp1-shapes.toml");

fn scenario(kind: SensorKind) -> Scenario {
    let mut s = parse_str(EXP1, "exp1-shapes.toml").expect("the paper's scenario reads");
    s.duration_s = 60.0;
    s.sensor.kind = kind;
    s
}

fn realtime(c: &mut Criterion) {
    let mut g = c.benchmark_group("sim_60s_paper_exp1");
    g.sample_size(10);
    for (name, kind) in [
        ("lidar_360x31", SensorKind::Lidar),
        ("oracle", SensorKind::Oracle),
    ] {
        let s = scenario(kind);
        g.bench_function(name, |b| {
            b.iter(|| escapefield_sim::run(&s, PlannerKind::Escape).expect("runs"))
        });
    }
    g.finish();
}

criterion_group!(benches, realtime);
criterion_main!(benches);
