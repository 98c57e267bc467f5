//! Heights on a regular grid of the scenario's plane, interpolated bilinearly: the form in
//! which the planner reads terrain (a few nanoseconds a query, against a microsecond for a
//! geodesic and a projection per point).

use crate::geometry::{Aabb, Vec2, grid_index};

/// Heights at the nodes `origin + (i·step, j·step)` of the plane, m.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightGrid {
    origin_m: Vec2,
    step_m: f64,
    nx: usize,
    ny: usize,
    values_m: Vec<f64>,
    outside_m: f64,
    /// Whole blocks of [`BLOCK_CELLS`]² cells along x and y, each block's slope bound and
    /// the largest of its nodes' values.
    blocks: (usize, usize),
    block_slopes: Vec<f64>,
    block_max: Vec<f64>,
}

/// Cells per side of a block of the bounds read by [`HeightGrid::slope_near`] and
/// [`HeightGrid::max_in`].
const BLOCK_CELLS: usize = 8;

impl HeightGrid {
    /// A grid of `nx × ny` nodes (row-major along x), `outside_m` wherever it is read beyond
    /// its nodes.
    #[must_use]
    pub fn new(origin_m: Vec2, step_m: f64, nx: usize, ny: usize, values_m: Vec<f64>, outside_m: f64) -> Self {
        debug_assert_eq!(values_m.len(), nx * ny);
        debug_assert!(nx >= 2 && ny >= 2 && step_m > 0.0);
        let mut grid = Self {
            origin_m,
            step_m,
            nx,
            ny,
            values_m,
            outside_m,
            blocks: (0, 0),
            block_slopes: Vec::new(),
            block_max: Vec::new(),
        };
        grid.bound_blocks();
        grid
    }

    /// The bounds of every whole block of cells. Its slope bound: the largest over its
    /// cells of the steepest slope of the cell's bilinear patch (`+∞` if a corner is not
    /// finite); a patch's x-slope is linear in y between its bottom and top edges' slopes,
    /// and its y-slope linear in x, so the larger of each pair bounds it. Its maximum: the
    /// largest value of its nodes, edges included (`f64::max`'s, as [`HeightGrid::max_in`]
    /// takes it).
    fn bound_blocks(&mut self) {
        let b = BLOCK_CELLS;
        let (bw, bh) = ((self.nx - 1) / b, (self.ny - 1) / b);
        let mut slopes = vec![0.0f64; bw * bh];
        let mut maxima = vec![f64::NEG_INFINITY; bw * bh];
        for (k, m) in maxima.iter_mut().enumerate() {
            let (bi, bj) = (k % bw, k / bw);
            for j in bj * b..=bj * b + b {
                for i in bi * b..=bi * b + b {
                    *m = m.max(self.at(i, j));
                }
            }
        }
        for j in 0..bh * b {
            for i in 0..bw * b {
                let (v00, v10, v01, v11) = (self.at(i, j), self.at(i + 1, j), self.at(i, j + 1), self.at(i + 1, j + 1));
                let g = if [v00, v10, v01, v11].iter().all(|v| v.is_finite()) {
                    let gx = (v10 - v00).abs().max((v11 - v01).abs());
                    let gy = (v01 - v00).abs().max((v11 - v10).abs());
                    gx.hypot(gy) / self.step_m
                } else {
                    f64::INFINITY
                };
                let slot = &mut slopes[(j / b) * bw + i / b];
                *slot = slot.max(g);
            }
        }
        self.blocks = (bw, bh);
        self.block_slopes = slopes;
        self.block_max = maxima;
    }

    /// A bound of the bilinear surface's slope, m per m, over every point within
    /// [`HeightGrid::slope_reach_m`] of `p`: `+∞` where that disc may leave the whole blocks
    /// of cells or meet a value that is not finite. With it a march along a line can pass
    /// samples whose sign the distance already decides.
    #[must_use]
    pub fn slope_near(&self, p: Vec2) -> f64 {
        let q = (p - self.origin_m) / self.slope_reach_m();
        let (bw, bh) = self.blocks;
        // the block holding p and its eight neighbours hold the disc
        if !(q.x >= 1.0 && q.y >= 1.0 && q.x < bw as f64 - 1.0 && q.y < bh as f64 - 1.0) {
            return f64::INFINITY;
        }
        let (bx, by) = (grid_index(q.x), grid_index(q.y));
        let mut m = 0.0f64;
        for j in by - 1..=by + 1 {
            for i in bx - 1..=bx + 1 {
                m = m.max(self.block_slopes[j * bw + i]);
            }
        }
        m
    }

    /// How far from its point [`HeightGrid::slope_near`]'s bound holds, m: a block's side.
    #[must_use]
    pub fn slope_reach_m(&self) -> f64 {
        BLOCK_CELLS as f64 * self.step_m
    }

    /// The nodes covering `region` at `step_m`: `(origin, nx, ny)`.
    #[must_use]
    pub fn layout(region: &Aabb, step_m: f64) -> (Vec2, usize, usize) {
        let size = region.size();
        let nx = ((size.x / step_m).ceil() as usize + 1).max(2);
        let ny = ((size.y / step_m).ceil() as usize + 1).max(2);
        (region.min, nx, ny)
    }

    /// Position of node `(i, j)`.
    #[must_use]
    pub fn node_m(&self, i: usize, j: usize) -> Vec2 {
        self.origin_m + self.step_m * Vec2::new(i as f64, j as f64)
    }

    /// Node spacing, m.
    #[must_use]
    pub fn step_m(&self) -> f64 {
        self.step_m
    }

    /// Nodes along x and y.
    #[must_use]
    pub fn dimensions(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Value at node `(i, j)`.
    #[must_use]
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.values_m[j * self.nx + i]
    }

    /// The box the nodes span.
    #[must_use]
    pub fn extent(&self) -> Aabb {
        Aabb::from_corners(self.origin_m, self.node_m(self.nx - 1, self.ny - 1))
    }

    /// Bilinear value at `p`, m.
    #[must_use]
    pub fn value_m(&self, p: Vec2) -> f64 {
        self.value_and_gradient(p).0
    }

    /// Bilinear value at `p` and its gradient (m per m), `outside_m` and zero beyond the nodes.
    #[must_use]
    #[inline]
    pub fn value_and_gradient(&self, p: Vec2) -> (f64, Vec2) {
        let q = (p - self.origin_m) / self.step_m;
        let (w, h) = ((self.nx - 1) as f64, (self.ny - 1) as f64);
        if !(q.x >= 0.0 && q.y >= 0.0 && q.x <= w && q.y <= h) {
            return (self.outside_m, Vec2::ZERO);
        }
        // truncation of a value at least 0 is its floor, and no call into libm
        let i = grid_index(q.x).min(self.nx - 2);
        let j = grid_index(q.y).min(self.ny - 2);
        let (fx, fy) = (q.x - i as f64, q.y - j as f64);
        // the two rows of the cell, one bounds check each
        let k = j * self.nx + i;
        let (r0, r1) = (&self.values_m[k..k + 2], &self.values_m[k + self.nx..k + self.nx + 2]);
        let (v00, v10, v01, v11) = (r0[0], r0[1], r1[0], r1[1]);
        let value = (1.0 - fy) * ((1.0 - fx) * v00 + fx * v10) + fy * ((1.0 - fx) * v01 + fx * v11);
        let gx = (1.0 - fy) * (v10 - v00) + fy * (v11 - v01);
        let gy = (1.0 - fx) * (v01 - v00) + fx * (v11 - v10);
        let grad = Vec2::new(gx, gy) / self.step_m;
        if grad.is_finite() { (value, grad) } else { (value, Vec2::ZERO) }
    }

    /// Largest node value over the cells that meet `region` (bilinear values never exceed
    /// their cell's corners, so no value of the grid inside `region` is larger); `outside_m`
    /// when `region` reaches beyond the nodes.
    #[must_use]
    pub fn max_in(&self, region: &Aabb) -> f64 {
        let lo = (region.min - self.origin_m) / self.step_m;
        let hi = (region.max - self.origin_m) / self.step_m;
        let (w, h) = ((self.nx - 1) as f64, (self.ny - 1) as f64);
        if lo.x < 0.0 || lo.y < 0.0 || hi.x > w || hi.y > h {
            return self.outside_m;
        }
        let (i0, j0) = (lo.x.floor() as usize, lo.y.floor() as usize);
        let (i1, j1) = ((hi.x.ceil() as usize).min(self.nx - 1), (hi.y.ceil() as usize).min(self.ny - 1));
        // nodes [is.start, is.end) × [js.start, js.end), one by one
        let scan = |m: f64, is: std::ops::Range<usize>, js: std::ops::Range<usize>| {
            js.flat_map(|j| is.clone().map(move |i| (i, j))).fold(m, |m, (i, j)| m.max(self.at(i, j)))
        };
        // the whole blocks whose nodes lie in the range are read by their maxima, the nodes
        // around them one by one
        let b = BLOCK_CELLS;
        let blocks_in = |n0: usize, n1: usize, count: usize| {
            // blocks k with k·b ≥ n0 and k·b + b ≤ n1
            let first = n0.div_ceil(b);
            let last = (n1.checked_sub(b)? / b).min(count.checked_sub(1)?);
            (first <= last).then_some((first, last))
        };
        let (Some((bi0, bi1)), Some((bj0, bj1))) = (blocks_in(i0, i1, self.blocks.0), blocks_in(j0, j1, self.blocks.1))
        else {
            return scan(f64::NEG_INFINITY, i0..i1 + 1, j0..j1 + 1);
        };
        let mut m = f64::NEG_INFINITY;
        for bj in bj0..=bj1 {
            for bi in bi0..=bi1 {
                m = m.max(self.block_max[bj * self.blocks.0 + bi]);
            }
        }
        // the nodes the blocks cover: [ci0, ci1] × [rj0, rj1]
        let (ci0, ci1, rj0, rj1) = (bi0 * b, bi1 * b + b, bj0 * b, bj1 * b + b);
        m = scan(m, i0..i1 + 1, j0..rj0);
        m = scan(m, i0..i1 + 1, rj1 + 1..j1 + 1);
        m = scan(m, i0..ci0, rj0..rj1 + 1);
        scan(m, ci1 + 1..i1 + 1, rj0..rj1 + 1)
    }
}

/// How many samples after one a march along a line may pass unread: `margin_m` is how far
/// the sample's value is from changing sign, and each step moves `step_xy_m` in the plane
/// and `step_z_m` in altitude over a surface whose slope is at most `slope` within
/// `reach_m` of the sample ([`HeightGrid::slope_near`]). The value then changes by at most
/// `slope·step_xy_m + step_z_m` a step, so the samples passed keep the sign (with room for
/// rounding); none where the bound is unknown.
#[must_use]
pub fn samples_keeping_sign(margin_m: f64, slope: f64, reach_m: f64, step_xy_m: f64, step_z_m: f64) -> usize {
    let per_step = slope * step_xy_m + step_z_m;
    let room = margin_m * (1.0 - 1e-9) - 1e-6;
    if !(per_step >= 0.0 && per_step.is_finite() && room > 0.0 && room.is_finite()) {
        return 0;
    }
    // a level line over level ground keeps its sign as far as the bound holds; an ∞ (a
    // line straight up) or a large count saturates
    let by_sign = room / per_step;
    let by_reach = reach_m / step_xy_m;
    by_sign.min(by_reach) as usize
}

/// Running maximum over `[i − w, i + w]` of a strided sequence, in place, in O(n) whatever
/// the window (van Herk / Gil–Werman: block-wise prefix and suffix maxima). Values beyond
/// the ends count as `edge`. Hand-written: a 1-D running maximum is a few lines, and the
/// image-processing crates that have one bring a whole imaging stack for it.
pub(super) fn running_max(values: &mut [f64], w: usize, edge: f64, prefix: &mut Vec<f64>, suffix: &mut Vec<f64>) {
    let n = values.len();
    if n == 0 || w == 0 {
        return;
    }
    let k = 2 * w + 1;
    // padded sequence: w edge values, the values, w edge values
    let len = n + 2 * w;
    let at = |t: usize| if t < w || t >= w + n { edge } else { values[t - w] };
    prefix.clear();
    suffix.clear();
    prefix.resize(len, f64::NEG_INFINITY);
    suffix.resize(len, f64::NEG_INFINITY);
    for t in 0..len {
        prefix[t] = if t % k == 0 { at(t) } else { prefix[t - 1].max(at(t)) };
    }
    for t in (0..len).rev() {
        suffix[t] = if t % k == k - 1 || t == len - 1 { at(t) } else { suffix[t + 1].max(at(t)) };
    }
    // window of value i is padded [i, i + 2w]
    for (i, v) in values.iter_mut().enumerate() {
        *v = suffix[i].max(prefix[i + 2 * w]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_max_matches_a_brute_force_window() {
        let data: Vec<f64> = (0..37).map(|i| ((i * 7919) % 23) as f64).collect();
        for w in [1usize, 2, 3, 5, 18, 40] {
            let mut v = data.clone();
            running_max(&mut v, w, -1.0, &mut Vec::new(), &mut Vec::new());
            for (i, got) in v.iter().enumerate() {
                let lo = i.saturating_sub(w);
                let hi = (i + w).min(data.len() - 1);
                let mut want = data[lo..=hi].iter().copied().fold(f64::NEG_INFINITY, f64::max);
                if i < w || i + w >= data.len() {
                    want = want.max(-1.0);
                }
                assert_eq!(*got, want, "w {w} i {i}");
            }
        }
    }

    #[test]
    fn bilinear_grid_is_exact_on_a_plane_and_bounded_by_its_corners() {
        let (nx, ny) = (5, 4);
        let f = |p: Vec2| 3.0 + 0.01 * p.x - 0.02 * p.y;
        let origin = Vec2::new(-100.0, 50.0);
        let values = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| f(origin + 100.0 * Vec2::new(f64::from(i), f64::from(j))));
        let g = HeightGrid::new(origin, 100.0, nx as usize, ny as usize, values.collect(), f64::INFINITY);
        let p = Vec2::new(123.0, 211.0);
        let (v, grad) = g.value_and_gradient(p);
        assert!((v - f(p)).abs() < 1e-9);
        assert!((grad - Vec2::new(0.01, -0.02)).length() < 1e-12);
        assert_eq!(g.value_m(Vec2::new(-101.0, 60.0)), f64::INFINITY);
        let region = Aabb::from_corners(Vec2::new(0.0, 60.0), Vec2::new(150.0, 140.0));
        // cells touching the region span x in [0, 200], y in [50, 150]
        assert!((g.max_in(&region) - f(Vec2::new(200.0, 50.0))).abs() < 1e-9);
    }

    /// A grid of ripples and spikes, each node's value from a hash of its index.
    fn rough(nx: usize, ny: usize) -> HeightGrid {
        let values = (0..nx * ny)
            .map(|k| {
                let h = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17) % 1000;
                200.0 * ((k % nx) as f64 * 0.3).sin() + h as f64 * if k % 37 == 0 { 1.5 } else { 0.1 }
            })
            .collect();
        HeightGrid::new(Vec2::new(-500.0, 300.0), 30.0, nx, ny, values, f64::INFINITY)
    }

    #[test]
    fn the_slope_bound_holds_between_any_two_points_within_its_reach() {
        let g = rough(90, 70);
        let reach = g.slope_reach_m();
        assert!((reach - 240.0).abs() < 1e-12);
        let mut known = 0;
        for k in 0..2_000 {
            let f =
                |i: u64| ((k as u64 * 7 + i).wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
            let p = Vec2::new(-500.0 + 2_670.0 * f(1), 300.0 + 2_070.0 * f(2));
            let bound = g.slope_near(p);
            if !bound.is_finite() {
                continue;
            }
            known += 1;
            // two points of the disc of the reach around p
            let at = |r: f64, a: f64| p + reach * r.sqrt() * Vec2::new(a.cos(), a.sin());
            let (u, v) = (at(f(3), std::f64::consts::TAU * f(4)), at(f(5), std::f64::consts::TAU * f(6)));
            let rise = (g.value_m(u) - g.value_m(v)).abs();
            assert!(
                rise <= bound * u.distance(v) * (1.0 + 1e-9) + 1e-9,
                "{rise} over {} with bound {bound}",
                u.distance(v)
            );
            // and the bound is no looser than the steepest cell near p can make it
            let (_, grad) = g.value_and_gradient(p);
            assert!(grad.length() <= bound * (1.0 + 1e-9));
        }
        assert!(known > 1_000, "the bound is known over the interior: {known}");
    }

    #[test]
    fn no_slope_is_bounded_at_the_edges_or_near_an_unknown_node() {
        let mut values: Vec<f64> = (0..80 * 80).map(|k| (k % 80) as f64).collect();
        values[40 * 80 + 40] = f64::NAN;
        let g = HeightGrid::new(Vec2::ZERO, 10.0, 80, 80, values, f64::INFINITY);
        // one block (80 m) from the edge the disc may leave the grid
        assert_eq!(g.slope_near(Vec2::new(5.0, 400.0)), f64::INFINITY);
        assert_eq!(g.slope_near(Vec2::new(400.0, 785.0)), f64::INFINITY);
        // the unknown node's block and its neighbours
        assert_eq!(g.slope_near(Vec2::new(400.0, 400.0)), f64::INFINITY);
        assert_eq!(g.slope_near(Vec2::new(330.0, 470.0)), f64::INFINITY);
        // elsewhere, the plane's slope, 1 m per 10 m
        assert!((g.slope_near(Vec2::new(150.0, 150.0)) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn the_largest_value_in_a_region_reads_blocks_and_the_nodes_around_them() {
        let g = rough(90, 70);
        // every node of the range, one by one
        let plain = |r: &Aabb| {
            let lo = (r.min - g.origin_m) / g.step_m;
            let hi = (r.max - g.origin_m) / g.step_m;
            let (i1, j1) = ((hi.x.ceil() as usize).min(g.nx - 1), (hi.y.ceil() as usize).min(g.ny - 1));
            let mut m = f64::NEG_INFINITY;
            for j in lo.y.floor() as usize..=j1 {
                for i in lo.x.floor() as usize..=i1 {
                    m = m.max(g.at(i, j));
                }
            }
            m
        };
        for k in 0..3_000u64 {
            let f = |i: u64| ((k * 5 + i).wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
            // corners anywhere in the grid, from a point to the whole of it
            let a = Vec2::new(-500.0 + 2_670.0 * f(1), 300.0 + 2_070.0 * f(2));
            let b = Vec2::new(-500.0 + 2_670.0 * f(3).powi(k as i32 % 3 + 1), 300.0 + 2_070.0 * f(4));
            let r = Aabb::from_corners(a.min(b), a.max(b));
            assert_eq!(g.max_in(&r), plain(&r), "{r:?}");
        }
        // beyond the nodes: the value outside
        let r = Aabb::from_corners(Vec2::new(-600.0, 300.0), Vec2::new(0.0, 400.0));
        assert_eq!(g.max_in(&r), f64::INFINITY);
    }
}
