//! Wendland C2 (Wendland 1995; Dehnen & Aly 2012), support 2h: in 1D
//! f(q) = (1 - q/2)^3 (1 + 3q/2), in 2D f(q) = (1 - q/2)^4 (1 + 2q). Its Fourier transform is
//! positive, so it does not pair.

use crate::math::Real;

/// Normalisation sigma_D.
pub fn norm(dim: usize) -> f64 {
    match dim {
        1 => 5.0 / 8.0,
        _ => 7.0 / (4.0 * std::f64::consts::PI),
    }
}

/// f(q) and f'(q) for q < 2.
#[inline(always)]
pub fn shape<R: Real, const D: usize>(q: R) -> (R, R) {
    let one = R::one();
    let a = one - R::of(0.5) * q;
    let a2 = a * a;
    if D == 1 {
        (a2 * a * (one + R::of(1.5) * q), R::of(-3.0) * q * a2)
    } else {
        (a2 * a2 * (one + R::of(2.0) * q), R::of(-5.0) * q * a2 * a)
    }
}

/// f'(q) / q for q < 2, without a division.
#[inline(always)]
pub fn gradient<R: Real, const D: usize>(q: R) -> R {
    let a = R::one() - R::of(0.5) * q;
    if D == 1 {
        R::of(-3.0) * a * a
    } else {
        R::of(-5.0) * a * a * a
    }
}
