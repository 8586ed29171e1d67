//! A body-mounted scanning lidar simulated by ray casting.

use escapefield_onboard::perception::{LidarBeam, LidarScan};
use escapefield_scenario::{SensorCfg, SensorMount};
use escapefield_world::obstacles::{RayFan, World};
use glam::{DMat3, DQuat, DVec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::layout::BeamLayout;

/// A scanning lidar with seeded range noise and dropout. Beams are fixed in
/// the body frame and cast from the sensor's position against the world's
/// obstacles and the ground plane z = 0.
#[derive(Debug, Clone)]
pub struct Lidar {
    layout: BeamLayout,
    range_m: f64,
    period_s: f64,
    noise: Option<Normal<f64>>,
    dropout: f64,
    rng: ChaCha8Rng,
    fan: RayFan,
    /// The ring is kept level (only the body's yaw turns it).
    level: bool,
}

impl Lidar {
    /// A lidar as `cfg` describes it (kind `lidar`: the azimuth x elevation
    /// grid; `lidar2d`: one ring at elevation 0), mounted as
    /// [`SensorCfg::mount`] says, its noise drawn from a
    /// ChaCha8 generator seeded with `seed`.
    pub fn new(cfg: &SensorCfg, seed: u64) -> Lidar {
        let noise = if cfg.noise_std_m > 0.0 && cfg.noise_std_m.is_finite() {
            Normal::new(0.0, cfg.noise_std_m).ok()
        } else {
            None
        };
        Lidar {
            layout: BeamLayout::new(cfg),
            range_m: cfg.range_m.max(0.0),
            period_s: if cfg.rate_hz > 0.0 {
                1.0 / cfg.rate_hz
            } else {
                f64::INFINITY
            },
            noise,
            dropout: if cfg.dropout.is_finite() {
                cfg.dropout.clamp(0.0, 1.0)
            } else {
                0.0
            },
            rng: ChaCha8Rng::seed_from_u64(seed),
            fan: RayFan::new(),
            level: cfg.mount() == SensorMount::Level,
        }
    }

    /// Time between scans, s (1 / rate).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Maximum range, m.
    pub fn range_m(&self) -> f64 {
        self.range_m
    }

    /// The beam pattern in the body frame.
    pub fn layout(&self) -> &BeamLayout {
        &self.layout
    }

    /// One scan taken at `t_s` (s) from `origin_m` (m, world) with the body
    /// attitude `world_from_body`; `world` must be posed at `t_s`.
    pub fn scan(
        &mut self,
        world: &World,
        t_s: f64,
        origin_m: DVec3,
        world_from_body: DQuat,
    ) -> LidarScan {
        let mut scan = LidarScan {
            t_s,
            origin_m,
            max_range_m: self.range_m,
            azimuth_count: 0,
            ring_count: 0,
            azimuth_wraps: false,
            beams: Vec::with_capacity(self.layout.beam_count()),
        };
        self.scan_into(&mut scan, world, t_s, origin_m, world_from_body);
        scan
    }

    /// Like [`Lidar::scan`], written into `scan` (its beam storage reused).
    pub fn scan_into(
        &mut self,
        scan: &mut LidarScan,
        world: &World,
        t_s: f64,
        origin_m: DVec3,
        world_from_body: DQuat,
    ) {
        scan.t_s = t_s;
        scan.origin_m = origin_m;
        scan.max_range_m = self.range_m;
        scan.azimuth_count = self.layout.azimuth_count;
        scan.ring_count = self.layout.ring_count;
        scan.azimuth_wraps = self.layout.azimuth_wraps;
        scan.beams.clear();
        world.ray_fan_into(origin_m, self.range_m, &mut self.fan);
        let attitude = world_from_body.normalize();
        let rot = if self.level {
            // Only the heading of the body's x axis turns a level mount.
            let x = attitude * DVec3::X;
            let yaw_rad = if x.x.hypot(x.y) > 1e-9 {
                x.y.atan2(x.x)
            } else {
                0.0
            };
            DMat3::from_rotation_z(yaw_rad)
        } else {
            DMat3::from_quat(attitude)
        };
        let range = self.range_m;
        // The ground returns only to a sensor above it. (Branch-free: the
        // beams of one ring may point either side of level.)
        let above_ground = origin_m.z > 0.0;
        let origin_z = origin_m.z;
        scan.beams
            .extend(self.layout.dirs_body.iter().map(move |&dir_body| {
                let dir = rot * dir_body;
                let t = origin_z / -dir.z;
                let hits_ground = above_ground & (dir.z < 0.0) & (t <= range);
                LidarBeam {
                    dir_world: dir,
                    range_m: if hits_ground { t } else { f64::INFINITY },
                }
            }));
        // Then each obstacle in range, nearest first, against the beams
        // that can meet its bounding sphere (the others would miss it): each
        // beam meets the obstacles in the same order, with the same bounds,
        // as one ray cast against them all.
        let n_az = self.layout.azimuth_count;
        let body_from_world = rot.transpose();
        for k in 0..self.fan.candidate_count() {
            let window = match self.fan.bounding_sphere(k) {
                Some((rel_center_m, radius_m)) => {
                    let dist_m = rel_center_m.length();
                    let half_angle_rad = (radius_m / dist_m).min(1.0).asin();
                    self.layout
                        .window(body_from_world * rel_center_m, half_angle_rad)
                }
                // The origin inside its bounding sphere: any beam may meet it.
                None => self.layout.all_beams(),
            };
            for ring in window.rings.clone() {
                for azimuths in &window.azimuths {
                    let row = ring * n_az;
                    let Some(beams) = scan.beams.get_mut(row + azimuths.start..row + azimuths.end)
                    else {
                        continue;
                    };
                    for beam in beams {
                        if let Some(t) =
                            self.fan
                                .cast_candidate(k, beam.dir_world, beam.range_m.min(range))
                        {
                            beam.range_m = t;
                        }
                    }
                }
            }
        }
        if self.dropout > 0.0 || self.noise.is_some() {
            for beam in &mut scan.beams {
                beam.range_m = corrupt(&mut self.rng, self.noise, self.dropout, beam.range_m);
            }
        }
    }
}

/// The measured range of a true range `range_m` (m): dropped with probability
/// `dropout` (no return), else with Gaussian `noise` added, never below 0.
fn corrupt(rng: &mut ChaCha8Rng, noise: Option<Normal<f64>>, dropout: f64, range_m: f64) -> f64 {
    if dropout > 0.0 && rng.random::<f64>() < dropout {
        return f64::INFINITY;
    }
    match noise {
        Some(noise) if range_m.is_finite() => (range_m + noise.sample(rng)).max(0.0),
        _ => range_m,
    }
}
