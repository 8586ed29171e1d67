use escapefield_bench::exclusion::optimum_lag;
use escapefield_bench::generate::{generate, Family};
fn main() {
    for seed in 0..3 {
        let s = generate(Family::Mixed, seed).unwrap();
        for v in [5.0, 10.0, 15.0, 20.0] {
            let sc = s.scenario(v);
            let l = optimum_lag(&sc, &s.optimum.points_m);
            println!("seed {seed} v {v}: dur {:.1} lag {:.1} excluded {}", sc.duration_s, l.max_lag_m, l.excluded);
        }
    }
}
