//! One picture per family: a generated scene seen from above, with its road,
//! its offline optimum and the path one planner flew.

use std::path::{Path, PathBuf};

use escapefield_eval::figure::{LineStyle, Marker, MarkerShape, PathFigure, PathSeries, Rgb, View};
use escapefield_eval::EvalError;
use escapefield_onboard::geometry::Geometry;
use escapefield_world::World;
use glam::DVec3;

use crate::course::frame_at;
use crate::generate::BenchScene;

/// The figure of `scene`: obstacles (intruders where they meet the drone),
/// the GME's road, the optimum, and `flown` (label, path) if given.
pub fn scene_figure(
    scene: &BenchScene,
    speed_mps: f64,
    flown: Option<(&str, Vec<DVec3>)>,
) -> PathFigure {
    let c = &scene.course;
    let mut fig = PathFigure::new(format!(
        "{}, seed {}: {} obstacle encounters, optimum {:.1} m",
        scene.family, scene.seed, c.encounters, scene.optimum.length_m
    ));
    let statics = World::from_obstacles(&c.statics);
    for i in 0..statics.len() {
        fig = fig.obstacle(statics.geometry(i), None);
    }
    for it in &c.intruders {
        let f = frame_at(&c.road_m, it.at_m);
        let center_m = f.point(0.0, it.left_m, c.follow_up_m + it.up_m);
        fig = fig.obstacle(
            Geometry::Sphere {
                center_m,
                radius_m: it.radius_m,
            },
            Some(format!("{:?} {:.0} m/s", it.kind, it.speed_mps).to_lowercase()),
        );
    }
    let road: Vec<DVec3> = c
        .gme_path(speed_mps)
        .iter()
        .map(|p| p.extend(0.0))
        .collect();
    fig = fig.path(PathSeries::new("GME road", road, Rgb::GREY).style(LineStyle::Dashed));
    fig = fig.path(
        PathSeries::new(
            "shortest path keeping d0",
            scene.optimum.points_m.clone(),
            Rgb::GREEN,
        )
        .style(LineStyle::Dotted)
        .width(3),
    );
    if let Some((label, pts)) = flown {
        fig = fig.path(PathSeries::new(label, pts, Rgb::BLUE));
    }
    if let Some(start) = scene.optimum.points_m.first() {
        fig = fig.marker(Marker::new(*start, MarkerShape::Triangle, Rgb::BLACK).label("start"));
    }
    fig
}

/// Writes the top view of `fig` as `stem.svg` and `stem.png` in `dir`; returns the PNG's path.
pub fn write_top(fig: &PathFigure, dir: &Path, stem: &str) -> Result<PathBuf, EvalError> {
    std::fs::create_dir_all(dir).map_err(|source| EvalError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    fig.write(View::Top, &dir.join(format!("{stem}.svg")))?;
    let png = dir.join(format!("{stem}.png"));
    fig.write(View::Top, &png)?;
    Ok(png)
}
