//! The beam pattern of a lidar in its body frame.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::ops::Range;

use escapefield_scenario::{SensorCfg, SensorKind};
use glam::DVec3;

/// Slack when counting how many steps fit in a span, in steps.
const COUNT_SLACK: f64 = 1e-9;

/// Widening of a cone before its beams are chosen, rad: far above the
/// rounding of beam directions (about 1e-16 rad), so that no beam inside the
/// cone is left out.
const CONE_SLACK_RAD: f64 = 1e-6;

/// The beams of a layout that can lie within a cone: the rings `rings`, and in
/// each of them the azimuth indices of the (at most three, disjoint) ranges
/// `azimuths`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BeamWindow {
    /// Ring indices.
    pub rings: Range<usize>,
    /// Azimuth index ranges (beam `az` of each ring), disjoint.
    pub azimuths: [Range<usize>; 3],
}

/// Beam directions of a scan in the body frame, stored ring by ring
/// (`dirs_body[ring * azimuth_count + az]`), rings from the lowest elevation up.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamLayout {
    /// Beams per ring.
    pub azimuth_count: usize,
    /// Number of rings.
    pub ring_count: usize,
    /// Whether the azimuth covers the full circle.
    pub azimuth_wraps: bool,
    /// Azimuth of each beam of a ring, rad, from body +x counter-clockwise
    /// (seen from above); in [0, 2 pi) for a full circle, else centred on +x.
    pub azimuths_rad: Vec<f64>,
    /// Elevation of each ring, rad, up from the body x-y plane.
    pub elevations_rad: Vec<f64>,
    /// Unit beam directions in the body frame.
    pub dirs_body: Vec<DVec3>,
}

impl BeamLayout {
    /// The layout a sensor configuration describes: `lidar2d` is one ring at
    /// elevation 0; otherwise rings from `elevation_deg[0]` to
    /// `elevation_deg[1]` every `elevation_step_deg`.
    pub fn new(cfg: &SensorCfg) -> BeamLayout {
        let azimuth_wraps = cfg.azimuth_fov_deg >= 360.0;
        let az_step = cfg.azimuth_step_deg.to_radians();
        let azimuths_rad: Vec<f64> = if az_step.is_nan() || az_step <= 0.0 {
            vec![0.0]
        } else if azimuth_wraps {
            let n = ((std::f64::consts::TAU / az_step) - COUNT_SLACK)
                .ceil()
                .max(1.0) as usize;
            (0..n).map(|k| k as f64 * az_step).collect()
        } else {
            let fov = cfg.azimuth_fov_deg.max(0.0).to_radians();
            let n = (fov / az_step + COUNT_SLACK).floor() as usize + 1;
            let start = -0.5 * (n - 1) as f64 * az_step;
            (0..n).map(|k| start + k as f64 * az_step).collect()
        };
        let elevations_rad: Vec<f64> = match cfg.kind {
            SensorKind::Lidar2d => vec![0.0],
            SensorKind::Lidar | SensorKind::Oracle => {
                let lo = cfg.elevation_deg[0].min(cfg.elevation_deg[1]).to_radians();
                let hi = cfg.elevation_deg[0].max(cfg.elevation_deg[1]).to_radians();
                let step = cfg.elevation_step_deg.to_radians();
                if step > 0.0 {
                    let n = ((hi - lo) / step + COUNT_SLACK).floor() as usize + 1;
                    (0..n).map(|j| lo + j as f64 * step).collect()
                } else {
                    vec![0.5 * (lo + hi)]
                }
            }
        };
        let mut dirs_body = Vec::with_capacity(azimuths_rad.len() * elevations_rad.len());
        for &el in &elevations_rad {
            let (sin_el, cos_el) = el.sin_cos();
            for &az in &azimuths_rad {
                let (sin_az, cos_az) = az.sin_cos();
                dirs_body.push(DVec3::new(cos_el * cos_az, cos_el * sin_az, sin_el));
            }
        }
        BeamLayout {
            azimuth_count: azimuths_rad.len(),
            ring_count: elevations_rad.len(),
            azimuth_wraps,
            azimuths_rad,
            elevations_rad,
            dirs_body,
        }
    }

    /// Total number of beams per scan.
    pub fn beam_count(&self) -> usize {
        self.dirs_body.len()
    }

    /// The window of every beam.
    pub fn all_beams(&self) -> BeamWindow {
        BeamWindow {
            rings: 0..self.ring_count,
            azimuths: [0..self.azimuth_count, 0..0, 0..0],
        }
    }

    /// The beams whose nominal directions may lie within `half_angle_rad`
    /// (rad) of the body-frame direction `axis_body` (any length): every beam
    /// within the cone is in the window (the window may hold more). A
    /// non-finite or zero axis, or a half-angle of 90 deg or more (or NaN),
    /// gives [`BeamLayout::all_beams`].
    pub fn window(&self, axis_body: DVec3, half_angle_rad: f64) -> BeamWindow {
        let all = self.all_beams();
        let half = half_angle_rad + CONE_SLACK_RAD;
        let horizontal = axis_body.x.hypot(axis_body.y);
        if !(half < FRAC_PI_2 && axis_body.is_finite() && (horizontal > 0.0 || axis_body.z != 0.0))
        {
            return all;
        }
        // A beam's elevation differs from the axis's by at most the angle
        // between them.
        let el = axis_body.z.atan2(horizontal);
        let (el_lo, el_hi) = (el - half, el + half);
        let rings = self.elevations_rad.partition_point(|&e| e < el_lo)
            ..self.elevations_rad.partition_point(|&e| e <= el_hi);
        // Its azimuth by at most asin(sin(half) / cos(el)), unless the cone
        // holds a pole.
        if el.abs() + half >= FRAC_PI_2 {
            return BeamWindow { rings, ..all };
        }
        let ratio = half.sin() / el.cos();
        if ratio.is_nan() || ratio >= 1.0 {
            return BeamWindow { rings, ..all };
        }
        let spread = ratio.asin();
        let az = axis_body.y.atan2(axis_body.x);
        let azimuths = [-TAU, 0.0, TAU].map(|shift| {
            let (lo, hi) = (az - spread + shift, az + spread + shift);
            let start = self.azimuths_rad.partition_point(|&a| a < lo);
            let end = self.azimuths_rad.partition_point(|&a| a <= hi);
            start..end.max(start)
        });
        BeamWindow { rings, azimuths }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use escapefield_scenario::SensorMount;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every beam within a cone is in the cone's window, for cones of every
    /// size pointing anywhere (the poles and the azimuth seam included), on
    /// a full circle and on a partial one.
    #[test]
    fn a_window_holds_every_beam_within_its_cone() {
        let layouts = [
            BeamLayout::new(&SensorCfg::default()),
            BeamLayout::new(&SensorCfg {
                azimuth_fov_deg: 200.0,
                azimuth_step_deg: 0.7,
                elevation_deg: [-90.0, 90.0],
                elevation_step_deg: 2.5,
                mount: Some(SensorMount::Level),
                ..SensorCfg::default()
            }),
            BeamLayout::new(&SensorCfg {
                kind: SensorKind::Lidar2d,
                ..SensorCfg::default()
            }),
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut inside, mut windowed) = (0usize, 0usize);
        for layout in &layouts {
            for k in 0..400 {
                let axis = match k % 4 {
                    // Near a pole, and on the azimuth seam behind.
                    0 => DVec3::new(rng.random_range(-0.05..0.05), 0.0, 1.0),
                    1 => DVec3::new(-1.0, rng.random_range(-1e-3..1e-3), 0.1),
                    _ => DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    ),
                };
                let half = rng.random_range(0.0..1.7f64);
                let w = layout.window(axis, half);
                let n_az = layout.azimuth_count;
                let in_window = |i: usize| {
                    w.rings.contains(&(i / n_az))
                        && w.azimuths.iter().any(|r| r.contains(&(i % n_az)))
                };
                for (i, dir) in layout.dirs_body.iter().enumerate() {
                    let within = dir.angle_between(axis) <= half;
                    inside += usize::from(within);
                    windowed += usize::from(in_window(i));
                    assert!(
                        !within || in_window(i),
                        "beam {dir} within {half} of {axis}"
                    );
                }
            }
        }
        // The windows are more than every beam.
        assert!(
            inside > 10_000 && windowed < 3 * inside,
            "{inside} {windowed}"
        );
    }
}
