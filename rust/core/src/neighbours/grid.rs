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
    dims: [usize; D],
    /// Period of each periodic axis; `None` for open (wall-bounded) axes.
    period: [Option<R>; D],
    radius: R,
    /// `cell_start[c]..cell_start[c + 1]` are the sorted positions of the points in cell `c`.
    cell_start: Vec<u32>,
    cell_of: Vec<u32>,
}

impl<R: Real, const D: usize> CellGrid<R, D> {
    /// A grid over the box `[lo, hi]` whose cells are at least `radius` wide. `period[a]` marks
    /// axis `a` as periodic: then `hi - lo` must be the period and cells tile it exactly.
    pub fn new(lo: Vector<R, D>, hi: Vector<R, D>, radius: R, periodic: [bool; D]) -> Self {
        let mut dims = [1usize; D];
        let mut inv_cell = [R::one(); D];
        let mut period = [None; D];
        for a in 0..D {
            let extent = hi[a] - lo[a];
            let n = if periodic[a] {
                (extent / radius).floor().to_f64().max(1.0) as usize
            } else {
                (extent / radius).ceil().to_f64().max(1.0) as usize
            };
            dims[a] = n;
            inv_cell[a] = if periodic[a] {
                R::of(n as f64) / extent
            } else {
                R::one() / radius
            };
            if periodic[a] {
                period[a] = Some(extent);
            }
        }
        Self {
            origin: lo,
            inv_cell,
            dims,
            period,
            radius,
            cell_start: Vec::new(),
            cell_of: Vec::new(),
        }
    }

    /// As [`CellGrid::new`], keeping this grid's allocations.
    pub fn reshape(&mut self, lo: Vector<R, D>, hi: Vector<R, D>, radius: R, periodic: [bool; D]) {
        let cell_start = std::mem::take(&mut self.cell_start);
        let cell_of = std::mem::take(&mut self.cell_of);
        *self = Self::new(lo, hi, radius, periodic);
        (self.cell_start, self.cell_of) = (cell_start, cell_of);
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        heap_bytes(&self.cell_start) + heap_bytes(&self.cell_of)
    }

    /// The search radius the grid was built for [m].
    pub fn radius(&self) -> R {
        self.radius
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
            let f = ((x[a] - self.origin[a]) * self.inv_cell[a]).to_f64();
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
    /// the grid's. Visits neighbours in a fixed order (by cell, then by sorted position), so
    /// sums over them do not depend on threads.
    #[inline(always)]
    pub fn for_each_neighbor(
        &self,
        x: &Vector<R, D>,
        radius: R,
        sorted: &[Vector<R, D>],
        mut f: impl FnMut(usize, Vector<R, D>, R),
    ) {
        debug_assert!(radius <= self.radius * R::of(1.000001));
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
            let n0 = self.dims[0] as isize;
            let (lo, hi) = (c[0] as isize - 1, c[0] as isize + 1);
            let mut ranges = [(0isize, -1isize); 2];
            if self.period[0].is_some() {
                if n0 < 3 {
                    ranges[0] = (0, n0 - 1);
                } else if lo < 0 {
                    ranges = [(0, hi), (n0 - 1, n0 - 1)];
                } else if hi >= n0 {
                    ranges = [(lo, n0 - 1), (0, 0)];
                } else {
                    ranges[0] = (lo, hi);
                }
            } else {
                ranges[0] = (lo.max(0), hi.min(n0 - 1));
            }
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

    fn check<const D: usize>(periodic: [bool; D], n: usize, seed: u64) {
        let mut s = seed;
        let lo = Vector::<f64, D>::zeros();
        let mut hi = Vector::<f64, D>::zeros();
        for a in 0..D {
            hi[a] = 3.0 + 7.0 * lcg(&mut s);
        }
        let points: Vec<Vector<f64, D>> = (0..n)
            .map(|_| Vector::from_fn(|a, _| hi[a] * lcg(&mut s)))
            .collect();
        let radius = 0.4 + 0.5 * lcg(&mut s);
        let mut grid = CellGrid::new(lo, hi, radius, periodic);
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
