//! Leapfrog kick-drift-kick with an adaptive step (the pieces `Simulation::step` assembles).
//!
//! v^{n+1/2} = v^n + dt/2 a^n;  x^{n+1} = x^n + dt v^{n+1/2};  an evolved depth drifts with
//! the half-step velocity, A^{n+1} = A^n + dt dA/dt(x^{n+1}, v^{n+1/2}) (Stormer-Verlet for
//! the depth-velocity pair); the forces at n+1 take the predicted v* = v^{n+1/2} + dt/2 a^n
//! for the viscosity;  v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}.

use crate::math::{Real, Vector};

/// First half kick and drift of one particle.
#[inline(always)]
pub fn kick_drift<R: Real, const D: usize>(
    x: &mut Vector<R, D>,
    v: &mut Vector<R, D>,
    a: &Vector<R, D>,
    dt: R,
) {
    *v += *a * (R::of(0.5) * dt);
    *x += *v * dt;
}

/// The largest stable step of one particle: the CFL limit dt = cfl h / (c + |v|) and the
/// acceleration limit dt = 0.25 sqrt(h / |a|) (Monaghan 1992).
#[inline]
pub fn stable_dt<R: Real, const D: usize>(
    cfl: R,
    h: R,
    c: R,
    v: &Vector<R, D>,
    a: &Vector<R, D>,
) -> R {
    let courant = cfl * h / (c + v.norm());
    let a = a.norm();
    if a > R::zero() {
        courant.min(R::of(0.25) * (h / a).sqrt())
    } else {
        courant
    }
}

/// The step to take with `remaining` time left: the whole rest if `dt` reaches it, half of it
/// if `dt` would leave a sliver shorter than half a step, else `dt`.
pub fn clamp_to_end(dt: f64, remaining: f64) -> f64 {
    if dt >= remaining {
        remaining
    } else if dt > 0.5 * remaining {
        0.5 * remaining
    } else {
        dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_land_exactly_on_the_end() {
        let mut t = 0.0;
        let end = 1.0;
        let mut n = 0;
        while t < end {
            let dt = clamp_to_end(0.3, end - t);
            t = if dt >= end - t { end } else { t + dt };
            n += 1;
        }
        assert_eq!(t, end);
        assert_eq!(n, 4);
    }

    #[test]
    fn leapfrog_is_second_order_on_a_harmonic_oscillator() {
        // x'' = -x; error at t = 1 must fall by ~4 when dt halves.
        let error = |dt: f64| {
            let (mut x, mut v) = (Vector::<f64, 1>::new(1.0), Vector::<f64, 1>::new(0.0));
            let mut a = -x;
            for _ in 0..(1.0 / dt).round() as usize {
                kick_drift(&mut x, &mut v, &a, dt);
                a = -x;
                v += a * (0.5 * dt);
            }
            (x[0] - 1f64.cos()).abs()
        };
        let ratio = error(0.01) / error(0.005);
        assert!((ratio - 4.0).abs() < 0.2, "ratio {ratio}");
    }
}
