use escapefield_bench::generate::{generate, Family};
use escapefield_onboard::planner::PlannerKind;
fn main() {
    for f in Family::ALL {
        let t = std::time::Instant::now();
        let mut worst = 0.0f64;
        for seed in 0..20 {
            let t1 = std::time::Instant::now();
            let s = generate(f, seed).unwrap();
            let dt = t1.elapsed().as_secs_f64();
            worst = worst.max(dt);
            if seed < 1 {
                for v in [5.0, 20.0] {
                    let sc = s.scenario(v);
                    let t2 = std::time::Instant::now();
                    let log = escapefield_sim::run(&sc, PlannerKind::Escape).unwrap();
                    let m = escapefield_eval::compute_metrics(&log);
                    println!("  run v{v}: {:.1}s sim in {:.2}s wall, completed {} collided {} lost {}", log.end_s, t2.elapsed().as_secs_f64(), m.completed, m.collided, m.gme_lost);
                }
            }
        }
        println!("{f}: 20 seeds in {:.2}s, worst {:.3}s", t.elapsed().as_secs_f64(), worst);
    }
}
