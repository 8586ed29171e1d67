//! Synthetic lidar scans for the perception tests and bench: exact ray casts
//! against `Geometry` shapes and the ground plane z = 0 (the sensor crate is
//! not a dependency of the on-board crate).
#![allow(dead_code)]

use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::perception::{LidarBeam, LidarScan};
use escapefield_onboard::types::VehicleState;
use glam::DVec3;

/// A lidar's beam pattern.
#[derive(Debug, Clone, Copy)]
pub struct Pattern {
    /// Azimuth field of view, deg (360 wraps).
    pub azimuth_fov_deg: f64,
    /// Azimuth step, deg.
    pub azimuth_step_deg: f64,
    /// Lowest and highest ring, deg.
    pub elevation_deg: (f64, f64),
    /// Ring step, deg.
    pub elevation_step_deg: f64,
    /// Maximum range, m.
    pub range_m: f64,
}

impl Pattern {
    /// The scenario file's default lidar: 360 x 31 beams, +-45 deg, 40 m.
    pub const DEFAULT: Pattern = Pattern {
        azimuth_fov_deg: 360.0,
        azimuth_step_deg: 1.0,
        elevation_deg: (-45.0, 45.0),
        elevation_step_deg: 3.0,
        range_m: 40.0,
    };
}

/// The scan of `shapes` (and the ground) from `origin_m` at `t_s`.
pub fn scan(pattern: &Pattern, t_s: f64, origin_m: DVec3, shapes: &[Geometry]) -> LidarScan {
    let wraps = pattern.azimuth_fov_deg >= 360.0 - 1e-9;
    let n_az = if wraps {
        (360.0 / pattern.azimuth_step_deg).round() as usize
    } else {
        (pattern.azimuth_fov_deg / pattern.azimuth_step_deg).round() as usize + 1
    };
    let (el_lo, el_hi) = pattern.elevation_deg;
    let n_ring = ((el_hi - el_lo) / pattern.elevation_step_deg).round() as usize + 1;
    let az0 = if wraps {
        0.0
    } else {
        -0.5 * pattern.azimuth_fov_deg
    };
    let mut beams = Vec::with_capacity(n_az * n_ring);
    for ring in 0..n_ring {
        let el = (el_lo + pattern.elevation_step_deg * ring as f64).to_radians();
        for k in 0..n_az {
            let az = (az0 + pattern.azimuth_step_deg * k as f64).to_radians();
            let dir = DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            let mut r = f64::INFINITY;
            for g in shapes {
                if let Some(t) = g.ray_cast(origin_m, dir) {
                    r = r.min(t);
                }
            }
            if dir.z < 0.0 {
                r = r.min(-origin_m.z / dir.z);
            }
            if r > pattern.range_m {
                r = f64::INFINITY;
            }
            beams.push(LidarBeam {
                dir_world: dir,
                range_m: r,
            });
        }
    }
    LidarScan {
        t_s,
        origin_m,
        max_range_m: pattern.range_m,
        azimuth_count: n_az,
        ring_count: n_ring,
        azimuth_wraps: wraps,
        beams,
    }
}

/// A vehicle state at `pos_m` moving at `vel_mps`.
pub fn vehicle(t_s: f64, pos_m: DVec3, vel_mps: DVec3) -> VehicleState {
    VehicleState {
        t_s,
        pos_m,
        vel_mps,
        yaw_rad: 0.0,
    }
}

/// An upright cylinder standing on the ground: centre of its base, radius, height.
pub fn upright_cylinder(base_m: DVec3, radius_m: f64, height_m: f64) -> Geometry {
    Geometry::Cylinder {
        center_m: base_m + DVec3::Z * (0.5 * height_m),
        axis: DVec3::Z,
        radius_m,
        half_length_m: 0.5 * height_m,
    }
}

/// An axis-aligned box: centre and full size.
pub fn aligned_box(center_m: DVec3, size_m: DVec3) -> Geometry {
    Geometry::Box {
        center_m,
        half_extents_m: size_m * 0.5,
        yaw_rad: 0.0,
    }
}

/// A tiny deterministic normal-noise source (xorshift64* and Box-Muller).
pub struct Noise(u64);

impl Noise {
    /// Seeded.
    pub fn new(seed: u64) -> Self {
        Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The scan with Gaussian range noise of `std_m` and a `dropout` probability
/// of a beam returning nothing, as the sensor's `noise_std_m` and `dropout`.
pub fn degrade(mut scan: LidarScan, noise: &mut Noise, std_m: f64, dropout: f64) -> LidarScan {
    for b in &mut scan.beams {
        if noise.uniform() < dropout {
            b.range_m = f64::INFINITY;
        } else if b.range_m.is_finite() {
            b.range_m += std_m * noise.normal();
        }
    }
    scan
}

/// The scan (default pattern, at t = 0) of a wall 200 m wide and 40 m tall,
/// square to the x axis, `dist_m` ahead of the drone at (0, 0, 10), with the
/// drone's position (m) and the scan's beams with a return (the ground's too).
pub fn wall_ahead(dist_m: f64) -> (LidarScan, DVec3, usize) {
    let wall = [aligned_box(
        DVec3::new(dist_m + 1.0, 0.0, 20.0),
        DVec3::new(2.0, 200.0, 40.0),
    )];
    let drone = DVec3::new(0.0, 0.0, 10.0);
    let s = scan(&Pattern::DEFAULT, 0.0, drone, &wall);
    let returns = s.beams.iter().filter(|b| b.range_m.is_finite()).count();
    (s, drone, returns)
}
