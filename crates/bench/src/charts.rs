//! The summary's figures: success rate against speed per planner (one panel
//! per family) and the distribution of the runs' smallest clearance (box
//! plots per planner, one panel per family), as SVG and PNG.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::evaluate::RunRecord;
use crate::summary::SummaryRow;
use escapefield_eval::font;
use escapefield_eval::stats::percentile;

/// A chart could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("figure `{path}`: {message}")]
pub struct ChartError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

/// Line colours of the planners (matplotlib's tab10), in order.
const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn color(k: usize) -> RGBColor {
    COLORS[k % COLORS.len()]
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn grid_dims(n: usize) -> (usize, usize) {
    let cols = if n <= 1 {
        1
    } else if n <= 4 {
        2
    } else {
        3
    };
    (n.div_ceil(cols).max(1), cols)
}

fn success_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[SummaryRow],
    families: &[&str],
    planners: &[&str],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (nr, nc) = grid_dims(families.len());
    let areas = root.split_evenly((nr, nc));
    let speeds: Vec<f64> = rows.iter().map(|r| r.speed_mps).collect();
    let lo = speeds.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo - 1.0, hi + 1.0)
    } else {
        (0.0, 25.0)
    };
    for (area, fam) in areas.iter().zip(families) {
        let mut chart = ChartBuilder::on(area)
            .caption(*fam, (font::FAMILY, 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(lo..hi, 0.0..105.0)?;
        chart
            .configure_mesh()
            .x_desc("GME speed, m/s")
            .y_desc("success, %")
            .label_style((font::FAMILY, 14))
            .draw()?;
        for (k, p) in planners.iter().enumerate() {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.family == *fam && r.label() == *p)
                .filter_map(|r| r.success_rate.map(|s| (r.speed_mps, 100.0 * s)))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let c = color(k);
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                .label(*p)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
            chart.draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 4, c.filled())))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font((font::FAMILY, 13))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn clearance_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    records: &[RunRecord],
    families: &[&str],
    planners: &[&str],
    d0_m: f64,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (nr, nc) = grid_dims(families.len());
    let areas = root.split_evenly((nr, nc));
    for (area, fam) in areas.iter().zip(families) {
        let per: Vec<Vec<f64>> = planners
            .iter()
            .map(|p| {
                records
                    .iter()
                    .filter(|r| r.family == *fam && r.label() == *p && !r.excluded)
                    .filter_map(|r| r.min_clearance_m)
                    .map(|c| c.clamp(-1.0, 6.0))
                    .collect()
            })
            .collect();
        let n = planners.len() as f64;
        let mut chart = ChartBuilder::on(area)
            .caption(*fam, (font::FAMILY, 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(-0.5..n - 0.5, -1.0..6.0)?;
        let names: Vec<String> = planners.iter().map(|s| s.to_string()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(planners.len())
            .x_label_formatter(&|x| {
                let k = x.round();
                if (x - k).abs() < 0.01 && k >= 0.0 {
                    names.get(k as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc("smallest clearance per run, m")
            .label_style((font::FAMILY, 14))
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(-0.5, d0_m), (n - 0.5, d0_m)],
            RGBColor(214, 39, 40).stroke_width(1),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(-0.5, 0.0), (n - 0.5, 0.0)],
            BLACK.stroke_width(1),
        )))?;
        for (k, v) in per.iter().enumerate() {
            let q = |p: f64| percentile(v, p);
            let (Some(p05), Some(p25), Some(p50), Some(p75), Some(p95)) =
                (q(5.0), q(25.0), q(50.0), q(75.0), q(95.0))
            else {
                continue;
            };
            let x = k as f64;
            let c = color(k);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x - 0.3, p25), (x + 0.3, p75)],
                c.mix(0.35).filled(),
            )))?;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x - 0.3, p25), (x + 0.3, p75)],
                c.stroke_width(1),
            )))?;
            for seg in [
                vec![(x - 0.3, p50), (x + 0.3, p50)],
                vec![(x, p75), (x, p95)],
                vec![(x, p25), (x, p05)],
                vec![(x - 0.15, p95), (x + 0.15, p95)],
                vec![(x - 0.15, p05), (x + 0.15, p05)],
            ] {
                chart.draw_series(std::iter::once(PathElement::new(seg, c.stroke_width(2))))?;
            }
        }
    }
    root.present()?;
    Ok(())
}

fn err(path: &Path, e: impl std::fmt::Display) -> ChartError {
    ChartError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `success_vs_speed.svg` and `.png` into `dir`.
pub fn write_success_vs_speed(
    dir: &Path,
    rows: &[SummaryRow],
    families: &[&str],
    planners: &[&str],
) -> Result<(), ChartError> {
    font::ensure_registered().map_err(|e| err(dir, e))?;
    let (nr, nc) = grid_dims(families.len());
    let size = (460 * nc as u32, 340 * nr as u32);
    let svg = dir.join("success_vs_speed.svg");
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        success_panels(&root, rows, families, planners).map_err(|e| err(&svg, e))?;
    }
    let png = dir.join("success_vs_speed.png");
    let root = BitMapBackend::new(&png, size).into_drawing_area();
    success_panels(&root, rows, families, planners).map_err(|e| err(&png, e))
}

/// Writes `clearance.svg` and `.png` into `dir` (box: quartiles; whiskers: 5th
/// and 95th percentiles; red line: d0; values clipped to [-1, 6] m).
pub fn write_clearance(
    dir: &Path,
    records: &[RunRecord],
    families: &[&str],
    planners: &[&str],
    d0_m: f64,
) -> Result<(), ChartError> {
    font::ensure_registered().map_err(|e| err(dir, e))?;
    let (nr, nc) = grid_dims(families.len());
    let size = (460 * nc as u32, 340 * nr as u32);
    let svg = dir.join("clearance.svg");
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        clearance_panels(&root, records, families, planners, d0_m).map_err(|e| err(&svg, e))?;
    }
    let png = dir.join("clearance.png");
    let root = BitMapBackend::new(&png, size).into_drawing_area();
    clearance_panels(&root, records, families, planners, d0_m).map_err(|e| err(&png, e))
}
