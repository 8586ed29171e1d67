//! Path figures: labelled paths, obstacles, markers and an optional zoomed
//! panel, in a top view (x-y), a side view (x-z) or a 3-D perspective view,
//! written as SVG or PNG with the bundled DejaVu Sans font.
//!
//! ```no_run
//! use escapefield_eval::figure::{PathFigure, PathSeries, Rgb, View};
//! use glam::DVec3;
//! let fig = PathFigure::new("A straight flight")
//!     .path(PathSeries::new("drone", vec![DVec3::new(0.0, 0.0, 10.0), DVec3::new(50.0, 0.0, 10.0)], Rgb::BLUE));
//! fig.write(View::Top, std::path::Path::new("top.svg")).unwrap();
//! ```

mod camera;
mod draw;
mod geom2d;
mod mesh;
mod scene;

use std::path::Path;

use escapefield_onboard::geometry::Geometry;
use glam::DVec3;

pub use camera::{Camera, View};
pub use draw::MAX_PLOT_COORD;
pub use mesh::Mesh;

use crate::error::EvalError;

/// An opaque colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// The drone's path (matplotlib's tab:blue).
    pub const BLUE: Rgb = Rgb(31, 119, 180);
    /// The follow track (tab:green).
    pub const GREEN: Rgb = Rgb(44, 160, 44);
    /// Warnings and turn starts (tab:orange).
    pub const ORANGE: Rgb = Rgb(255, 127, 14);
    /// Collisions (tab:red).
    pub const RED: Rgb = Rgb(214, 39, 40);
    /// Closest approaches (tab:purple).
    pub const PURPLE: Rgb = Rgb(148, 103, 189);
    /// The GME (dark grey).
    pub const GREY: Rgb = Rgb(90, 90, 90);
    /// Obstacles (tab:brown).
    pub const BROWN: Rgb = Rgb(140, 86, 75);
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
}

/// How a path's line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// A continuous line.
    #[default]
    Solid,
    /// Dashes.
    Dashed,
    /// Dots.
    Dotted,
}

/// One labelled path (world ENU points, m).
#[derive(Debug, Clone, PartialEq)]
pub struct PathSeries {
    /// Legend text; an empty label stays out of the legend.
    pub label: String,
    /// The path's points, m.
    pub points_m: Vec<DVec3>,
    /// Line colour.
    pub color: Rgb,
    /// Line style.
    pub style: LineStyle,
    /// Line width, px.
    pub width_px: u32,
    /// Also draw its shadow on the ground in the 3-D view.
    pub ground_shadow: bool,
}

impl PathSeries {
    /// A solid 2 px path.
    pub fn new(label: impl Into<String>, points_m: Vec<DVec3>, color: Rgb) -> Self {
        PathSeries {
            label: label.into(),
            points_m,
            color,
            style: LineStyle::Solid,
            width_px: 2,
            ground_shadow: false,
        }
    }

    /// With this line style.
    pub fn style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }

    /// With this line width, px.
    pub fn width(mut self, width_px: u32) -> Self {
        self.width_px = width_px.max(1);
        self
    }

    /// With its ground shadow drawn in the 3-D view.
    pub fn shadow(mut self) -> Self {
        self.ground_shadow = true;
        self
    }
}

/// One obstacle to draw, at one moment.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleShape {
    /// Its exact shape and pose.
    pub geometry: Geometry,
    /// A short label written next to it (e.g. its index); `None` for none.
    pub label: Option<String>,
    /// Fill and outline colour (the fill is translucent).
    pub color: Rgb,
}

/// How a marker is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerShape {
    /// A filled circle.
    Circle,
    /// A cross (x).
    Cross,
    /// A filled triangle.
    Triangle,
    /// A filled diamond.
    Diamond,
}

/// A marked point with an optional label (e.g. "turn starts here").
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Where, m.
    pub pos_m: DVec3,
    /// Glyph.
    pub shape: MarkerShape,
    /// Colour.
    pub color: Rgb,
    /// Text written next to it; `None` for none.
    pub label: Option<String>,
    /// Legend entry for this kind of marker; markers with equal legend text share one entry.
    pub legend: Option<String>,
}

impl Marker {
    /// A marker without label or legend entry.
    pub fn new(pos_m: DVec3, shape: MarkerShape, color: Rgb) -> Self {
        Marker {
            pos_m,
            shape,
            color,
            label: None,
            legend: None,
        }
    }

    /// With a label next to it.
    pub fn label(mut self, text: impl Into<String>) -> Self {
        self.label = Some(text.into());
        self
    }

    /// With a legend entry.
    pub fn legend(mut self, text: impl Into<String>) -> Self {
        self.legend = Some(text.into());
        self
    }
}

/// A box of the world (m) a zoomed panel shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Lowest corner, m.
    pub lo_m: DVec3,
    /// Highest corner, m.
    pub hi_m: DVec3,
}

/// A figure of paths among obstacles, drawn in one of three [`View`]s.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFigure {
    /// Title above the figure.
    pub title: String,
    /// Paths, drawn in order (the last on top).
    pub paths: Vec<PathSeries>,
    /// Obstacles.
    pub obstacles: Vec<ObstacleShape>,
    /// Legend text for the obstacles.
    pub obstacle_legend: String,
    /// Marked points.
    pub markers: Vec<Marker>,
    /// A region shown again, zoomed, in a panel below the main one.
    pub inset: Option<Region>,
    /// Figure width, px (the height follows from the content).
    pub width_px: u32,
}

impl PathFigure {
    /// An empty figure 1200 px wide.
    pub fn new(title: impl Into<String>) -> Self {
        PathFigure {
            title: title.into(),
            paths: Vec::new(),
            obstacles: Vec::new(),
            obstacle_legend: "obstacle".to_string(),
            markers: Vec::new(),
            inset: None,
            width_px: 1200,
        }
    }

    /// Adds a path.
    pub fn path(mut self, p: PathSeries) -> Self {
        self.paths.push(p);
        self
    }

    /// Adds an obstacle in the default colour.
    pub fn obstacle(mut self, geometry: Geometry, label: Option<String>) -> Self {
        self.obstacles.push(ObstacleShape {
            geometry,
            label,
            color: Rgb::BROWN,
        });
        self
    }

    /// Adds a marker.
    pub fn marker(mut self, m: Marker) -> Self {
        self.markers.push(m);
        self
    }

    /// Adds a zoomed panel of `region`.
    pub fn inset(mut self, region: Region) -> Self {
        self.inset = Some(region);
        self
    }

    /// Sets the figure's width, px (at least 400).
    pub fn width(mut self, width_px: u32) -> Self {
        self.width_px = width_px.max(400);
        self
    }

    /// Writes the figure in `view` to `path`: PNG if its extension is `png`, SVG otherwise.
    pub fn write(&self, view: View, path: &Path) -> Result<(), EvalError> {
        let is_png = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if is_png {
            self.write_png(view, path)
        } else {
            self.write_svg(view, path)
        }
    }

    /// Writes the figure in `view` as SVG.
    pub fn write_svg(&self, view: View, path: &Path) -> Result<(), EvalError> {
        draw::write_svg(self, view, path)
    }

    /// Writes the figure in `view` as PNG.
    pub fn write_png(&self, view: View, path: &Path) -> Result<(), EvalError> {
        draw::write_png(self, view, path)
    }

    /// The figure in `view` as an SVG document.
    pub fn to_svg_string(&self, view: View) -> Result<String, EvalError> {
        draw::svg_string(self, view)
    }
}
