//! Water depth by kernel summation with a variable smoothing length.
//!
//! The depth plays the role of density: A_i = sum_j m_j W(x_i - x_j, h_i), with m_j the water
//! volume of particle j, and h_i = eta (m_i / A_i)^(1/D) ties the smoothing length to the
//! particle's area (Rodriguez-Paz & Bonet 2005; Vacondio, Rogers & Stansby 2012; Price 2012).
//! The pair is solved by Newton-Raphson on f(h) = m_i (eta/h)^D - sum_j m_j W(r_ij, h), and
//! Omega_i = 1 + h_i/(D A_i) sum_j m_j dW/dh is the grad-h factor of the force and continuity.

use crate::kernels::SUPPORT;
use crate::math::{pow_dim, Real};
use crate::neighbours::Sums;

/// The solution of the depth-smoothing length pair for one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthSolution<R> {
    /// Water depth A [m].
    pub depth: R,
    /// Smoothing length h [m].
    pub h: R,
    /// Grad-h factor Omega.
    pub omega: R,
    /// False if h reached `h_max` (the grid must be rebuilt with larger cells).
    pub within_grid: bool,
    /// |m (eta/h)^D - A| / (m (eta/h)^D) at the returned h: 0 at the root; large where there
    /// is none (a kernel too narrow for the lattice sends h to 0).
    pub residual: R,
}

/// Iteration cap; Newton from the previous step's h converges in two or three.
const MAX_ITERATIONS: usize = 50;

/// Solves for the depth and smoothing length of the cloud entry `k`, starting from `h_guess`.
/// `eta` is the smoothing ratio h/dx and `h_max` the largest h the grid can serve.
#[allow(clippy::too_many_arguments)]
pub fn solve<R: Real, const D: usize>(
    k: usize,
    sums: Sums<'_, R, D>,
    eta: R,
    h_guess: R,
    h_max: R,
    tolerance: R,
) -> DepthSolution<R> {
    let Sums {
        cloud,
        grid,
        kernel,
    } = sums;
    let xi = cloud.x[k];
    let mi = cloud.mass[k];
    let dim = R::of(D as f64);
    let support = R::of(SUPPORT);
    let sums = |h: R| {
        let (mut sum, mut dsum_dh) = (R::zero(), R::zero());
        grid.for_each_neighbor(&xi, support * h, &cloud.x, |j, _, r2| {
            let (w, _, dw_dh) = kernel.w_derivatives(r2.sqrt(), h);
            sum += cloud.mass[j] * w;
            dsum_dh += cloud.mass[j] * dw_dh;
        });
        (sum, dsum_dh)
    };
    let mut h = h_guess.min(h_max);
    let mut within_grid = true;
    let (mut sum, mut dsum_dh) = sums(h);
    for _ in 0..MAX_ITERATIONS {
        let target = mi * pow_dim::<R, D>(eta / h);
        let f = target - sum;
        if f.abs() <= tolerance * target {
            break;
        }
        let df = -dim * target / h - dsum_dh;
        // Newton where it points downhill; otherwise the fixed-point update h = eta (m/A)^(1/D),
        // which always moves towards the root. Steps are limited to a factor 2.
        let mut h_new = if df < R::zero() {
            h - f / df
        } else {
            eta * crate::math::root_dim::<R, D>(mi / sum)
        };
        h_new = h_new.max(R::of(0.5) * h).min(R::of(2.0) * h);
        if h_new >= h_max {
            h_new = h_max;
            within_grid = h < h_max;
            if !within_grid {
                break;
            }
        }
        h = h_new;
        (sum, dsum_dh) = sums(h);
    }
    let omega = R::one() + h / (dim * sum) * dsum_dh;
    let target = mi * pow_dim::<R, D>(eta / h);
    DepthSolution {
        depth: sum,
        h,
        omega,
        within_grid,
        residual: ((target - sum) / target).abs(),
    }
}

/// The depth of the cloud entry `k` by kernel summation at its own, fixed smoothing length:
/// A_i = sum_j m_j W(r_ij, h_i).
pub fn sum_fixed<R: Real, const D: usize>(k: usize, sums: Sums<'_, R, D>) -> R {
    let Sums {
        cloud,
        grid,
        kernel,
    } = sums;
    let h = cloud.h[k];
    let inv_h = R::one() / h;
    let mut sum = R::zero();
    grid.for_each_neighbor(&cloud.x[k], R::of(SUPPORT) * h, &cloud.x, |j, _, r2| {
        sum += cloud.mass[j] * kernel.w_inv(r2.sqrt(), inv_h);
    });
    sum
}
