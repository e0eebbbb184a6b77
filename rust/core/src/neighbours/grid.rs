//! Neighbour search: a cell-linked list over cells sorted by a counting sort (O(N) per build).
//!
//! Points are binned into square cells at least one search radius wide; the caller stores its
//! particles in the returned cell order, so the particles of one row of cells are contiguous and
//! a neighbour query visits `3^(D-1)` contiguous index ranges. Periodic axes wrap cells and use
//! the minimum-image separation, which keeps `r_ij = -r_ji` exact in floating point.

use rayon::prelude::*;

use crate::math::{heap_bytes, Real, Vector};

/// Cells and the sorted order of the points binned into them.
#[derive(Clone, Debug)]
pub struct CellGrid<R: Real, const D: usize> {
    origin: Vector<R, D>,
    inv_cell: [R; D],
    /// Cell width on each axis, 1 / inv_cell.
    width: [R; D],
    dims: [usize; D],
    /// Period of each periodic axis; `None` for open (wall-bounded) axes.
    period: [Option<R>; D],
    radius: R,
    /// Whether every cell is at least `radius` wide (then a query visits the 3^D cells
    /// around its own, with no per-row arithmetic).
    coarse: bool,
    /// `cell_start[c]..cell_start[c + 1]` are the sorted positions of the points in cell `c`.
    cell_start: Vec<u32>,
    cell_of: Vec<u32>,
    /// The largest reach of the points of each cell (see [`CellGrid::bound_cells`]; empty
    /// unless set, and never on cells at least the radius wide).
    cell_reach: Vec<R>,
}

impl<R: Real, const D: usize> CellGrid<R, D> {
    /// A grid over the box `[lo, hi]` whose cells are at least `radius` wide. `period[a]` marks
    /// axis `a` as periodic: then `hi - lo` must be the period and cells tile it exactly.
    pub fn new(lo: Vector<R, D>, hi: Vector<R, D>, radius: R, periodic: [bool; D]) -> Self {
        Self::with_cells(lo, hi, radius, radius, periodic)
    }

    /// A grid for queries of radius up to `radius` whose cells are at least `cell` wide
    /// (`cell` <= `radius`): a query of radius rho visits the cells within rho, so where the
    /// smoothing length varies the cells can follow the smallest support and each particle
    /// searches only as far as its own reaches.
    pub fn with_cells(
        lo: Vector<R, D>,
        hi: Vector<R, D>,
        radius: R,
        cell: R,
        periodic: [bool; D],
    ) -> Self {
        let cell = cell.min(radius);
        let mut dims = [1usize; D];
        let mut inv_cell = [R::one(); D];
        let mut width = [R::one(); D];
        let mut period = [None; D];
        for a in 0..D {
            let extent = hi[a] - lo[a];
            let n = if periodic[a] {
                (extent / cell).floor().to_f64().max(1.0) as usize
            } else {
                (extent / cell).ceil().to_f64().max(1.0) as usize
            };
            dims[a] = n;
            inv_cell[a] = if periodic[a] {
                R::of(n as f64) / extent
            } else {
                R::one() / cell
            };
            width[a] = R::one() / inv_cell[a];
            if periodic[a] {
                period[a] = Some(extent);
            }
        }
        Self {
            origin: lo,
            inv_cell,
            width,
            dims,
            period,
            radius,
            coarse: cell >= radius,
            cell_start: Vec::new(),
            cell_of: Vec::new(),
            cell_reach: Vec::new(),
        }
    }

    /// As [`CellGrid::with_cells`], keeping this grid's allocations.
    pub fn reshape(
        &mut self,
        lo: Vector<R, D>,
        hi: Vector<R, D>,
        radius: R,
        cell: R,
        periodic: [bool; D],
    ) {
        let cell_start = std::mem::take(&mut self.cell_start);
        let cell_of = std::mem::take(&mut self.cell_of);
        let mut cell_reach = std::mem::take(&mut self.cell_reach);
        cell_reach.clear();
        *self = Self::with_cells(lo, hi, radius, cell, periodic);
        (self.cell_start, self.cell_of, self.cell_reach) = (cell_start, cell_of, cell_reach);
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        heap_bytes(&self.cell_start) + heap_bytes(&self.cell_of) + heap_bytes(&self.cell_reach)
    }

    /// Gives each cell the largest `scale * value[k]` of its points (`value` in sorted order,
    /// after [`CellGrid::sort`]) as its reach, for [`CellGrid::for_each_in_reach`]. Cells at
    /// least the radius wide keep none (a query there visits its 3^D cells whatever their
    /// reach).
    pub fn bound_cells(&mut self, value: &[R], scale: R) {
        self.cell_reach.clear();
        if self.coarse {
            return;
        }
        let start = &self.cell_start;
        self.cell_reach
            .par_extend((0..start.len() - 1).into_par_iter().map(|c| {
                scale
                    * value[start[c] as usize..start[c + 1] as usize]
                        .iter()
                        .fold(R::zero(), |m, &r| m.max(r))
            }));
    }

    /// Whether the cells are at least the largest radius wide.
    pub fn coarse(&self) -> bool {
        self.coarse
    }

    /// The largest search radius the grid was built for [m].
    pub fn radius(&self) -> R {
        self.radius
    }

    /// The cells of axis `a` within `rho` of the point with cell coordinate `f` (in cell
    /// widths from the origin): the unwrapped index range [floor(f - reach), floor(f + reach)],
    /// padded by a relative 1e-9 so that rounding never drops a cell a point within `rho`
    /// lies in (the pairs themselves are then cut exactly at `rho`).
    #[inline(always)]
    fn span(&self, a: usize, f: R, rho: R) -> (isize, isize) {
        let reach = rho * self.inv_cell[a] * R::of(1.0 + 1e-9);
        let lo = (f - reach).floor().to_f64() as isize;
        let hi = (f + reach).floor().to_f64() as isize;
        let n = self.dims[a] as isize;
        if self.period[a].is_some() {
            (lo, hi)
        } else {
            (lo.max(0), hi.min(n - 1))
        }
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.dims.iter().product()
    }

    #[inline(always)]
    fn cell_coords(&self, x: &Vector<R, D>) -> [usize; D] {
        let mut c = [0usize; D];
        for a in 0..D {
            // A saturating cast truncates: the same cell as floor() for f >= 0, and cell 0 for
            // f < 0 or NaN, as the clamp wants (and no libm call per query).
            let mut f = ((x[a] - self.origin[a]) * self.inv_cell[a]).to_f64();
            let n = self.dims[a] as f64;
            if self.period[a].is_some() && !(0.0..n).contains(&f) {
                // A query from outside a periodic box: its image inside.
                f = f.rem_euclid(n);
            }
            c[a] = (f as usize).min(self.dims[a] - 1);
        }
        c
    }

    #[inline(always)]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut index = 0;
        for a in (0..D).rev() {
            index = index * self.dims[a] + c[a];
        }
        index
    }

    /// Bins `points` and returns the stable cell order: `order[k]` is the point stored at sorted
    /// position `k`. Neighbour queries then take positions in that order.
    pub fn sort(&mut self, points: &[Vector<R, D>], order: &mut Vec<u32>) {
        self.sort_chained(points, &[], order);
    }

    /// As [`CellGrid::sort`] for the points of `first` followed by those of `second`, without
    /// joining them in one array (the particles and their wall images).
    pub fn sort_chained(
        &mut self,
        first: &[Vector<R, D>],
        second: &[Vector<R, D>],
        order: &mut Vec<u32>,
    ) {
        let ncell = self.cell_count();
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        let mut cell_of = std::mem::take(&mut self.cell_of);
        let this = &*self;
        first
            .par_iter()
            .chain(second.par_iter())
            .map(|x| this.linear(&this.cell_coords(x)) as u32)
            .collect_into_vec(&mut cell_of);
        self.cell_of = cell_of;
        let points_len = first.len() + second.len();
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        let mut fill = self.cell_start[..ncell].to_vec();
        order.clear();
        order.resize(points_len, 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut fill[c as usize];
            order[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    /// Separation `a - b`, with the minimum image on periodic axes.
    #[inline(always)]
    pub fn separation(&self, a: &Vector<R, D>, b: &Vector<R, D>) -> Vector<R, D> {
        let mut r = a - b;
        for axis in 0..D {
            if let Some(l) = self.period[axis] {
                let half = R::of(0.5) * l;
                if r[axis] > half {
                    r[axis] -= l;
                } else if r[axis] < -half {
                    r[axis] += l;
                }
            }
        }
        r
    }

    /// Calls `f(k, r, r2)` for every sorted position `k` whose point lies within `radius` of
    /// `x`, with `r = x - sorted[k]` (minimum image) and `r2 = |r|^2`. `radius` must not exceed
    /// the grid's. Visits only the cells within `radius` (rows of cells along axes 1..D, each
    /// cut to the chord of the ball through it) and neighbours in a fixed order (by row, by
    /// cell, then by sorted position), so sums over them do not depend on threads.
    #[inline(always)]
    pub fn for_each_neighbor(
        &self,
        x: &Vector<R, D>,
        radius: R,
        sorted: &[Vector<R, D>],
        f: impl FnMut(usize, Vector<R, D>, R),
    ) {
        self.for_each_in_reach(x, radius, None, sorted, f)
    }

    /// As [`CellGrid::for_each_neighbor`], skipping every cell c farther from `x` than
    /// `own + reach_c`, `reach_c` the largest reach of its points ([`CellGrid::bound_cells`]):
    /// the points j within `own + reach_j` of `x` are all visited, in the same order, and
    /// none of the cells skipped holds one. A query for the pairs within their mean support,
    /// |r| < h_x + h_j, then visits only the cells such a pair can lie in: where one particle's
    /// h is large, the others do not search as far as it reaches (without the bound a single
    /// particle of 5x the others' h made every step 6.5x dearer; BENCHMARKS.md). On cells at
    /// least the radius wide, or before [`CellGrid::bound_cells`], it is
    /// [`CellGrid::for_each_neighbor`], and so it is with `own` = `None`.
    #[inline(always)]
    pub fn for_each_in_reach(
        &self,
        x: &Vector<R, D>,
        radius: R,
        own: Option<R>,
        sorted: &[Vector<R, D>],
        mut f: impl FnMut(usize, Vector<R, D>, R),
    ) {
        let own = own.filter(|_| !self.cell_reach.is_empty());
        debug_assert!(radius <= self.radius * R::of(1.000001));
        if self.coarse {
            return self.for_each_neighbor_coarse(x, radius, sorted, f);
        }
        let radius2 = radius * radius;
        let mut coord = [R::zero(); D];
        for a in 0..D {
            // Clamped a cell beyond the grid (a query from outside the box, or not finite:
            // max and min drop a NaN): only ever nearer the cells, so no neighbour is lost.
            // A periodic axis wraps the query into the box first.
            let n = R::of(self.dims[a] as f64);
            let mut f = (x[a] - self.origin[a]) * self.inv_cell[a];
            if self.period[a].is_some() {
                f -= n * (f / n).floor();
            }
            coord[a] = f.max(-R::one()).min(n + R::one());
        }
        // The rows: every combination of cells on axes 1..D within the radius, each axis
        // ascending (unwrapped), the last axis slowest.
        let mut lo = [0isize; D];
        let mut hi = [0isize; D];
        let mut rows = 1usize;
        for a in 1..D {
            let (l, h) = self.span(a, coord[a], radius);
            let n = self.dims[a] as isize;
            let (l, h) = if self.period[a].is_some() && h - l + 1 >= n {
                // The ball covers the whole periodic axis: each cell once.
                (l, l + n - 1)
            } else {
                (l, h)
            };
            if h < l {
                return;
            }
            lo[a] = l;
            hi[a] = h;
            rows *= (h - l + 1) as usize;
        }
        for combo in 0..rows {
            let mut cell = [0usize; D];
            let mut code = combo;
            // The squared distance from x to the row's slab on axes 1..D.
            let mut d2 = R::zero();
            for a in 1..D {
                let count = (hi[a] - lo[a] + 1) as usize;
                let unwrapped = lo[a] + (code % count) as isize;
                code /= count;
                let n = self.dims[a] as isize;
                if self.period[a].is_none() || hi[a] - lo[a] + 1 < n {
                    let below = R::of(unwrapped as f64) - coord[a];
                    let above = coord[a] - R::of((unwrapped + 1) as f64);
                    let gap = below.max(above).max(R::zero()) * self.width[a];
                    d2 += gap * gap;
                }
                cell[a] = unwrapped.rem_euclid(n) as usize;
            }
            if d2 > radius2 * R::of(1.0 + 1e-9) {
                continue;
            }
            cell[0] = 0;
            let row_base = self.linear(&cell);
            let chord = (radius2 - d2).max(R::zero()).sqrt();
            let (l0, h0) = self.span(0, coord[0], chord);
            let ranges = self.axis0_ranges(l0, h0);
            match own {
                None => self.scan_row(row_base, ranges, x, radius2, sorted, &mut f),
                Some(own) => self.scan_row_bounded(
                    row_base, ranges, coord[0], d2, own, x, radius2, sorted, &mut f,
                ),
            }
        }
    }

    /// As [`CellGrid::scan_row`], cell by cell, skipping a cell whose distance from `x` (its
    /// gap `d2` squared on axes 1..D and its own on axis 0, from the cell coordinate `f0`)
    /// is at least `own` plus its reach.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn scan_row_bounded(
        &self,
        row_base: usize,
        ranges: [(isize, isize); 2],
        f0: R,
        d2: R,
        own: R,
        x: &Vector<R, D>,
        radius2: R,
        sorted: &[Vector<R, D>],
        f: &mut impl FnMut(usize, Vector<R, D>, R),
    ) {
        let n0 = self.dims[0] as isize;
        let periodic = self.period[0].is_some();
        for (a, b) in ranges {
            for i in a..=b {
                let cell = row_base + i as usize;
                // The gap on axis 0 to the cell (its nearest image on a periodic axis).
                let gap = |i: isize| {
                    let below = R::of(i as f64) - f0;
                    let above = f0 - R::of((i + 1) as f64);
                    below.max(above).max(R::zero())
                };
                let mut g = gap(i);
                if periodic {
                    g = g.min(gap(i - n0)).min(gap(i + n0));
                }
                let g = g * self.width[0];
                let reach = own + self.cell_reach[cell];
                if d2 + g * g > reach * reach * R::of(1.0 + 1e-9) {
                    continue;
                }
                self.scan_row(row_base, [(i, i), (0, -1)], x, radius2, sorted, f);
            }
        }
    }

    /// The cells l0..=h0 of axis 0 (unwrapped) as at most two index ranges of a row: a
    /// periodic axis wraps (each cell once), an open one clamps.
    #[inline(always)]
    fn axis0_ranges(&self, l0: isize, h0: isize) -> [(isize, isize); 2] {
        let n0 = self.dims[0] as isize;
        let mut ranges = [(0isize, -1isize); 2];
        if self.period[0].is_some() {
            if h0 - l0 + 1 >= n0 {
                ranges[0] = (0, n0 - 1);
            } else if l0 < 0 {
                ranges = [(0, h0), (l0 + n0, n0 - 1)];
            } else if h0 >= n0 {
                ranges = [(l0, n0 - 1), (0, h0 - n0)];
            } else {
                ranges[0] = (l0, h0);
            }
        } else {
            ranges[0] = (l0.max(0), h0.min(n0 - 1));
        }
        ranges
    }

    /// Calls `f` for the points of the row at `row_base` in the cell `ranges` that lie within
    /// sqrt(`radius2`) of `x` (the cells of a range are contiguous in sorted order).
    #[inline(always)]
    fn scan_row(
        &self,
        row_base: usize,
        ranges: [(isize, isize); 2],
        x: &Vector<R, D>,
        radius2: R,
        sorted: &[Vector<R, D>],
        f: &mut impl FnMut(usize, Vector<R, D>, R),
    ) {
        for (a, b) in ranges {
            if b < a {
                continue;
            }
            let start = self.cell_start[row_base + a as usize] as usize;
            let end = self.cell_start[row_base + b as usize + 1] as usize;
            for (k, xk) in sorted[start..end].iter().enumerate() {
                let r = self.separation(x, xk);
                let r2 = r.norm_squared();
                if r2 < radius2 {
                    f(start + k, r, r2);
                }
            }
        }
    }

    /// [`CellGrid::for_each_neighbor`] on cells at least the radius wide: the 3^D cells
    /// around the query's.
    #[inline(always)]
    fn for_each_neighbor_coarse(
        &self,
        x: &Vector<R, D>,
        radius: R,
        sorted: &[Vector<R, D>],
        mut f: impl FnMut(usize, Vector<R, D>, R),
    ) {
        let radius2 = radius * radius;
        let c = self.cell_coords(x);
        let rows = 3usize.pow(D as u32 - 1);
        'rows: for combo in 0..rows {
            // Cell coordinates on axes 1..D for this row; axis 0 is scanned as a range.
            let mut cell = c;
            let mut code = combo;
            for a in 1..D {
                let offset = (code % 3) as isize - 1;
                code /= 3;
                let n = self.dims[a] as isize;
                let mut ca = c[a] as isize + offset;
                if self.period[a].is_some() {
                    if n < 3 && offset != 0 && (n == 1 || offset == 1) {
                        // Fewer than three cells: each distinct cell visited once.
                        continue 'rows;
                    }
                    ca = ca.rem_euclid(n);
                } else if ca < 0 || ca >= n {
                    continue 'rows;
                }
                cell[a] = ca as usize;
            }
            cell[0] = 0;
            let row_base = self.linear(&cell);
            let ranges = self.axis0_ranges(c[0] as isize - 1, c[0] as isize + 1);
            self.scan_row(row_base, ranges, x, radius2, sorted, &mut f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (no dependency needed for tests).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A box of random sides from 3 to 10 with `n` random points in it, drawn from `s`.
    fn random_box<const D: usize>(
        s: &mut u64,
        n: usize,
    ) -> (Vector<f64, D>, Vector<f64, D>, Vec<Vector<f64, D>>) {
        let lo = Vector::<f64, D>::zeros();
        let mut hi = Vector::<f64, D>::zeros();
        for a in 0..D {
            hi[a] = 3.0 + 7.0 * lcg(s);
        }
        let points = (0..n)
            .map(|_| Vector::from_fn(|a, _| hi[a] * lcg(s)))
            .collect();
        (lo, hi, points)
    }

    fn check<const D: usize>(periodic: [bool; D], n: usize, seed: u64) {
        check_cells(periodic, n, seed, 1.0);
    }

    /// As `check`, on cells `cell_factor` times the largest radius wide.
    fn check_cells<const D: usize>(periodic: [bool; D], n: usize, seed: u64, cell_factor: f64) {
        let mut s = seed;
        let (lo, hi, points) = random_box::<D>(&mut s, n);
        let radius = 0.4 + 0.5 * lcg(&mut s);
        let mut grid = CellGrid::with_cells(lo, hi, radius, cell_factor * radius, periodic);
        let mut order = Vec::new();
        grid.sort(&points, &mut order);
        let sorted: Vec<_> = order.iter().map(|&i| points[i as usize]).collect();
        for (i, x) in points.iter().enumerate() {
            let query_radius = radius * lcg(&mut s);
            let mut found: Vec<u32> = Vec::new();
            grid.for_each_neighbor(x, query_radius, &sorted, |k, r, r2| {
                assert!((r.norm_squared() - r2).abs() < 1e-12);
                found.push(order[k]);
            });
            found.sort_unstable();
            let mut brute: Vec<u32> = (0..n as u32)
                .filter(|&j| grid.separation(x, &points[j as usize]).norm() < query_radius)
                .collect();
            brute.sort_unstable();
            assert_eq!(found, brute, "point {i}, periodic {periodic:?}");
        }
    }

    #[test]
    fn matches_brute_force_on_random_points() {
        for seed in 0..5 {
            check::<1>([false], 300, seed);
            check::<1>([true], 300, seed);
            check::<2>([false, false], 500, seed);
            check::<2>([true, false], 500, seed);
            check::<2>([false, true], 500, seed);
            check::<2>([true, true], 500, seed);
        }
    }

    #[test]
    fn cells_narrower_than_the_radius_find_the_same_neighbours() {
        for seed in 20..24 {
            for factor in [0.13, 0.3, 0.5, 0.77] {
                check_cells::<1>([false], 200, seed, factor);
                check_cells::<1>([true], 200, seed, factor);
                check_cells::<2>([false, false], 400, seed, factor);
                check_cells::<2>([true, false], 400, seed, factor);
                check_cells::<2>([false, true], 400, seed, factor);
                check_cells::<2>([true, true], 400, seed, factor);
            }
        }
    }

    /// Random points with reaches varying 8-fold on cells narrower than the radius: the
    /// bounded query finds every point j within `own + reach_j` (brute force), in the order
    /// the unbounded query visits them.
    fn check_reach<const D: usize>(periodic: [bool; D], n: usize, seed: u64) {
        let mut s = seed;
        let (lo, hi, points) = random_box::<D>(&mut s, n);
        let reach: Vec<f64> = (0..n).map(|_| 0.05 + 0.35 * lcg(&mut s).powi(4)).collect();
        let largest = reach.iter().cloned().fold(0.0, f64::max);
        let radius = 2.0 * largest;
        let mut grid = CellGrid::with_cells(lo, hi, radius, 0.1, periodic);
        let mut order = Vec::new();
        grid.sort(&points, &mut order);
        let sorted: Vec<_> = order.iter().map(|&i| points[i as usize]).collect();
        let sorted_reach: Vec<f64> = order.iter().map(|&i| reach[i as usize]).collect();
        grid.bound_cells(&sorted_reach, 1.0);
        let (mut visited, mut candidates) = (0, 0);
        for (i, x) in points.iter().enumerate() {
            let own = reach[i];
            let within =
                |j: u32| grid.separation(x, &points[j as usize]).norm() < own + reach[j as usize];
            let mut all = Vec::new();
            grid.for_each_neighbor(x, own + largest, &sorted, |k, _, _| all.push(order[k]));
            let mut found = Vec::new();
            grid.for_each_in_reach(x, own + largest, Some(own), &sorted, |k, _, _| {
                found.push(order[k])
            });
            let expected: Vec<u32> = all.iter().copied().filter(|&j| within(j)).collect();
            let kept: Vec<u32> = found.iter().copied().filter(|&j| within(j)).collect();
            assert_eq!(kept, expected, "point {i}, periodic {periodic:?}");
            let brute = (0..n as u32).filter(|&j| within(j)).count();
            assert_eq!(kept.len(), brute, "point {i}, periodic {periodic:?}");
            (visited, candidates) = (visited + found.len(), candidates + all.len());
        }
        // The bound skips cells: most points' reach is far below the largest.
        assert!(10 * visited < 9 * candidates, "{visited} of {candidates}");
    }

    #[test]
    fn a_query_bounded_by_the_cells_reach_finds_every_pair_in_order() {
        for seed in 30..34 {
            check_reach::<1>([false], 300, seed);
            check_reach::<1>([true], 300, seed);
            check_reach::<2>([false, false], 600, seed);
            check_reach::<2>([true, false], 600, seed);
            check_reach::<2>([true, true], 600, seed);
        }
    }

    #[test]
    fn queries_from_outside_the_box_or_not_finite_do_not_panic() {
        let points: Vec<Vector<f64, 2>> = (0..50)
            .map(|i| Vector::<f64, 2>::new(0.1 * i as f64, 0.05 * i as f64))
            .collect();
        for (periodic, cell) in [
            ([false, false], 0.2),
            ([true, true], 0.2),
            ([false, false], 0.6),
            ([true, true], 0.6),
        ] {
            let mut grid = CellGrid::with_cells(
                Vector::<f64, 2>::zeros(),
                Vector::<f64, 2>::new(5.0, 2.5),
                0.6,
                cell,
                periodic,
            );
            let mut order = Vec::new();
            grid.sort(&points, &mut order);
            let sorted: Vec<_> = order.iter().map(|&i| points[i as usize]).collect();
            for x in [
                Vector::<f64, 2>::new(-3.0, 1.0),
                Vector::<f64, 2>::new(5.3, 2.7),
                Vector::<f64, 2>::new(f64::NAN, 1.0),
                Vector::<f64, 2>::new(f64::INFINITY, f64::NEG_INFINITY),
            ] {
                let mut found = 0;
                grid.for_each_neighbor(&x, 0.6, &sorted, |_, _, _| found += 1);
                let brute = points
                    .iter()
                    .filter(|p| grid.separation(&x, p).norm() < 0.6)
                    .count();
                assert_eq!(found, brute, "{x:?}, periodic {periodic:?}, cell {cell}");
            }
        }
    }

    #[test]
    fn narrow_periodic_boxes_visit_each_cell_once() {
        // Boxes of one and two cells along a periodic axis.
        for seed in 10..14 {
            let mut s = seed;
            let width = 1.05 + 1.9 * lcg(&mut s);
            let points: Vec<Vector<f64, 2>> = (0..200)
                .map(|_| Vector::<f64, 2>::new(width * lcg(&mut s), 5.0 * lcg(&mut s)))
                .collect();
            let mut grid = CellGrid::new(
                Vector::<f64, 2>::zeros(),
                Vector::<f64, 2>::new(width, 5.0),
                1.0,
                [true, false],
            );
            let mut order = Vec::new();
            grid.sort(&points, &mut order);
            let sorted: Vec<_> = order.iter().map(|&i| points[i as usize]).collect();
            for x in &points {
                let mut found = Vec::new();
                grid.for_each_neighbor(x, 0.5, &sorted, |k, _, _| found.push(order[k]));
                let mut unique = found.clone();
                unique.sort_unstable();
                unique.dedup();
                assert_eq!(found.len(), unique.len(), "a neighbour was visited twice");
                let brute = (0..200)
                    .filter(|&j| grid.separation(x, &points[j]).norm() < 0.5)
                    .count();
                assert_eq!(found.len(), brute);
            }
        }
    }
}
