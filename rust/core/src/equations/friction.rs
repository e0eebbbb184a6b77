//! Manning's bed friction, dv/dt = -g n^2 |v| v / A^(4/3).
//!
//! The friction is split off the step (half before the leapfrog's first kick, half after its
//! last) and each part integrated exactly: at a fixed depth the speed obeys du/dt = -k u^2 with
//! k = g n^2 / A^(4/3), so u(dt) = u / (1 + k u dt), and the direction does not change. The
//! update only ever shrinks the velocity, never reverses it, and stays stable however large k
//! grows as the depth goes to zero (it is the semi-implicit scheme of the shallow-water codes,
//! here exact rather than linearised).

use crate::math::{Real, Vector};

/// The velocity `v` [m/s] after `dt` [s] of Manning friction at depth `depth` [m] with
/// roughness `n` [s/m^(1/3)] and gravity `g` [m/s^2].
#[inline]
pub fn manning<R: Real, const D: usize>(
    v: Vector<R, D>,
    depth: R,
    n: R,
    g: R,
    dt: R,
) -> Vector<R, D> {
    let k = g * n * n / depth.powf(R::of(4.0 / 3.0));
    v / (R::one() + k * v.norm() * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manning_friction_is_exact_for_a_uniform_current_and_never_reverses_it() {
        let (u0, depth, n, g) = (1.0, 0.5, 0.03, 9.81);
        let k = g * n * n / f64::powf(depth, 4.0 / 3.0);
        let mut v = Vector::<f64, 2>::new(0.6 * u0, -0.8 * u0);
        for _ in 0..1000 {
            v = manning(v, depth, n, g, 0.01);
        }
        let exact = u0 / (1.0 + k * u0 * 10.0);
        assert!((v.norm() - exact).abs() < 1e-12 * exact);
        assert!((v[0] / v[1] + 0.75).abs() < 1e-12);
        // A vanishing depth stops the flow without overshoot.
        let v = manning(Vector::<f64, 1>::new(3.0), 1e-12, 0.03, g, 1.0);
        assert!(v[0] > 0.0 && v[0] < 1e-6);
    }
}
