//! The beam pattern of a lidar in its body frame.

use escapefield_scenario::{SensorCfg, SensorKind};
use glam::DVec3;

/// Slack when counting how many steps fit in a span, in steps.
const COUNT_SLACK: f64 = 1e-9;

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
}
