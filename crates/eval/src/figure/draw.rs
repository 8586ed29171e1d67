//! Laying out and drawing a path figure with plotters (SVG and PNG backends).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::camera::{Camera, Projector, View};
use super::geom2d::{clip_polygon, clip_polyline, Rect2, P2};
use super::scene::{self, Anchor, Glyph, Prim, Scene};
use super::{LineStyle, MarkerShape, PathFigure, Rgb};
use crate::error::EvalError;

/// The font family every text uses.
const FONT: &str = crate::font::FAMILY;

/// Height of the title row, px.
const TITLE_H: u32 = 44;
/// 2-D panel: space for the y tick labels and axis name (left), px.
const LEFT_2D: u32 = 100;
/// 2-D panel: space for the x tick labels and axis name (bottom), px.
const BOTTOM_2D: u32 = 58;
/// Space above a panel's plot (for its subtitle), px.
const TOP: u32 = 30;
/// Space right of a plot, px.
const RIGHT: u32 = 28;
/// 3-D panel margin on the other sides, px.
const MARGIN_3D: u32 = 12;

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn rgba(c: Rgb, alpha: f64) -> RGBAColor {
    RGBAColor(c.0, c.1, c.2, alpha.clamp(0.0, 1.0))
}

/// One panel of a figure: its content, the window of the plane it shows and its layout.
struct Panel {
    scene: Scene,
    window: Rect2,
    height_px: u32,
    axes: Option<(&'static str, &'static str)>,
    legend: bool,
    /// Height of a legend strip below the plot, px; 0 puts the legend inside the plot.
    legend_strip_px: u32,
    subtitle: Option<String>,
    zoom_box: Option<Rect2>,
}

/// Legend line height, px.
const LEGEND_LINE_H: i32 = 24;
/// Legend glyph width, px.
const LEGEND_GLYPH_W: i32 = 36;
/// Width of one legend character, px (conservative for DejaVu Sans at 16 px).
const LEGEND_CHAR_W: f64 = 10.0;

/// The height of a legend strip below a plot `plot_w` x `plot_h` px: 0 when
/// the legend fits inside it (at most 55 % of its height), px.
fn legend_strip(scene: &Scene, plot_w: f64, plot_h: f64) -> u32 {
    let n = scene.legend.len();
    if n == 0 || (15 + LEGEND_LINE_H * n as i32) as f64 <= 0.55 * plot_h {
        return 0;
    }
    let mut rows = 1u32;
    let mut x = 0.0;
    for (_, t) in &scene.legend {
        let w = (LEGEND_GLYPH_W + 8 + 24) as f64 + LEGEND_CHAR_W * t.chars().count() as f64;
        if x > 0.0 && x + w > plot_w {
            rows += 1;
            x = 0.0;
        }
        x += w;
    }
    rows * (LEGEND_LINE_H as u32 + 4) + 10
}

/// Extends `r` so that it has the aspect of `w_px` x `h_px` (equal scale on both axes),
/// around its centre, or upward only when `anchor_bottom`.
fn fit_aspect(r: Rect2, w_px: f64, h_px: f64, anchor_bottom: bool) -> Rect2 {
    let s = (w_px / r.du().max(1e-9)).min(h_px / r.dv().max(1e-9));
    let (du, dv) = (w_px / s, h_px / s);
    let cu = 0.5 * (r.u0 + r.u1);
    let cv = 0.5 * (r.v0 + r.v1);
    let (v0, v1) = if anchor_bottom {
        (r.v0, r.v0 + dv)
    } else {
        (cv - 0.5 * dv, cv + 0.5 * dv)
    };
    Rect2 {
        u0: cu - 0.5 * du,
        u1: cu + 0.5 * du,
        v0,
        v1,
    }
}

/// Plot height for a content of aspect dv/du in a plot `plot_w` px wide, clamped, px.
fn plot_height(r: &Rect2, plot_w: f64, min_h: f64, max_h: f64) -> f64 {
    (plot_w * r.dv() / r.du().max(1e-9)).clamp(min_h, max_h)
}

/// Builds the panels of `fig` in `view`.
fn panels(fig: &PathFigure, view: View) -> Vec<Panel> {
    let w = fig.width_px as f64;
    let mut out = Vec::new();
    match view {
        View::Top | View::Side => {
            let proj = if view == View::Top {
                Projector::Top
            } else {
                Projector::Side
            };
            let axes = if view == View::Top {
                ("x (m, east)", "y (m, north)")
            } else {
                ("x (m, east)", "z (m, up)")
            };
            let plot_w = w - (LEFT_2D + RIGHT) as f64;
            let mut scene = scene::build(fig, &proj, None);
            if view == View::Side {
                // the ground below z = 0
                let far = 1e7;
                scene.prims.insert(
                    0,
                    Prim::Background {
                        pts: vec![(-far, -far), (far, -far), (far, 0.0), (-far, 0.0)],
                        color: Rgb(205, 180, 140),
                        alpha: 0.45,
                    },
                );
            }
            let mut content = if scene.bounds.is_empty() {
                Rect2 {
                    u0: 0.0,
                    u1: 10.0,
                    v0: 0.0,
                    v1: 10.0,
                }
            } else {
                scene.bounds
            };
            if view == View::Side {
                content.v0 = content.v0.min(0.0);
            }
            let content = sane_window(&content).padded(0.04, 2.0, 10.0);
            let plot_h = plot_height(&content, plot_w, 240.0, 720.0);
            let window = fit_aspect(content, plot_w, plot_h, view == View::Side);
            let inset = fig.inset.map(|r| {
                let (a, b) = match view {
                    View::Top => ((r.lo_m.x, r.lo_m.y), (r.hi_m.x, r.hi_m.y)),
                    _ => ((r.lo_m.x, r.lo_m.z), (r.hi_m.x, r.hi_m.z)),
                };
                let mut z = Rect2::EMPTY;
                z.include(a);
                z.include(b);
                z
            });
            let strip = legend_strip(&scene, plot_w, plot_h);
            out.push(Panel {
                scene: scene.clone(),
                window,
                height_px: plot_h.round() as u32 + TOP + BOTTOM_2D + strip,
                axes: Some(axes),
                legend: true,
                legend_strip_px: strip,
                subtitle: None,
                zoom_box: inset,
            });
            if let Some(z) = inset {
                let zc = z.padded(0.02, 0.5, 4.0);
                let ph = plot_height(&zc, plot_w, 300.0, 640.0);
                out.push(Panel {
                    scene,
                    window: fit_aspect(zc, plot_w, ph, false),
                    height_px: ph.round() as u32 + TOP + BOTTOM_2D,
                    axes: Some(axes),
                    legend: false,
                    legend_strip_px: 0,
                    subtitle: Some("zoom (same scale on both axes)".to_string()),
                    zoom_box: None,
                });
            }
        }
        View::Perspective(cam) => {
            let heading = scene::main_heading_rad(fig);
            let (lo, hi) =
                scene::world_bounds(fig).unwrap_or((glam::DVec3::ZERO, glam::DVec3::splat(10.0)));
            let cam = cam.unwrap_or_else(|| Camera::looking_at(lo.with_z(0.0), hi, heading));
            let plot_w = w - (2 * MARGIN_3D) as f64;
            let mut push = |scene: Scene, subtitle: Option<String>, legend: bool| {
                let content = if scene.bounds.is_empty() {
                    Rect2 {
                        u0: -1.0,
                        u1: 1.0,
                        v0: -1.0,
                        v1: 1.0,
                    }
                } else {
                    scene.bounds
                };
                let content = sane_window(&content).padded(0.03, 0.0, 1e-6);
                let ph = plot_height(&content, plot_w, 380.0, 760.0);
                let strip = if legend {
                    legend_strip(&scene, plot_w, ph)
                } else {
                    0
                };
                out.push(Panel {
                    scene,
                    window: fit_aspect(content, plot_w, ph, false),
                    height_px: ph.round() as u32 + TOP + MARGIN_3D + strip,
                    axes: None,
                    legend,
                    legend_strip_px: strip,
                    subtitle,
                    zoom_box: None,
                });
            };
            push(
                scene::build(fig, &Projector::perspective(&cam), None),
                None,
                true,
            );
            if let Some(r) = fig.inset {
                let zcam = Camera::looking_at(r.lo_m.with_z(0.0), r.hi_m, heading);
                let zs = scene::build(fig, &Projector::perspective(&zcam), Some(&r));
                push(zs, Some("zoom".to_string()), false);
            }
        }
    }
    out
}

/// Largest absolute plot coordinate drawn, m (or the perspective's projected
/// units): beyond it plotters' axis key points never finish, and no scenario
/// within its bounds (positions within 100 km) comes near it.
pub const MAX_PLOT_COORD: f64 = 1e7;

/// The plot window `w`, each edge clamped into [-[`MAX_PLOT_COORD`],
/// [`MAX_PLOT_COORD`]] (NaN edges replaced), never empty, so that drawing it
/// always ends.
pub(crate) fn sane_window(w: &Rect2) -> Rect2 {
    let clamp = |x: f64, fallback: f64| {
        if x.is_nan() {
            fallback
        } else {
            x.clamp(-MAX_PLOT_COORD, MAX_PLOT_COORD)
        }
    };
    let (mut u0, mut u1) = (clamp(w.u0, 0.0), clamp(w.u1, 10.0));
    let (mut v0, mut v1) = (clamp(w.v0, 0.0), clamp(w.v1, 10.0));
    if u1 <= u0 {
        (u0, u1) = (
            u0.min(MAX_PLOT_COORD - 10.0),
            u0.min(MAX_PLOT_COORD - 10.0) + 10.0,
        );
    }
    if v1 <= v0 {
        (v0, v1) = (
            v0.min(MAX_PLOT_COORD - 10.0),
            v0.min(MAX_PLOT_COORD - 10.0) + 10.0,
        );
    }
    Rect2 { u0, u1, v0, v1 }
}

/// Total size of the figure, px.
fn figure_size(fig: &PathFigure, panels: &[Panel]) -> (u32, u32) {
    (
        fig.width_px,
        TITLE_H + panels.iter().map(|p| p.height_px).sum::<u32>(),
    )
}

/// Draws the figure on a root area of [`figure_size`].
fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &PathFigure,
    panels: &[Panel],
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let title_style = TextStyle::from((FONT, 24).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Center));
    root.draw(&Text::new(
        fig.title.clone(),
        ((fig.width_px / 2) as i32, (TITLE_H / 2) as i32),
        title_style,
    ))
    .map_err(e)?;
    let mut y = TITLE_H as i32;
    for p in panels {
        let (_, rest) = root.split_vertically(y);
        let (area, _) = rest.split_vertically(p.height_px as i32);
        draw_panel(root, &area, p).map_err(e)?;
        y += p.height_px as i32;
    }
    root.present().map_err(e)?;
    Ok(())
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> DrawResult<DB> {
    let w = &p.window;
    let (_, area_h) = area.dim_in_pixel();
    let (area, strip) = area.split_vertically(area_h.saturating_sub(p.legend_strip_px) as i32);
    let mut builder = ChartBuilder::on(&area);
    builder.margin_top(TOP).margin_right(RIGHT);
    if p.axes.is_some() {
        builder
            .margin_left(8)
            .x_label_area_size(BOTTOM_2D)
            .y_label_area_size(LEFT_2D);
    } else {
        builder.margin_left(MARGIN_3D).margin_bottom(MARGIN_3D);
    }
    let w = &sane_window(w);
    let mut chart = builder.build_cartesian_2d(w.u0..w.u1, w.v0..w.v1)?;
    if let Some((xd, yd)) = p.axes {
        chart
            .configure_mesh()
            .x_desc(xd)
            .y_desc(yd)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .light_line_style(RGBColor(246, 246, 246))
            .bold_line_style(RGBColor(218, 218, 218))
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| tick(*y))
            .x_labels(12)
            .y_labels(8)
            .draw()?;
    }
    let plot = chart.plotting_area().clone();
    let map = |q: P2| plot.map_coordinate(&q);
    let (px, py) = plot.get_pixel_range();

    if let Some(sub) = &p.subtitle {
        let style = TextStyle::from((FONT, 17).into_font())
            .color(&RGBColor(60, 60, 60))
            .pos(Pos::new(HPos::Left, VPos::Bottom));
        root.draw(&Text::new(sub.clone(), (px.start, py.start - 6), style))?;
    }

    let mut placed: Vec<[i32; 4]> = Vec::new();
    for prim in &p.scene.prims {
        draw_prim(root, w, &map, prim, &mut placed)?;
    }
    if let Some(z) = &p.zoom_box {
        let ring = [
            (z.u0, z.v0),
            (z.u1, z.v0),
            (z.u1, z.v1),
            (z.u0, z.v1),
            (z.u0, z.v0),
        ];
        for piece in clip_polyline(&ring, w) {
            let pix: Vec<(i32, i32)> = piece.iter().map(|q| map(*q)).collect();
            dashed(root, &pix, RGBColor(80, 80, 80).stroke_width(1), 6.0, 4.0)?;
        }
        let style = TextStyle::from((FONT, 13).into_font())
            .color(&RGBColor(80, 80, 80))
            .pos(Pos::new(HPos::Left, VPos::Bottom));
        let (x, y) = map((z.u0, z.v1));
        root.draw(&Text::new("zoom", (x + 2, y - 2), style))?;
    }
    if p.legend && !p.scene.legend.is_empty() {
        if p.legend_strip_px > 0 {
            let (_, sy) = strip.get_pixel_range();
            draw_legend_strip(root, &p.scene, px, sy.start)?;
        } else {
            draw_legend(root, &p.scene, w, (px, py), &map)?;
        }
    }
    Ok(())
}

/// Draws a polyline in pixels as dashes of `on` px separated by `off` px.
fn dashed<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pix: &[(i32, i32)],
    style: ShapeStyle,
    on: f64,
    off: f64,
) -> DrawResult<DB> {
    let period = on + off;
    let mut phase = 0.0f64; // distance into the current period
    for s in pix.windows(2) {
        let (a, b) = (
            (s[0].0 as f64, s[0].1 as f64),
            (s[1].0 as f64, s[1].1 as f64),
        );
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        if len <= 0.0 {
            continue;
        }
        let mut t = 0.0f64;
        while t < len {
            let in_on = phase < on;
            let left = if in_on { on - phase } else { period - phase };
            let step = left.min(len - t);
            if in_on {
                let p0 = (a.0 + (b.0 - a.0) * t / len, a.1 + (b.1 - a.1) * t / len);
                let t1 = t + step;
                let p1 = (a.0 + (b.0 - a.0) * t1 / len, a.1 + (b.1 - a.1) * t1 / len);
                root.draw(&PathElement::new(
                    vec![
                        (p0.0.round() as i32, p0.1.round() as i32),
                        (p1.0.round() as i32, p1.1.round() as i32),
                    ],
                    style,
                ))?;
            }
            t += step;
            phase = (phase + step) % period;
        }
    }
    Ok(())
}

fn line_pixels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pix: &[(i32, i32)],
    color: RGBAColor,
    width_px: u32,
    style: LineStyle,
) -> DrawResult<DB> {
    let shape = ShapeStyle {
        color,
        filled: false,
        stroke_width: width_px,
    };
    match style {
        LineStyle::Solid => root.draw(&PathElement::new(pix.to_vec(), shape)),
        LineStyle::Dashed => dashed(root, pix, shape, 9.0 + width_px as f64, 6.0),
        LineStyle::Dotted => dashed(root, pix, shape, 2.0, 3.0 + width_px as f64),
    }
}

fn marker_glyph<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    shape: MarkerShape,
    color: RGBColor,
    r: i32,
) -> DrawResult<DB> {
    let fill = color.filled();
    let edge = BLACK.stroke_width(1);
    match shape {
        MarkerShape::Circle => {
            root.draw(&Circle::new((x, y), r, fill))?;
            root.draw(&Circle::new((x, y), r, edge))
        }
        MarkerShape::Cross => {
            let st = color.stroke_width(3);
            root.draw(&PathElement::new(vec![(x - r, y - r), (x + r, y + r)], st))?;
            root.draw(&PathElement::new(vec![(x - r, y + r), (x + r, y - r)], st))
        }
        MarkerShape::Triangle => {
            let pts = vec![(x, y - r - 1), (x + r, y + r - 1), (x - r, y + r - 1)];
            root.draw(&Polygon::new(pts.clone(), fill))?;
            let mut ring = pts;
            ring.push(ring[0]);
            root.draw(&PathElement::new(ring, edge))
        }
        MarkerShape::Diamond => {
            let pts = vec![(x, y - r - 1), (x + r, y), (x, y + r + 1), (x - r, y)];
            root.draw(&Polygon::new(pts.clone(), fill))?;
            let mut ring = pts;
            ring.push(ring[0]);
            root.draw(&PathElement::new(ring, edge))
        }
    }
}

/// Text with a translucent white box behind it, anchored at `pos` (moved
/// up or down by whole lines if it would overlap a text in `placed`).
#[allow(clippy::too_many_arguments)]
fn boxed_text<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    (x, y): (i32, i32),
    size_px: u32,
    color: RGBColor,
    h: HPos,
    v: VPos,
    placed: &mut Vec<[i32; 4]>,
) -> DrawResult<DB> {
    let style = TextStyle::from((FONT, size_px).into_font())
        .color(&color)
        .pos(Pos::new(h, v));
    let (tw, th) = root.estimate_text_size(text, &style)?;
    let (tw, th) = (tw as i32, th as i32);
    let x0 = match h {
        HPos::Left => x,
        HPos::Center => x - tw / 2,
        HPos::Right => x - tw,
    };
    let y0 = match v {
        VPos::Top => y,
        VPos::Center => y - th / 2,
        VPos::Bottom => y - th,
    };
    let line = th + 4;
    let overlaps = |r: &[i32; 4]| {
        placed
            .iter()
            .any(|q| r[0] < q[2] && q[0] < r[2] && r[1] < q[3] && q[1] < r[3])
    };
    let rect_at = |dy: i32| [x0 - 2, y0 - 1 + dy, x0 + tw + 2, y0 + th + 1 + dy];
    let dy = [0, -line, line, -2 * line, 2 * line, -3 * line, 3 * line]
        .into_iter()
        .find(|dy| !overlaps(&rect_at(*dy)))
        .unwrap_or(0);
    let r = rect_at(dy);
    placed.push(r);
    root.draw(&Rectangle::new(
        [(r[0], r[1]), (r[2], r[3])],
        WHITE.mix(0.75).filled(),
    ))?;
    root.draw(&Text::new(text.to_string(), (x, y + dy), style))
}

/// A tick label: a number without needless decimals.
fn tick(x: f64) -> String {
    let r = (x * 1000.0).round() / 1000.0;
    let s = format!("{r}");
    if s == "-0" {
        "0".to_string()
    } else {
        s
    }
}

fn draw_prim<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    window: &Rect2,
    map: &dyn Fn(P2) -> (i32, i32),
    prim: &Prim,
    placed: &mut Vec<[i32; 4]>,
) -> DrawResult<DB> {
    match prim {
        Prim::Fill { pts, color, alpha } | Prim::Background { pts, color, alpha } => {
            let clipped = clip_polygon(pts, window);
            if clipped.len() >= 3 {
                let pix: Vec<(i32, i32)> = clipped.iter().map(|q| map(*q)).collect();
                root.draw(&Polygon::new(pix, rgba(*color, *alpha).filled()))?;
            }
        }
        Prim::Line {
            pts,
            color,
            alpha,
            width_px,
            style,
        } => {
            for piece in clip_polyline(pts, window) {
                let pix: Vec<(i32, i32)> = piece.iter().map(|q| map(*q)).collect();
                line_pixels(root, &pix, rgba(*color, *alpha), *width_px, *style)?;
            }
        }
        Prim::Marker {
            at,
            shape,
            color,
            label,
        } => {
            if window.contains(*at) {
                let c = map(*at);
                marker_glyph(root, c, *shape, rgb(*color), 7)?;
                if let Some(text) = label {
                    boxed_text(
                        root,
                        text,
                        (c.0 + 10, c.1 - 8),
                        14,
                        BLACK,
                        HPos::Left,
                        VPos::Bottom,
                        placed,
                    )?;
                }
            }
        }
        Prim::Text {
            at,
            text,
            size_px,
            color,
            anchor,
        } => {
            if window.contains(*at) {
                let c = map(*at);
                if *anchor == Anchor::Above {
                    let up = (c.0, c.1 - 4);
                    return boxed_text(
                        root,
                        text,
                        up,
                        *size_px,
                        rgb(*color),
                        HPos::Center,
                        VPos::Bottom,
                        placed,
                    );
                }
                let (h, v, c) = match anchor {
                    Anchor::Above => (HPos::Center, VPos::Bottom, (c.0, c.1 - 4)),
                    Anchor::Center => (HPos::Center, VPos::Center, c),
                    Anchor::Right => (HPos::Left, VPos::Center, c),
                };
                let text_color = rgb(*color);
                let style = TextStyle::from((FONT, *size_px).into_font())
                    .color(&text_color)
                    .pos(Pos::new(h, v));
                root.draw(&Text::new(text.clone(), c, style))?;
            }
        }
    }
    Ok(())
}

/// One legend glyph centred vertically on `cy`, starting at `gx`.
fn legend_glyph<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    glyph: &Glyph,
    gx: i32,
    cy: i32,
) -> DrawResult<DB> {
    let gw = LEGEND_GLYPH_W;
    match glyph {
        Glyph::Line(c, st, wpx) => {
            line_pixels(root, &[(gx, cy), (gx + gw, cy)], rgba(*c, 1.0), *wpx, *st)
        }
        Glyph::Fill(c) => {
            root.draw(&Rectangle::new(
                [(gx, cy - 7), (gx + gw, cy + 7)],
                rgba(*c, 0.3).filled(),
            ))?;
            root.draw(&Rectangle::new(
                [(gx, cy - 7), (gx + gw, cy + 7)],
                rgb(*c).stroke_width(2),
            ))
        }
        Glyph::Marker(s, c) => marker_glyph(root, (gx + gw / 2, cy), *s, rgb(*c), 7),
    }
}

/// The legend in rows below the plot, from the plot's left edge, wrapping at its right edge.
fn draw_legend_strip<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scene: &Scene,
    px: std::ops::Range<i32>,
    y0: i32,
) -> DrawResult<DB> {
    let style = TextStyle::from((FONT, 16).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let mut x = px.start;
    let mut cy = y0 + 4 + LEGEND_LINE_H / 2;
    for (glyph, text) in &scene.legend {
        let tw = root.estimate_text_size(text, &style)?.0 as i32;
        let w = LEGEND_GLYPH_W + 8 + tw + 24;
        if x > px.start && x + w > px.end {
            x = px.start;
            cy += LEGEND_LINE_H + 4;
        }
        legend_glyph(root, glyph, x, cy)?;
        root.draw(&Text::new(
            text.clone(),
            (x + LEGEND_GLYPH_W + 8, cy),
            style.clone(),
        ))?;
        x += w;
    }
    Ok(())
}

/// The legend, in the corner of the plot that hides the least content.
fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scene: &Scene,
    window: &Rect2,
    (px, py): (std::ops::Range<i32>, std::ops::Range<i32>),
    map: &dyn Fn(P2) -> (i32, i32),
) -> DrawResult<DB> {
    let style = TextStyle::from((FONT, 16).into_font()).color(&BLACK);
    let mut text_w = 0i32;
    for (_, t) in &scene.legend {
        text_w = text_w.max(root.estimate_text_size(t, &style)?.0 as i32);
    }
    let line_h = 24i32;
    let (glyph_w, pad) = (36i32, 10i32);
    let bw = pad + glyph_w + 8 + text_w + pad;
    let bh = pad + line_h * scene.legend.len() as i32 + pad / 2;
    let inset = 8;
    let corners = [
        (px.end - inset - bw, py.start + inset),
        (px.start + inset, py.start + inset),
        (px.end - inset - bw, py.end - inset - bh),
        (px.start + inset, py.end - inset - bh),
    ];
    // what each corner box would hide: line and text pixels, and the area of filled shapes
    let mut pixels: Vec<(i32, i32)> = Vec::new();
    let mut fills: Vec<Vec<(f64, f64)>> = Vec::new();
    for prim in &scene.prims {
        match prim {
            Prim::Line { pts, .. } | Prim::Fill { pts, .. } => {
                for piece in clip_polyline(pts, window) {
                    for w2 in piece.windows(2) {
                        // one sample per 4 px of line
                        let (a, b) = (map(w2[0]), map(w2[1]));
                        let len = ((b.0 - a.0) as f64).hypot((b.1 - a.1) as f64);
                        let n = ((len / 4.0).ceil() as i32).clamp(1, 1000);
                        for k in 0..n {
                            pixels.push((a.0 + (b.0 - a.0) * k / n, a.1 + (b.1 - a.1) * k / n));
                        }
                    }
                }
                if let Prim::Fill { pts, .. } = prim {
                    let poly = clip_polygon(pts, window);
                    fills.push(
                        poly.iter()
                            .map(|q| {
                                let (x, y) = map(*q);
                                (x as f64, y as f64)
                            })
                            .collect(),
                    );
                }
            }
            Prim::Marker { at, .. } | Prim::Text { at, .. } => {
                pixels.extend(std::iter::repeat_n(map(*at), 100));
            }
            Prim::Background { .. } => {}
        }
    }
    let hidden = |(x0, y0): (i32, i32)| {
        let lines = pixels
            .iter()
            .filter(|(x, y)| *x >= x0 && *x <= x0 + bw && *y >= y0 && *y <= y0 + bh)
            .count();
        let mut area = 0usize;
        for i in 0..=8 {
            for j in 0..=8 {
                let p = ((x0 + bw * i / 8) as f64, (y0 + bh * j / 8) as f64);
                area += fills
                    .iter()
                    .filter(|poly| point_in_polygon(p, poly))
                    .count();
            }
        }
        // a line sample stands for 4 px of line; an area sample for 1/81 of the box
        4 * lines + area * (bw * bh) as usize / 81 / 40
    };
    let (x0, y0) = corners
        .iter()
        .copied()
        .min_by_key(|c| hidden(*c))
        .unwrap_or(corners[0]);
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        WHITE.mix(0.88).filled(),
    ))?;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))?;
    for (k, (glyph, text)) in scene.legend.iter().enumerate() {
        let cy = y0 + pad + line_h * k as i32 + line_h / 2;
        let gx = x0 + pad;
        legend_glyph(root, glyph, gx, cy)?;
        let ts = style.clone().pos(Pos::new(HPos::Left, VPos::Center));
        root.draw(&Text::new(text.clone(), (gx + glyph_w + 8, cy), ts))?;
    }
    Ok(())
}

/// Whether `p` lies inside the polygon (even-odd rule).
fn point_in_polygon(p: (f64, f64), poly: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + n - 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) * (b.0 - a.0) / (b.1 - a.1) {
            inside = !inside;
        }
    }
    inside
}

fn plot_err(path: &Path, message: String) -> EvalError {
    EvalError::Plot {
        path: path.to_path_buf(),
        message,
    }
}

/// Writes `fig` in `view` as SVG to `path`.
pub(crate) fn write_svg(fig: &PathFigure, view: View, path: &Path) -> Result<(), EvalError> {
    let svg = svg_string(fig, view)?;
    std::fs::write(path, svg).map_err(|source| EvalError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// `fig` in `view` as an SVG document.
pub(crate) fn svg_string(fig: &PathFigure, view: View) -> Result<String, EvalError> {
    let p = Path::new("<svg>");
    crate::font::ensure_registered().map_err(|m| plot_err(p, m))?;
    let ps = panels(fig, view);
    let size = figure_size(fig, &ps);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        render(&root, fig, &ps).map_err(|m| plot_err(p, m))?;
    }
    Ok(out)
}

/// Writes `fig` in `view` as PNG to `path`.
pub(crate) fn write_png(fig: &PathFigure, view: View, path: &Path) -> Result<(), EvalError> {
    crate::font::ensure_registered().map_err(|m| plot_err(path, m))?;
    let ps = panels(fig, view);
    let size = figure_size(fig, &ps);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    render(&root, fig, &ps).map_err(|m| plot_err(path, m))
}
