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
//! wave; here the depth jump is taken between MUSCL reconstructions at the pair's midpoint
//! (each side's corrected gradient, limited by minmod against the pair's own difference), so
//! it vanishes for a linear depth field and stays first order at a front, and the u-jump term
//! carries Zhang et al.'s limiter beta = min(3 max(u_L - u_R, 0) / c, 1), quadratic in weak
//! compression.
//!
//! Gradients use the kernel correction of Bonet & Lok (1999): B_i = M_i^{-1} with
//! M_i = sum_j V_j grad W_ij (x) (x_j - x_i), so that sum_j V_j (f_j - f_i) B_i grad W_ij is
//! exact for a linear f on any arrangement (first-order consistency).

use nalgebra::SMatrix;

use crate::equations::pressure::PressureForm;
use crate::equations::viscosity::minmod;
use crate::math::{Real, Vector};
use crate::neighbours::Sums;

/// A D x D matrix.
pub type Matrix<R, const D: usize> = SMatrix<R, D, D>;

/// Zhang, Hu & Adams (2017)'s limiter coefficient on the compression dissipation.
const LIMITER: f64 = 3.0;

/// What the first pass finds at a particle: its kernel correction, corrected depth gradient
/// and corrected velocity divergence (split by axis for split layers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gradients<R: Real, const D: usize> {
    /// B_i.
    pub correction: Matrix<R, D>,
    /// grad A [-].
    pub grad_depth: Vector<R, D>,
    /// d(v_a)/d(x_a) for each axis a [1/s]; they sum to div v.
    pub div_v_axis: Vector<R, D>,
    /// The velocity gradient d(v_a)/d(x_b) [1/s].
    pub grad_v: Matrix<R, D>,
}

/// [`Gradients`] of the cloud entry `k`.
pub fn gradients<R: Real, const D: usize>(k: usize, sums: Sums<'_, R, D>) -> Gradients<R, D> {
    let cloud = sums.cloud;
    let (vi, ai) = (cloud.v[k], cloud.depth[k]);
    let mut moment = Matrix::<R, D>::zeros();
    let mut dv = Matrix::<R, D>::zeros();
    let mut da = Vector::<R, D>::zeros();
    sums.each_pair(k, |j, r, _, g| {
        // r = x_i - x_j; grad_i W_ij = g r; the particle itself adds nothing.
        let area_grad = r * (cloud.mass[j] / cloud.depth[j] * g);
        // sum_j V_j grad W_ij (x) (x_j - x_i).
        moment -= area_grad * r.transpose();
        dv += (cloud.v[j] - vi) * area_grad.transpose();
        da += area_grad * (cloud.depth[j] - ai);
    });
    let correction = moment.try_inverse().unwrap_or_else(Matrix::identity);
    // grad f = B^T sum_j V_j (f_j - f_i) grad W_ij; grad v = dv B.
    let grad_depth = correction.transpose() * da;
    let grad_v = dv * correction;
    Gradients {
        correction,
        grad_depth,
        div_v_axis: grad_v.diagonal(),
        grad_v,
    }
}

/// The depth smoothing of the continuity equation at entry `k`, A_i sum_j V_j 2 (U* - u-bar)
/// n . grad W_ij from the reconstructed depth jump [m/s]; `grad` holds each entry's corrected
/// depth gradient (mirrored for wall images).
pub fn depth_flux<R: Real, const D: usize>(
    k: usize,
    sums: Sums<'_, R, D>,
    grad: &[Vector<R, D>],
    gravity: R,
) -> R {
    let cloud = sums.cloud;
    let half = R::of(0.5);
    let ai = cloud.depth[k];
    let mut flux = R::zero();
    sums.each_pair(k, |j, r, r2, g| {
        if r2 == R::zero() {
            return;
        }
        let aj = cloud.depth[j];
        // Half-increments to the midpoint along x_j - x_i = -r, limited by the pair's own.
        let jump = aj - ai;
        let left = ai + half * minmod(-grad[k].dot(&r), jump);
        let right = aj - half * minmod(-grad[j].dot(&r), jump);
        let (cl, cr) = ((gravity * left).sqrt(), (gravity * right).sqrt());
        let impedance = left * cl + right * cr;
        let p_jump = half * gravity * (left * left - right * right);
        // (U* - u-bar) = (P_L - P_R) / (Z_L + Z_R) along n; n . grad_i W = -g r2 / r ... with
        // grad_i W = g r and n = -r / |r|: n . grad W = -g |r|.
        flux -= cloud.mass[j] / aj * R::of(2.0) * p_jump / impedance * g * r2.sqrt();
    });
    -ai * flux
}

/// Acceleration of entry `k` with the Riemann pressure P*: `correction` is B_i (used by the
/// consistent form); `background` is the constant P0 taken out of the conservative form's
/// 2 P* (see [`crate::config::Config::background_depth`]).
pub fn force<R: Real, const D: usize>(
    k: usize,
    sums: Sums<'_, R, D>,
    correction: &Matrix<R, D>,
    gravity: R,
    form: PressureForm,
    background: R,
) -> Vector<R, D> {
    let cloud = sums.cloud;
    let half = R::of(0.5);
    let (vi, ai) = (cloud.v[k], cloud.depth[k]);
    let pi = half * gravity * ai * ai;
    let zi = ai * cloud.sound[k];
    let mut sum = Vector::<R, D>::zeros();
    sums.each_pair(k, |j, r, r2, g| {
        if r2 == R::zero() {
            return;
        }
        let aj = cloud.depth[j];
        let pj = half * gravity * aj * aj;
        let zj = aj * cloud.sound[j];
        // u_L - u_R along n = -r/|r|: (v_i - v_j) . n; > 0 when the pair compresses.
        let du = -(vi - cloud.v[j]).dot(&r) / r2.sqrt();
        let c_mean = half * (cloud.sound[k] + cloud.sound[j]);
        let beta = (R::of(LIMITER) * du.max(R::zero()) / c_mean).min(R::one());
        let dissipation = R::of(2.0) * zi * zj / (zi + zj) * beta * du;
        let area = cloud.mass[j] / aj;
        // 2 P* with P* from the acoustic solver at equal weights Z_R P_L + Z_L P_R.
        let pressure = match form {
            PressureForm::Symmetric => {
                R::of(2.0) * ((zj * pi + zi * pj) / (zi + zj) - background) + dissipation
            }
            PressureForm::Difference => R::of(2.0) * (zi * (pj - pi)) / (zi + zj) + dissipation,
        };
        sum += r * (area * pressure * g);
    });
    match form {
        PressureForm::Symmetric => -sum / ai,
        PressureForm::Difference => -(correction.transpose() * sum) / ai,
    }
}
