//! Wendland C4, support 2h: in 1D f(q) = (1 - q/2)^5 (1 + 5q/2 + 2q^2), in 2D
//! f(q) = (1 - q/2)^6 (1 + 3q + 35q^2/12). Smoother and closer to a Gaussian than C2, at a
//! little more cost.

use crate::math::Real;

/// Normalisation sigma_D.
pub fn norm(dim: usize) -> f64 {
    match dim {
        1 => 3.0 / 4.0,
        _ => 9.0 / (4.0 * std::f64::consts::PI),
    }
}

/// f(q) and f'(q) for q < 2.
#[inline(always)]
pub fn shape<R: Real, const D: usize>(q: R) -> (R, R) {
    let (one, two) = (R::one(), R::of(2.0));
    let a = one - R::of(0.5) * q;
    let a2 = a * a;
    let a4 = a2 * a2;
    if D == 1 {
        (
            a4 * a * (one + q * (R::of(2.5) + two * q)),
            R::of(-3.5) * q * a4 * (one + two * q),
        )
    } else {
        (
            a4 * a2 * (one + q * (R::of(3.0) + R::of(35.0 / 12.0) * q)),
            R::of(-14.0 / 3.0) * q * a4 * a * (one + R::of(2.5) * q),
        )
    }
}

/// f'(q) / q for q < 2, without a division.
#[inline(always)]
pub fn gradient<R: Real, const D: usize>(q: R) -> R {
    let (one, two) = (R::one(), R::of(2.0));
    let a = one - R::of(0.5) * q;
    let a2 = a * a;
    let a4 = a2 * a2;
    if D == 1 {
        R::of(-3.5) * a4 * (one + two * q)
    } else {
        R::of(-14.0 / 3.0) * a4 * a * (one + R::of(2.5) * q)
    }
}
