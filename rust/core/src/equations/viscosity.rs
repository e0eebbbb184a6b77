//! Artificial viscosity Pi_ij, added to the pressure term of compressing pairs only.
//!
//! Each form is a type, so a pair loop is compiled once per form and a scene without viscosity
//! pays nothing for it ([`NoViscosity`] folds away).

use rayon::prelude::*;

use crate::equations::riemann::Matrix;
use crate::math::{Real, Vector};
use crate::particles::State;

/// A pairwise viscous term. `vr` = v_ij . x_ij, `r2` = |x_ij|^2, and the barred quantities are
/// pair averages: smoothing length, wave speed, depth and coefficient alpha.
pub trait Viscosity<R: Real>: Copy + Send + Sync {
    /// Pi_ij [m/s^2], zero for separating pairs (`vr >= 0`).
    fn pi(&self, vr: R, r2: R, h: R, c: R, depth: R, alpha: R) -> R;
}

/// No artificial viscosity.
#[derive(Clone, Copy, Debug)]
pub struct NoViscosity;

impl<R: Real> Viscosity<R> for NoViscosity {
    #[inline(always)]
    fn pi(&self, _: R, _: R, _: R, _: R, _: R, _: R) -> R {
        R::zero()
    }
}

/// Monaghan (1992): Pi = -alpha c mu / A with mu = h v_ij.x_ij / (r^2 + 0.01 h^2).
#[derive(Clone, Copy, Debug)]
pub struct Monaghan;

impl<R: Real> Viscosity<R> for Monaghan {
    #[inline(always)]
    fn pi(&self, vr: R, r2: R, h: R, c: R, depth: R, alpha: R) -> R {
        // Branch-free: the sign of v_ij . x_ij is a coin toss in a wave, and a mispredicted
        // branch per pair costs more than the arithmetic.
        // -alpha c mu / A with mu = h min(vr, 0) / (r^2 + 0.01 h^2), with one division.
        -alpha * c * h * vr.min(R::zero()) / ((r2 + R::of(0.01) * h * h) * depth)
    }
}

/// Lax-Friedrichs (Riemann-type) flux of Ata & Soulaimani (2005), PySPH's default for shallow
/// water: Pi = -c v_ij.x_ij / (A sqrt(r^2 + 0.01 h^2)). It has no coefficient; `alpha` (the
/// switch's value, 1 without a switch) scales it.
#[derive(Clone, Copy, Debug)]
pub struct LaxFriedrichs;

impl<R: Real> Viscosity<R> for LaxFriedrichs {
    #[inline(always)]
    fn pi(&self, vr: R, r2: R, h: R, c: R, depth: R, alpha: R) -> R {
        -alpha * c * vr.min(R::zero()) / (depth * (r2 + R::of(0.01) * h * h).sqrt())
    }
}

/// How a pair's viscosity sees the velocity difference.
pub trait Jump<R: Real, const D: usize>: Copy + Send + Sync {
    /// The velocity jump between entries `k` and `j` (velocities `vk`, `vj`, `r` = x_k - x_j).
    fn jump(
        &self,
        k: usize,
        j: usize,
        vk: &Vector<R, D>,
        vj: &Vector<R, D>,
        r: &Vector<R, D>,
    ) -> Vector<R, D>;
}

/// The plain difference v_k - v_j: the viscosity acts on every compressing pair.
#[derive(Clone, Copy, Debug)]
pub struct Plain;

impl<R: Real, const D: usize> Jump<R, D> for Plain {
    #[inline(always)]
    fn jump(
        &self,
        _: usize,
        _: usize,
        vk: &Vector<R, D>,
        vj: &Vector<R, D>,
        _: &Vector<R, D>,
    ) -> Vector<R, D> {
        vk - vj
    }
}

/// The jump between the two sides' linear reconstructions at the pair's midpoint, each
/// side's increment limited by minmod against the pair's own difference (Frontiere, Raskin &
/// Owen 2017; Rosswog 2020): zero for a linear velocity field, the whole difference for
/// grid-scale noise and at a bore. The viscosity then spares smooth flow and keeps damping
/// what a lattice or a front excites.
#[derive(Clone, Copy, Debug)]
pub struct Reconstructed<'a, R: Real, const D: usize> {
    /// Each cloud entry's velocity gradient d(v_a)/d(x_b).
    pub grad: &'a [Matrix<R, D>],
}

impl<R: Real, const D: usize> Jump<R, D> for Reconstructed<'_, R, D> {
    #[inline(always)]
    fn jump(
        &self,
        k: usize,
        j: usize,
        vk: &Vector<R, D>,
        vj: &Vector<R, D>,
        r: &Vector<R, D>,
    ) -> Vector<R, D> {
        // Increments from each side to the midpoint along x_j - x_k = -r.
        let (sk, sj) = (-(self.grad[k] * r), -(self.grad[j] * r));
        let delta = vj - vk;
        let half = R::of(0.5);
        Vector::<R, D>::from_fn(|a, _| {
            let left = vk[a] + half * minmod(sk[a], delta[a]);
            let right = vj[a] - half * minmod(sj[a], delta[a]);
            left - right
        })
    }
}

/// Minmod of two slopes: the smaller in size if they agree in sign, else zero.
#[inline(always)]
pub fn minmod<R: Real>(a: R, b: R) -> R {
    if a * b <= R::zero() {
        R::zero()
    } else if a.abs() < b.abs() {
        a
    } else {
        b
    }
}

/// Morris & Monaghan (1997) switch: each particle's alpha relaxes to `alpha_min` over
/// tau = h / (decay c) and grows where the flow compresses,
/// d alpha/dt = -(alpha - alpha_min)/tau + max(-div v, 0)(alpha_max - alpha).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorrisMonaghan<R> {
    /// Floor of alpha (0 lets smooth waves travel undamped).
    pub alpha_min: R,
    /// Ceiling of alpha, reached in bores.
    pub alpha_max: R,
    /// Decay constant l in tau = h / (l c); 0.1-0.2 in the literature.
    pub decay: R,
}

impl<R: Real> MorrisMonaghan<R> {
    /// One implicit-Euler step of the switch equation (unconditionally stays in
    /// [alpha_min, alpha_max]).
    #[inline]
    pub fn advance(&self, alpha: R, div_v: R, h: R, c: R, dt: R) -> R {
        let source = (-div_v).max(R::zero());
        let inv_tau = self.decay * c / h;
        (alpha + dt * (self.alpha_min * inv_tau + source * self.alpha_max))
            / (R::one() + dt * (inv_tau + source))
    }
}

impl<R: Real> MorrisMonaghan<R> {
    /// Advances every particle's alpha over `dt` from its div v, h and wave speed
    /// sqrt(g A).
    pub fn advance_all<const D: usize>(&self, st: &mut State<R, D>, gravity: R, dt: R) {
        st.alpha
            .par_iter_mut()
            .zip(st.div_v.par_iter())
            .zip(st.h.par_iter().zip(st.depth.par_iter()))
            .for_each(|((alpha, div_v), (h, depth))| {
                *alpha = self.advance(*alpha, *div_v, *h, (gravity * *depth).sqrt(), dt);
            });
    }
}

/// Runs `$body` with `$v` bound to the viscosity type `$kind` names: one monomorphised pair
/// loop per viscosity, chosen once per evaluation.
macro_rules! with_viscosity {
    ($kind:expr, $v:ident => $body:expr) => {
        match $kind {
            $crate::config::ViscosityKind::None => {
                let $v = $crate::equations::viscosity::NoViscosity;
                $body
            }
            $crate::config::ViscosityKind::Monaghan => {
                let $v = $crate::equations::viscosity::Monaghan;
                $body
            }
            $crate::config::ViscosityKind::LaxFriedrichs => {
                let $v = $crate::equations::viscosity::LaxFriedrichs;
                $body
            }
        }
    };
}
pub(crate) use with_viscosity;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_compressing_pairs_are_damped() {
        for vr in [0.0, 0.5] {
            assert_eq!(Monaghan.pi(vr, 1.0, 1.0, 3.0, 1.0, 1.0), 0.0);
            assert_eq!(LaxFriedrichs.pi(vr, 1.0, 1.0, 3.0, 1.0, 1.0), 0.0);
        }
        assert!(Monaghan.pi(-0.5, 1.0, 1.0, 3.0, 1.0, 1.0) > 0.0);
        assert!(LaxFriedrichs.pi(-0.5_f64, 1.0, 1.0, 3.0, 1.0, 1.0) > 0.0);
    }

    #[test]
    fn switch_relaxes_to_floor_and_rises_under_compression() {
        let s = MorrisMonaghan {
            alpha_min: 0.0,
            alpha_max: 1.0,
            decay: 0.2,
        };
        let mut a = 1.0;
        for _ in 0..1000 {
            a = s.advance(a, 0.0, 0.1, 3.0, 0.01);
        }
        assert!(a < 1e-6);
        for _ in 0..1000 {
            a = s.advance(a, -100.0, 0.1, 3.0, 0.01);
        }
        assert!(a > 0.9 && a <= 1.0);
    }
}
