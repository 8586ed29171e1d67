//! A fixed amount of perception work for instruction counts: `update_scan`
//! on one 360 x 31 scan of a wall 200 m wide and 40 m tall, straight ahead of
//! the drone at the given distance (m, default 5), repeated the given number
//! of times (default 200). Prints the scan's returns and the wall time per
//! call. Under `valgrind --tool=callgrind --toggle-collect='*update_scan*'`
//! the instructions per call are the total over the count (repeatable on a
//! busy machine, where the wall time is not).
//!
//! ```sh
//! cargo run --release -p escapefield-onboard --example scan_cost -- 5 200
//! ```

#[path = "../tests/perception_util/scan.rs"]
mod scan;

use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

use escapefield_onboard::perception::{Perception, PerceptionConfig};
use glam::DVec3;
use scan::vehicle;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dist_m = match args.first().map(|a| a.parse::<f64>()) {
        None => 5.0,
        Some(Ok(d)) if d.is_finite() && d > 0.0 => d,
        Some(_) => {
            eprintln!(
                "scan_cost: the distance (first argument) must be a positive number of metres"
            );
            return ExitCode::FAILURE;
        }
    };
    let count = match args.get(1).map(|a| a.parse::<u32>()) {
        None => 200,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("scan_cost: the count (second argument) must be a positive whole number");
            return ExitCode::FAILURE;
        }
    };
    let (s, drone, returns) = scan::wall_ahead(dist_m);
    let mut p = Perception::new(PerceptionConfig::default());
    let start = Instant::now();
    for _ in 0..count {
        p.update_scan(black_box(&s), &vehicle(0.0, drone, DVec3::ZERO));
    }
    let per_call_us = start.elapsed().as_secs_f64() * 1e6 / f64::from(count);
    println!(
        "wall {dist_m} m ahead: {returns} returns of {} beams, {count} calls, {per_call_us:.1} us per call",
        s.beams.len()
    );
    ExitCode::SUCCESS
}
