//! The M4 cubic B-spline (Monaghan & Lattanzio 1985): f(q) = 1 - 3/2 q^2 + 3/4 q^3 for
//! q < 1, (2 - q)^3 / 4 for 1 <= q < 2. Cheap; prone to pairing at h/dx > 1.5.

use crate::math::Real;

/// Normalisation sigma_D.
pub fn norm(dim: usize) -> f64 {
    match dim {
        1 => 2.0 / 3.0,
        _ => 10.0 / (7.0 * std::f64::consts::PI),
    }
}

/// f(q) and f'(q) for q < 2.
#[inline(always)]
pub fn shape<R: Real>(q: R) -> (R, R) {
    let (one, two) = (R::one(), R::of(2.0));
    if q < one {
        let q2 = q * q;
        (
            one - R::of(1.5) * q2 + R::of(0.75) * q2 * q,
            q * (R::of(-3.0) + R::of(2.25) * q),
        )
    } else {
        let a = two - q;
        (R::of(0.25) * a * a * a, R::of(-0.75) * a * a)
    }
}

/// f'(q) / q for q < 2 (a division only in the outer part).
#[inline(always)]
pub fn gradient<R: Real>(q: R) -> R {
    if q < R::one() {
        R::of(-3.0) + R::of(2.25) * q
    } else {
        let a = R::of(2.0) - q;
        R::of(-0.75) * a * a / q
    }
}
