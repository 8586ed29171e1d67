//! The one-screen summary a run prints on the terminal.

use std::fmt::Write;

use escapefield_sim::log::RunLog;

use crate::metrics::{Metrics, PassSide};
use crate::outputs::outcome_text;

/// The one-screen summary of a run: how it ended, the clearance, the side
/// taken at each blocking obstacle, tracking error, oscillations and planner
/// step time.
pub fn summary_text(log: &RunLog, m: &Metrics) -> String {
    let sc = &log.scenario;
    let mut s = String::new();
    let _ = writeln!(s, "scenario {} · planner {}", m.scenario, m.planner);
    let outcome = match (m.collided, m.gme_lost) {
        _ if m.diverged => format!(
            "FAILED: {}; the run stopped there (a fault of the simulation, not an outcome of the flight)",
            outcome_text(m)
        ),
        (false, false) => "COMPLETED: no collision, GME kept".to_string(),
        _ => {
            let mut t = format!("NOT COMPLETED: {}", outcome_text(m));
            if let Some(p) = m.collision_pos_m {
                let _ = write!(t, " at ({:.1}, {:.1}, {:.1}) m", p.x, p.y, p.z);
            }
            if m.collided && m.gme_lost {
                t.push_str("; GME also lost");
            }
            if let (false, Some(tl)) = (m.collided, m.gme_lost_s) {
                let _ = write!(t, " (more than 50 m from the follow point at {tl:.1} s)");
            }
            t
        }
    };
    let _ = writeln!(s, "  result       {outcome}");
    let climb = match m.climb_end_s {
        Some(t) => format!("climb ended at {t:.1} s"),
        None => "minimum altitude never reached".to_string(),
    };
    let _ = writeln!(
        s,
        "  run          {:.1} s simulated, {} planner steps, {:.1} m flown, {climb}",
        m.duration_s, m.steps, m.path_length_m
    );
    let clearance = match m.min_clearance_m {
        Some(c) => format!(
            "min {c:.2} m (accepted d0 = {:.2} m){}",
            sc.drone.clearance_m,
            if c < sc.drone.clearance_m {
                "  below d0"
            } else {
                ""
            }
        ),
        None => "no obstacles".to_string(),
    };
    let _ = writeln!(s, "  clearance    {clearance}");
    let _ = writeln!(
        s,
        "  tracking     RMS {:.2} m, max {:.2} m; track offset left {:.2} / right {:.2} / up {:.2} / down {:.2} m",
        m.tracking_error_rms_m,
        m.tracking_error_max_m,
        m.max_left_offset_m,
        m.max_right_offset_m,
        m.max_up_offset_m,
        m.max_down_offset_m
    );
    let _ = writeln!(
        s,
        "  altitude     {:.2} to {:.2} m after the climb",
        m.min_altitude_m, m.max_altitude_m
    );
    let _ = writeln!(
        s,
        "  smoothness   {} oscillations ({} sideways, {} vertical), jerk RMS {:.2} m/s³",
        m.oscillations, m.sideways_reversals, m.vertical_reversals, m.jerk_rms_mps3
    );
    let _ = writeln!(
        s,
        "  planner step median {:.0} µs, p99 {:.0} µs, max {:.0} µs (wall); {:.0} / {:.0} / {:.0} µs CPU",
        m.planner_step_us_median,
        m.planner_step_us_p99,
        m.planner_step_us_max,
        m.planner_cpu_us_median,
        m.planner_cpu_us_p99,
        m.planner_cpu_us_max
    );
    if m.obstacles.is_empty() {
        let _ = writeln!(s, "  obstacles    none");
    } else {
        let blocking = m.obstacles.iter().filter(|o| o.blocks_track).count();
        let _ = writeln!(
            s,
            "  obstacles    {} ({} blocking the follow track)",
            m.obstacles.len(),
            blocking
        );
        for o in &m.obstacles {
            let mut line = format!("    #{:<2} {:<8} ", o.index, o.shape);
            if o.blocks_track {
                let side = match o.side {
                    PassSide::Ahead => "stayed ahead".to_string(),
                    s => format!("passed {s}"),
                };
                let _ = write!(line, "blocks track, {side:<12}");
            } else {
                let _ = write!(line, "{:<26}", "off the track");
            }
            let _ = write!(line, "  min clearance {:.2} m", o.min_clearance_m);
            if o.abeam {
                let _ = write!(
                    line,
                    ", abeam offset {:.2} m sideways / {:.2} m vertical",
                    o.max_sideways_offset_m, o.max_vertical_offset_m
                );
            }
            if let Some(d) = o.turn_start_distance_m {
                let _ = write!(line, ", turn started {d:.1} m away");
            }
            let _ = writeln!(s, "{line}");
        }
    }
    s
}
