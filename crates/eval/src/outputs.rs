//! Everything a run writes in its output folder: `metrics.json`,
//! `trajectory.csv`, and the path figures `top`, `side` and `3d` as SVG and PNG.

use std::path::Path;

use escapefield_sim::log::RunLog;
use escapefield_world::obstacles::World;
use glam::DVec3;

use crate::error::EvalError;
use crate::figure::{LineStyle, Marker, MarkerShape, PathFigure, PathSeries, Region, Rgb, View};
use crate::metrics::{compute_with, Analysis, Metrics};
use crate::trajectory;

/// The three figures of a run: file stem and view.
pub const RUN_FIGURES: [(&str, View); 3] = [
    ("top", View::Top),
    ("side", View::Side),
    ("3d", View::Perspective(None)),
];

/// Writes `metrics.json` (pretty), `trajectory.csv`, `top.svg`, `side.svg`,
/// `3d.svg` and a PNG of each figure into `dir` (created if missing), and
/// returns the metrics.
pub fn write_run_outputs(log: &RunLog, dir: &Path) -> Result<Metrics, EvalError> {
    std::fs::create_dir_all(dir).map_err(|source| EvalError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let an = Analysis::new(log);
    let metrics = compute_with(log, &an);

    let json_path = dir.join("metrics.json");
    let json = serde_json::to_string_pretty(&metrics).map_err(|source| EvalError::Json {
        path: json_path.clone(),
        source,
    })?;
    std::fs::write(&json_path, json + "\n").map_err(|source| EvalError::Io {
        path: json_path.clone(),
        source,
    })?;

    trajectory::write_with(log, &an, &dir.join("trajectory.csv"))?;

    let fig = run_figure(log, &metrics);
    for (stem, view) in RUN_FIGURES {
        fig.write_svg(view, &dir.join(format!("{stem}.svg")))?;
        fig.write_png(view, &dir.join(format!("{stem}.png")))?;
    }
    Ok(metrics)
}

/// A length with two decimals, never "-0.00".
pub(crate) fn fmt2(x: f64) -> String {
    if x.abs() < 0.005 {
        "0.00".to_string()
    } else {
        format!("{x:.2}")
    }
}

/// One line saying how the run ended.
pub fn outcome_text(m: &Metrics) -> String {
    if let Some(t) = m.diverged_s {
        return format!(
            "simulation diverged: non-finite {} at {t:.3} s",
            m.diverged_quantity.as_deref().unwrap_or("state")
        );
    }
    match (m.first_collision_s, m.gme_lost) {
        (Some(t), _) => format!(
            "collision with {} at {t:.2} s",
            m.collision_with.as_deref().unwrap_or("?")
        ),
        (None, true) => "GME lost".to_string(),
        (None, false) => "completed".to_string(),
    }
}

/// Most obstacles a run's figure draws: a scene with more draws the ones
/// that block the track and then the nearest to the drone, and says so in
/// the title (a 10,000-obstacle scene otherwise writes a 3-D SVG of 250 MB).
pub const MAX_FIGURE_OBSTACLES: usize = 200;

/// Indices of the obstacles a run's figure draws, in file order: all of them
/// up to [`MAX_FIGURE_OBSTACLES`], else the blocking ones first and then the
/// nearest to the drone (by their minimum clearance).
fn drawn_obstacles(m: &Metrics, count: usize) -> Vec<usize> {
    let n = count.min(m.obstacles.len());
    if n <= MAX_FIGURE_OBSTACLES {
        return (0..n).collect();
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| {
        let (oa, ob) = (&m.obstacles[a], &m.obstacles[b]);
        ob.blocks_track
            .cmp(&oa.blocks_track)
            .then(oa.min_clearance_m.total_cmp(&ob.min_clearance_m))
    });
    order.truncate(MAX_FIGURE_OBSTACLES);
    order.sort_unstable();
    order
}

/// The path figure of a run: drone path, follow track, GME path, the
/// obstacles at the drone's closest approach to each (moving ones also with
/// their centre's path), the start, the collision, and for every obstacle
/// that blocks the track where the turn started and the closest approach; a
/// zoomed panel around the blocking obstacles when the run is much longer
/// than they are.
pub fn run_figure(log: &RunLog, m: &Metrics) -> PathFigure {
    let rows = &log.rows;
    let title = format!(
        "{} · planner {} · {}",
        log.scenario.name,
        log.planner,
        outcome_text(m)
    );
    let mut drone: Vec<DVec3> = rows.iter().map(|r| r.pos_m).collect();
    if let Some(c) = log.collision {
        drone.push(c.pos_m);
    }
    let mut fig = PathFigure::new(title)
        .path(
            PathSeries::new("GME", rows.iter().map(|r| r.gme_pos_m).collect(), Rgb::GREY).width(2),
        )
        .path(
            PathSeries::new(
                "follow track",
                rows.iter().map(|r| r.follow_m).collect(),
                Rgb::GREEN,
            )
            .style(LineStyle::Dashed)
            .width(2),
        )
        .path(
            PathSeries::new("drone", drone.clone(), Rgb::BLUE)
                .width(2)
                .shadow(),
        );

    let mut world = World::new(&log.scenario);
    let drawn = drawn_obstacles(m, world.len());
    if drawn.len() < world.len() {
        fig.title = format!(
            "{} · {} of {} obstacles drawn (the nearest to the drone)",
            fig.title,
            drawn.len(),
            world.len()
        );
    }
    for (i, om) in drawn.iter().map(|&i| (i, &m.obstacles[i])) {
        world.set_time(om.closest_approach_s);
        fig = fig.obstacle(world.geometry(i), Some(format!("#{i}")));
        if world.obstacle(i).moving && !rows.is_empty() {
            let centre: Vec<DVec3> = rows
                .iter()
                .map(|r| {
                    world.set_time(r.t_s);
                    world.obstacle(i).center_m
                })
                .collect();
            let label = if fig.paths.iter().any(|p| p.label == "moving obstacle") {
                ""
            } else {
                "moving obstacle"
            };
            fig = fig.path(
                PathSeries::new(label, centre, Rgb::BROWN)
                    .style(LineStyle::Dotted)
                    .width(2),
            );
        }
    }

    if let Some(first) = rows.first() {
        fig = fig.marker(
            Marker::new(first.pos_m, MarkerShape::Circle, Rgb::BLACK)
                .label("start")
                .legend("start"),
        );
    }
    for om in m.obstacles.iter().filter(|o| o.blocks_track) {
        if let (Some(p), Some(d)) = (om.turn_start_m, om.turn_start_distance_m) {
            fig = fig.marker(
                Marker::new(p, MarkerShape::Triangle, Rgb::ORANGE)
                    .label(format!("turn starts, {d:.1} m from #{}", om.index))
                    .legend("turn starts"),
            );
        }
        if om.min_clearance_m > 0.0 {
            fig = fig.marker(
                Marker::new(om.closest_approach_m, MarkerShape::Diamond, Rgb::PURPLE)
                    .label(format!("{} m from #{}", fmt2(om.min_clearance_m), om.index))
                    .legend("closest approach"),
            );
        }
    }
    if let Some(c) = log.collision {
        fig = fig.marker(
            Marker::new(c.pos_m, MarkerShape::Cross, Rgb::RED)
                .label(format!("collision, {:.2} s", c.t_s))
                .legend("collision"),
        );
    }

    // zoom on the blocking obstacles when the run is much longer than they are
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for om in m.obstacles.iter().filter(|o| o.blocks_track) {
        world.set_time(om.closest_approach_s);
        let (a, b) = world.bounds(om.index);
        lo = lo.min(a);
        hi = hi.max(b);
    }
    if lo.x <= hi.x && !drone.is_empty() {
        let (dlo, dhi) = drone.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(a, b), p| (a.min(*p), b.max(*p)),
        );
        let size = hi - lo;
        let margin = 15.0 + 0.1 * size.x.max(size.y);
        let zoom = Region {
            lo_m: DVec3::new(lo.x - margin, lo.y - margin, 0.0),
            hi_m: DVec3::new(hi.x + margin, hi.y + margin, hi.z.max(dhi.z) + 3.0),
        };
        let run_span = (dhi.x - dlo.x).max(dhi.y - dlo.y);
        let zoom_span = (zoom.hi_m.x - zoom.lo_m.x).max(zoom.hi_m.y - zoom.lo_m.y);
        if run_span > 1.5 * zoom_span {
            fig = fig.inset(zoom);
        }
    }
    fig
}
