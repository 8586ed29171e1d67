//! Plane geometry for figures: rectangles, clipping, convex hulls, nice tick steps.

use glam::DVec3;

/// A point of a figure's plane, in the view's units (m for top and side views).
pub type P2 = (f64, f64);

/// An axis-aligned rectangle of the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect2 {
    /// Lowest horizontal coordinate.
    pub u0: f64,
    /// Highest horizontal coordinate.
    pub u1: f64,
    /// Lowest vertical coordinate.
    pub v0: f64,
    /// Highest vertical coordinate.
    pub v1: f64,
}

impl Default for Rect2 {
    /// The empty rectangle.
    fn default() -> Self {
        Rect2::EMPTY
    }
}

impl Rect2 {
    /// The empty rectangle (grows with [`Rect2::include`]).
    pub const EMPTY: Rect2 = Rect2 {
        u0: f64::INFINITY,
        u1: f64::NEG_INFINITY,
        v0: f64::INFINITY,
        v1: f64::NEG_INFINITY,
    };

    /// Grows the rectangle to include `p` (non-finite points are ignored).
    pub fn include(&mut self, p: P2) {
        if p.0.is_finite() && p.1.is_finite() {
            self.u0 = self.u0.min(p.0);
            self.u1 = self.u1.max(p.0);
            self.v0 = self.v0.min(p.1);
            self.v1 = self.v1.max(p.1);
        }
    }

    /// Whether nothing was included.
    pub fn is_empty(&self) -> bool {
        self.u0 > self.u1 || self.v0 > self.v1
    }

    /// Width.
    pub fn du(&self) -> f64 {
        self.u1 - self.u0
    }

    /// Height.
    pub fn dv(&self) -> f64 {
        self.v1 - self.v0
    }

    /// Whether `p` lies inside (borders included).
    pub fn contains(&self, p: P2) -> bool {
        p.0 >= self.u0 && p.0 <= self.u1 && p.1 >= self.v0 && p.1 <= self.v1
    }

    /// Grown by `frac` of its size plus `min` on every side, at least to a size of `min_size`.
    pub fn padded(&self, frac: f64, min: f64, min_size: f64) -> Rect2 {
        let pu = (self.du() * frac + min)
            .max(0.5 * (min_size - self.du()))
            .max(0.0);
        let pv = (self.dv() * frac + min)
            .max(0.5 * (min_size - self.dv()))
            .max(0.0);
        Rect2 {
            u0: self.u0 - pu,
            u1: self.u1 + pu,
            v0: self.v0 - pv,
            v1: self.v1 + pv,
        }
    }
}

/// Clips the segment a-b to the rectangle (Liang-Barsky); `None` if it lies outside.
pub fn clip_segment(a: P2, b: P2, r: &Rect2) -> Option<(P2, P2)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (p, q) in [
        (-dx, a.0 - r.u0),
        (dx, r.u1 - a.0),
        (-dy, a.1 - r.v0),
        (dy, r.v1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Clips a polyline to the rectangle: the pieces that lie inside, each with at least two points.
pub fn clip_polyline(pts: &[P2], r: &Rect2) -> Vec<Vec<P2>> {
    let mut out: Vec<Vec<P2>> = Vec::new();
    let mut cur: Vec<P2> = Vec::new();
    for w in pts.windows(2) {
        match clip_segment(w[0], w[1], r) {
            Some((a, b)) => {
                if cur.last() != Some(&a) {
                    if cur.len() >= 2 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
            }
            None => {
                if cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// Clips a polygon to the rectangle (Sutherland-Hodgman); empty if it lies outside.
pub fn clip_polygon(pts: &[P2], r: &Rect2) -> Vec<P2> {
    let mut poly: Vec<P2> = pts.to_vec();
    type Edge = (fn(P2, &Rect2) -> bool, fn(P2, P2, &Rect2) -> P2);
    let edges: [Edge; 4] = [
        (|p, r| p.0 >= r.u0, |a, b, r| cut_u(a, b, r.u0)),
        (|p, r| p.0 <= r.u1, |a, b, r| cut_u(a, b, r.u1)),
        (|p, r| p.1 >= r.v0, |a, b, r| cut_v(a, b, r.v0)),
        (|p, r| p.1 <= r.v1, |a, b, r| cut_v(a, b, r.v1)),
    ];
    for (inside, cut) in edges {
        if poly.is_empty() {
            break;
        }
        let input = std::mem::take(&mut poly);
        for k in 0..input.len() {
            let cur = input[k];
            let prev = input[(k + input.len() - 1) % input.len()];
            match (inside(cur, r), inside(prev, r)) {
                (true, true) => poly.push(cur),
                (true, false) => {
                    poly.push(cut(prev, cur, r));
                    poly.push(cur);
                }
                (false, true) => poly.push(cut(prev, cur, r)),
                (false, false) => {}
            }
        }
    }
    poly
}

fn cut_u(a: P2, b: P2, u: f64) -> P2 {
    let t = if b.0 != a.0 {
        (u - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    (u, a.1 + t * (b.1 - a.1))
}

fn cut_v(a: P2, b: P2, v: f64) -> P2 {
    let t = if b.1 != a.1 {
        (v - a.1) / (b.1 - a.1)
    } else {
        0.0
    };
    (a.0 + t * (b.0 - a.0), v)
}

/// Clips the segment a-b (m) to the axis-aligned box [lo, hi] (m); `None` if it lies outside.
pub fn clip_segment_3d(a: DVec3, b: DVec3, lo: DVec3, hi: DVec3) -> Option<(DVec3, DVec3)> {
    let d = b - a;
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for k in 0..3 {
        for (p, q) in [(-d[k], a[k] - lo[k]), (d[k], hi[k] - a[k])] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
                if t0 > t1 {
                    return None;
                }
            }
        }
    }
    Some((a + d * t0, a + d * t1))
}

/// The convex hull of points (counter-clockwise, Andrew's monotone chain).
pub fn convex_hull(points: &[P2]) -> Vec<P2> {
    let mut p: Vec<P2> = points
        .iter()
        .copied()
        .filter(|q| q.0.is_finite() && q.1.is_finite())
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: P2, a: P2, b: P2| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<P2> = Vec::with_capacity(2 * p.len());
    for &q in &p {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
            hull.pop();
        }
        hull.push(q);
    }
    let lower_len = hull.len() + 1;
    for &q in p.iter().rev().skip(1) {
        while hull.len() >= lower_len && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
        {
            hull.pop();
        }
        hull.push(q);
    }
    hull.pop();
    hull
}

/// A "nice" step (1, 2 or 5 times a power of ten) near `span / target_count`.
pub fn nice_step(span: f64, target_count: f64) -> f64 {
    let raw = (span / target_count.max(1.0)).abs();
    if !raw.is_finite() || raw <= 0.0 {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point_is_the_square() {
        let h = convex_hull(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5)]);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&(0.5, 0.5)));
    }

    #[test]
    fn a_segment_through_a_rectangle_is_cut_at_its_sides() {
        let r = Rect2 {
            u0: 0.0,
            u1: 10.0,
            v0: 0.0,
            v1: 10.0,
        };
        let (a, b) = clip_segment((-5.0, 5.0), (15.0, 5.0), &r).unwrap();
        assert_eq!((a, b), ((0.0, 5.0), (10.0, 5.0)));
        assert!(clip_segment((-5.0, -5.0), (-1.0, 20.0), &r).is_none());
    }

    #[test]
    fn a_polygon_half_outside_is_cut_in_half() {
        let r = Rect2 {
            u0: 0.0,
            u1: 10.0,
            v0: 0.0,
            v1: 10.0,
        };
        let p = clip_polygon(&[(5.0, 2.0), (15.0, 2.0), (15.0, 4.0), (5.0, 4.0)], &r);
        let umax = p.iter().map(|q| q.0).fold(f64::MIN, f64::max);
        assert_eq!(umax, 10.0);
        assert_eq!(p.len(), 4);
    }

    #[test]
    fn nice_steps_are_1_2_5() {
        assert_eq!(nice_step(100.0, 10.0), 10.0);
        assert_eq!(nice_step(230.0, 10.0), 20.0);
        assert_eq!(nice_step(4.5, 10.0), 0.5);
    }
}
