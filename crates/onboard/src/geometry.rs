//! Exact obstacle geometry (what the `oracle` sensor hands over) with the
//! queries perception and planners need: distance to the surface, the nearest
//! surface point, the support function (how far the shape reaches along a
//! direction), its axis-aligned bounds and a ray cast. All analytic.

use glam::DVec3;

/// Below this, a direction component counts as zero when picking among the
/// points that tie for the support (a face or an edge faces the direction).
const TIE_EPS: f64 = 1e-9;

/// An exact convex shape in world coordinates (ENU, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// A sphere.
    Sphere {
        /// Centre, m.
        center_m: DVec3,
        /// Radius, m.
        radius_m: f64,
    },
    /// A finite solid cylinder with flat caps, any axis.
    Cylinder {
        /// Geometric centre, m.
        center_m: DVec3,
        /// Unit axis direction.
        axis: DVec3,
        /// Radius, m.
        radius_m: f64,
        /// Half the length along the axis, m.
        half_length_m: f64,
    },
    /// A box rotated by `yaw_rad` about the vertical axis through its centre.
    Box {
        /// Geometric centre, m.
        center_m: DVec3,
        /// Half extents along its own x, y, z before yaw, m.
        half_extents_m: DVec3,
        /// Rotation about +z, rad.
        yaw_rad: f64,
    },
}

/// The unit axis of a cylinder (+z when the stored axis is zero or not finite).
fn unit_axis(axis: DVec3) -> DVec3 {
    let n = axis.length();
    if n.is_finite() && n > 0.0 {
        axis / n
    } else {
        DVec3::Z
    }
}

/// The box's own unit axes (x, y after yaw; z up).
fn box_axes(yaw_rad: f64) -> [DVec3; 3] {
    let (s, c) = yaw_rad.sin_cos();
    [DVec3::new(c, s, 0.0), DVec3::new(-s, c, 0.0), DVec3::Z]
}

/// +1 for x >= 0, -1 otherwise (never 0, so a point on a plane picks a side).
fn side(x: f64) -> f64 {
    if x >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// Entry and exit parameters of the line `o + t u` through the slab `|x| <= h`
/// (`x = o + t u` in one coordinate), or `None` if it misses.
fn slab(o: f64, u: f64, h: f64) -> Option<(f64, f64)> {
    if u.abs() < 1e-300 {
        return if o.abs() <= h {
            Some((f64::NEG_INFINITY, f64::INFINITY))
        } else {
            None
        };
    }
    let t0 = (-h - o) / u;
    let t1 = (h - o) / u;
    Some((t0.min(t1), t0.max(t1)))
}

impl Geometry {
    /// The shape's geometric centre, m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::new(1.0, 2.0, 3.0), radius_m: 1.0 };
    /// assert_eq!(s.center(), DVec3::new(1.0, 2.0, 3.0));
    /// ```
    pub fn center(&self) -> DVec3 {
        match *self {
            Geometry::Sphere { center_m, .. }
            | Geometry::Cylinder { center_m, .. }
            | Geometry::Box { center_m, .. } => center_m,
        }
    }

    /// Whether every parameter is finite and every size non-negative (the
    /// other queries give finite answers only for such shapes).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let bad = Geometry::Sphere { center_m: DVec3::new(f64::NAN, 0.0, 0.0), radius_m: 1.0 };
    /// assert!(!bad.is_valid());
    /// ```
    pub fn is_valid(&self) -> bool {
        match *self {
            Geometry::Sphere { center_m, radius_m } => {
                center_m.is_finite() && radius_m.is_finite() && radius_m >= 0.0
            }
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                center_m.is_finite()
                    && axis.is_finite()
                    && radius_m.is_finite()
                    && radius_m >= 0.0
                    && half_length_m.is_finite()
                    && half_length_m >= 0.0
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                center_m.is_finite()
                    && half_extents_m.is_finite()
                    && half_extents_m.min_element() >= 0.0
                    && yaw_rad.is_finite()
            }
        }
    }

    /// The same shape moved by `offset_m`, m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::ZERO, radius_m: 1.0 };
    /// assert_eq!(s.translated(DVec3::X).center(), DVec3::X);
    /// ```
    pub fn translated(&self, offset_m: DVec3) -> Geometry {
        let mut g = *self;
        match &mut g {
            Geometry::Sphere { center_m, .. }
            | Geometry::Cylinder { center_m, .. }
            | Geometry::Box { center_m, .. } => *center_m += offset_m,
        }
        g
    }

    /// Signed distance from `p_m` to the surface, m: positive outside,
    /// negative inside (minus the depth to the nearest face).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// // Upright cylinder r 10 at (60, 11.5): the x axis passes 1.5 m from it.
    /// let c = Geometry::Cylinder {
    ///     center_m: DVec3::new(60.0, 11.5, 7.5), axis: DVec3::Z,
    ///     radius_m: 10.0, half_length_m: 7.5,
    /// };
    /// assert!((c.distance(DVec3::new(60.0, 0.0, 10.0)) - 1.5).abs() < 1e-12);
    /// // A unit box: 0.5 m deep at its centre.
    /// let b = Geometry::Box { center_m: DVec3::ZERO, half_extents_m: DVec3::splat(0.5), yaw_rad: 0.3 };
    /// assert!((b.distance(DVec3::ZERO) + 0.5).abs() < 1e-12);
    /// ```
    pub fn distance(&self, p_m: DVec3) -> f64 {
        match *self {
            Geometry::Sphere { center_m, radius_m } => (p_m - center_m).length() - radius_m,
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let a = unit_axis(axis);
                let d = p_m - center_m;
                let h = d.dot(a);
                let rho = (d - a * h).length();
                let dr = rho - radius_m;
                let dh = h.abs() - half_length_m;
                if dr > 0.0 || dh > 0.0 {
                    (dr.max(0.0).powi(2) + dh.max(0.0).powi(2)).sqrt()
                } else {
                    dr.max(dh)
                }
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let u = box_axes(yaw_rad);
                let d = p_m - center_m;
                let q = DVec3::new(d.dot(u[0]), d.dot(u[1]), d.z);
                let o = q.abs() - half_extents_m;
                o.max(DVec3::ZERO).length() + o.max_element().min(0.0)
            }
        }
    }

    /// The surface point nearest to `p_m`, m (for a point inside: on the nearest face).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::ZERO, radius_m: 2.0 };
    /// assert!((s.nearest_point(DVec3::new(0.0, 5.0, 0.0)) - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12);
    /// let b = Geometry::Box { center_m: DVec3::ZERO, half_extents_m: DVec3::new(1.0, 2.0, 3.0), yaw_rad: 0.0 };
    /// assert_eq!(b.nearest_point(DVec3::new(5.0, 5.0, 0.0)), DVec3::new(1.0, 2.0, 0.0));
    /// ```
    pub fn nearest_point(&self, p_m: DVec3) -> DVec3 {
        match *self {
            Geometry::Sphere { center_m, radius_m } => {
                let d = p_m - center_m;
                let n = d.length();
                let dir = if n > 0.0 && n.is_finite() {
                    d / n
                } else {
                    DVec3::Z
                };
                center_m + dir * radius_m
            }
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let a = unit_axis(axis);
                let d = p_m - center_m;
                let h = d.dot(a);
                let radial = d - a * h;
                let rho = radial.length();
                let e_r = if rho > 1e-12 {
                    radial / rho
                } else {
                    a.any_orthonormal_vector()
                };
                let inside = rho <= radius_m && h.abs() <= half_length_m;
                let (rho_n, h_n) = if inside {
                    if radius_m - rho < half_length_m - h.abs() {
                        (radius_m, h)
                    } else {
                        (rho, side(h) * half_length_m)
                    }
                } else {
                    (rho.min(radius_m), clamp_sym(h, half_length_m))
                };
                center_m + a * h_n + e_r * rho_n
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let u = box_axes(yaw_rad);
                let d = p_m - center_m;
                let mut q = [d.dot(u[0]), d.dot(u[1]), d.z];
                let h = half_extents_m.to_array();
                let inside = (0..3).all(|k| q[k].abs() <= h[k]);
                if inside {
                    let mut k_best = 0;
                    for k in 1..3 {
                        if h[k] - q[k].abs() < h[k_best] - q[k_best].abs() {
                            k_best = k;
                        }
                    }
                    q[k_best] = side(q[k_best]) * h[k_best];
                } else {
                    for k in 0..3 {
                        q[k] = clamp_sym(q[k], h[k]);
                    }
                }
                center_m + u[0] * q[0] + u[1] * q[1] + u[2] * q[2]
            }
        }
    }

    /// The support function: the largest `dir · x` over the shape's points
    /// `x`, m times the length of `dir` (for a unit `dir`: how far the shape
    /// reaches along it, measured from the world origin).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// // The box of experiment 1: y from -4 to 10, top at z = 15.
    /// let b = Geometry::Box {
    ///     center_m: DVec3::new(137.5, 3.0, 7.5), half_extents_m: DVec3::new(12.5, 7.0, 7.5), yaw_rad: 0.0,
    /// };
    /// assert!((b.support(DVec3::Y) - 10.0).abs() < 1e-12);
    /// assert!((b.support(-DVec3::Y) - 4.0).abs() < 1e-12);
    /// assert!((b.support(DVec3::Z) - 15.0).abs() < 1e-12);
    /// ```
    pub fn support(&self, dir: DVec3) -> f64 {
        match *self {
            Geometry::Sphere { center_m, radius_m } => center_m.dot(dir) + radius_m * dir.length(),
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let a = unit_axis(axis);
                let s = dir.dot(a);
                center_m.dot(dir) + half_length_m * s.abs() + radius_m * (dir - a * s).length()
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let u = box_axes(yaw_rad);
                center_m.dot(dir)
                    + half_extents_m.x * dir.dot(u[0]).abs()
                    + half_extents_m.y * dir.dot(u[1]).abs()
                    + half_extents_m.z * dir.z.abs()
            }
        }
    }

    /// A point of the shape where the support along `dir` is reached, m; when a
    /// whole face or edge reaches it, the one of those points nearest to `near_m`.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let b = Geometry::Box { center_m: DVec3::ZERO, half_extents_m: DVec3::new(1.0, 2.0, 3.0), yaw_rad: 0.0 };
    /// // The whole +y face reaches y = 2; the point of it nearest (0, 9, 1) is (0, 2, 1).
    /// assert_eq!(b.support_point(DVec3::Y, DVec3::new(0.0, 9.0, 1.0)), DVec3::new(0.0, 2.0, 1.0));
    /// ```
    pub fn support_point(&self, dir: DVec3, near_m: DVec3) -> DVec3 {
        let dir_len = dir.length();
        if !(dir_len > 0.0 && dir_len.is_finite()) {
            return self.nearest_point(near_m);
        }
        let dir = dir / dir_len;
        match *self {
            Geometry::Sphere { center_m, radius_m } => center_m + dir * radius_m,
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let a = unit_axis(axis);
                let s = dir.dot(a);
                let d_perp = dir - a * s;
                let rel = near_m - center_m;
                let h_ref = rel.dot(a);
                let h = if s.abs() > TIE_EPS {
                    side(s) * half_length_m
                } else {
                    clamp_sym(h_ref, half_length_m)
                };
                let n_perp = d_perp.length();
                let radial = if n_perp > TIE_EPS {
                    d_perp / n_perp * radius_m
                } else {
                    let r_ref = rel - a * h_ref;
                    let n = r_ref.length();
                    if n > radius_m {
                        r_ref / n * radius_m
                    } else {
                        r_ref
                    }
                };
                center_m + a * h + radial
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let u = box_axes(yaw_rad);
                let rel = near_m - center_m;
                let h = half_extents_m.to_array();
                let mut p = center_m;
                for k in 0..3 {
                    let s = dir.dot(u[k]);
                    let q = if s.abs() > TIE_EPS {
                        side(s) * h[k]
                    } else {
                        clamp_sym(rel.dot(u[k]), h[k])
                    };
                    p += u[k] * q;
                }
                p
            }
        }
    }

    /// The axis-aligned bounding box, (min, max), m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// // A unit-half-extent box yawed 90 degrees swaps its x and y extents.
    /// let b = Geometry::Box {
    ///     center_m: DVec3::ZERO, half_extents_m: DVec3::new(2.0, 1.0, 1.0),
    ///     yaw_rad: std::f64::consts::FRAC_PI_2,
    /// };
    /// let (lo, hi) = b.aabb();
    /// assert!((hi.x - 1.0).abs() < 1e-12 && (hi.y - 2.0).abs() < 1e-12 && (lo.z + 1.0).abs() < 1e-12);
    /// ```
    pub fn aabb(&self) -> (DVec3, DVec3) {
        let (c, half) = match *self {
            Geometry::Sphere { center_m, radius_m } => (center_m, DVec3::splat(radius_m)),
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let a = unit_axis(axis);
                let sin = |x: f64| (1.0 - x * x).max(0.0).sqrt();
                let half = DVec3::new(
                    half_length_m * a.x.abs() + radius_m * sin(a.x),
                    half_length_m * a.y.abs() + radius_m * sin(a.y),
                    half_length_m * a.z.abs() + radius_m * sin(a.z),
                );
                (center_m, half)
            }
            Geometry::Box {
                center_m,
                half_extents_m: h,
                yaw_rad,
            } => {
                let (s, co) = yaw_rad.sin_cos();
                let half = DVec3::new(
                    co.abs() * h.x + s.abs() * h.y,
                    s.abs() * h.x + co.abs() * h.y,
                    h.z,
                );
                (center_m, half)
            }
        };
        (c - half, c + half)
    }

    /// Casts the ray `origin_m + t dir` (t >= 0, `dir` need not be unit) and
    /// returns the first `t` at which it is inside the shape (0 when the origin
    /// is inside), or `None` if it never is. For a unit `dir`, `t` is in m.
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use glam::DVec3;
    /// let s = Geometry::Sphere { center_m: DVec3::new(10.0, 0.0, 0.0), radius_m: 1.0 };
    /// assert!((s.ray_cast(DVec3::ZERO, DVec3::X).unwrap_or(0.0) - 9.0).abs() < 1e-12);
    /// assert_eq!(s.ray_cast(DVec3::ZERO, -DVec3::X), None);
    /// ```
    pub fn ray_cast(&self, origin_m: DVec3, dir: DVec3) -> Option<f64> {
        let (t0, t1) = match *self {
            Geometry::Sphere { center_m, radius_m } => {
                let o = origin_m - center_m;
                let a = dir.length_squared();
                if a <= 0.0 {
                    return (o.length() <= radius_m).then_some(0.0);
                }
                let b = o.dot(dir);
                let c = o.length_squared() - radius_m * radius_m;
                let disc = b * b - a * c;
                if disc.is_nan() || disc < 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                ((-b - sq) / a, (-b + sq) / a)
            }
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => {
                let ax = unit_axis(axis);
                let o = origin_m - center_m;
                let (oh, uh) = (o.dot(ax), dir.dot(ax));
                let (h0, h1) = slab(oh, uh, half_length_m)?;
                let (or, ur) = (o - ax * oh, dir - ax * uh);
                let a = ur.length_squared();
                let c = or.length_squared() - radius_m * radius_m;
                let (r0, r1) = if a < 1e-300 {
                    if c <= 0.0 {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    } else {
                        return None;
                    }
                } else {
                    let b = or.dot(ur);
                    let disc = b * b - a * c;
                    if disc.is_nan() || disc < 0.0 {
                        return None;
                    }
                    let sq = disc.sqrt();
                    ((-b - sq) / a, (-b + sq) / a)
                };
                (h0.max(r0), h1.min(r1))
            }
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => {
                let u = box_axes(yaw_rad);
                let o = origin_m - center_m;
                let h = half_extents_m.to_array();
                let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
                for k in 0..3 {
                    let (a, b) = slab(o.dot(u[k]), dir.dot(u[k]), h[k])?;
                    t0 = t0.max(a);
                    t1 = t1.min(b);
                }
                (t0, t1)
            }
        };
        let t_enter = t0.max(0.0);
        (t_enter <= t1 && t_enter.is_finite()).then_some(t_enter)
    }
}

/// `x` limited to `[-h, h]`; unlike `f64::clamp` it never panics (a negative
/// or NaN `h`, which only malformed input can give, yields a finite answer or NaN, not a crash).
fn clamp_sym(x: f64, h: f64) -> f64 {
    x.max(-h).min(h)
}
