//! The incident wave of a generating layer: a sum of linear long waves that the layer relaxes
//! the state to, in place of still water (a relaxation zone, Mayer, Garapon & Sorensen 1998;
//! Jacobsen, Fuhrman & Fredsoe 2012).
//!
//! With the target S_I(x, t) a solution of the linearised shallow-water equations, the
//! deviation q - S_I obeys the same equations with the same sink, so it is absorbed exactly
//! as a wave in a plain layer is (docs/absorbing-layers.md): what the target prescribes enters
//! the domain, and what the domain sends back leaves it.
//!
//! Each component k is a long wave of amplitude a_k, angular frequency w_k, direction n_k and
//! phase p_k over the still depth H (the layer's, or the local level - z_b over a bed):
//!
//! ```text
//! eta = r(t) sum_k a_k cos(w_k / c n_k . (x - x0) - w_k t + p_k),   c = sqrt(g H),
//! v   = r(t) sum_k (c / H) a_k cos(...) n_k,
//! ```
//!
//! with x0 the layer's reference point and r(t) a ramp, (1 - cos(pi t / T_r)) / 2 up to T_r,
//! that starts the wave from rest without a front.
//!
//! Any other target (a focused group, a measured record, a solitary wave) is a [`WaveField`]:
//! sampled at the layer's particles for each sink, in one call (the Python binding's is a
//! callable `(points, t) -> (eta, velocity)`).

use std::fmt;
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::math::{Real, Vector};

/// A generating layer's target given by its values at points: the surface elevation above
/// the still level [m] and the velocity [m/s] at `points` at time `t` [s], one of each per
/// point. Called once per sink (twice a step) with the particles in the layer.
pub trait WaveField<R: Real, const D: usize>: Send + Sync {
    /// The wave at `points` at `time`; an error (a wrong shape, a failed callback) stops the
    /// run with the state before the step.
    fn sample(&self, points: &[Vector<R, D>], time: f64) -> Result<(Vec<R>, Vec<Vector<R, D>>)>;
}

/// A shared [`WaveField`]; two are equal when they are the same field.
#[derive(Clone)]
pub struct Field<R: Real, const D: usize>(pub Arc<dyn WaveField<R, D>>);

impl<R: Real, const D: usize> fmt::Debug for Field<R, D> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Field(..)")
    }
}

impl<R: Real, const D: usize> PartialEq for Field<R, D> {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl<R: Real, const D: usize> Field<R, D> {
    /// The field at `points` at `time` as wave states, checked: one finite surface and
    /// velocity per point. The surface's share by axis follows the direction of the velocity,
    /// n = v / |v| (eta n_a^2, exact for a wave travelling one way), equal shares where the
    /// velocity is zero.
    pub fn states(&self, points: &[Vector<R, D>], time: f64) -> Result<Vec<WaveState<R, D>>> {
        let (eta, velocity) = self.0.sample(points, time)?;
        if eta.len() != points.len() || velocity.len() != points.len() {
            return Err(Error::invalid(
                "incident",
                format!(
                    "the wave field returned {} surface values and {} velocities for {} points; \
                     it must return one of each per point",
                    eta.len(),
                    velocity.len(),
                    points.len()
                ),
            ));
        }
        let share = R::one() / R::of(D as f64);
        eta.iter()
            .zip(&velocity)
            .enumerate()
            .map(|(k, (&eta, &velocity))| {
                if !(eta.is_finite() && velocity.iter().all(|v| v.is_finite())) {
                    return Err(Error::invalid(
                        "incident",
                        format!(
                            "the wave field returned a non-finite value at t = {time} s, point \
                             {k} ({:?}): eta = {eta}, velocity = {:?}",
                            points[k].as_slice(),
                            velocity.as_slice()
                        ),
                    ));
                }
                let speed = velocity.norm_squared();
                let parts = if speed > R::zero() {
                    velocity.component_mul(&velocity) * (eta / speed)
                } else {
                    Vector::from_element(eta * share)
                };
                Ok(WaveState {
                    eta,
                    parts,
                    velocity,
                })
            })
            .collect()
    }
}

/// A sum of linear long waves, prescribed in a generating layer.
#[derive(Clone, Debug, PartialEq)]
pub struct Incident<R: Real, const D: usize> {
    /// Amplitudes a_k [m].
    pub amplitude: Vec<f64>,
    /// Angular frequencies w_k [rad/s].
    pub omega: Vec<f64>,
    /// Unit directions of travel n_k.
    pub direction: Vec<Vector<R, D>>,
    /// Phases p_k at the reference point and t = 0 [rad].
    pub phase: Vec<f64>,
    /// The reference point x0 [m].
    pub origin: Vector<R, D>,
    /// Ramp time T_r [s] (0: none).
    pub ramp: f64,
    /// Gravity g [m/s^2].
    pub gravity: f64,
}

/// The incident wave's state at a point: the surface, its share by axis (the parts of the
/// split layer, sum_k eta_k n_k,a^2, which add up to eta) and the velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveState<R: Real, const D: usize> {
    /// Surface elevation above the still depth [m].
    pub eta: R,
    /// eta by axis [m].
    pub parts: Vector<R, D>,
    /// Velocity [m/s].
    pub velocity: Vector<R, D>,
}

impl<R: Real, const D: usize> Incident<R, D> {
    /// Checks the components (finite, positive frequencies, unit directions, as many of each).
    pub fn validate(&self) -> Result<()> {
        let n = self.amplitude.len();
        let bad = |what: String| Err(Error::invalid("incident", what));
        if self.omega.len() != n || self.direction.len() != n || self.phase.len() != n {
            return bad(format!(
                "needs as many frequencies, directions and phases as amplitudes ({n})"
            ));
        }
        if n == 0 {
            return bad("has no wave component".into());
        }
        for k in 0..n {
            let norm = self.direction[k].norm().to_f64();
            let finite = self.amplitude[k].is_finite()
                && self.phase[k].is_finite()
                && self.omega[k].is_finite()
                && self.omega[k] > 0.0;
            if !finite || (norm - 1.0).abs() > 1e-9 {
                return bad(format!(
                    "component {k} must have a finite amplitude and phase, a frequency > 0 and \
                     a unit direction"
                ));
            }
        }
        if !(self.ramp.is_finite() && self.ramp >= 0.0) {
            return bad(format!(
                "the ramp must be a time >= 0 [s], got {}",
                self.ramp
            ));
        }
        Ok(())
    }

    /// The ramp factor r(t) in [0, 1].
    #[inline]
    pub fn ramp_at(&self, t: f64) -> f64 {
        if t >= self.ramp {
            1.0
        } else if t <= 0.0 {
            0.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * t / self.ramp).cos())
        }
    }

    /// The wave at `x` and time `t` [s] over the still depth `still` [m] (none over dry
    /// ground: zero).
    pub fn at(&self, x: &Vector<R, D>, t: f64, still: R) -> WaveState<R, D> {
        let mut out = WaveState {
            eta: R::zero(),
            parts: Vector::zeros(),
            velocity: Vector::zeros(),
        };
        let (depth, ramp) = (still.to_f64(), self.ramp_at(t));
        if depth <= 0.0 || ramp == 0.0 {
            return out;
        }
        let c = (self.gravity * depth).sqrt();
        let offset = x - self.origin;
        for k in 0..self.amplitude.len() {
            let n = &self.direction[k];
            // The phase in f64: w t reaches 1e5 rad in long runs.
            let along = offset.dot(n).to_f64();
            let w = self.omega[k];
            let eta = ramp * self.amplitude[k] * (w / c * along - w * t + self.phase[k]).cos();
            let e = R::of(eta);
            out.eta += e;
            out.parts += n.component_mul(n) * e;
            out.velocity += n * R::of(eta * c / depth);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wave(angle: f64) -> Incident<f64, 2> {
        Incident {
            amplitude: vec![0.01],
            omega: vec![2.0 * std::f64::consts::PI / 4.0],
            direction: vec![Vector::<f64, 2>::new(angle.cos(), angle.sin())],
            phase: vec![0.3],
            origin: Vector::zeros(),
            ramp: 8.0,
            gravity: 9.81,
        }
    }

    /// A long wave solves the linear equations: eta_t + H div v = 0 and v_t + g grad eta = 0,
    /// checked by central differences in x and t after the ramp.
    #[test]
    fn a_component_is_a_linear_long_wave() {
        let (w, h, g) = (wave(0.5), 1.0, 9.81);
        let (x, t, d) = (Vector::<f64, 2>::new(1.3, -0.7), 20.0, 1e-4);
        let at = |x: Vector<f64, 2>, t: f64| w.at(&x, t, h);
        let eta_t = (at(x, t + d).eta - at(x, t - d).eta) / (2.0 * d);
        let mut div = 0.0;
        let mut grad = Vector::<f64, 2>::zeros();
        for a in 0..2 {
            let mut e = Vector::<f64, 2>::zeros();
            e[a] = d;
            div += (at(x + e, t).velocity[a] - at(x - e, t).velocity[a]) / (2.0 * d);
            grad[a] = (at(x + e, t).eta - at(x - e, t).eta) / (2.0 * d);
        }
        let v_t = (at(x, t + d).velocity - at(x, t - d).velocity) / (2.0 * d);
        assert!((eta_t + h * div).abs() < 1e-8);
        assert!((v_t + grad * g).norm() < 1e-8);
        let s = at(x, t);
        assert!((s.parts.sum() - s.eta).abs() < 1e-15);
    }

    #[test]
    fn the_ramp_starts_from_rest_and_reaches_the_full_wave() {
        let w = wave(0.0);
        assert_eq!(w.ramp_at(0.0), 0.0);
        assert_eq!(w.at(&Vector::zeros(), 0.0, 1.0).eta, 0.0);
        assert!((w.ramp_at(4.0) - 0.5).abs() < 1e-15);
        assert_eq!(w.ramp_at(8.0), 1.0);
        assert_eq!(w.at(&Vector::zeros(), 3.0, 0.0).eta, 0.0);
    }

    /// A field of fixed values, `n` of each whatever the points.
    struct Fixed(Vec<f64>, Vec<Vector<f64, 2>>);

    impl WaveField<f64, 2> for Fixed {
        fn sample(&self, _: &[Vector<f64, 2>], _: f64) -> Result<(Vec<f64>, Vec<Vector<f64, 2>>)> {
            Ok((self.0.clone(), self.1.clone()))
        }
    }

    #[test]
    fn a_field_shares_its_surface_by_its_velocity_and_is_checked() {
        let points = [Vector::<f64, 2>::zeros(); 2];
        let (a, b) = (0.6f64, 0.8f64);
        let field = Field(Arc::new(Fixed(
            vec![0.01, 0.02],
            vec![Vector::<f64, 2>::new(a, b), Vector::zeros()],
        )));
        let s = field.states(&points, 1.0).unwrap();
        // eta n_a^2 along the velocity's direction; equal shares at rest; both sum to eta.
        assert!((s[0].parts - Vector::<f64, 2>::new(0.01 * a * a, 0.01 * b * b)).norm() < 1e-17);
        assert_eq!(s[1].parts, Vector::<f64, 2>::new(0.01, 0.01));
        assert!((s[0].parts.sum() - 0.01).abs() < 1e-17);
        let short = Field(Arc::new(Fixed(vec![0.0], vec![Vector::zeros(); 2])));
        assert!(short.states(&points, 0.0).is_err());
        let nan = Field(Arc::new(Fixed(
            vec![0.0, f64::NAN],
            vec![Vector::zeros(); 2],
        )));
        let message = nan.states(&points, 0.0).unwrap_err().to_string();
        assert!(
            message.contains("non-finite") && message.contains("point 1"),
            "{message}"
        );
    }

    #[test]
    fn bad_components_are_refused() {
        let mut w = wave(0.0);
        w.omega[0] = 0.0;
        assert!(w.validate().is_err());
        let mut w = wave(0.0);
        w.direction[0] *= 2.0;
        assert!(w.validate().is_err());
        let mut w = wave(0.0);
        w.phase.clear();
        assert!(w.validate().is_err());
        assert!(wave(0.2).validate().is_ok());
    }
}
