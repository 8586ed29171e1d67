//! Many rays from one origin (a lidar scan): the obstacles within range are
//! gathered once through the BVH, with the origin-dependent terms of their
//! ray casts precomputed, and each ray is first tested against their
//! bounding spheres.

use escapefield_onboard::geometry::SeenFrom;
use glam::DVec3;

use super::World;

/// One obstacle of a fan.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FanItem {
    /// Obstacle index in the world.
    index: usize,
    /// Centre of its bounding sphere minus the origin, m.
    rel_center_m: DVec3,
    /// Squared radius of its bounding sphere, m².
    radius_sq_m2: f64,
    /// Squared distance of the origin from that centre, m².
    dist_sq_m2: f64,
    /// Whether the origin lies inside the bounding sphere (no cull then).
    inside_bound: bool,
    /// Corners of its bounding box minus the origin, m.
    rel_min_m: DVec3,
    /// See `rel_min_m`.
    rel_max_m: DVec3,
    /// The obstacle seen from the origin.
    seen: SeenFrom,
}

/// Rays cast from one origin against the obstacles near it, prepared by
/// [`World::ray_fan_into`]. Valid until the world's time changes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RayFan {
    origin_m: DVec3,
    max_range_m: f64,
    near: Vec<usize>,
    items: Vec<FanItem>,
}

impl RayFan {
    /// An empty fan (no obstacles), to be filled by [`World::ray_fan_into`].
    pub fn new() -> RayFan {
        RayFan::default()
    }

    /// The rays' common origin, m.
    pub fn origin_m(&self) -> DVec3 {
        self.origin_m
    }

    /// The range the fan's obstacles were gathered for, m.
    pub fn max_range_m(&self) -> f64 {
        self.max_range_m
    }

    /// Number of obstacles the fan's rays are tested against.
    pub fn candidate_count(&self) -> usize {
        self.items.len()
    }

    /// Nearest obstacle hit by the ray along the unit vector `dir` within
    /// `max_m` (m, at most the fan's range): its distance (m; 0 when the
    /// origin is inside it) and index.
    #[inline]
    pub fn cast(&self, dir: DVec3, max_m: f64) -> Option<(f64, usize)> {
        let mut best = max_m.min(self.max_range_m);
        let mut hit = None;
        for item in &self.items {
            if let Some(t) = item.cast(dir, best) {
                best = t;
                hit = Some((t, item.index));
            }
        }
        hit
    }

    /// The ray along the unit vector `dir` against the fan's `k`-th obstacle
    /// (nearest first, `k < candidate_count()`) within `max_m` (m, capped at
    /// the fan's range): its distance, m. Casting a ray against the
    /// obstacles in order, each with the bound left by the last hit, gives
    /// [`RayFan::cast`]'s answer; an obstacle the ray cannot meet (outside
    /// [`RayFan::bounding_sphere`]) may be left out.
    #[inline]
    pub fn cast_candidate(&self, k: usize, dir: DVec3, max_m: f64) -> Option<f64> {
        self.items
            .get(k)
            .and_then(|item| item.cast(dir, max_m.min(self.max_range_m)))
    }

    /// The bounding sphere of the fan's `k`-th obstacle: its centre relative
    /// to the origin (m) and its radius (m); `None` when the origin lies
    /// inside it (every ray may meet it) or `k` is out of range.
    pub fn bounding_sphere(&self, k: usize) -> Option<(DVec3, f64)> {
        let item = self.items.get(k)?;
        (!item.inside_bound).then(|| (item.rel_center_m, item.radius_sq_m2.sqrt()))
    }
}

impl FanItem {
    /// The ray along the unit vector `dir` against this obstacle within
    /// `best` (m): its distance, m.
    #[inline]
    fn cast(&self, dir: DVec3, best: f64) -> Option<f64> {
        if !self.inside_bound {
            // The ray must cross the bounding sphere before `best`.
            let b = dir.dot(self.rel_center_m);
            if b < 0.0 {
                return None;
            }
            let half_chord_sq = self.radius_sq_m2 - (self.dist_sq_m2 - b * b);
            if half_chord_sq < 0.0 {
                return None;
            }
            let beyond = b - best;
            if beyond > 0.0 && beyond * beyond > half_chord_sq {
                return None;
            }
        }
        // And its bounding box before `best` (slabs; a NaN from a ray in
        // a face plane is ignored by min/max, a grazing miss).
        let inv = dir.recip();
        let t1 = self.rel_min_m * inv;
        let t2 = self.rel_max_m * inv;
        let enter = t1.min(t2).max_element().max(0.0);
        let leave = t1.max(t2).min_element();
        if leave < enter || enter > best {
            return None;
        }
        self.seen.cast(dir, best)
    }
}

impl World {
    /// Prepares `fan` for rays from `origin_m` (m) reaching `max_range_m` (m):
    /// the obstacles whose bounding boxes come within range, nearest first.
    pub fn ray_fan_into(&self, origin_m: DVec3, max_range_m: f64, fan: &mut RayFan) {
        fan.origin_m = origin_m;
        fan.max_range_m = max_range_m.max(0.0);
        let mut near = std::mem::take(&mut fan.near);
        self.near_into(origin_m, fan.max_range_m, &mut near);
        fan.items.clear();
        fan.items.extend(near.iter().map(|&index| {
            let g = &self.geometries[index];
            let rel_center_m = g.center() - origin_m;
            let radius = g.bounding_radius_m();
            let (radius_sq_m2, dist_sq_m2) = (radius * radius, rel_center_m.length_squared());
            let (lo_m, hi_m) = g.aabb();
            FanItem {
                index,
                rel_center_m,
                radius_sq_m2,
                dist_sq_m2,
                inside_bound: dist_sq_m2 <= radius_sq_m2,
                rel_min_m: lo_m - origin_m,
                rel_max_m: hi_m - origin_m,
                seen: g.seen_from(origin_m),
            }
        }));
        fan.near = near;
        fan.items
            .sort_by(|a, b| a.dist_sq_m2.total_cmp(&b.dist_sq_m2));
    }

    /// A fan of rays from `origin_m` (m) reaching `max_range_m` (m); see
    /// [`World::ray_fan_into`].
    pub fn ray_fan(&self, origin_m: DVec3, max_range_m: f64) -> RayFan {
        let mut fan = RayFan::new();
        self.ray_fan_into(origin_m, max_range_m, &mut fan);
        fan
    }
}
