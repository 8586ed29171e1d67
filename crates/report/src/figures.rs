//! The report's figures, one set per experiment like the paper's Figs. 6 to 9:
//! a 3-D perspective view, a top view and a side view with the obstacles drawn.
//! Experiment 2 overlays its four speeds with the turn starts marked; the
//! comparison overlays the escape, D-APF and APF paths with a zoomed panel of
//! the avoidance.

use std::path::{Path, PathBuf};

use escapefield_eval::figure::{
    LineStyle, Marker, MarkerShape, PathFigure, PathSeries, Region, Rgb, View,
};
use escapefield_eval::outputs::run_figure;
use escapefield_eval::PassSide;
use escapefield_onboard::planner::PlannerKind;
use escapefield_world::obstacles::World;
use glam::DVec3;
use rayon::prelude::*;

use crate::claims::gme_speed_mps;
use crate::error::{io_err, ReportError};
use crate::experiments::{
    ExperimentId, RunSpec, Variant, COMPARISON_FILE, EXP1_FILE, EXP2_FILES, EXP3_FILE,
};
use crate::passage::passage;
use crate::runs::{progress_bar, PaperRun, Runs};

/// The views of every experiment's figure, in the order the report shows them.
pub const VIEWS: [View; 3] = [View::Perspective(None), View::Top, View::Side];

/// Colours of overlaid paths, in order.
const PALETTE: [Rgb; 5] = [Rgb::BLUE, Rgb::GREEN, Rgb::ORANGE, Rgb::RED, Rgb::PURPLE];

/// How far past the last obstacle an overlay's paths are drawn, m.
const PAST_LAST_OBSTACLE_M: f64 = 60.0;

/// One written view of an experiment's figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureFile {
    /// `3d`, `top` or `side`.
    pub view: &'static str,
    /// The SVG, relative to the report's folder.
    pub svg: PathBuf,
    /// The PNG, relative to the report's folder.
    pub png: PathBuf,
}

/// An experiment's figure, written in every view.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureSet {
    /// The experiment.
    pub experiment: ExperimentId,
    /// What the figure shows, one sentence.
    pub caption: String,
    /// Its views.
    pub files: Vec<FigureFile>,
}

/// A view's name for captions.
pub fn view_title(view: &str) -> &'static str {
    match view {
        "3d" => "3-D path (perspective)",
        "top" => "top view",
        _ => "side view",
    }
}

/// The x range of a figure's paths, m.
#[derive(Debug, Clone, Copy)]
struct XRange(f64, f64);

impl XRange {
    /// From the start up to `max_x_m`.
    fn upto(max_x_m: f64) -> Self {
        XRange(f64::NEG_INFINITY, max_x_m)
    }

    /// The points from the first at or past the range's start to the last before its end.
    fn clip(&self, pts: impl Iterator<Item = DVec3>) -> Vec<DVec3> {
        pts.skip_while(|p| p.x < self.0)
            .take_while(|p| p.x <= self.1)
            .collect()
    }
}

/// The positions of a run's rows within `x` (plus its collision point).
fn drone_points(r: &PaperRun, x: XRange) -> Vec<DVec3> {
    let mut pts = x.clip(r.log.rows.iter().map(|row| row.pos_m));
    if let Some(c) = r.log.collision {
        pts.push(c.pos_m);
    }
    pts
}

/// The GME's path within `x`.
fn gme_points(r: &PaperRun, x: XRange) -> Vec<DVec3> {
    x.clip(r.log.rows.iter().map(|row| row.gme_pos_m))
}

/// The largest x of a scenario's obstacles at t = 0, m.
fn last_obstacle_x_m(r: &PaperRun) -> f64 {
    let world = World::new(r.scenario());
    (0..world.len())
        .map(|i| world.bounds(i).1.x)
        .fold(0.0, f64::max)
}

/// Adds a run's obstacles, each drawn at the drone's closest approach to it.
fn with_obstacles(mut fig: PathFigure, r: &PaperRun) -> PathFigure {
    let mut world = World::new(r.scenario());
    for (i, om) in r.metrics.obstacles.iter().enumerate().take(world.len()) {
        world.set_time(om.closest_approach_s);
        fig = fig.obstacle(world.geometry(i), Some(format!("#{i}")));
    }
    fig
}

/// A collision marker, if the run ended in one.
fn with_collision(fig: PathFigure, r: &PaperRun, who: &str) -> PathFigure {
    match r.log.collision {
        Some(c) => fig.marker(
            Marker::new(c.pos_m, MarkerShape::Cross, Rgb::RED)
                .label(format!("{who} collides, {:.1} s", c.t_s))
                .legend("collision"),
        ),
        None => fig,
    }
}

/// Experiment 1 (Fig. 6): the run's own figure.
fn exp1_figure(runs: &Runs) -> Result<(PathFigure, String), ReportError> {
    let r = runs.get(&RunSpec::new(
        ExperimentId::Exp1,
        EXP1_FILE,
        PlannerKind::Escape,
    ))?;
    let mut fig = run_figure(&r.log, &r.metrics);
    fig.title = format!(
        "Experiment 1 (cf. Fig. 6): escape force, GME at {:.0} m/s",
        gme_speed_mps(r.scenario())
    );
    Ok((
        fig,
        "The drone's path (blue) among the five obstacles of experiment 1, with its follow \
         track (dashed green) and the GME (grey); triangles mark where each turn starts, \
         diamonds the closest approach."
            .to_string(),
    ))
}

/// How far before the box experiment 2's paths are drawn, m.
const EXP2_BEFORE_BOX_M: f64 = 45.0;

/// Experiment 2 (Fig. 7): the four speeds overlaid, each turn start marked.
fn exp2_figure(runs: &Runs) -> Result<(PathFigure, String), ReportError> {
    let mut fig = PathFigure::new(
        "Experiment 2 (cf. Fig. 7): the head-on box at four GME speeds, escape force",
    );
    for (k, file) in EXP2_FILES.iter().enumerate() {
        let r = runs.get(&RunSpec::new(ExperimentId::Exp2, file, PlannerKind::Escape))?;
        let world = World::new(r.scenario());
        let box_lo_x = if world.is_empty() {
            0.0
        } else {
            world.bounds(0).0.x
        };
        let x = XRange(
            box_lo_x - EXP2_BEFORE_BOX_M,
            last_obstacle_x_m(r) + PAST_LAST_OBSTACLE_M,
        );
        if k == 0 {
            fig = fig.path(PathSeries::new("GME", gme_points(r, x), Rgb::GREY));
            fig = with_obstacles(fig, r);
        }
        let color = PALETTE[k % PALETTE.len()];
        let v = gme_speed_mps(r.scenario());
        let turn = r.metrics.obstacles.first().and_then(|o| o.turn_start_m);
        let label = turn_label(&format!("{v:.0} m/s"), r);
        fig = fig.path(
            PathSeries::new(label, drone_points(r, x), color)
                .width(2)
                .shadow(),
        );
        if let Some(p) = turn {
            fig = fig.marker(Marker::new(p, MarkerShape::Triangle, color).legend("turn starts"));
        }
        if let Some(c) = r.log.collision {
            fig =
                fig.marker(Marker::new(c.pos_m, MarkerShape::Cross, Rgb::RED).legend("collision"));
        }
    }
    Ok((
        fig,
        "The drone's paths past the box at GME speeds of 5, 10, 15 and 20 m/s (drawn from 45 m \
         before the box); each triangle, in its path's colour, marks where that run \
         starts to turn, and the legend gives its clearance to the box then."
            .to_string(),
    ))
}

/// A path's legend text with where its turn around obstacle #0 starts, or how it ended.
fn turn_label(what: &str, r: &PaperRun) -> String {
    let turn = r
        .metrics
        .obstacles
        .first()
        .and_then(|o| o.turn_start_distance_m);
    match (r.log.collision, turn) {
        (Some(c), _) => format!("{what}, collides at {:.1} s", c.t_s),
        (None, Some(d)) => format!("{what}, turn starts {d:.1} m out"),
        (None, None) => format!("{what}, no turn"),
    }
}

/// Experiment 3 (Fig. 8): the intruder run, and the same sphere held still.
fn exp3_figure(runs: &Runs) -> Result<(PathFigure, String), ReportError> {
    let spec = RunSpec::new(ExperimentId::Exp3, EXP3_FILE, PlannerKind::Escape);
    let r = runs.get(&spec)?;
    let still = runs.get(&RunSpec {
        variant: Variant::ObstaclesStill,
        ..spec
    })?;
    let max_x = XRange::upto(last_obstacle_x_m(r) + PAST_LAST_OBSTACLE_M);
    let mut fig = PathFigure::new(
        "Experiment 3 (cf. Fig. 8): an intruding quadrotor head-on at 3 m/s, escape force",
    )
    .path(PathSeries::new("GME", gme_points(r, max_x), Rgb::GREY))
    .path(
        PathSeries::new(
            turn_label("drone, sphere held still (control)", still),
            drone_points(still, max_x),
            Rgb::GREEN,
        )
        .style(LineStyle::Dashed),
    )
    .path(
        PathSeries::new(
            turn_label("drone, intruder flying", r),
            drone_points(r, max_x),
            Rgb::BLUE,
        )
        .shadow(),
    );

    // the intruder's centre over the run, and the intruder at the closest approach
    let mut world = World::new(r.scenario());
    let centre: Vec<DVec3> = r
        .log
        .rows
        .iter()
        .map(|row| {
            world.set_time(row.t_s);
            world
                .obstacles()
                .first()
                .map_or(DVec3::ZERO, |o| o.center_m)
        })
        .collect();
    fig =
        fig.path(PathSeries::new("intruder's centre", centre, Rgb::BROWN).style(LineStyle::Dotted));
    fig = with_obstacles(fig, r);
    let still_world = World::new(still.scenario());
    if !still_world.is_empty() {
        fig = fig.obstacle(still_world.geometry(0), Some("#0 held still".to_string()));
    }
    for (run, color, who) in [(r, Rgb::BLUE, "flying"), (still, Rgb::GREEN, "still")] {
        if let Some(o) = run.metrics.obstacles.first() {
            if let Some(p) = o.turn_start_m {
                fig =
                    fig.marker(Marker::new(p, MarkerShape::Triangle, color).legend("turn starts"));
            }
        }
        fig = with_collision(fig, run, who);
    }
    // the intruder is small: zoom on the encounter
    if let Some(o) = r.metrics.obstacles.first() {
        let c = o.closest_approach_m;
        fig = fig.inset(Region {
            lo_m: DVec3::new(c.x - 40.0, c.y - 8.0, 0.0),
            hi_m: DVec3::new(c.x + 25.0, c.y + 8.0, c.z + 4.0),
        });
    }
    Ok((
        fig,
        "The drone's path past the intruder (blue; the intruder drawn where it is at the \
         closest approach, its centre's path dotted) and, dashed, past the same sphere held \
         still; triangles mark where each turn starts. The lower panel zooms on the encounter."
            .to_string(),
    ))
}

/// A path's legend text with how the run ended, or which way it went round its last obstacle.
fn way_round_label(what: &str, r: &PaperRun) -> String {
    if let Some(c) = r.log.collision {
        return format!("{what}, collides at {:.1} s", c.t_s);
    }
    let last = r.metrics.obstacles.len().checked_sub(1);
    match last.and_then(|i| passage(&r.log, i)).map(|p| p.side) {
        Some(PassSide::Left) => format!("{what}, left of the box"),
        Some(PassSide::Right) => format!("{what}, right of the box"),
        Some(PassSide::Over) => format!("{what}, over the box"),
        Some(PassSide::Under) => format!("{what}, under the box"),
        _ => what.to_string(),
    }
}

/// The comparison (Fig. 9): escape, D-APF and APF overlaid, the avoidance zoomed.
fn comparison_figure(runs: &Runs) -> Result<(PathFigure, String), ReportError> {
    let mut fig = PathFigure::new(
        "Section IV-B (cf. Fig. 9): escape force, D-APF and general APF, GME at 5 m/s",
    );
    let planners = [
        (
            PlannerKind::Escape,
            "escape force",
            Rgb::BLUE,
            LineStyle::Solid,
        ),
        (PlannerKind::Dapf, "D-APF", Rgb::ORANGE, LineStyle::Solid),
        (PlannerKind::Apf, "general APF", Rgb::RED, LineStyle::Dashed),
    ];
    let mut first = true;
    for (kind, label, color, style) in planners {
        let r = runs.get(&RunSpec::new(
            ExperimentId::Comparison,
            COMPARISON_FILE,
            kind,
        ))?;
        let max_x = XRange::upto(last_obstacle_x_m(r) + PAST_LAST_OBSTACLE_M);
        if first {
            fig = fig.path(PathSeries::new("GME", gme_points(r, max_x), Rgb::GREY));
            fig = with_obstacles(fig, r);
            first = false;
        }
        let legend = way_round_label(label, r);
        fig = fig.path(
            PathSeries::new(legend, drone_points(r, max_x), color)
                .style(style)
                .shadow(),
        );
        fig = with_collision(fig, r, label);
    }
    // the enlarged section: the box and the avoidance around it
    let r = runs.get(&RunSpec::new(
        ExperimentId::Comparison,
        COMPARISON_FILE,
        PlannerKind::Escape,
    ))?;
    let world = World::new(r.scenario());
    if world.len() >= 3 {
        let (lo, hi) = world.bounds(2);
        fig = fig.inset(Region {
            lo_m: DVec3::new(lo.x - 30.0, lo.y - 8.0, 0.0),
            hi_m: DVec3::new(hi.x + 15.0, hi.y + 4.0, hi.z + 8.0),
        });
    }
    Ok((
        fig,
        "The escape-force (blue), D-APF (orange) and general APF (red, dashed) paths past the \
         symmetric pair and the box; the lower panel enlarges the avoidance of the box, as the \
         paper's Fig. 9 does."
            .to_string(),
    ))
}

/// The figure of an experiment and its caption.
pub fn experiment_figure(
    e: ExperimentId,
    runs: &Runs,
) -> Result<(PathFigure, String), ReportError> {
    match e {
        ExperimentId::Exp1 => exp1_figure(runs),
        ExperimentId::Exp2 => exp2_figure(runs),
        ExperimentId::Exp3 => exp3_figure(runs),
        ExperimentId::Comparison => comparison_figure(runs),
    }
}

/// Writes every experiment's figure in every view as SVG and PNG into
/// `out_dir/figures/`, in parallel.
pub fn write_figures(
    runs: &Runs,
    out_dir: &Path,
    progress: bool,
) -> Result<Vec<FigureSet>, ReportError> {
    let dir = out_dir.join("figures");
    std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let figs = ExperimentId::ALL
        .iter()
        .map(|&e| experiment_figure(e, runs).map(|f| (e, f)))
        .collect::<Result<Vec<_>, _>>()?;
    let jobs: Vec<(usize, View)> = (0..figs.len())
        .flat_map(|k| VIEWS.iter().map(move |&v| (k, v)))
        .collect();
    let bar = progress_bar(jobs.len(), progress, "figures");
    let files = jobs
        .par_iter()
        .map(|&(k, view)| {
            let (e, (fig, _)) = &figs[k];
            let stem = format!("{}-{}", e.slug(), view.name());
            let svg = PathBuf::from("figures").join(format!("{stem}.svg"));
            let png = PathBuf::from("figures").join(format!("{stem}.png"));
            fig.write_svg(view, &out_dir.join(&svg))?;
            fig.write_png(view, &out_dir.join(&png))?;
            bar.inc(1);
            Ok::<_, ReportError>((
                k,
                FigureFile {
                    view: view.name(),
                    svg,
                    png,
                },
            ))
        })
        .collect::<Result<Vec<_>, _>>()?;
    bar.finish();
    Ok(figs
        .into_iter()
        .enumerate()
        .map(|(k, (experiment, (_, caption)))| FigureSet {
            experiment,
            caption,
            files: files
                .iter()
                .filter(|(j, _)| *j == k)
                .map(|(_, f)| f.clone())
                .collect(),
        })
        .collect())
}
