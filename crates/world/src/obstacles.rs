//! The obstacles of the simulated world: their shapes, their motion, a BVH
//! over them, and the geometric queries the simulator and the sensors need
//! (ray casts, clearance, nearest points, swept-sphere contact).
//!
//! All positions are world ENU in m, times in s. The ground (z = 0) is not an
//! obstacle here: the simulator and the lidar handle it themselves.

mod fan;
mod motion;
mod sweep;

pub use fan::RayFan;

use escapefield_onboard::geometry::Geometry;
use escapefield_scenario::{ObstacleCfg, Scenario};
use glam::DVec3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode, BvhWorkspace};
use parry3d_f64::query::Ray;

use motion::Motion;

/// An obstacle's shape and size (its pose is [`WorldObstacle::center_m`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius_m: f64,
    },
    /// A box yawed about the vertical through its centre.
    Box {
        /// Half extents along its own x, y, z before yaw, m.
        half_extents_m: DVec3,
        /// Rotation about +z, rad (counter-clockwise seen from above).
        yaw_rad: f64,
    },
    /// A solid cylinder with flat caps.
    Cylinder {
        /// Radius, m.
        radius_m: f64,
        /// Half its length along the axis, m.
        half_length_m: f64,
        /// Unit axis direction.
        axis: DVec3,
    },
}

/// One obstacle as it is at the world's current time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldObstacle {
    /// Shape and size.
    pub shape: Shape,
    /// Geometric centre now, m.
    pub center_m: DVec3,
    /// Velocity now, m/s (zero for a still obstacle, or one at rest at the
    /// end of its path).
    pub vel_mps: DVec3,
    /// Whether the obstacle moves at all (velocity or path).
    pub moving: bool,
}

/// The obstacles of a scenario, posed at the current time, with a BVH over
/// them. Obstacle `i` is the scenario's `i`-th `[[obstacle]]`.
#[derive(Clone)]
pub struct World {
    obstacles: Vec<WorldObstacle>,
    geometries: Vec<Geometry>,
    motions: Vec<Motion>,
    moving: Vec<usize>,
    bvh: Bvh,
    workspace: BvhWorkspace,
    t_s: f64,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("t_s", &self.t_s)
            .field("obstacles", &self.obstacles)
            .finish_non_exhaustive()
    }
}

impl World {
    /// The world of a scenario, at t = 0.
    pub fn new(scenario: &Scenario) -> World {
        World::from_obstacles(&scenario.obstacles)
    }

    /// A world of these obstacles (possibly none), at t = 0.
    pub fn from_obstacles(obstacles: &[ObstacleCfg]) -> World {
        let mut world_obstacles = Vec::with_capacity(obstacles.len());
        let mut geometries = Vec::with_capacity(obstacles.len());
        let mut motions = Vec::with_capacity(obstacles.len());
        for cfg in obstacles {
            let geometry = cfg.shape.geometry();
            let motion = Motion::from_cfg(&cfg.motion, cfg.shape.center());
            world_obstacles.push(WorldObstacle {
                shape: shape_of(&geometry),
                center_m: geometry.center(),
                vel_mps: DVec3::ZERO,
                moving: motion.is_moving(),
            });
            geometries.push(geometry);
            motions.push(motion);
        }
        let moving = (0..motions.len())
            .filter(|&i| motions[i].state_at(0.0).is_some())
            .collect();
        let aabbs: Vec<Aabb> = geometries.iter().map(parry_aabb).collect();
        let mut world = World {
            obstacles: world_obstacles,
            geometries,
            motions,
            moving,
            bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs),
            workspace: BvhWorkspace::default(),
            t_s: 0.0,
        };
        world.set_time(0.0);
        world
    }

    /// Moves every moving obstacle to its pose at `t_s` (s) and refits the BVH.
    pub fn set_time(&mut self, t_s: f64) {
        self.t_s = t_s;
        if self.moving.is_empty() {
            return;
        }
        for &i in &self.moving {
            if let Some((center_m, vel_mps)) = self.motions[i].state_at(t_s) {
                self.geometries[i] = self.geometries[i].moved_to(center_m);
                self.obstacles[i].center_m = center_m;
                self.obstacles[i].vel_mps = vel_mps;
                // Leaf indices are obstacle indices; fewer than 2^32 obstacles.
                self.bvh
                    .insert_or_update_partially(parry_aabb(&self.geometries[i]), i as u32, 0.0);
            }
        }
        self.bvh.refit(&mut self.workspace);
    }

    /// The time the obstacles are posed at, s.
    pub fn time_s(&self) -> f64 {
        self.t_s
    }

    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// Whether there are no obstacles.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// Obstacle `i` now. Panics if `i >= len()`.
    pub fn obstacle(&self, i: usize) -> &WorldObstacle {
        &self.obstacles[i]
    }

    /// All obstacles now, in scenario order.
    pub fn obstacles(&self) -> &[WorldObstacle] {
        &self.obstacles
    }

    /// Exact geometry of obstacle `i` now, as the on-board code describes it.
    /// Panics if `i >= len()`.
    pub fn geometry(&self, i: usize) -> Geometry {
        self.geometries[i]
    }

    /// World-axis-aligned bounding box of obstacle `i` now: (min, max) corners, m.
    pub fn bounds(&self, i: usize) -> (DVec3, DVec3) {
        self.geometries[i].aabb()
    }

    /// Radius of a sphere about obstacle `i`'s centre that contains it, m.
    pub fn bounding_radius_m(&self, i: usize) -> f64 {
        self.geometries[i].bounding_radius_m()
    }

    /// Nearest obstacle hit by the ray from `origin_m` along the unit vector
    /// `dir` within `max_range_m` (m): its distance (m; 0 when the origin is
    /// inside an obstacle) and index. The ground is not an obstacle.
    pub fn cast_ray(&self, origin_m: DVec3, dir: DVec3, max_range_m: f64) -> Option<(f64, usize)> {
        let ray = Ray::new(origin_m, dir);
        let geometries = &self.geometries;
        self.bvh
            .cast_ray(&ray, max_range_m, |leaf, best_m| {
                geometries[leaf as usize].cast_ray(origin_m, dir, best_m)
            })
            .map(|(leaf, t_m)| (t_m, leaf as usize))
    }

    /// Distance (m) along the unit vector `dir` from `origin_m` to obstacle
    /// `i` alone, if within `max_range_m`; 0 when the origin is inside it.
    pub fn cast_ray_to(
        &self,
        i: usize,
        origin_m: DVec3,
        dir: DVec3,
        max_range_m: f64,
    ) -> Option<f64> {
        self.geometries[i].cast_ray(origin_m, dir, max_range_m)
    }

    /// The smallest clearance of a sphere of `radius_m` at `p_m` over all
    /// obstacles (surface distance minus radius, m; negative when they overlap,
    /// by the penetration depth) and which obstacle; `None` without obstacles.
    pub fn clearance(&self, p_m: DVec3, radius_m: f64) -> Option<(f64, usize)> {
        let geometries = &self.geometries;
        self.bvh
            .find_best(
                f64::INFINITY,
                |node: &BvhNode, _| aabb_distance_lower_bound(node, p_m),
                |leaf, _| Some(geometries[leaf as usize].distance(p_m)),
            )
            .map(|(leaf, d_m)| (d_m - radius_m, leaf as usize))
    }

    /// Clearance of a sphere of `radius_m` at `p_m` to obstacle `i` (m,
    /// negative when they overlap).
    pub fn clearance_to(&self, i: usize, p_m: DVec3, radius_m: f64) -> f64 {
        self.geometries[i].distance(p_m) - radius_m
    }

    /// The point of obstacle `i`'s surface nearest to `p_m` (m), also when
    /// `p_m` is inside it.
    pub fn nearest_point(&self, i: usize, p_m: DVec3) -> DVec3 {
        self.geometries[i].proximity(p_m).surface_m
    }

    /// Unit outward normal of obstacle `i`'s distance field at `p_m`: the
    /// direction from its nearest surface point to an outside `p_m`.
    pub fn normal(&self, i: usize, p_m: DVec3) -> DVec3 {
        self.geometries[i].proximity(p_m).normal
    }

    /// First contact of a sphere of `radius_m` moving straight from `p0_m` to
    /// `p1_m` with the obstacles as they are now: the fraction of the way in
    /// [0, 1] at which it first touches one, and which. 0 if it touches at the
    /// start. Exact for any step length: it cannot tunnel through thin walls.
    pub fn sweep(&self, p0_m: DVec3, p1_m: DVec3, radius_m: f64) -> Option<(f64, usize)> {
        let r = DVec3::splat(radius_m.max(0.0));
        let query = Aabb::new(p0_m.min(p1_m) - r, p0_m.max(p1_m) + r);
        let mut best: Option<(f64, usize)> = None;
        for leaf in self.bvh.intersect_aabb(&query) {
            let i = leaf as usize;
            if let Some(frac) = sweep::first_contact(&self.geometries[i], p0_m, p1_m, radius_m) {
                if best.is_none_or(|(b, _)| frac < b) {
                    best = Some((frac, i));
                }
            }
        }
        best
    }

    /// Like [`World::sweep`] against obstacle `i` alone.
    pub fn sweep_to(&self, i: usize, p0_m: DVec3, p1_m: DVec3, radius_m: f64) -> Option<f64> {
        sweep::first_contact(&self.geometries[i], p0_m, p1_m, radius_m)
    }

    /// Indices of the obstacles whose bounding boxes come within `range_m` of
    /// `p_m` (a superset of those whose surface does), in increasing order.
    pub fn near(&self, p_m: DVec3, range_m: f64) -> Vec<usize> {
        let mut out = Vec::new();
        self.near_into(p_m, range_m, &mut out);
        out
    }

    /// Like [`World::near`], written into `out` (cleared first) to reuse its
    /// allocation.
    pub fn near_into(&self, p_m: DVec3, range_m: f64, out: &mut Vec<usize>) {
        out.clear();
        let r = DVec3::splat(range_m.max(0.0));
        let query = Aabb::new(p_m - r, p_m + r);
        out.extend(
            self.bvh
                .intersect_aabb(&query)
                .map(|leaf| leaf as usize)
                .filter(|&i| {
                    let (lo_m, hi_m) = self.geometries[i].aabb();
                    (p_m.clamp(lo_m, hi_m) - p_m).length() <= range_m
                }),
        );
        out.sort_unstable();
    }
}

/// A lower bound of the signed distance from `p_m` to anything in the node:
/// the distance to its box outside, and minus infinity inside it (an obstacle
/// there may contain the point to any depth).
fn aabb_distance_lower_bound(node: &BvhNode, p_m: DVec3) -> f64 {
    let (mins, maxs) = (node.mins(), node.maxs());
    let out = (mins - p_m).max(p_m - maxs).max(DVec3::ZERO);
    if out == DVec3::ZERO {
        f64::MIN
    } else {
        out.length()
    }
}

/// The BVH leaf box of a shape (its [`Geometry::aabb`]).
fn parry_aabb(g: &Geometry) -> Aabb {
    let (lo_m, hi_m) = g.aabb();
    Aabb::new(lo_m, hi_m)
}

/// The public shape description (size and orientation, no pose) of a shape.
fn shape_of(g: &Geometry) -> Shape {
    match *g {
        Geometry::Sphere { radius_m, .. } => Shape::Sphere { radius_m },
        Geometry::Box {
            half_extents_m,
            yaw_rad,
            ..
        } => Shape::Box {
            half_extents_m,
            yaw_rad,
        },
        Geometry::Cylinder {
            axis,
            radius_m,
            half_length_m,
            ..
        } => Shape::Cylinder {
            radius_m,
            half_length_m,
            axis,
        },
    }
}
