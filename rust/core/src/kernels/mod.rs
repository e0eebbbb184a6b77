//! Smoothing kernels W(r, h) = sigma_D / h^D f(q), q = r/h, all with compact support q < 2.
//!
//! The kernel is chosen once per simulation; `match` on a `Copy` enum inside the pair loop is
//! perfectly predicted and costs far less than the pair arithmetic around it.

pub mod cubic_spline;
pub mod wendland_c2;
pub mod wendland_c4;

use crate::math::{pow_dim, Real};

/// The kernels the solver offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelKind {
    /// M4 cubic B-spline (Monaghan & Lattanzio 1985). Cheap, prone to pairing at h/dx > 1.5.
    CubicSpline,
    /// Wendland C2 (Wendland 1995; Dehnen & Aly 2012): positive Fourier transform, no pairing.
    WendlandC2,
    /// Wendland C4: smoother and closer to a Gaussian than C2, at a little more cost.
    WendlandC4,
}

impl KernelKind {
    /// Every kernel, for tests and parameter sweeps.
    pub const ALL: [KernelKind; 3] = [Self::CubicSpline, Self::WendlandC2, Self::WendlandC4];
}

/// A kernel bound to a dimension and a precision.
#[derive(Clone, Copy, Debug)]
pub struct Kernel<R: Real, const D: usize> {
    kind: KernelKind,
    norm: R,
}

/// Support radius in units of h, the same for every kernel here.
pub const SUPPORT: f64 = 2.0;

impl<R: Real, const D: usize> Kernel<R, D> {
    /// The kernel `kind` in `D` dimensions.
    pub fn new(kind: KernelKind) -> Self {
        assert!(
            D == 1 || D == 2,
            "kernels are defined in 1 and 2 dimensions, not {D}"
        );
        let norm = match kind {
            KernelKind::CubicSpline => cubic_spline::norm(D),
            KernelKind::WendlandC2 => wendland_c2::norm(D),
            KernelKind::WendlandC4 => wendland_c4::norm(D),
        };
        Self {
            kind,
            norm: R::of(norm),
        }
    }

    /// Which kernel this is.
    pub fn kind(&self) -> KernelKind {
        self.kind
    }

    /// The dimensionless shape f(q) and its derivative f'(q); both vanish for q >= 2.
    #[inline(always)]
    pub fn shape(&self, q: R) -> (R, R) {
        let two = R::of(2.0);
        if q >= two {
            return (R::zero(), R::zero());
        }
        match self.kind {
            KernelKind::CubicSpline => cubic_spline::shape(q),
            KernelKind::WendlandC2 => wendland_c2::shape::<R, D>(q),
            KernelKind::WendlandC4 => wendland_c4::shape::<R, D>(q),
        }
    }

    /// W(r, h) [1/m^D].
    #[inline(always)]
    pub fn w(&self, r: R, h: R) -> R {
        self.norm / pow_dim::<R, D>(h) * self.shape(r / h).0
    }

    /// W and its partial derivatives: (W, dW/dr, dW/dh).
    #[inline(always)]
    pub fn w_derivatives(&self, r: R, h: R) -> (R, R, R) {
        let inv_h = R::one() / h;
        let q = r * inv_h;
        let (f, df) = self.shape(q);
        let scale = self.norm / pow_dim::<R, D>(h);
        let w = scale * f;
        let dw_dr = scale * inv_h * df;
        let dw_dh = -scale * inv_h * (R::of(D as f64) * f + q * df);
        (w, dw_dr, dw_dh)
    }

    /// f'(q)/q, finite at q = 0 (every shape here has f'(q) ~ q there); zero for q >= 2.
    /// Written without a division by q where the shape allows it (all but the cubic's outer
    /// part), because a division per pair costs more than the polynomial.
    #[inline(always)]
    pub fn shape_gradient(&self, q: R) -> R {
        let two = R::of(2.0);
        if q >= two {
            return R::zero();
        }
        match self.kind {
            KernelKind::CubicSpline => cubic_spline::gradient(q),
            KernelKind::WendlandC2 => wendland_c2::gradient::<R, D>(q),
            KernelKind::WendlandC4 => wendland_c4::gradient::<R, D>(q),
        }
    }

    /// W(r, h) [1/m^D] from 1/h, for loops where h is fixed and its inverse computed once.
    #[inline(always)]
    pub fn w_inv(&self, r: R, inv_h: R) -> R {
        self.norm * pow_dim::<R, D>(inv_h) * self.shape(r * inv_h).0
    }

    /// dW/dr divided by r [1/m^(D+2)] from 1/h: the factor that multiplies the separation
    /// vector in grad W = (dW/dr / r) r_vec. Finite at r = 0.
    #[inline(always)]
    pub fn gradient_inv(&self, r: R, inv_h: R) -> R {
        self.norm * pow_dim::<R, D>(inv_h) * inv_h * inv_h * self.shape_gradient(r * inv_h)
    }

    /// dW/dr divided by r [1/m^(D+2)], see [`Kernel::gradient_inv`].
    #[inline(always)]
    pub fn dw_dr_over_r(&self, r: R, h: R) -> R {
        self.gradient_inv(r, R::one() / h)
    }
}

/// 2 / (h_i + h_j), the inverse of a pair's mean smoothing length. Most pairs of a fixed-h run
/// share one h, and then it is 1/h_i, known without a division per pair (bitwise the same).
#[inline(always)]
pub(crate) fn inverse_mean_h<R: Real>(hi: R, inv_hi: R, hj: R) -> R {
    if hj == hi {
        inv_hi
    } else {
        R::of(2.0) / (hi + hj)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numerical integral of W over its support (midpoint rule; polar in 2D).
    fn integral<const D: usize>(kind: KernelKind, h: f64) -> f64 {
        let k = Kernel::<f64, D>::new(kind);
        let n = 20_000;
        let rmax = SUPPORT * h;
        let dr = rmax / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                let shell = if D == 1 {
                    2.0
                } else {
                    2.0 * std::f64::consts::PI * r
                };
                k.w(r, h) * shell * dr
            })
            .sum()
    }

    #[test]
    fn kernels_are_normalised_in_1d_and_2d() {
        for kind in KernelKind::ALL {
            for h in [0.1, 1.0, 3.7] {
                let i1 = integral::<1>(kind, h);
                let i2 = integral::<2>(kind, h);
                // Midpoint rule with 20000 intervals: error O(1e-8) for these C1+ shapes.
                assert!((i1 - 1.0).abs() < 1e-7, "{kind:?} 1D h={h}: {i1}");
                assert!((i2 - 1.0).abs() < 1e-7, "{kind:?} 2D h={h}: {i2}");
            }
        }
    }

    /// Checks W's derivatives in `D` dimensions against central differences.
    fn check_derivatives<const D: usize>(kind: KernelKind) {
        let k = Kernel::<f64, D>::new(kind);
        let h = 0.7;
        let e = 1e-6;
        let scale = k.w(0.0, h);
        for i in 1..40 {
            let r = 0.05 * i as f64 * h;
            let (w, dw_dr, dw_dh) = k.w_derivatives(r, h);
            let fd_r = (k.w(r + e, h) - k.w(r - e, h)) / (2.0 * e);
            let fd_h = (k.w(r, h + e) - k.w(r, h - e)) / (2.0 * e);
            // Central differences are O(e^2) accurate for smooth shapes; the cubic spline's
            // second derivative jumps at q = 1, which still leaves O(e) there.
            assert!(
                (fd_r - dw_dr).abs() < 1e-6 * scale,
                "{kind:?} {D}D dW/dr at r={r}"
            );
            assert!(
                (fd_h - dw_dh).abs() < 1e-6 * scale,
                "{kind:?} {D}D dW/dh at r={r}"
            );
            assert!((w - k.w(r, h)).abs() <= 1e-14 * scale);
            assert!((k.dw_dr_over_r(r, h) * r - dw_dr).abs() < 1e-12 * scale);
            assert!((k.w_inv(r, 1.0 / h) - w).abs() <= 1e-14 * scale);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for kind in KernelKind::ALL {
            check_derivatives::<1>(kind);
            check_derivatives::<2>(kind);
        }
    }

    #[test]
    fn support_is_compact_and_kernel_positive_inside() {
        for kind in KernelKind::ALL {
            let k = Kernel::<f64, 2>::new(kind);
            let h = 1.3;
            assert_eq!(k.w(SUPPORT * h, h), 0.0);
            assert_eq!(k.w(SUPPORT * h * 1.01, h), 0.0);
            assert_eq!(k.w_derivatives(5.0 * h, h), (0.0, 0.0, 0.0));
            for i in 0..100 {
                let r = i as f64 * 0.0199 * h;
                assert!(k.w(r, h) > 0.0, "{kind:?} at q={}", r / h);
                assert!(k.w_derivatives(r, h).1 <= 0.0, "{kind:?} not decreasing");
            }
        }
    }

    #[test]
    fn single_precision_agrees_with_double() {
        for kind in KernelKind::ALL {
            let k64 = Kernel::<f64, 2>::new(kind);
            let k32 = Kernel::<f32, 2>::new(kind);
            for i in 0..50 {
                let r = i as f64 * 0.04;
                let a = k64.w(r, 1.0);
                let b = k32.w(r as f32, 1.0) as f64;
                assert!((a - b).abs() < 1e-6 * k64.w(0.0, 1.0));
            }
        }
    }
}
