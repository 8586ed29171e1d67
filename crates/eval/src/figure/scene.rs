//! A figure's content projected onto the plane of one view: filled
//! polygons, lines, markers and texts in drawing order, plus the legend.

use escapefield_onboard::geometry::Geometry;
use glam::DVec3;

use super::camera::Projector;
use super::geom2d::{clip_segment_3d, convex_hull, nice_step, Rect2, P2};
use super::mesh::Mesh;
use super::{LineStyle, MarkerShape, PathFigure, Region, Rgb};

/// Light direction for the shading of 3-D faces (toward the light).
const LIGHT: DVec3 = DVec3::new(0.35, -0.45, 0.82);

/// Where a text sits relative to its point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    /// Centred above the point.
    Above,
    /// Centred on the point.
    Center,
    /// To the right of the point, vertically centred.
    Right,
}

/// One drawing primitive in plane coordinates.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Prim {
    /// A filled polygon.
    Fill {
        pts: Vec<P2>,
        color: Rgb,
        alpha: f64,
    },
    /// A filled polygon behind everything (the ground), ignored when placing the legend.
    Background {
        pts: Vec<P2>,
        color: Rgb,
        alpha: f64,
    },
    /// A polyline.
    Line {
        pts: Vec<P2>,
        color: Rgb,
        alpha: f64,
        width_px: u32,
        style: LineStyle,
    },
    /// A marker glyph with an optional label.
    Marker {
        at: P2,
        shape: MarkerShape,
        color: Rgb,
        label: Option<String>,
    },
    /// A text.
    Text {
        at: P2,
        text: String,
        size_px: u32,
        color: Rgb,
        anchor: Anchor,
    },
}

/// A legend entry's glyph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Glyph {
    Line(Rgb, LineStyle, u32),
    Fill(Rgb),
    Marker(MarkerShape, Rgb),
}

/// A view's content.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scene {
    /// Primitives in drawing order.
    pub prims: Vec<Prim>,
    /// Bounds of the content (not of the texts), plane units.
    pub bounds: Rect2,
    /// Legend entries.
    pub legend: Vec<(Glyph, String)>,
}

impl Scene {
    fn push_line(&mut self, pts: Vec<P2>, color: Rgb, alpha: f64, width_px: u32, style: LineStyle) {
        if pts.len() >= 2 {
            for p in &pts {
                self.bounds.include(*p);
            }
            self.prims.push(Prim::Line {
                pts,
                color,
                alpha,
                width_px,
                style,
            });
        }
    }

    fn push_fill(&mut self, pts: Vec<P2>, color: Rgb, alpha: f64) {
        if pts.len() >= 3 {
            for p in &pts {
                self.bounds.include(*p);
            }
            self.prims.push(Prim::Fill { pts, color, alpha });
        }
    }

    fn push_text(&mut self, at: P2, text: String, size_px: u32, color: Rgb, anchor: Anchor) {
        self.bounds.include(at);
        self.prims.push(Prim::Text {
            at,
            text,
            size_px,
            color,
            anchor,
        });
    }
}

/// World points projected and cut into continuous plane polylines.
fn project_polyline(proj: &Projector, pts: &[DVec3], clip: Option<&Region>) -> Vec<Vec<P2>> {
    let mut out: Vec<Vec<P2>> = Vec::new();
    let mut cur: Vec<P2> = Vec::new();
    let flush = |cur: &mut Vec<P2>, out: &mut Vec<Vec<P2>>| {
        if cur.len() >= 2 {
            out.push(std::mem::take(cur));
        }
        cur.clear();
    };
    if pts.len() == 1 {
        if let Some(p) = proj.project(pts[0]) {
            out.push(vec![p, p]);
        }
        return out;
    }
    for w in pts.windows(2) {
        let seg = match clip {
            Some(r) => clip_segment_3d(w[0], w[1], r.lo_m, r.hi_m),
            None => Some((w[0], w[1])),
        };
        let Some((a, b)) = seg else {
            flush(&mut cur, &mut out);
            continue;
        };
        let Some((pa, pb)) = proj.project_segment(a, b) else {
            flush(&mut cur, &mut out);
            continue;
        };
        let joined = cur
            .last()
            .is_some_and(|l| (l.0 - pa.0).abs() < 1e-12 && (l.1 - pa.1).abs() < 1e-12);
        if !joined {
            flush(&mut cur, &mut out);
            cur.push(pa);
        }
        cur.push(pb);
    }
    flush(&mut cur, &mut out);
    out
}

/// Shaded colour of a face with normal `n`.
fn shade(c: Rgb, n: DVec3) -> Rgb {
    let k = 0.62 + 0.38 * n.dot(LIGHT.normalize()).max(0.0);
    let f = |x: u8| ((x as f64) * k + 255.0 * (1.0 - k) * 0.25).clamp(0.0, 255.0) as u8;
    Rgb(f(c.0), f(c.1), f(c.2))
}

/// `c` blended halfway toward white.
fn light(c: Rgb) -> Rgb {
    let f = |x: u8| ((x as u16 + 255) / 2) as u8;
    Rgb(f(c.0), f(c.1), f(c.2))
}

/// The world box of everything in the figure (paths, obstacles, markers), m.
pub(crate) fn world_bounds(fig: &PathFigure) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut add = |p: DVec3| {
        if p.is_finite() {
            lo = lo.min(p);
            hi = hi.max(p);
        }
    };
    for p in &fig.paths {
        p.points_m.iter().for_each(|q| add(*q));
    }
    for o in &fig.obstacles {
        Mesh::of(&o.geometry).vertices.iter().for_each(|q| add(*q));
    }
    for m in &fig.markers {
        add(m.pos_m);
    }
    (lo.x <= hi.x).then_some((lo, hi))
}

/// The main direction of travel: from the first to the last point of the first path, rad.
pub(crate) fn main_heading_rad(fig: &PathFigure) -> f64 {
    fig.paths
        .iter()
        .find(|p| p.points_m.len() >= 2)
        .map(|p| {
            let d = p.points_m[p.points_m.len() - 1] - p.points_m[0];
            if d.x.hypot(d.y) > 1e-9 {
                d.y.atan2(d.x)
            } else {
                0.0
            }
        })
        .unwrap_or(0.0)
}

/// The content of `fig` in the view of `proj`; a perspective view limited to `clip` (m) if given.
pub(crate) fn build(fig: &PathFigure, proj: &Projector, clip: Option<&Region>) -> Scene {
    let mut sc = Scene::default();
    let inside = |p: DVec3| match clip {
        Some(r) => p.cmpge(r.lo_m).all() && p.cmple(r.hi_m).all(),
        None => true,
    };

    if proj.is_perspective() {
        ground_grid(fig, proj, clip, &mut sc);
        for p in fig.paths.iter().filter(|p| p.ground_shadow) {
            let shadow: Vec<DVec3> = p
                .points_m
                .iter()
                .map(|q| DVec3::new(q.x, q.y, 0.0))
                .collect();
            for piece in project_polyline(proj, &shadow, clip) {
                sc.push_line(piece, Rgb(150, 150, 150), 0.8, 1, LineStyle::Solid);
            }
        }
    }

    // obstacles, far ones first
    let mut order: Vec<(f64, usize, Mesh)> = fig
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let mesh = Mesh::of(&o.geometry);
            let c = mesh.vertices.iter().sum::<DVec3>() / mesh.vertices.len().max(1) as f64;
            (proj.depth(c), i, mesh)
        })
        .filter(|(_, _, mesh)| match clip {
            Some(r) => {
                let lo = mesh
                    .vertices
                    .iter()
                    .fold(DVec3::splat(f64::INFINITY), |a, v| a.min(*v));
                let hi = mesh
                    .vertices
                    .iter()
                    .fold(DVec3::splat(f64::NEG_INFINITY), |a, v| a.max(*v));
                lo.cmple(r.hi_m).all() && hi.cmpge(r.lo_m).all()
            }
            None => true,
        })
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, i, mesh) in &order {
        let o = &fig.obstacles[*i];
        if proj.is_perspective() {
            draw_mesh_3d(proj, mesh, o.color, &mut sc);
        } else {
            let pts: Vec<P2> = mesh
                .vertices
                .iter()
                .filter_map(|v| proj.project(*v))
                .collect();
            let hull = convex_hull(&pts);
            if hull.len() >= 3 {
                let mut ring = hull.clone();
                ring.push(hull[0]);
                sc.push_fill(hull, o.color, 0.30);
                sc.push_line(ring, o.color, 1.0, 2, LineStyle::Solid);
            }
        }
        if let Some(label) = &o.label {
            // above the highest projected vertex
            let top = mesh
                .vertices
                .iter()
                .filter_map(|v| proj.project(*v))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some(top) = top {
                sc.push_text(top, label.clone(), 15, Rgb(90, 40, 30), Anchor::Above);
            }
        }
    }
    if !fig.obstacles.is_empty() {
        sc.legend
            .push((Glyph::Fill(Rgb::BROWN), fig.obstacle_legend.clone()));
    }

    // paths; in perspective, what an obstacle hides is drawn faint
    let geoms: Vec<Geometry> = order
        .iter()
        .map(|(_, i, _)| fig.obstacles[*i].geometry)
        .collect();
    let step_m = world_bounds(fig)
        .map_or(1.0, |(lo, hi)| (hi - lo).length() / 300.0)
        .max(0.05);
    for p in &fig.paths {
        match proj.eye() {
            Some(eye) if !geoms.is_empty() => {
                for (hidden, run) in occlusion_runs(eye, &geoms, &p.points_m, step_m) {
                    let (alpha, width) = if hidden { (0.4, 1) } else { (1.0, p.width_px) };
                    for piece in project_polyline(proj, &run, clip) {
                        sc.push_line(piece, p.color, alpha, width, p.style);
                    }
                }
            }
            _ => {
                for piece in project_polyline(proj, &p.points_m, clip) {
                    sc.push_line(piece, p.color, 1.0, p.width_px, p.style);
                }
            }
        }
        if !p.label.is_empty() {
            sc.legend
                .push((Glyph::Line(p.color, p.style, p.width_px), p.label.clone()));
        }
    }

    // markers
    for m in fig.markers.iter().filter(|m| inside(m.pos_m)) {
        if proj.is_perspective() && m.pos_m.z > 0.0 {
            let foot = DVec3::new(m.pos_m.x, m.pos_m.y, 0.0);
            for piece in project_polyline(proj, &[m.pos_m, foot], None) {
                sc.push_line(piece, m.color, 0.7, 1, LineStyle::Dotted);
            }
        }
        if let Some(at) = proj.project(m.pos_m) {
            sc.bounds.include(at);
            sc.prims.push(Prim::Marker {
                at,
                shape: m.shape,
                color: m.color,
                label: m.label.clone(),
            });
        }
        if let Some(text) = &m.legend {
            if !sc.legend.iter().any(|(_, t)| t == text) {
                sc.legend
                    .push((Glyph::Marker(m.shape, m.color), text.clone()));
            }
        }
    }
    sc
}

/// A polyline cut into runs that obstacles hide from `eye` (true) or not,
/// with segments subdivided to at most `step_m`.
fn occlusion_runs(
    eye: DVec3,
    geoms: &[Geometry],
    pts: &[DVec3],
    step_m: f64,
) -> Vec<(bool, Vec<DVec3>)> {
    // hidden: the sight line enters an obstacle before the point (points
    // inside an obstacle are hidden too; points on its surface are not)
    let hidden = |p: DVec3| {
        let d = p - eye;
        geoms
            .iter()
            .any(|g| g.ray_cast(eye, d).is_some_and(|t| t < 1.0 - 1e-6))
    };
    let mut runs: Vec<(bool, Vec<DVec3>)> = Vec::new();
    for w in pts.windows(2) {
        let n = (((w[1] - w[0]).length() / step_m).ceil() as usize).clamp(1, 10_000);
        for k in 0..n {
            let a = w[0].lerp(w[1], k as f64 / n as f64);
            let b = w[0].lerp(w[1], (k + 1) as f64 / n as f64);
            let h = hidden(0.5 * (a + b));
            match runs.last_mut() {
                Some((rh, run)) if *rh == h => run.push(b),
                _ => runs.push((h, vec![a, b])),
            }
        }
    }
    runs
}

/// Front faces (shaded, opaque), then visible sharp edges and silhouette edges.
fn draw_mesh_3d(proj: &Projector, mesh: &Mesh, color: Rgb, sc: &mut Scene) {
    let front: Vec<bool> = (0..mesh.faces.len())
        .map(|f| proj.faces_viewer(mesh.face_center(f), mesh.normals[f]))
        .collect();
    let mut faces: Vec<(f64, usize)> = (0..mesh.faces.len())
        .filter(|&f| front[f])
        .map(|f| (proj.depth(mesh.face_center(f)), f))
        .collect();
    faces.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, f) in faces {
        let pts: Option<Vec<P2>> = mesh.faces[f]
            .iter()
            .map(|&k| proj.project(mesh.vertices[k]))
            .collect();
        if let Some(pts) = pts {
            sc.push_fill(pts, shade(light(color), mesh.normals[f]), 1.0);
        }
    }
    let dark = Rgb(
        (color.0 as f64 * 0.6) as u8,
        (color.1 as f64 * 0.6) as u8,
        (color.2 as f64 * 0.6) as u8,
    );
    for (&(a, b), adj) in &mesh.edge_faces {
        let visible = adj.iter().any(|&f| front[f]);
        let silhouette = adj.iter().any(|&f| front[f]) && adj.iter().any(|&f| !front[f]);
        let sharp = mesh.sharp_edges.contains(&(a, b));
        if (sharp && visible) || silhouette {
            if let Some((pa, pb)) = proj.project_segment(mesh.vertices[a], mesh.vertices[b]) {
                sc.push_line(vec![pa, pb], dark, 1.0, 1, LineStyle::Solid);
            }
        }
    }
}

/// A ground grid (z = 0) under the content, with metre labels and a vertical axis.
fn ground_grid(fig: &PathFigure, proj: &Projector, clip: Option<&Region>, sc: &mut Scene) {
    let (lo, hi) = match clip {
        Some(r) => (r.lo_m, r.hi_m),
        None => match world_bounds(fig) {
            Some(b) => b,
            None => return,
        },
    };
    let span = (hi.x - lo.x).max(hi.y - lo.y).max(1.0);
    let step = nice_step(span, 8.0);
    let pad = if clip.is_some() { 0.0 } else { 0.05 * span };
    let x0 = ((lo.x - pad) / step).floor() * step;
    let x1 = ((hi.x + pad) / step).ceil() * step;
    let y0 = ((lo.y - pad) / step).floor() * step;
    let y1 = ((hi.y + pad) / step).ceil() * step;
    let grey = Rgb(200, 200, 200);
    let count = |a: f64, b: f64| ((b - a) / step).round().max(0.0) as usize;
    for k in 0..=count(x0, x1) {
        let x = x0 + k as f64 * step;
        for piece in project_polyline(
            proj,
            &[DVec3::new(x, y0, 0.0), DVec3::new(x, y1, 0.0)],
            None,
        ) {
            sc.push_line(piece, grey, 1.0, 1, LineStyle::Solid);
        }
    }
    for k in 0..=count(y0, y1) {
        let y = y0 + k as f64 * step;
        for piece in project_polyline(
            proj,
            &[DVec3::new(x0, y, 0.0), DVec3::new(x1, y, 0.0)],
            None,
        ) {
            sc.push_line(piece, grey, 1.0, 1, LineStyle::Solid);
        }
    }
    // labels along the nearer edges
    let ty = if proj.depth(DVec3::new(0.5 * (x0 + x1), y0, 0.0))
        < proj.depth(DVec3::new(0.5 * (x0 + x1), y1, 0.0))
    {
        y0 - 0.04 * (y1 - y0).max(step)
    } else {
        y1 + 0.04 * (y1 - y0).max(step)
    };
    let tx = if proj.depth(DVec3::new(x0, 0.5 * (y0 + y1), 0.0))
        < proj.depth(DVec3::new(x1, 0.5 * (y0 + y1), 0.0))
    {
        x0 - 0.04 * (x1 - x0).max(step)
    } else {
        x1 + 0.04 * (x1 - x0).max(step)
    };
    let label_color = Rgb(70, 70, 70);
    let every_x = (count(x0, x1) / 8).max(1);
    for k in (0..=count(x0, x1)).step_by(every_x) {
        let x = x0 + k as f64 * step;
        if let Some(p) = proj.project(DVec3::new(x, ty, 0.0)) {
            sc.push_text(p, fmt_m(x), 13, label_color, Anchor::Center);
        }
    }
    let every_y = (count(y0, y1) / 8).max(1);
    for k in (0..=count(y0, y1)).step_by(every_y) {
        let y = y0 + k as f64 * step;
        if let Some(p) = proj.project(DVec3::new(tx, y, 0.0)) {
            sc.push_text(p, fmt_m(y), 13, label_color, Anchor::Center);
        }
    }
    // axis names beyond the ends of the labelled edges: x past its far end, y past the end away from the x labels
    let x_end = x1 + 0.08 * (x1 - x0).max(step);
    if let Some(p) = proj.project(DVec3::new(x_end, ty, 0.0)) {
        sc.push_text(p, "x (m, east)".to_string(), 15, Rgb::BLACK, Anchor::Center);
    }
    let y_end = if ty < 0.5 * (y0 + y1) {
        y1 + 0.08 * (y1 - y0).max(step)
    } else {
        y0 - 0.08 * (y1 - y0).max(step)
    };
    if let Some(p) = proj.project(DVec3::new(tx, y_end, 0.0)) {
        sc.push_text(
            p,
            "y (m, north)".to_string(),
            15,
            Rgb::BLACK,
            Anchor::Center,
        );
    }
    // vertical axis at the farthest corner
    let corners = [
        DVec3::new(x0, y0, 0.0),
        DVec3::new(x1, y0, 0.0),
        DVec3::new(x0, y1, 0.0),
        DVec3::new(x1, y1, 0.0),
    ];
    let far = corners
        .iter()
        .copied()
        .max_by(|a, b| proj.depth(*a).total_cmp(&proj.depth(*b)))
        .unwrap_or(corners[0]);
    let ztop = hi.z.max(1.0);
    let zstep = nice_step(ztop, 2.0);
    let ztop = (ztop / zstep).ceil() * zstep;
    for piece in project_polyline(proj, &[far, far + DVec3::Z * ztop], None) {
        sc.push_line(piece, Rgb(120, 120, 120), 1.0, 1, LineStyle::Solid);
    }
    let nz = (ztop / zstep).round() as usize;
    for k in 1..=nz {
        let z = k as f64 * zstep;
        if let Some(p) = proj.project(far + DVec3::Z * z) {
            sc.push_text(
                p,
                format!("  z {}", fmt_m(z)),
                13,
                label_color,
                Anchor::Right,
            );
        }
    }
}

/// A coordinate in m without needless decimals.
fn fmt_m(x: f64) -> String {
    let r = (x * 10.0).round() / 10.0;
    if (r - r.round()).abs() < 1e-9 {
        format!("{}", r.round() as i64)
    } else {
        format!("{r:.1}")
    }
}
