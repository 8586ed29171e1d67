//! Lazy Theta* (Nash, Koenig and Tovey, "Lazy Theta*: Any-angle path planning
//! and path length analysis in 3D", AAAI 2010) on a lazily evaluated 3-D grid.
//!
//! A node is a cell centre; it is free when it lies in the space of the query
//! and its distance to every obstacle is at least the inflation. A node's
//! parent is any earlier node in line of sight, checked with the exact
//! swept-sphere query, so the path is a polyline of few long segments.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::DVec3;

use super::PathQuery;

/// What one search found.
pub(crate) struct SearchResult {
    /// The path from start to goal, if any.
    pub path: Option<Vec<DVec3>>,
    /// Nodes expanded.
    pub expansions: usize,
}

/// The 26 neighbour offsets of a cell.
fn offsets() -> Vec<[i64; 3]> {
    let mut v = Vec::with_capacity(26);
    for dx in -1..=1 {
        for dy in -1..=1 {
            for dz in -1..=1 {
                if (dx, dy, dz) != (0, 0, 0) {
                    v.push([dx, dy, dz]);
                }
            }
        }
    }
    v
}

/// The grid and the per-cell state of one search.
struct Grid<'q, 'w> {
    q: &'q PathQuery<'w>,
    inflation_m: f64,
    origin_m: DVec3,
    cell_m: f64,
    n: [i64; 3],
    /// Surface distance at the cell centre (NaN = not evaluated yet), m.
    dist_m: Vec<f32>,
    /// Per column: 0 unknown, 1 inside the corridor, 2 outside.
    column: Vec<u8>,
    g_m: Vec<f64>,
    parent: Vec<u32>,
    closed: Vec<bool>,
    /// Per column: a lower bound of the horizontal distance to the goal within
    /// the corridor (empty without a corridor), m.
    h2d_m: Vec<f32>,
}

impl<'q, 'w> Grid<'q, 'w> {
    fn new(q: &'q PathQuery<'w>, inflation_m: f64) -> Self {
        let c = q.cell_m.max(0.1);
        let (mut lo, mut hi) = (q.start_m.min(q.goal_m), q.start_m.max(q.goal_m));
        match &q.corridor {
            Some(cor) => {
                let (a, b) = cor.bounds_m();
                lo = lo.min(a.extend(lo.z));
                hi = hi.max(b.extend(hi.z));
            }
            None => {
                let m = DVec3::new(q.margin_m, q.margin_m, 0.0);
                lo -= m;
                hi += m;
            }
        }
        // Never higher than needed: above every obstacle's top (plus the inflation) all is free.
        let mut top = q.start_m.z.max(q.goal_m.z);
        for i in 0..q.world.len() {
            top = top.max(q.world.bounds(i).1.z + inflation_m + c);
        }
        lo.z = q.z_min_m;
        hi.z = q.z_max_m.min(top);
        let s = q.start_m;
        let origin_m = DVec3::new(
            s.x - c * ((s.x - lo.x) / c).floor(),
            s.y - c * ((s.y - lo.y) / c).floor(),
            s.z - c * ((s.z - lo.z).max(0.0) / c).floor(),
        );
        let count = |lo: f64, hi: f64| (((hi - lo) / c).floor() as i64 + 1).max(1);
        let n = [
            count(origin_m.x, hi.x),
            count(origin_m.y, hi.y),
            count(origin_m.z, hi.z.max(origin_m.z)),
        ];
        let cells = (n[0] * n[1] * n[2]) as usize;
        Grid {
            q,
            inflation_m,
            origin_m,
            cell_m: c,
            n,
            dist_m: vec![f32::NAN; cells],
            column: vec![0; (n[0] * n[1]) as usize],
            g_m: vec![f64::INFINITY; cells],
            parent: vec![u32::MAX; cells],
            closed: vec![false; cells],
            h2d_m: Vec::new(),
        }
    }

    /// Fills [`Grid::h2d_m`]: Dijkstra over the columns inside the corridor with
    /// 16 neighbours, from the goal's column; scaled by 1/1.03 so that it stays
    /// below the true horizontal distance (a 16-neighbour path is at most 2.7 %
    /// longer than the straight line it follows).
    fn fill_corridor_heuristic(&mut self, goal_m: DVec3) {
        let Some(cor) = self.q.corridor.clone() else {
            return;
        };
        let (nx, ny) = (self.n[0], self.n[1]);
        let cols = (nx * ny) as usize;
        let inside: Vec<bool> = (0..cols)
            .map(|k| {
                let (ix, iy) = ((k as i64) % nx, (k as i64) / nx);
                let p =
                    self.origin_m.truncate() + glam::DVec2::new(ix as f64, iy as f64) * self.cell_m;
                cor.contains_within(p, self.cell_m)
            })
            .collect();
        let mut dist = vec![f64::INFINITY; cols];
        let g = self.nearest_cell(goal_m);
        let start = (g[1] * nx + g[0]) as usize;
        let goal_xy = goal_m.truncate();
        let col_xy = |k: usize| {
            let (ix, iy) = ((k as i64) % nx, (k as i64) / nx);
            self.origin_m.truncate() + glam::DVec2::new(ix as f64, iy as f64) * self.cell_m
        };
        dist[start] = col_xy(start).distance(goal_xy);
        let mut heap = BinaryHeap::new();
        heap.push((key(dist[start]), start));
        let mut steps = Vec::new();
        for dx in -2i64..=2 {
            for dy in -2i64..=2 {
                let m = dx.abs().max(dy.abs());
                let gcd1 =
                    !(dx.abs() == 2 && dy.abs() % 2 == 0 || dy.abs() == 2 && dx.abs() % 2 == 0);
                if m > 0 && gcd1 {
                    steps.push((dx, dy, ((dx * dx + dy * dy) as f64).sqrt() * self.cell_m));
                }
            }
        }
        while let Some((Reverse(bits), k)) = heap.pop() {
            let d = f64::from_bits(bits);
            if d > dist[k] {
                continue;
            }
            let (ix, iy) = ((k as i64) % nx, (k as i64) / nx);
            for &(dx, dy, len) in &steps {
                let (jx, jy) = (ix + dx, iy + dy);
                if jx < 0 || jy < 0 || jx >= nx || jy >= ny {
                    continue;
                }
                let j = (jy * nx + jx) as usize;
                if !inside[j] {
                    continue;
                }
                let nd = d + len;
                if nd < dist[j] {
                    dist[j] = nd;
                    heap.push((key(nd), j));
                }
            }
        }
        self.h2d_m = dist.iter().map(|&d| (d / 1.03) as f32).collect();
    }

    /// The heuristic of cell `i`: the straight distance to the goal, or the
    /// corridor bound if larger, m.
    fn heuristic(&self, i: usize, goal_m: DVec3) -> f64 {
        let p = self.center(i);
        let e = p.distance(goal_m);
        if self.h2d_m.is_empty() {
            return e;
        }
        let c = self.coords(i);
        let h = self.h2d_m[(c[1] * self.n[0] + c[0]) as usize] as f64;
        if h.is_finite() {
            e.max(h)
        } else {
            e
        }
    }

    fn index(&self, c: [i64; 3]) -> Option<usize> {
        if (0..3).all(|k| c[k] >= 0 && c[k] < self.n[k]) {
            Some(((c[2] * self.n[1] + c[1]) * self.n[0] + c[0]) as usize)
        } else {
            None
        }
    }

    fn coords(&self, i: usize) -> [i64; 3] {
        let i = i as i64;
        let nxy = self.n[0] * self.n[1];
        [i % self.n[0], (i % nxy) / self.n[0], i / nxy]
    }

    fn center(&self, i: usize) -> DVec3 {
        let c = self.coords(i);
        self.origin_m + DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * self.cell_m
    }

    fn nearest_cell(&self, p: DVec3) -> [i64; 3] {
        let r = (p - self.origin_m) / self.cell_m;
        [
            (r.x.round() as i64).clamp(0, self.n[0] - 1),
            (r.y.round() as i64).clamp(0, self.n[1] - 1),
            (r.z.round() as i64).clamp(0, self.n[2] - 1),
        ]
    }

    /// Surface distance at cell `i`'s centre (cached), m; infinite without obstacles.
    fn dist(&mut self, i: usize) -> f64 {
        let d = self.dist_m[i];
        if !d.is_nan() {
            return d as f64;
        }
        let p = self.center(i);
        let d = self
            .q
            .world
            .clearance(p, 0.0)
            .map_or(f64::INFINITY, |(d, _)| d);
        self.dist_m[i] = d as f32;
        d
    }

    fn free(&mut self, i: usize) -> bool {
        let c = self.coords(i);
        let col = (c[1] * self.n[0] + c[0]) as usize;
        if self.column[col] == 0 {
            let p = self.center(i);
            let inside = self
                .q
                .corridor
                .as_ref()
                .is_none_or(|cor| cor.contains(p.truncate()));
            self.column[col] = if inside { 1 } else { 2 };
        }
        if self.column[col] == 2 {
            return false;
        }
        let z = self.center(i).z;
        if z < self.q.z_min_m - 1e-9 || z > self.q.z_max_m + 1e-9 {
            return false;
        }
        self.dist(i) >= self.inflation_m - super::CHECK_SLACK_M
    }

    /// Line of sight between two free cells.
    fn los(&mut self, a: usize, b: usize) -> bool {
        if a == b {
            return true;
        }
        let (pa, pb) = (self.center(a), self.center(b));
        if !self.q.corridor_free(pa, pb) {
            return false;
        }
        let half = 0.5 * pa.distance(pb);
        // Every point of the segment is within `half` of an end: far enough from both, it is free.
        if self.dist(a) >= self.inflation_m + half && self.dist(b) >= self.inflation_m + half {
            return true;
        }
        self.q.sweep_free(pa, pb, self.inflation_m)
    }
}

/// Heap key: a non-negative f64 orders as its bits.
fn key(f: f64) -> Reverse<u64> {
    Reverse(f.max(0.0).to_bits())
}

/// Searches `q` with obstacles inflated by `inflation_m`.
pub(crate) fn search(q: &PathQuery<'_>, inflation_m: f64) -> SearchResult {
    let mut grid = Grid::new(q, inflation_m);
    let none = SearchResult {
        path: None,
        expansions: 0,
    };
    let Some(start) = grid.index(grid.nearest_cell(q.start_m)) else {
        return none;
    };
    if !grid.free(start) {
        return none;
    }
    // The goal node: the free cell nearest the goal that sees it.
    let gc = grid.nearest_cell(q.goal_m);
    let mut goal = None;
    let mut best_d = f64::INFINITY;
    for [dx, dy, dz] in offsets().into_iter().chain([[0, 0, 0]]) {
        if let Some(i) = grid.index([gc[0] + dx, gc[1] + dy, gc[2] + dz]) {
            let p = grid.center(i);
            let d = p.distance(q.goal_m);
            if d < best_d && grid.free(i) && q.segment_free(p, q.goal_m, inflation_m) {
                best_d = d;
                goal = Some(i);
            }
        }
    }
    let Some(goal) = goal else {
        return none;
    };
    let offs = offsets();
    grid.fill_corridor_heuristic(q.goal_m);
    grid.g_m[start] = 0.0;
    grid.parent[start] = start as u32;
    let mut open = BinaryHeap::new();
    open.push((key(grid.heuristic(start, q.goal_m)), start));
    let mut expansions = 0;
    let mut found = false;
    while let Some((Reverse(fbits), s)) = open.pop() {
        if grid.closed[s] {
            continue;
        }
        let ps = grid.center(s);
        if f64::from_bits(fbits) > grid.g_m[s] + grid.heuristic(s, q.goal_m) + 1e-9 {
            continue; // stale entry
        }
        expansions += 1;
        let cs = grid.coords(s);
        // SetVertex: the assumed line of sight to the parent may not hold.
        let par = grid.parent[s] as usize;
        if par != s && !grid.los(par, s) {
            let mut best = (f64::INFINITY, u32::MAX);
            for o in &offs {
                if let Some(n) = grid.index([cs[0] + o[0], cs[1] + o[1], cs[2] + o[2]]) {
                    if grid.closed[n] && grid.los(n, s) {
                        let cand = grid.g_m[n] + grid.center(n).distance(ps);
                        if cand < best.0 {
                            best = (cand, n as u32);
                        }
                    }
                }
            }
            if best.1 == u32::MAX {
                continue;
            }
            grid.g_m[s] = best.0;
            grid.parent[s] = best.1;
        }
        grid.closed[s] = true;
        if s == goal {
            found = true;
            break;
        }
        let par = grid.parent[s] as usize;
        let ppar = grid.center(par);
        for o in &offs {
            let Some(n) = grid.index([cs[0] + o[0], cs[1] + o[1], cs[2] + o[2]]) else {
                continue;
            };
            if grid.closed[n] || !grid.free(n) {
                continue;
            }
            // The grid edge itself must be free (a lazy parent may fall back on it).
            if !grid.los(s, n) {
                continue;
            }
            let pn = grid.center(n);
            let cand = grid.g_m[par] + ppar.distance(pn);
            if cand < grid.g_m[n] - 1e-12 {
                grid.g_m[n] = cand;
                grid.parent[n] = par as u32;
                open.push((key(cand + grid.heuristic(n, q.goal_m)), n));
            }
        }
    }
    if !found {
        return SearchResult {
            path: None,
            expansions,
        };
    }
    let mut cells = vec![goal];
    let mut cur = goal;
    while grid.parent[cur] as usize != cur {
        cur = grid.parent[cur] as usize;
        cells.push(cur);
        if cells.len() > grid.g_m.len() {
            return SearchResult {
                path: None,
                expansions,
            };
        }
    }
    cells.reverse();
    let mut path: Vec<DVec3> = cells.iter().map(|&i| grid.center(i)).collect();
    path[0] = q.start_m;
    if path.last().is_some_and(|p| p.distance(q.goal_m) > 1e-9) {
        path.push(q.goal_m);
    }
    SearchResult {
        path: Some(path),
        expansions,
    }
}
