//! The sorted cloud: particles and their wall images gathered in neighbour-grid order, the
//! layout every pair loop reads, and how it is built from the state.

use rayon::prelude::*;

use super::CellGrid;
use crate::boundary::{mirrored, Domain, Ghosts, Side};
use crate::equations::viscosity::Viscosity;
use crate::error::{Error, Result};
use crate::kernels::{inverse_mean_h, Kernel, SUPPORT};
use crate::math::{heap_bytes, Real, Vector};
use crate::particles::State;
use crate::terrain::Raster;

/// Particles and their wall images, stored in neighbour-grid order for the pair loops.
#[derive(Clone, Debug, Default)]
pub struct Cloud<R: Real, const D: usize> {
    /// Position [m].
    pub x: Vec<Vector<R, D>>,
    /// Velocity [m/s] at the time the derivatives are evaluated.
    pub v: Vec<Vector<R, D>>,
    /// Water depth A [m].
    pub depth: Vec<R>,
    /// Water volume carried by the particle, the SPH "mass" m [m^(D+1)].
    pub mass: Vec<R>,
    /// Smoothing length h [m].
    pub h: Vec<R>,
    /// Grad-h factor Omega (summation) or first moment M1 (continuity); empty for the Riemann
    /// scheme.
    pub omega: Vec<R>,
    /// Artificial viscosity coefficient alpha (empty without artificial viscosity).
    pub alpha: Vec<R>,
    /// Wave speed c = sqrt(g A) [m/s].
    pub sound: Vec<R>,
    /// Corrected depth gradient (schemes that reconstruct the depth; empty otherwise).
    pub grad: Vec<Vector<R, D>>,
    /// Velocity gradient (schemes that reconstruct the velocity; empty otherwise).
    pub grad_v: Vec<crate::equations::riemann::Matrix<R, D>>,
    /// Bed elevation z_b [m] (empty over a flat bed).
    pub bed: Vec<R>,
    /// Corrected bed gradient (the Riemann scheme over a bed; empty otherwise).
    pub grad_bed: Vec<Vector<R, D>>,
    /// Free-edge weight in [0, 1] (the Riemann scheme over a bed; empty otherwise).
    pub edge: Vec<R>,
    /// The weight of the dry side at a free edge, in [0, 1] (over a bed; empty otherwise).
    pub dry_side: Vec<R>,
    /// Kernel correction B (schemes that correct gradients; empty otherwise).
    pub correction: Vec<crate::equations::riemann::Matrix<R, D>>,
    /// The depth flux of the Riemann scheme's continuity pass [m/s] (empty otherwise).
    pub flux: Vec<R>,
    /// Index of the real particle this entry is (or mirrors).
    pub source: Vec<u32>,
    /// Zero for a real particle; otherwise the ghost's mirror axes (see `boundary::Ghosts`).
    pub flip: Vec<u8>,
}

impl<R: Real, const D: usize> Cloud<R, D> {
    /// Number of entries (particles and ghosts).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the cloud is empty.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The artificial viscosity Pi_ij of entries `k` and `j` (`vr` = v_ij . x_ij, `r2` =
    /// |x_ij|^2) at smoothing length `h`, with the pair's mean wave speed, depth and alpha.
    #[inline(always)]
    pub fn viscosity<V: Viscosity<R>>(
        &self,
        viscosity: V,
        k: usize,
        j: usize,
        vr: R,
        r2: R,
        h: R,
    ) -> R {
        let half = R::of(0.5);
        viscosity.pi(
            vr,
            r2,
            h,
            half * (self.sound[k] + self.sound[j]),
            half * (self.depth[k] + self.depth[j]),
            half * (self.alpha[k] + self.alpha[j]),
        )
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        heap_bytes(&self.x)
            + heap_bytes(&self.v)
            + heap_bytes(&self.depth)
            + heap_bytes(&self.mass)
            + heap_bytes(&self.h)
            + heap_bytes(&self.omega)
            + heap_bytes(&self.alpha)
            + heap_bytes(&self.sound)
            + heap_bytes(&self.grad)
            + heap_bytes(&self.grad_v)
            + heap_bytes(&self.correction)
            + heap_bytes(&self.flux)
            + heap_bytes(&self.bed)
            + heap_bytes(&self.grad_bed)
            + heap_bytes(&self.edge)
            + heap_bytes(&self.dry_side)
            + heap_bytes(&self.source)
            + heap_bytes(&self.flip)
    }

    /// Empties every column, keeping the allocations.
    pub fn clear(&mut self) {
        self.x.clear();
        self.v.clear();
        self.depth.clear();
        self.mass.clear();
        self.h.clear();
        self.omega.clear();
        self.alpha.clear();
        self.sound.clear();
        self.grad.clear();
        self.grad_v.clear();
        self.correction.clear();
        self.flux.clear();
        self.bed.clear();
        self.grad_bed.clear();
        self.edge.clear();
        self.dry_side.clear();
        self.source.clear();
        self.flip.clear();
    }
}

/// The grid's cells follow the smallest support once the largest is this many times it;
/// below, the coarse search's simpler arithmetic per query is the cheaper. On a 2D dam break
/// 1.1, 1.25 and 1.6 timed the same (BENCHMARKS.md).
const FINE_CELLS: f64 = 1.25;

/// How far, in a particle's own supports, [`Sums::each_candidate`] looks at most: where h
/// varies by less than this factor the candidates are all within the grid's radius, as they
/// were before the cap (a bore's rarefaction grows h 1.35x in 1D, 1.8x in the 2D circular
/// dam break), and where it varies more (a thin film's h grows 16x) no particle pays for the
/// largest.
pub const CANDIDATE_REACH: f64 = 2.0;

/// What a pair sum reads: the sorted cloud, its grid and the kernel.
#[derive(Clone, Copy, Debug)]
pub struct Sums<'a, R: Real, const D: usize> {
    /// Particles and images in grid order.
    pub cloud: &'a Cloud<R, D>,
    /// The grid the cloud is sorted on.
    pub grid: &'a CellGrid<R, D>,
    /// The smoothing kernel.
    pub kernel: &'a Kernel<R, D>,
}

impl<'a, R: Real, const D: usize> Sums<'a, R, D> {
    /// The sums over `nb`'s cloud with `kernel`.
    pub fn of(nb: &'a Neighbours<R, D>, kernel: &'a Kernel<R, D>) -> Self {
        Self {
            cloud: &nb.cloud,
            grid: &nb.grid,
            kernel,
        }
    }
}

impl<R: Real, const D: usize> Sums<'_, R, D> {
    /// Calls `f(j, r, r2, g)` for every entry j within entry k's reach, with
    /// `r = x_k - x_j`, `r2 = |r|^2` and `g = W'(|r|) / |r|` at the pair's mean smoothing
    /// length, so that grad_k W_kj = g r. The entry itself comes with r = 0. The fixed-h pair
    /// sums are all written over this.
    ///
    /// The reach covers every pair whose kernel support 2 (h_k + h_j) / 2 contains it, and
    /// may offer some beyond it, where g is exactly zero: a pair sum is then the same on any
    /// grid if every term is proportional to g (a maximum over pairs must skip g = 0). The
    /// reach is (2 h_k + R) / 2 for the grid's radius R >= 2 h_max, not R itself: where h
    /// varies (a thinning flow grows it) the particles of small h do not pay for the largest.
    #[inline(always)]
    pub fn each_pair(&self, k: usize, mut f: impl FnMut(usize, Vector<R, D>, R, R)) {
        let reach = (R::of(0.5) * (R::of(SUPPORT) * self.cloud.h[k] + self.grid.radius()))
            .min(self.grid.radius());
        if self.grid.coarse() {
            // h hardly varies: nearly every candidate is within its pair's support.
            self.visit::<false>(k, reach, |j, r, r2, g, _| f(j, r, r2, g));
        } else {
            // Many candidates lie beyond their pair's support: skipped before the pair's
            // arithmetic (which would add exact zeros), and the cells where no pair's
            // support reaches, h_k + h_j with the cell's largest h_j, are not searched.
            self.visit::<true>(k, reach, |j, r, r2, g, _| f(j, r, r2, g));
        }
    }

    /// As [`Sums::each_pair`], for every entry within the grid's radius R = 2 h_max of entry
    /// `k`, but no farther than [`CANDIDATE_REACH`] times its own support (g is zero beyond
    /// the pair's support): for a quantity that looks as far as the largest support where h
    /// varies, the force pass's blend weight, which was measured with it. Uncapped, it
    /// depended on the largest h in the run, not on the neighbours: a single thin film's
    /// particle of 5x the others' h made every particle's force pass search 5x as far.
    #[inline(always)]
    pub fn each_candidate(&self, k: usize, mut f: impl FnMut(usize, Vector<R, D>, R, R)) {
        self.visit::<false>(k, self.candidate_reach(k), |j, r, r2, g, _| f(j, r, r2, g));
    }

    /// As [`Sums::each_candidate`], with the kernel's value W(|r|) at the pair's mean
    /// smoothing length as a fifth argument, `f(j, r, r2, g, w)`.
    #[inline(always)]
    pub fn each_candidate_valued(&self, k: usize, f: impl FnMut(usize, Vector<R, D>, R, R, R)) {
        self.visit::<false>(k, self.candidate_reach(k), f);
    }

    /// min(R, [`CANDIDATE_REACH`] 2 h_k) for entry `k`.
    #[inline(always)]
    fn candidate_reach(&self, k: usize) -> R {
        (R::of(CANDIDATE_REACH * SUPPORT) * self.cloud.h[k]).min(self.grid.radius())
    }

    /// The entries within `reach` of entry `k` with their kernel gradient and value (which
    /// the callers that do not read it never compute: the closure is inlined and the value
    /// is pure arithmetic); with `CUT`, only those within the pair's support.
    #[inline(always)]
    fn visit<const CUT: bool>(
        &self,
        k: usize,
        reach: R,
        mut f: impl FnMut(usize, Vector<R, D>, R, R, R),
    ) {
        let (cloud, kernel) = (self.cloud, self.kernel);
        let hk = cloud.h[k];
        let inv_hk = R::one() / hk;
        let support2 = R::of(SUPPORT * SUPPORT);
        // With CUT, only the pairs |r| < SUPPORT (h_k + h_j) / 2 count: the cells no such pair
        // can lie in (their largest h, `bound_cells`, is too small) are not searched.
        let own = CUT.then(|| R::of(0.5 * SUPPORT) * hk);
        self.grid
            .for_each_in_reach(&cloud.x[k], reach, own, &cloud.x, |j, r, r2| {
                let inv_h = inverse_mean_h(hk, inv_hk, cloud.h[j]);
                if !CUT || r2 * inv_h * inv_h < support2 {
                    let dist = r2.sqrt();
                    f(
                        j,
                        r,
                        r2,
                        kernel.gradient_inv(dist, inv_h),
                        kernel.w_inv(dist, inv_h),
                    )
                }
            });
    }
}

/// Which of the optional per-particle columns a scheme's cloud holds (each absent: no
/// memory, no gather).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Columns {
    /// The artificial viscosity's alpha, gathered from the state.
    pub alpha: bool,
    /// The grad-h factor or moment, set to 1 by the build (the scheme writes its own).
    pub omega: bool,
}

/// Everything a pair loop reads besides the kernel: the cell grid, the wall images, the
/// sorted cloud and each particle's slot in it. Rebuilt at every evaluation; the allocations
/// are kept from one step to the next.
#[derive(Debug)]
pub struct Neighbours<R: Real, const D: usize> {
    /// The cell grid the cloud is sorted on.
    pub grid: CellGrid<R, D>,
    /// Particles and images in grid order.
    pub cloud: Cloud<R, D>,
    /// Wall images of the particles near walls.
    pub ghosts: Ghosts<R, D>,
    /// Entry k of the cloud is point order[k]: a particle, or image order[k] - N.
    pub order: Vec<u32>,
    /// Particle i's entry in the cloud.
    pub slot: Vec<u32>,
}

impl<R: Real, const D: usize> Neighbours<R, D> {
    /// Empty, for `n` particles in `domain`.
    pub fn new(domain: &Domain<R, D>, n: usize) -> Self {
        Self {
            grid: CellGrid::new(domain.lo, domain.hi, R::one(), domain.periodic()),
            cloud: Cloud::default(),
            ghosts: Ghosts::default(),
            order: Vec::new(),
            slot: vec![0; n],
        }
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.grid.memory_bytes()
            + self.cloud.memory_bytes()
            + self.ghosts.memory_bytes()
            + heap_bytes(&self.order)
            + heap_bytes(&self.slot)
    }

    /// Makes the wall images and stores particles and images in grid order, for a search
    /// `radius` [m], with velocities `v` (the state's, or a predicted one) and the optional
    /// `columns`; over a `bed` (with the state's bed column sampled) the wall images stand
    /// on it as [`Ghosts::stand_on`] says. `step` and `time` name the step in the error a
    /// collapsed smoothing length gives.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        &mut self,
        domain: &Domain<R, D>,
        st: &State<R, D>,
        v: &[Vector<R, D>],
        columns: Columns,
        bed: Option<&Raster<R, D>>,
        radius: R,
        (step, time, running): (u64, f64, bool),
    ) -> Result<()> {
        let n = st.x.len();
        let extent = domain.extent();
        let mut lo = domain.lo;
        let mut hi = domain.hi;
        // Along an open axis the grid spans the particles, not the box: water that fills a
        // small part of a large box (a reservoir above a dry floodplain) would otherwise ask
        // for cells by the box's area and be taken for a collapsed arrangement below. Points
        // beyond the grid (wall images) fall into its edge cells.
        let (first, last) = bounds(&st.x);
        for a in 0..D {
            if domain.sides[a][0] == Side::Periodic {
                if extent[a] < R::of(2.0) * radius && running {
                    // Long enough at the start: the smoothing length grew with the particles'
                    // volumes (a stretched flow), which is the run's doing, not the scene's.
                    return Err(smoothing_length_diverged(
                        st,
                        (step, time),
                        format!(
                            "the flow stretched the particles apart, their smoothing length grew \
                             with their volume, and the kernel support ({} m) is now more than \
                             half the periodic axis {a} ({} m long); make that axis longer than \
                             {} m, split the stretched particles (`split_spacing=1.5`, Riemann \
                             formulation), or avoid draining the water there",
                            radius,
                            extent[a],
                            R::of(2.0) * radius
                        ),
                    ));
                }
                if extent[a] < R::of(2.0) * radius {
                    return Err(Error::invalid(
                        "lo, hi",
                        format!(
                            "periodic axis {a} is {} m long, shorter than two kernel supports \
                             ({} m); lengthen it or reduce dx",
                            extent[a],
                            R::of(2.0) * radius
                        ),
                    ));
                }
            } else {
                if first[a] <= last[a] {
                    (lo[a], hi[a]) = (lo[a].max(first[a]), hi[a].min(last[a]));
                }
                lo[a] -= radius;
                hi[a] += radius;
            }
        }
        // A collapsed smoothing length would ask for more cells than memory holds (an abort,
        // not an error); a sane grid has a few particles per cell.
        // Where h varies, cells follow the smallest support (each particle then searches
        // only its own reach; never below a tenth of the largest, which would only add empty
        // cells); where it hardly does, cells of the full radius cost less arithmetic per
        // query than they save in candidates.
        let small = R::of(SUPPORT) * st.h_min();
        let cell = if small * R::of(FINE_CELLS) < radius {
            small.max(R::of(0.1) * radius)
        } else {
            radius
        };
        let cells: f64 = (0..D)
            .map(|a| ((hi[a] - lo[a]) / cell).to_f64().max(1.0))
            .product();
        if cells.is_nan() || cells > 64.0 * n as f64 + 1024.0 {
            // The radius follows the smallest support that still covers every particle's; the
            // particle to name is the one whose h set it.
            return Err(smoothing_length_diverged(
                st,
                (step, time),
                "the particle arrangement collapsed or spread without bound; reduce `cfl` or \
                 refine `dx`"
                    .into(),
            ));
        }
        self.grid.reshape(lo, hi, radius, cell, domain.periodic());
        self.ghosts.build(domain, &st.x, radius);
        if let Some(bed) = bed.filter(|_| !st.bed.is_empty()) {
            self.ghosts.stand_on(bed, &st.x, &st.bed, &st.depth);
        }
        self.grid
            .sort_chained(&st.x, &self.ghosts.x, &mut self.order);
        // Gather every column in grid order, in parallel: entry k is point order[k], a real
        // particle or the ghost of one.
        let (order, ghosts) = (&self.order, &self.ghosts);
        let source_of = |p: u32| -> (usize, u8) {
            let p = p as usize;
            if p < n {
                (p, 0)
            } else {
                (ghosts.source[p - n] as usize, ghosts.flip[p - n])
            }
        };
        let c = &mut self.cloud;
        let len = order.len();
        c.x.resize(len, Vector::zeros());
        c.v.resize(len, Vector::zeros());
        for column in [&mut c.depth, &mut c.mass, &mut c.h] {
            column.resize(len, R::zero());
        }
        c.source.resize(len, 0);
        c.flip.resize(len, 0);
        // One pass writes every column of an entry (separate passes re-read the order and
        // the ghost tables once per column).
        c.x.par_iter_mut()
            .zip(c.v.par_iter_mut())
            .zip(c.depth.par_iter_mut().zip(c.mass.par_iter_mut()))
            .zip(c.h.par_iter_mut())
            .zip(c.source.par_iter_mut().zip(c.flip.par_iter_mut()))
            .zip(order.par_iter())
            .for_each(|(((((x, vk), (depth, mass)), h), (source, flip)), &p)| {
                let (i, f) = source_of(p);
                *x = if (p as usize) < n {
                    st.x[i]
                } else {
                    ghosts.x[p as usize - n]
                };
                *vk = mirrored(&v[i], f);
                (*depth, *mass) = standing(ghosts.lift_of(p, n), st.depth[i], st.mass[i]);
                *h = st.h[i];
                (*source, *flip) = (i as u32, f);
            });
        c.alpha.clear();
        if columns.alpha {
            c.alpha
                .par_extend(c.source.par_iter().map(|&i| st.alpha[i as usize]));
        }
        // The bed under each entry: a wall image stands on the bed continued through its
        // wall (boundary::Ghosts::stand_on).
        c.bed.clear();
        if !st.bed.is_empty() {
            c.bed.par_extend(
                c.source
                    .par_iter()
                    .zip(order.par_iter())
                    .map(|(&i, &p)| st.bed[i as usize] + ghosts.lift_of(p, n)),
            );
        }
        c.omega.clear();
        if columns.omega {
            c.omega.resize(order.len(), R::one());
        }
        c.sound.resize(order.len(), R::zero());
        self.grid.bound_cells(&c.h, R::of(0.5 * SUPPORT));
        // Particle splitting (crate::refinement) adds particles between builds.
        self.slot.resize(n, 0);
        for (k, &p) in order.iter().enumerate() {
            if (p as usize) < n {
                self.slot[p as usize] = k as u32;
            }
        }
        Ok(())
    }

    /// Each wall image's entry of the cloud column `column` (one per entry, or none): its
    /// particle's, through `mirror` (the image's mirror axes as the second argument).
    pub fn mirror_into_images<T: Copy>(&self, column: &mut [T], mirror: impl Fn(&T, u8) -> T) {
        let c = &self.cloud;
        if column.is_empty() {
            return;
        }
        for k in 0..c.len() {
            if c.flip[k] != 0 {
                column[k] = mirror(&column[self.slot[c.source[k] as usize] as usize], c.flip[k]);
            }
        }
    }

    /// Particle `i`'s velocity gradient as the last evaluation left it in the cloud (the
    /// Riemann scheme's fourth-order one, or the reconstructed viscosity's); zero where it
    /// has none (no evaluation since the cloud was built, or a particle added since).
    pub fn velocity_gradient(&self, i: usize) -> crate::equations::riemann::Matrix<R, D> {
        self.slot
            .get(i)
            .and_then(|&k| self.cloud.grad_v.get(k as usize))
            .copied()
            .unwrap_or(crate::equations::riemann::Matrix::zeros())
    }

    /// Copies the particles' `depth` and, when given, their `h` and grad-h factor `omega`
    /// (particle order) to their entries in the cloud, images included.
    pub fn refresh(&mut self, depth: &[R], h_omega: Option<(&[R], &[R])>) {
        let c = &mut self.cloud;
        match h_omega {
            Some((h, omega)) => c
                .depth
                .par_iter_mut()
                .zip(c.h.par_iter_mut())
                .zip(c.omega.par_iter_mut())
                .zip(c.source.par_iter())
                .for_each(|(((d, hk), om), &i)| {
                    let i = i as usize;
                    (*d, *hk, *om) = (depth[i], h[i], omega[i]);
                }),
            None => c
                .depth
                .par_iter_mut()
                .zip(c.source.par_iter())
                .for_each(|(d, &i)| *d = depth[i as usize]),
        }
        if h_omega.is_some() {
            self.bound_cells();
        }
    }

    /// Bounds each grid cell by the largest half support, SUPPORT h / 2, of its entries, so
    /// that the pair sums search only the cells their pairs' supports reach
    /// ([`Sums::each_pair`]).
    fn bound_cells(&mut self) {
        self.grid.bound_cells(&self.cloud.h, R::of(0.5 * SUPPORT));
    }
}

/// Within a step a particle's depth may fall below its image's lift (the bed the image
/// stands on rises above the surface); until the next build drops the image, it keeps this
/// share of its particle's depth (and its area), so that no entry has a depth of zero.
const IMAGE_FLOOR: f64 = 1e-3;

/// The depth and volume of a cloud entry whose particle has `depth` and `mass` and whose bed
/// stands `lift` above the particle's: the particle's own for a real entry (or an image over
/// a flat bed, lift 0), else the depth under the mirrored surface, with the particle's area
/// m / A ([`Ghosts::stand_on`]).
#[inline(always)]
pub fn standing<R: Real>(lift: R, depth: R, mass: R) -> (R, R) {
    if lift == R::zero() {
        return (depth, mass);
    }
    let image = (depth - lift).max(depth * R::of(IMAGE_FLOOR));
    (image, mass * (image / depth))
}

/// The lowest and the highest coordinate of `x` along each axis (+inf and -inf for no
/// points, for which the grid keeps the box).
fn bounds<R: Real, const D: usize>(x: &[Vector<R, D>]) -> (Vector<R, D>, Vector<R, D>) {
    let far = Vector::<R, D>::from_element(R::of(f64::INFINITY));
    x.par_iter()
        .fold_with((far, -far), |(lo, hi): (Vector<R, D>, Vector<R, D>), p| {
            (lo.inf(p), hi.sup(p))
        })
        .reduce(|| (far, -far), |(lo, hi), (l, h)| (lo.inf(&l), hi.sup(&h)))
}

/// A divergence of the smoothing length, named at the particle with the largest one (the
/// one that sets the search radius), with `advice`.
fn smoothing_length_diverged<R: Real, const D: usize>(
    st: &State<R, D>,
    (step, time): (u64, f64),
    advice: String,
) -> Error {
    let particle = (0..st.h.len())
        .max_by(|&a, &b| {
            st.h[a]
                .partial_cmp(&st.h[b])
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(0);
    Error::Diverged {
        step,
        time,
        particle,
        quantity: "smoothing length",
        value: st.h[particle].to_f64(),
        advice,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::KernelKind;

    /// Particles on a jittered 2D lattice whose smoothing lengths vary by 2.5x across the box
    /// (so the grid takes cells of the smallest support): every entry's pair sums over
    /// `each_pair` equal the brute-force sums over all entries within the pairs' supports.
    #[test]
    fn pair_sums_match_brute_force_where_h_varies() {
        let (n, dx) = (24usize, 0.1);
        let mut st = State::<f64, 2>::default();
        let mut seed = 7u64;
        let mut jitter = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.3 * dx
        };
        for j in 0..n {
            for i in 0..n {
                let x = Vector::<f64, 2>::new(
                    (i as f64 + 0.5) * dx + jitter(),
                    (j as f64 + 0.5) * dx + jitter(),
                );
                st.x.push(x);
                st.v.push(Vector::<f64, 2>::new(x[1], -x[0]));
                st.depth.push(1.0 + x[0]);
                st.mass.push((1.0 + x[0]) * dx * dx);
                st.h.push(1.3 * dx * (1.0 + 1.5 * x[0] / (n as f64 * dx)));
                st.alpha.push(0.0);
            }
        }
        let len = n as f64 * dx;
        let domain = Domain {
            lo: Vector::<f64, 2>::zeros(),
            hi: Vector::<f64, 2>::from_element(len),
            sides: [[Side::Wall; 2]; 2],
        };
        let radius = SUPPORT * st.h_max();
        let mut nb = Neighbours::new(&domain, st.len());
        let columns = Columns {
            alpha: true,
            omega: true,
        };
        nb.build(
            &domain,
            &st,
            &st.v.clone(),
            columns,
            None,
            radius,
            (0, 0.0, false),
        )
        .unwrap();
        assert!(!nb.grid.coarse(), "the test wants the fine cells");
        let kernel = Kernel::<f64, 2>::new(KernelKind::WendlandC2);
        let sums = Sums::of(&nb, &kernel);
        let cloud = &nb.cloud;
        for k in (0..cloud.x.len()).step_by(7) {
            let (mut count, mut moment) = (0usize, Vector::<f64, 2>::zeros());
            sums.each_pair(k, |j, r, _, g| {
                if g != 0.0 {
                    count += 1;
                }
                moment += r * (g * cloud.mass[j]);
            });
            let (mut brute_count, mut brute) = (0usize, Vector::<f64, 2>::zeros());
            for j in 0..cloud.x.len() {
                let r = cloud.x[k] - cloud.x[j];
                let hbar = 0.5 * (cloud.h[k] + cloud.h[j]);
                let g = kernel.gradient_inv(r.norm(), 1.0 / hbar);
                if g != 0.0 {
                    brute_count += 1;
                }
                brute += r * (g * cloud.mass[j]);
            }
            assert_eq!(count, brute_count, "entry {k}");
            assert!(
                (moment - brute).norm() <= 1e-12 * brute.norm().max(1.0),
                "entry {k}"
            );
        }
    }
}
