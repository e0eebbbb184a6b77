//! Riemann-solver terms for the evolved-depth scheme (Vila 1999; Zhang, Hu & Adams 2017),
//! with the shallow-water equations read as the isentropic gas equations with gamma = 2: the
//! depth A for the density, P = g A^2 / 2 for the pressure, c = sqrt(g A), Z = A c.
//!
//! Between particles i and j a 1D Riemann problem is posed along n = (x_j - x_i)/r with left
//! state i and right state j. Its linearised (acoustic) solution is, for impedances Z_L, Z_R,
//!
//! ```text
//! U* = (Z_L u_L + Z_R u_R + P_L - P_R) / (Z_L + Z_R)
//! P* = (Z_R P_L + Z_L P_R + Z_L Z_R beta (u_L - u_R)) / (Z_L + Z_R)
//! ```
//!
//! The P-jump of U* smooths the depth (a numerical flux), the u-jump of P* damps compression
//! (a bore). Left alone, both are first-order dissipation of size c h, which would damp every
//! wave. Here both are weighted by one shock sensor per pair,
//! s = min(3 (|A_R - A_L| / A-bar + max(u_L - u_R, 0) / c-bar), 1)
//! (Zhang et al.'s limiter on the compression, with the depth jump added): the depth jump is taken between MUSCL states at the pair's midpoint
//! (each side's corrected gradient, limited by minmod against the pair's own difference),
//! which is third order in smooth flow and the jump itself at a front, so the dissipation is
//! quadratic in smooth flow and full at a bore.
//!
//! Gradients use the kernel correction of Bonet & Lok (1999): B_i = M_i^{-1} (a
//! pseudo-inverse where the neighbours do not span the space, [`correction`]) with
//! M_i = sum_j V_j grad W_ij (x) (x_j - x_i), so that sum_j V_j (f_j - f_i) B_i grad W_ij is
//! exact for a linear f on any arrangement (first-order consistency). Its error is the
//! kernel's smoothing, O((k h)^2): a 2D wave at k dx = 0.2 runs 1 % slow at h = 1.3 dx, which
//! is 10-15 % of a radial pulse's peak after 8 m (docs/scheme.md). The pair terms therefore
//! take each pair's difference less a third of the two gradients' difference along the pair,
//!
//! ```text
//! f_j - f_i - (grad f_j - grad f_i) . (x_j - x_i) / 3,
//! ```
//!
//! which cancels the third-order Taylor terms (the odd part of f_j - f_i is
//! grad f . x + D3f[x,x,x]/6, that of (grad f_j - grad f_i) . x is D3f[x,x,x]/2): the wave
//! speed error falls to 0.01 % at k dx = 0.2. In the pressure sum the same correction is the
//! symmetric (grad P_j - grad P_i) . (x_i - x_j) / 3, so the pairs stay antisymmetric. Where
//! the sensor sees a front, the correction is weighted out by (1 - s).
//!
//! A collocated central scheme does not see its grid-scale mode: a velocity alternating from
//! particle to particle has no corrected gradient and exerts no pressure, and the geometric
//! part of the symmetric pressure sum, (P - P0) sum_j V_j B-bar_ij grad W_ij, drives it
//! wherever the gauge pressure P - P0 is not zero (a square lattice at rest 1 cm above H0
//! grew its velocities 1e5-fold in 10 s; a planar 2D dam break turned two-dimensional in
//! 3 s; docs/scheme.md, finding 8). The Riemann dissipation therefore also acts, with
//! weight (1 - s), on the jump between the pair's *reconstructed* midpoint velocities,
//!
//! ```text
//! v_L - v_R = (v_i + grad v_i . (x_j - x_i) / 2) - (v_j - grad v_j . (x_j - x_i) / 2),
//! ```
//!
//! unlimited, with the fourth-order velocity gradient of the continuity pass: third order in
//! smooth flow (zero for a linear field on any arrangement; with the plain corrected gradient
//! the kernel's O((kh)^2) error showed through, 2.4 % on the 2D Gaussian against 2.05 %), the
//! whole difference for the grid-scale mode, which the gradients do not see. Its normal part
//! enters P* (weight [`NORMAL_DAMPING`], gated by the sensor, [`NORMAL_GATE`]); its
//! tangential part, which a 1D Riemann problem along the pair does not carry but which the
//! grid-scale mode of a stretched lattice lives in, is a shear stress of the same impedance
//! (weight [`SHEAR_DAMPING`]). Both are pairwise antisymmetric and only remove energy.
//!
//! That damping slows the lattice's modes but cannot stop them: the conservative sum's
//! geometric part is a static stiffness on the positions, and under a positive gauge
//! pressure the square lattice buckles (rows sliding against each other; the linearised
//! scheme has a real eigenvalue, 6.9 /s for a lake 0.727 m deep over H0 = 0.5 m at
//! dx = 0.05). The default therefore blends the conservative form with the consistent one
//! by each particle's sensor ([`PressureForm::Blended`], see [`force`]): conservative at a
//! bore, consistent, with nothing that acts on the positions alone, in smooth flow
//! (docs/scheme.md, finding 9).
//!
//! The consistent sum alone is not stable on a disordered arrangement: it is not the
//! negative adjoint of the continuity's corrected divergence (the conservative sum nearly
//! is), so the two exchange energy with the arrangement. A 2D lake at rest on a lattice
//! jittered by 0.2 dx grew from 1e-9 to 3e-2 m/s in 5 s, and one on the particles a bore
//! through refilling layers had left in its domain from 1e-10 to 9e-3 m/s in 8 s
//! (docs/scheme.md, finding 12). The conservative sum differs from the consistent one by
//! the geometric coupling 2 (P_i - P0) sum_j V_j B-bar_ij grad W_ij; taken about the
//! particle's local mean pressure instead of the background's ([`adjoint_coupling`]) it
//! keeps that coupling for the arrangement's disturbances and has no static part. In 2D
//! every random jitter then decays; in 1D, and on a structured 2D jitter, the growth is
//! slower but not gone (finding 12), which particle shifting takes away by relaxing the
//! arrangement itself ([`crate::equations::shifting`], finding 13).

use nalgebra::SMatrix;

use crate::equations::bed;
use crate::equations::pressure::PressureForm;
use crate::equations::viscosity::minmod;
use crate::math::{Real, Vector};
use crate::neighbours::{Cloud, Sums};

/// A D x D matrix.
pub type Matrix<R, const D: usize> = SMatrix<R, D, D>;

/// Zhang, Hu & Adams (2017)'s limiter coefficient, here the sensor's gain.
const SENSOR_GAIN: f64 = 3.0;

/// Weight of the reconstructed normal velocity jump in P*, where the gate lets it act.
/// Measured (docs/scheme.md, findings 8 and 9): with the blended pressure form the damping
/// is no longer what keeps a lake at rest, only what keeps a bore's profile clean (Stoker
/// 0.161 % without, 0.114 % with it at dx = 0.01).
pub const NORMAL_DAMPING: f64 = 1.0;

/// The normal damping acts with weight min(1, G s): where the sensor sees a front or its
/// wake, not on a smooth wave (ungated, weight 1 doubled the 2D Gaussian's error).
pub const NORMAL_GATE: f64 = 10.0;

/// Weight of the reconstructed tangential velocity jump (the shear stress) in smooth flow,
/// ungated: it keeps a planar 2D dam break planar to round-off (gated, max |v_y| grew
/// 1e-15 -> 5e-8 m/s in 6 s).
pub const SHEAR_DAMPING: f64 = 0.3;

/// What the first pass finds at a particle: its kernel correction, corrected depth gradient
/// and corrected velocity divergence (split by axis for split layers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gradients<R: Real, const D: usize> {
    /// B_i.
    pub correction: Matrix<R, D>,
    /// grad A [-].
    pub grad_depth: Vector<R, D>,
    /// The velocity gradient d(v_a)/d(x_b) [1/s].
    pub grad_v: Matrix<R, D>,
    /// grad z_b [-] (zero over a flat bed).
    pub grad_bed: Vector<R, D>,
    /// How much of the kernel's support is dry, in [0, 1] (see [`edge_weight`]; zero when
    /// the scene has no bed, and so no free edge).
    pub edge: R,
    /// Whether the neighbours do not span the space (see [`correction`]): too few within the
    /// kernel's support, or all along one line.
    pub isolated: bool,
}

/// [`Gradients`] of the cloud entry `k`.
pub fn gradients<R: Real, const D: usize>(k: usize, sums: Sums<'_, R, D>) -> Gradients<R, D> {
    let cloud = sums.cloud;
    let (vi, ai) = (cloud.v[k], cloud.depth[k]);
    let mut moment = Matrix::<R, D>::zeros();
    let mut dv = Matrix::<R, D>::zeros();
    let mut da = Vector::<R, D>::zeros();
    let mut db = Vector::<R, D>::zeros();
    let mut completeness = Vector::<R, D>::zeros();
    let bed = !cloud.bed.is_empty();
    sums.each_pair(k, |j, r, _, g| {
        // r = x_i - x_j; grad_i W_ij = g r; the particle itself adds nothing.
        let area_grad = r * (cloud.mass[j] / cloud.depth[j] * g);
        // sum_j V_j grad W_ij (x) (x_j - x_i).
        moment -= area_grad * r.transpose();
        dv += (cloud.v[j] - vi) * area_grad.transpose();
        da += area_grad * (cloud.depth[j] - ai);
        if bed {
            db += area_grad * (cloud.bed[j] - cloud.bed[k]);
            completeness += area_grad;
        }
    });
    let (correction, spans) = self::correction(&moment);
    let isolated = !spans;
    // grad f = B^T sum_j V_j (f_j - f_i) grad W_ij; grad v = dv B.
    let grad_depth = correction.transpose() * da;
    let grad_v = dv * correction;
    Gradients {
        correction,
        grad_depth,
        grad_v,
        grad_bed: correction.transpose() * db,
        edge: if bed {
            edge_weight(completeness.norm() * cloud.h[k])
        } else {
            R::zero()
        },
        isolated,
    }
}

/// Below this |sum_j V_j grad W_ij| h a particle's kernel support is full (the sum vanishes
/// for a full support; the disorder of a run leaves a few hundredths).
const EDGE_LOW: f64 = 0.1;

/// From this |sum_j V_j grad W_ij| h a particle is at a free edge, a shoreline (a straight
/// edge gives W(0) h, 0.62 for the Wendland C2 kernel in 1D).
const EDGE_HIGH: f64 = 0.3;

/// The blend of the force's two pressure sums ([`force`]) takes the conservative one by a
/// particle's largest pair sensor less this floor (rescaled to reach 1 at 1): none in smooth
/// flow. With the sensor itself as the weight, the weight was linear in the compression that
/// round-off motion makes, and it multiplied the conservative sum's geometric error on a
/// disordered arrangement, of the order of the whole pressure over a bed (no background
/// pressure there): the error fed back on the motion, and a lake at rest over a bump, jittered
/// by 0.1 dx, grew from round-off to 7e-3 m/s in 1000 steps (2e-15 with the floor), and so
/// did the shoreline ring of a 2D island. Stoker at dx 0.01 moved from 0.1142 % to 0.1148 %
/// of h_left (order 0.86 from dx 0.02, both), the 2D Gaussian not at all (docs/scheme.md,
/// finding 10).
const BLEND_FLOOR: f64 = 0.02;

/// Above this smallest eigenvalue of a particle's moment matrix M_i = -sum_j V_j grad W_ij
/// (x) x_ij its support is full, however disordered: 1 on a lattice, 0.93 / 0.88 / 0.78
/// (lowest of 900) on a lattice jittered by up to 0.05 / 0.1 / 0.2 dx in 2D, where the
/// incompleteness reaches 0.10 / 0.21 / 0.42 and, alone, calls interior particles edges.
const FULL_MOMENT: f64 = 0.8;

/// Below this smallest eigenvalue of M_i a particle's support is cut by an edge: 0.49 at a
/// straight edge (0.56 at most with a 0.2 dx jitter), 0.59 at the inside corner of a
/// staircase shoreline, less at a tip or an outside corner.
const EDGE_MOMENT: f64 = 0.65;

/// A particle's edge weight from its kernel's incompleteness m = |sum_j V_j grad W_ij| h:
/// 0 below [`EDGE_LOW`], 1 from [`EDGE_HIGH`], linear between.
///
/// At a free edge (a shoreline, a front running onto a dry bed) the central scheme has no
/// boundary condition to close it: its one-sided sums leave a boundary term in the energy
/// balance (g A eta v at the edge particle, which the continuum's A = 0 at the shoreline
/// removes), and a lake at rest around an island grew its round-off at 0.6-10 /s. There the
/// Riemann solver's dissipation acts in full ([`force`], [`continuity`]), as a Godunov
/// scheme's does everywhere; it acts on the jumps of the reconstructed surface and of the
/// velocity, so a lake at rest, which has none, stays exactly at rest.
#[inline]
fn edge_weight<R: Real>(incompleteness: R) -> R {
    ramp(incompleteness, EDGE_LOW, EDGE_HIGH)
}

/// 0 below `low`, 1 from `high`, linear between.
#[inline]
fn ramp<R: Real>(x: R, low: f64, high: f64) -> R {
    ((x - R::of(low)) / R::of(high - low))
        .max(R::zero())
        .min(R::one())
}

/// The smallest eigenvalue of the symmetric part of a 1 x 1 or 2 x 2 matrix.
#[inline]
fn smallest_eigenvalue<R: Real, const D: usize>(m: &Matrix<R, D>) -> R {
    debug_assert!(D == 1 || D == 2, "the engine runs in 1D and 2D");
    if D == 1 {
        return m[(0, 0)];
    }
    let half = R::of(0.5);
    let (a, d, b) = (m[(0, 0)], m[(1, 1)], half * (m[(0, 1)] + m[(1, 0)]));
    let deviation = half * (a - d);
    half * (a + d) - (deviation * deviation + b * b).sqrt()
}

/// Below this smallest eigenvalue of a particle's moment matrix M_i (1 for a full support on
/// a lattice, 0.49 at a straight edge) its neighbours do not span that direction: a
/// gradient taken along it would be a difference over a spread of positions that is not
/// there, amplified by 1 / lambda.
pub const SPAN_CUT: f64 = 0.01;

/// The kernel correction B_i from the moment matrix `moment` = M_i, and whether the
/// neighbours span the space: M_i^{-1} where they do; where they do not, its inverse on the
/// directions they span and zero on the others (a pseudo-inverse), so that the corrected
/// gradients are exact for a linear field along what the neighbours see and say nothing
/// across it. That is a lone particle (B = 0) or, in 2D, a row of particles that a wave left
/// on a dry beach, all along one line: there M_i^{-1} was 1e20 across the row, and so were
/// the forces (a 2D runup flume diverged at 18.9 s; docs/coast.md, item 8). In 1D a
/// particle pressed against a neighbour 2 mm away, with the others far, had a moment below
/// 0.01 and its amplified gradients drove it on (a beach basin at dx 0.005 diverged at
/// 40.8 s, and runs its 120 s with the cut).
pub fn correction<R: Real, const D: usize>(moment: &Matrix<R, D>) -> (Matrix<R, D>, bool) {
    if smallest_eigenvalue(moment) > R::of(SPAN_CUT) {
        if let Some(inverse) = moment.try_inverse() {
            return (inverse, true);
        }
    }
    let mut b = Matrix::<R, D>::zeros();
    if let Some((lambda, q)) = leading_direction(moment).filter(|(l, _)| *l > R::of(SPAN_CUT)) {
        b = q * q.transpose() / lambda;
    }
    (b, false)
}

/// The part of the space a kernel correction `b` (from [`correction`]) does not span, as the
/// projector I - P onto it; zero where the neighbours span the space.
pub fn unspanned<R: Real, const D: usize>(b: &Matrix<R, D>) -> Matrix<R, D> {
    let trace = b.trace();
    // A full correction's eigenvalues are 1 / lambda_i with lambda_i > SPAN_CUT, so its
    // smallest is at least SPAN_CUT / (1 + SPAN_CUT) of its trace; one of rank one has a
    // smallest eigenvalue of round-off.
    if trace > R::zero() && smallest_eigenvalue(b) > R::of(1e-9) * trace {
        return Matrix::zeros();
    }
    if trace > R::zero() {
        Matrix::identity() - b / trace
    } else {
        Matrix::identity()
    }
}

/// The largest eigenvalue of the symmetric part of a 1 x 1 or 2 x 2 matrix and its unit
/// eigenvector (none for a zero matrix).
fn leading_direction<R: Real, const D: usize>(m: &Matrix<R, D>) -> Option<(R, Vector<R, D>)> {
    let mut q = Vector::<R, D>::zeros();
    if D == 1 {
        q[0] = R::one();
        return (m[(0, 0)] > R::zero()).then_some((m[(0, 0)], q));
    }
    let half = R::of(0.5);
    let (a, d, b) = (m[(0, 0)], m[(1, 1)], half * (m[(0, 1)] + m[(1, 0)]));
    let deviation = half * (a - d);
    let lambda = half * (a + d) + (deviation * deviation + b * b).sqrt();
    // The better conditioned of the two forms of the eigenvector.
    (q[0], q[1]) = if a >= d {
        (lambda - d, b)
    } else {
        (b, lambda - a)
    };
    let norm = q.norm();
    (norm > R::zero()).then(|| (lambda, q / norm))
}

/// The weight of the Riemann solver's dissipation of a pair over a bed: the shock sensor
/// `s`, or more where a particle is at a free edge ([`edge_weight`]) or where the bed jumps
/// between the two by a sizeable part of the water depth, 3 |z_j - z_i| / A-bar (`sum` =
/// A_L + A_R), the sensor's gain on a depth jump.
///
/// Where the bed is not resolved (a step, the steep ground at a shoreline) the central
/// scheme is not neutral: over a 0.25 m step in 0.5 m of water (2D, dx = 0.2 m) a lake at
/// rest grew its round-off at 0.8 /s, 3e-3 m/s after 1e4 steps. The dissipation acts only on
/// the jumps of the reconstructed surface and velocity, so a lake at rest stays at rest; the
/// pressure blend keeps the sensor's own weight, so the balance with the bed stays exact.
#[inline(always)]
fn dissipation_weight<R: Real, const D: usize>(
    cloud: &Cloud<R, D>,
    k: usize,
    j: usize,
    s: R,
    sum: R,
) -> R {
    let rough = if sum > R::zero() {
        (R::of(2.0 * SENSOR_GAIN) * (cloud.bed[j] - cloud.bed[k]).abs() / sum).min(R::one())
    } else {
        R::one()
    };
    s.max(cloud.edge[k]).max(cloud.edge[j]).max(rough)
}

/// The pair's MUSCL states at the midpoint: each side's depth extrapolated half-way along
/// x_j - x_i = -r with its corrected gradient, limited by minmod against the pair's own jump.
#[inline(always)]
fn midpoint_states<R: Real, const D: usize>(
    ai: R,
    aj: R,
    gi: &Vector<R, D>,
    gj: &Vector<R, D>,
    r: &Vector<R, D>,
) -> (R, R) {
    let half = R::of(0.5);
    let jump = aj - ai;
    (
        ai + half * minmod(-gi.dot(r), jump),
        aj - half * minmod(-gj.dot(r), jump),
    )
}

/// The pair's reconstructed states at its midpoint: the depths (A_L, A_R), never negative,
/// and the jump of the free surface eta = A + z_b between them, eta_L - eta_R.
///
/// Over a flat bed the states are [`midpoint_states`]'s. Over a bed the surface is what is
/// reconstructed (with the surface gradients grad A + grad z_b), and each side's depth is its
/// own depth plus its surface's rise to the midpoint, so that on a lake at rest, where eta is
/// the same everywhere, the jump is zero and the Riemann solver sees no wave: the sensor, the
/// depth flux and the dissipation all vanish however the depth varies (well balanced).
#[inline(always)]
fn reconstruct<R: Real, const D: usize>(
    cloud: &Cloud<R, D>,
    k: usize,
    j: usize,
    r: &Vector<R, D>,
) -> (R, R, R) {
    let (ai, aj) = (cloud.depth[k], cloud.depth[j]);
    if cloud.bed.is_empty() {
        let (left, right) = midpoint_states(ai, aj, &cloud.grad[k], &cloud.grad[j], r);
        return (left, right, left - right);
    }
    let (bi, bj) = (cloud.bed[k], cloud.bed[j]);
    let (gi, gj) = (
        cloud.grad[k] + cloud.grad_bed[k],
        cloud.grad[j] + cloud.grad_bed[j],
    );
    let (eta_l, eta_r) = midpoint_states(ai + bi, aj + bj, &gi, &gj, r);
    let left = (ai + (eta_l - (ai + bi))).max(R::zero());
    let right = (aj + (eta_r - (aj + bj))).max(R::zero());
    (left, right, eta_l - eta_r)
}

/// The pair's shock sensor in [0, 1], 3 (|eta_L - eta_R| / A-bar + max(du, 0) / c-bar), from
/// the midpoint states (third order in smooth flow, the jump itself at a front; the depth
/// jump over a flat bed) and the compression du = u_L - u_R.
#[inline(always)]
fn sensor<R: Real>(left: R, right: R, jump: R, du: R, c_mean: R) -> R {
    let mean = left + right;
    if mean <= R::zero() {
        return R::one();
    }
    let jump = jump.abs() * R::of(2.0) / mean;
    (R::of(SENSOR_GAIN) * (jump + du.max(R::zero()) / c_mean)).min(R::one())
}

/// The continuity equation's terms at entry `k`: the velocity gradient d(v_a)/d(x_b) [1/s],
/// fourth order in smooth flow (weighted to the plain corrected one by the sensor), and the
/// depth flux A_i sum_j V_j 2 s (U* - u-bar) n . grad W_ij [m/s], from the cloud's corrected
/// depth and velocity gradients (`cloud.grad`, `cloud.grad_v`) and the entry's own kernel
/// correction `correction` (B_k; the caller holds the cloud's column).
pub fn continuity<R: Real, const D: usize>(
    k: usize,
    sums: Sums<'_, R, D>,
    correction: &Matrix<R, D>,
    gravity: R,
) -> (Matrix<R, D>, R) {
    let cloud = sums.cloud;
    let grad_v = &cloud.grad_v;
    let (half, third) = (R::of(0.5), R::one() / R::of(3.0));
    let (vi, ai, gvi) = (cloud.v[k], cloud.depth[k], grad_v[k]);
    let mut dv = Matrix::<R, D>::zeros();
    let mut flux = R::zero();
    let edges = !cloud.edge.is_empty();
    sums.each_pair(k, |j, r, r2, g| {
        if r2 == R::zero() {
            return;
        }
        let aj = cloud.depth[j];
        let area = cloud.mass[j] / aj;
        let (left, right, jump) = reconstruct(cloud, k, j, &r);
        let dist = r2.sqrt();
        let du = -(vi - cloud.v[j]).dot(&r) / dist;
        let c_mean = half * (cloud.sound[k] + cloud.sound[j]);
        let s = sensor(left, right, jump, du, c_mean);
        let s_flux = if edges {
            dissipation_weight(cloud, k, j, s, left + right)
        } else {
            s
        };
        let area_grad = r * (area * g);
        // x_j - x_i = -r.
        let difference = cloud.v[j] - vi + (grad_v[j] - gvi) * r * (third * (R::one() - s_flux));
        dv += difference * area_grad.transpose();
        let (cl, cr) = ((gravity * left).sqrt(), (gravity * right).sqrt());
        let impedance = left * cl + right * cr;
        if impedance > R::zero() {
            // P_L - P_R = g (A_L + A_R) / 2 (eta_L - eta_R): over a flat bed
            // g (A_L^2 - A_R^2) / 2, over a bed the hydrostatic part of the jump taken out.
            let p_jump = half * gravity * (left + right) * jump;
            flux -= area * R::of(2.0) * s_flux * p_jump / impedance * g * dist;
        }
    });
    (dv * *correction, -ai * flux)
}

/// What [`depth_gradient`] finds for one entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthGradient<R: Real, const D: usize> {
    /// B_i.
    pub correction: Matrix<R, D>,
    /// grad A [-].
    pub grad_depth: Vector<R, D>,
    /// grad z_b [-] (zero over a flat bed).
    pub grad_bed: Vector<R, D>,
    /// sum_j V_j grad W_ij [1/m], pointing into the water at an edge (zero over a flat bed).
    pub completeness: Vector<R, D>,
    /// The weight of a free edge's dry-side push (see [`free_edge`]; zero over a flat bed).
    pub edge: R,
    /// Whether the neighbours do not span the space (see [`Gradients::isolated`]).
    pub isolated: bool,
}

/// The kernel correction and corrected depth gradient of entry `k` at the cloud's depths,
/// B_i = M_i^{-1} and B_i^T sum_j V_j (A_j - A_i) grad W_ij (as [`gradients`]): the force
/// pass needs both at the depths it reads, since V_j = m_j / A_j enters M_i.
pub fn depth_gradient<R: Real, const D: usize>(
    k: usize,
    sums: Sums<'_, R, D>,
) -> DepthGradient<R, D> {
    let cloud = sums.cloud;
    let ai = cloud.depth[k];
    let mut moment = Matrix::<R, D>::zeros();
    let mut da = Vector::<R, D>::zeros();
    let mut db = Vector::<R, D>::zeros();
    let mut completeness = Vector::<R, D>::zeros();
    let bed = !cloud.bed.is_empty();
    sums.each_pair(k, |j, r, _, g| {
        let area_grad = r * (cloud.mass[j] / cloud.depth[j] * g);
        moment -= area_grad * r.transpose();
        da += area_grad * (cloud.depth[j] - ai);
        if bed {
            db += area_grad * (cloud.bed[j] - cloud.bed[k]);
            completeness += area_grad;
        }
    });
    let (correction, spans) = self::correction(&moment);
    let isolated = !spans;
    let bt = correction.transpose();
    DepthGradient {
        isolated,
        correction,
        grad_depth: bt * da,
        grad_bed: bt * db,
        completeness,
        edge: if bed {
            free_edge(&completeness, &moment, cloud.h[k])
        } else {
            R::zero()
        },
    }
}

/// The weight of a particle's dry-side push ([`crate::equations::shoreline::dry_side`]): its
/// edge weight ([`edge_weight`], from the incompleteness sum_j V_j grad W_ij and `h`) where
/// its moment matrix M_i says the support is cut by an edge, gated by M_i's smallest
/// eigenvalue: 1 below [`EDGE_MOMENT`], 0 above [`FULL_MOMENT`].
///
/// The incompleteness alone is the gradient of the particles' local volume fraction, which
/// disorder makes as large as an edge's. On a jittered lattice, interior particles took the
/// edge's conservative sum, which has no background pressure: a lake at rest over a bed
/// (even a flat one) moved at 3e-3 m/s with a 0.05 dx jitter, 5e-2 with 0.2 dx. The moment
/// matrix, a sum of positive terms, is what an edge halves and disorder hardly moves. The
/// dissipation keeps the ungated weight: a staircase shoreline at rest needs it at the
/// particles the gate leaves out (gated, a 30-degree beach grew to 3e-6 m/s in 1e4 steps).
fn free_edge<R: Real, const D: usize>(
    completeness: &Vector<R, D>,
    moment: &Matrix<R, D>,
    h: R,
) -> R {
    let gate = R::one() - ramp(smallest_eigenvalue(moment), EDGE_MOMENT, FULL_MOMENT);
    edge_weight(completeness.norm() * h) * gate
}

/// The weight in [0, 1] of a full kernel support, from a particle's kernel correction
/// `correction` (B_i = M_i^{-1}): 1 where the smallest eigenvalue of M_i is at least
/// [`FULL_MOMENT`] (however disordered the arrangement), 0 from [`EDGE_MOMENT`] down (an
/// edge cuts the support) and for a particle whose neighbours do not span the space.
pub fn full_support<R: Real, const D: usize>(correction: &Matrix<R, D>) -> R {
    // The largest eigenvalue of the symmetric B_i is 1 / the smallest of M_i.
    let trace = correction.trace();
    let largest = if D == 1 {
        trace
    } else {
        trace - smallest_eigenvalue(correction)
    };
    if largest <= R::zero() {
        return R::zero();
    }
    ramp(R::one() / largest, EDGE_MOMENT, FULL_MOMENT)
}

/// How far a particle's pressure stands above the Shepard mean over its support (itself
/// included), P_i - sum_j V_j W_ij P_j / sum_j V_j W_ij, accumulated pair by pair as
/// differences, so that it is exactly zero where the pressure is uniform.
#[derive(Clone, Copy, Debug, Default)]
struct LocalMean<R> {
    weighted: R,
    weight: R,
}

impl<R: Real> LocalMean<R> {
    /// Adds a neighbour of weight V_j W_ij `w` and pressure difference `dp` = P_j - P_i.
    #[inline(always)]
    fn add(&mut self, w: R, dp: R) {
        self.weighted += w * dp;
        self.weight += w;
    }

    /// P_k less the mean, with entry `k`'s own weight (its area `area`).
    #[inline(always)]
    fn excess<const D: usize>(self, sums: Sums<'_, R, D>, k: usize, area: R) -> R {
        let own = sums.kernel.w_inv(R::zero(), R::one() / sums.cloud.h[k]) * area;
        -self.weighted / (self.weight + own)
    }
}

/// The part of the conservative sum's geometric term that the consistent sum lacks to be the
/// negative adjoint of the continuity's divergence, 2 (P_i - P-tilde_i) G_i with
/// G_i = sum_j V_j B-bar_ij grad W_ij and P-tilde_i the local mean pressure (`excess` is
/// P_i - P-tilde_i, [`LocalMean`]), added to the consistent sum (before the 1 / A_i).
///
/// On a disordered arrangement the consistent sum and the divergence exchange energy with
/// the positions: measured on a periodic 2D lake at rest (32 x 32 particles, 0.727 m deep at
/// dx = 0.05), from 1e-9 m/s, the default grew to 1.1e-5 m/s in 20 s with a 0.1 dx jitter
/// and to 3e-2 m/s in 5 s with 0.2 dx (it diverged at 0.3 dx); with this term every jitter
/// decays (1.5-1.8e-10 m/s at 60 s), and so do pairs of particles 0.3 dx apart. In 1D
/// (jitter 0.1 dx) it slows the growth, 9.2e-3 -> 1.7e-3 m/s at 40 s, but does not stop
/// it; particle shifting does (finding 13). The conservative sum has the coupling
/// with the background pressure P0, where its zero-order part 2 (P - P0) G_i is a static
/// force on the positions that buckles a lattice under a gauge pressure (finding 9); about
/// the local mean it has none: G_i = 0 on a lattice, and P_i - P-tilde_i is O(h^2) in a
/// smooth field, while a disturbance of the arrangement's scale keeps it whole
/// (docs/scheme.md, finding 12). Half the weight did not stop the 0.2 dx jitter. Over a
/// bed it is not added: the free edge reads the geometric sum there, and a jittered lake over
/// a flat bed does not grow (it takes the edge's terms where the jitter is large, finding 12).
#[inline(always)]
fn adjoint_coupling<R: Real, const D: usize>(geometric: &Vector<R, D>, excess: R) -> Vector<R, D> {
    *geometric * (R::of(2.0) * excess)
}

/// Acceleration of entry `k` with the Riemann pressure P*, from the cloud's corrections and
/// depth gradients (at the current depths). Each pair contributes to two sums:
/// - conservative: -(1/A_i) sum_j V_j [2 (P* - P0) + (1 - s) (grad P_j - grad P_i) .
///   (x_i - x_j) / 3] B-bar_ij grad W_ij with B-bar_ij = (B_i + B_j) / 2, antisymmetric pair
///   by pair; `background` is P0 (see [`crate::config::Config::background_depth`]);
/// - consistent: -(1/A_i) B_i^T sum_j V_j [2 (P* - P_i) + the same fourth-order term]
///   grad W_ij, exact for a linear depth on any arrangement, with no part that acts on the
///   positions alone.
///
/// `Symmetric` takes the first, `Difference` the second, `Blended` (the default) weights
/// them by the particle's largest pair sensor above [`BLEND_FLOOR`],
/// w_i = max(0, max_j s_ij - s_0) / (1 - s_0): conservative at a bore,
/// where Rankine-Hugoniot needs it, consistent in smooth flow, where the conservative sum's
/// geometric part 2 (P_i - P0) sum_j V_j B-bar_ij grad W_ij buckles the lattice wherever the
/// gauge pressure is not zero (docs/scheme.md, finding 9). The blend is per particle, not
/// per pair: a pair weight that varies along a front multiplies the O(1) gauge pressure by
/// the kernel gradient itself, where the particle weight multiplies only the difference
/// of the two sums, which is the small geometric residual. Both sums share P*'s
/// dissipation, Z-bar [s (u_L - u_R) + (1 - s) min(1, G s) c_n (v_L - v_R)_n] with the
/// reconstructed jump of the module's text, and the shear stress
/// (1/A_i) sum_j V_j Z-bar (1 - s) c_t (v_R - v_L)_t |grad W_ij|.
///
/// Over a bed there is no background pressure, and `Blended` takes the conservative sum less
/// its free-surface part F_i = 2 P_i sum_j V_j B-bar_ij grad W_ij, the part a uniform pressure
/// makes (about the particle's own pressure, as the consistent sum is). F_i is what pushes a
/// free edge, with the reconstructed depth's pressure P(A*) for P_i and by the edge weight
/// ([`crate::equations::shoreline`]), not by the sensor: a sensor-weighted F_i fed energy
/// into the swash at every runup (a closed beach basin's wave energy grew 182-fold in 120 s;
/// docs/coast.md).
///
/// With `CONCENTRATION` the pair loop also sums the particles' concentration gradient for
/// the next step's shift ([`Force::concentration`]; zero without, and nothing summed).
pub fn force<const CONCENTRATION: bool, R: Real, const D: usize>(
    k: usize,
    sums: Sums<'_, R, D>,
    gravity: R,
    form: PressureForm,
    background: R,
    step: R,
) -> Force<R, D> {
    let cloud = sums.cloud;
    let (half, third, two) = (R::of(0.5), R::one() / R::of(3.0), R::of(2.0));
    // sum_j V_j grad W_ij, the particles' concentration gradient (crate::equations::shifting).
    let mut concentration = Vector::<R, D>::zeros();
    let mut fill = R::zero();
    let (vi, ai) = (cloud.v[k], cloud.depth[k]);
    let pi = half * gravity * ai * ai;
    let zi = ai * cloud.sound[k];
    let grad_pi = cloud.grad[k] * (gravity * ai);
    let bi = cloud.correction[k].transpose();
    // Dissipation (shared), the conservative sum, the consistent sum before B_i^T.
    let mut shared = Vector::<R, D>::zeros();
    let mut conservative = Vector::<R, D>::zeros();
    let mut consistent = Vector::<R, D>::zeros();
    let mut sensor_max = R::zero();
    let bed = !cloud.bed.is_empty();
    let mut bed_sum = Vector::<R, D>::zeros();
    let mut surface_sum = Vector::<R, D>::zeros();
    // sum_j V_j B-bar_ij grad W_ij, the conservative sum's part that a uniform pressure makes.
    let mut geometric = Vector::<R, D>::zeros();
    // The surface form is only blended in at a free edge; inside it is not summed at all.
    let edge = if bed { cloud.edge[k] } else { R::zero() };
    let mut damping_rate = R::zero();
    // The local mean pressure of the adjoint coupling (flat bed, the consistent side only).
    let coupled = !bed && form != PressureForm::Symmetric;
    let mut mean = LocalMean::default();
    sums.each_candidate_valued(k, |j, r, r2, g, w| {
        if r2 == R::zero() {
            return;
        }
        let aj = cloud.depth[j];
        let pj = half * gravity * aj * aj;
        let zj = aj * cloud.sound[j];
        let dist = r2.sqrt();
        let n = -r / dist;
        // u_L - u_R along n = -r/|r|: (v_i - v_j) . n; > 0 when the pair compresses.
        let du = (vi - cloud.v[j]).dot(&n);
        let c_mean = half * (cloud.sound[k] + cloud.sound[j]);
        let (left, right, eta_jump) = reconstruct(cloud, k, j, &r);
        let s = sensor(left, right, eta_jump, du, c_mean);
        // The blend's weight looks as far as the largest support, 2 h_max, beyond the pair's
        // own where h varies (see `Sums::each_candidate`): measured better at a bore than
        // the pairs within their support alone (Stoker at dx 0.01: 0.114 % against 0.143 %).
        sensor_max = sensor_max.max(s);
        if g == R::zero() {
            return;
        }
        let s_damp = if bed {
            dissipation_weight(cloud, k, j, s, left + right)
        } else {
            s
        };
        let smooth = R::one() - s;
        // The reconstructed midpoint jump v_L - v_R (x_j - x_i = -r).
        let jump = cloud.v[j] - vi - (cloud.grad_v[k] + cloud.grad_v[j]) * (-r) * half;
        let normal = -jump.dot(&n);
        let gate = (R::of(NORMAL_GATE) * s).min(R::one());
        let mut z = two * zi * zj / (zi + zj);
        if bed {
            // Where the dissipation is there for an edge or the bed rather than a shock, the
            // impedance takes the larger wave speed, as Rusanov's flux does: the harmonic
            // mean, ~ 2 A_i c_i for a particle much shallower than its neighbour, left the
            // shallow particles of a staircase shoreline undamped against the full surface
            // gradient (a beach at rest at 30 degrees to the lattice grew 0.27 m/s in 4 s).
            // A nearly dry particle's damping rate is then large; see `step` below.
            let q = s_damp - s;
            let c_max = cloud.sound[k].max(cloud.sound[j]);
            z = z * (R::one() - q) + q * half * (ai + aj) * c_max;
        }
        let dissipation = z * (s_damp * du + smooth * gate * R::of(NORMAL_DAMPING) * normal);
        let area = cloud.mass[j] / aj;
        if CONCENTRATION {
            concentration += r * (area * g);
        }
        if bed {
            fill += w * area;
        }
        let grad_bar = (bi + cloud.correction[j].transpose()) * (r * (half * g));
        // The shear stress, along the tangential jump, with |grad W| = |g| |r|.
        let tangential = jump + n * normal;
        if bed || coupled {
            geometric += grad_bar * area;
        }
        if bed {
            damping_rate += area * z * s_damp * grad_bar.norm();
        } else if coupled {
            mean.add(w * area, pj - pi);
        }
        shared += grad_bar * (area * dissipation)
            - tangential * (area * z * smooth * R::of(SHEAR_DAMPING) * g.abs() * dist);
        // 2 P* with P* from the acoustic solver at equal weights Z_R P_L + Z_L P_R.
        let p_star = (zj * pi + zi * pj) / (zi + zj);
        // The fourth-order terms presume smooth fields on a full support: weighted out where
        // the dissipation is (a front, a free edge, a bed the particles do not resolve).
        let smooth_high = R::one() - s_damp;
        let high = (cloud.grad[j] * (gravity * aj) - grad_pi).dot(&r) * (third * smooth_high);
        if form != PressureForm::Difference {
            conservative += grad_bar * (area * (two * (p_star - background) + high));
        }
        if form != PressureForm::Symmetric {
            consistent += r * (area * g * (two * (p_star - pi) + high));
        }
        if bed {
            let weight = zi / (zi + zj);
            let term = bed::pair(cloud, k, j, &r, gravity, weight, smooth_high * third);
            bed_sum += r * (area * g * term);
            if edge > R::zero() {
                surface_sum += r
                    * (area * g * bed::surface_pair(cloud, k, j, &r, gravity, smooth_high * third));
            }
        }
    });
    // Below BLEND_FLOOR the flow is smooth, and the consistent sum alone acts.
    let floor = R::of(BLEND_FLOOR);
    sensor_max = ((sensor_max - floor) / (R::one() - floor)).max(R::zero());
    // Over a bed the default blend's conservative side is taken about the particle's own
    // pressure, and the free surface's part, 2 P_i sum_j V_j B-bar_ij grad W_ij, acts only at
    // a free edge (`push` below; crate::equations::shoreline), never by the sensor.
    let free_surface = if bed && form == PressureForm::Blended {
        geometric * (two * pi)
    } else {
        Vector::<R, D>::zeros()
    };
    if bed && form != PressureForm::Blended {
        // The other forms push through the whole conservative sum at a free edge.
        sensor_max = sensor_max.max(cloud.dry_side[k]);
    }
    conservative -= free_surface;
    let consistent = if coupled {
        let excess = mean.excess(sums, k, cloud.mass[k] / ai);
        bi * consistent + adjoint_coupling(&geometric, excess)
    } else {
        bi * consistent
    };
    let pressure = match form {
        PressureForm::Symmetric => conservative,
        PressureForm::Difference => consistent,
        PressureForm::Blended => conservative * sensor_max + consistent * (R::one() - sensor_max),
    };
    if bed && step > R::zero() {
        // The dissipation is explicit in the step: a rate beyond 1 / dt would overshoot and
        // grow (a particle 2e-4 m deep beside 1e-2 m grew 2000-fold every 10 steps). Only
        // nearly dry particles come near it; their damping is limited to what dt integrates.
        let rate = damping_rate / ai * step;
        if rate > R::one() {
            shared /= rate;
        }
    }
    if bed {
        fill += own_fill(sums, k);
        // Across the directions its neighbours do not span (a lone particle, a row stranded
        // on a beach; see `correction`) the pair sums say nothing: there the bed pulls with
        // its own slope, which `grad_bed` holds in those directions.
        let across = unspanned(&cloud.correction[k]) * cloud.grad_bed[k] * gravity;
        let inner = pressure + bi * bed_sum;
        if edge == R::zero() {
            return Force {
                accel: -(shared + inner) / ai - across,
                concentration,
                fill,
            };
        }
        // The edge pushes with the pressure of its reconstructed depth, P(A*) = g A*^2 / 2,
        // by its edge weight: dry_side = e A* / A, so e P(A*) / P_i = dry_side^2 / e.
        let dry = cloud.dry_side[k];
        let push = free_surface * (dry * dry / edge);
        // The surface form at a free edge, by the particle's edge weight (see crate::equations::bed).
        let at_edge = conservative * sensor_max
            + cloud.grad_bed[k] * (sensor_max * ai * gravity)
            + bi * surface_sum * (R::one() - sensor_max);
        return Force {
            accel: -(shared + inner * (R::one() - edge) + at_edge * edge + push) / ai - across,
            concentration,
            fill,
        };
    }
    Force {
        accel: -(shared + pressure) / ai,
        concentration,
        fill,
    }
}

/// sum_j V_j grad W_ij at entry `k` [1/m], as [`force`] sums it (the same pairs in the same
/// order, so the two agree bitwise), for a cloud that has not been through the force pass.
pub fn concentration<R: Real, const D: usize>(k: usize, sums: Sums<'_, R, D>) -> Vector<R, D> {
    let cloud = sums.cloud;
    let mut sum = Vector::<R, D>::zeros();
    sums.each_candidate(k, |j, r, r2, g| {
        if r2 != R::zero() && g != R::zero() {
            sum += r * (cloud.mass[j] / cloud.depth[j] * g);
        }
    });
    sum
}

/// The particles' concentration at entry `k`, C_k = sum_j V_j W_kj with entry k itself
/// ([`crate::equations::overlap`]), as [`force`] sums it over a bed (the same pairs in the
/// same order, so the two agree bitwise), for a cloud that has not been through the force
/// pass.
pub fn fill<R: Real, const D: usize>(k: usize, sums: Sums<'_, R, D>) -> R {
    let cloud = sums.cloud;
    let mut sum = R::zero();
    sums.each_candidate_valued(k, |j, _, r2, g, w| {
        if r2 != R::zero() && g != R::zero() {
            sum += w * (cloud.mass[j] / cloud.depth[j]);
        }
    });
    sum + own_fill(sums, k)
}

/// Entry `k`'s own share of its concentration, V_k W(0).
#[inline(always)]
fn own_fill<R: Real, const D: usize>(sums: Sums<'_, R, D>, k: usize) -> R {
    let cloud = sums.cloud;
    sums.kernel.w_inv(R::zero(), R::one() / cloud.h[k]) * (cloud.mass[k] / cloud.depth[k])
}

/// What [`force`] finds for one entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<R: Real, const D: usize> {
    /// The acceleration [m/s^2].
    pub accel: Vector<R, D>,
    /// C_i = sum_j V_j W_ij, the particles' concentration, over a bed (zero over a flat
    /// one), for [`crate::equations::overlap`].
    pub fill: R,
    /// sum_j V_j grad W_ij [1/m], the gradient of the particles' concentration, for
    /// [`crate::equations::shifting`] (zero unless asked for).
    pub concentration: Vector<R, D>,
}

#[cfg(test)]
mod tests {
    use super::*;

    type M2 = Matrix<f64, 2>;

    #[test]
    fn the_correction_inverts_what_the_neighbours_span_and_no_more() {
        // A full support: the inverse, and nothing left unspanned.
        let full = M2::new(0.9, 0.1, 0.1, 0.7);
        let (b, spans) = correction(&full);
        assert!(spans && (b * full - M2::identity()).norm() < 1e-14);
        assert_eq!(unspanned(&b), M2::zeros());
        // A row along the direction q (its moment q q^T lambda, with round-off across it):
        // the inverse along q, zero across, and the projector across it left over.
        let q = Vector::<f64, 2>::new(0.6, 0.8);
        let row = q * q.transpose() * 0.5 + M2::new(1e-20, 0.0, 0.0, -1e-20);
        let (b, spans) = correction(&row);
        assert!(
            !spans && (b - q * q.transpose() * 2.0).norm() < 1e-12,
            "{b}"
        );
        assert!((unspanned(&b) - (M2::identity() - q * q.transpose())).norm() < 1e-12);
        // Nothing within the support: no correction, nothing spanned.
        let (b, spans) = correction(&M2::zeros());
        assert!(!spans && b == M2::zeros());
        assert_eq!(unspanned(&b), M2::identity());
        // 1D: a lone particle is unspanned, any neighbour spans the line.
        let lone = correction(&Matrix::<f64, 1>::new(0.0));
        assert!(!lone.1 && unspanned(&lone.0)[(0, 0)] == 1.0);
        let pair = correction(&Matrix::<f64, 1>::new(0.4));
        assert!(pair.1 && (pair.0[(0, 0)] - 2.5).abs() < 1e-15);
    }
}
