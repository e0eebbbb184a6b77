//! The time loop, in one place: leapfrog kick-drift-kick with an adaptive step, the rollback
//! of a step that diverges, and the rule that lands a run exactly on its end time.
//!
//! v^{n+1/2} = v^n + dt/2 a^n;  x^{n+1} = x^n + dt v^{n+1/2};  an evolved depth drifts with
//! the half-step velocity, A^{n+1} = A^n + dt dA/dt(x^{n+1}, v^{n+1/2}) (Stormer-Verlet for
//! the depth-velocity pair); the forces at n+1 take the predicted v* = v^{n+1/2} + dt/2 a^n
//! for the viscosity;  v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}. What happens between the drift
//! and the last kick is the scheme's ([`Scheme::evaluate`]).

use std::time::Instant;

use rayon::prelude::*;

use crate::config::Config;
use crate::engine::{Checkpoint, Engine};
use crate::error::{Error, Result};
use crate::math::{Real, Vector};
use crate::scheme::Scheme;

/// Advances `e` to exactly `until` [s] with `scheme`; returns `Ok(false)` early, at a step
/// boundary and without changing the steps, once `deadline` passes or `max_steps` steps were
/// taken (so a caller can check for interrupts, record or checkpoint between calls and get
/// the same run as one call). With `rollback`, a step that diverges leaves the state as it
/// was before it.
pub fn advance<R: Real, const D: usize>(
    e: &mut Engine<R, D>,
    scheme: &impl Scheme<R, D>,
    rollback: &mut Option<Checkpoint<R, D>>,
    until: f64,
    deadline: Option<Instant>,
    max_steps: Option<u64>,
) -> Result<bool> {
    if !until.is_finite() || until < e.time {
        return Err(Error::invalid(
            "until",
            format!(
                "must be a finite time >= the current time {} s, got {until}",
                e.time
            ),
        ));
    }
    let stop_at = max_steps.map(|n| e.steps + n);
    while e.time < until {
        let remaining = until - e.time;
        let dt = clamp_to_end(e.dt_next.to_f64(), remaining);
        // A step below the clock's resolution at the run's time scale (|t| or what is left)
        // would take more than 1e16 steps to finish: the run would never end (a run bounded
        // by `max_steps` ends anyway, and may take such steps; none may take a step of 0).
        let resolution = f64::EPSILON * e.time.abs().max(remaining);
        let progresses = dt > 0.0 && (max_steps.is_some() || dt > resolution);
        if !progresses {
            return Err(stalled(e, dt));
        }
        if let Some(split) = e.config.split {
            // The free edge's invariant bounds before the particles change, which a split
            // passes on to its daughters (none unless the domain's particles split over a
            // bed, and none needed while no particle is stretched to its split).
            let splits = !split.layers_only
                && (0..e.state.len())
                    .into_par_iter()
                    .any(|i| split.stretched(&e.state, i));
            let mut bounds = if splits {
                e.invariant_bounds(R::zero())
            } else {
                Vec::new()
            };
            let merged = crate::refinement::merge_engine(e, &split, &mut bounds);
            // The new particles' rates and the step they allow, before the step takes them.
            if crate::refinement::split_engine(e, &split, bounds) || merged {
                scheme.start(e)?;
                continue;
            }
        }
        step(e, scheme, rollback, R::of(dt))?;
        // Land exactly on `until`, whatever the rounding of the last increments.
        e.time = if dt >= remaining {
            until
        } else {
            e.time + R::of(dt).to_f64()
        };
        e.steps += 1;
        // A layer empties over hundreds of steps: every 16th step's look costs nothing
        // measurable (every step's cost 1 % of a layered 2D step).
        if let Some(absorber) = e.absorber.as_ref().filter(|_| e.steps % 16 == 0) {
            let at = (e.steps, e.time);
            absorber.check_supply(&e.state, e.config.dx, at, || emptied_advice(&e.config))?;
        }
        if deadline.is_some_and(|d| Instant::now() >= d) || stop_at.is_some_and(|n| e.steps >= n) {
            return Ok(e.time >= until);
        }
    }
    Ok(true)
}

/// What lets an emptied layer go on: splitting its stretched particles, or more of them.
fn emptied_advice<R: Real>(config: &Config<R>) -> String {
    match config.split {
        None => "let the layers refill by particle splitting (`layer_split_spacing=1.5`, the \
                 default, which this run turned off; the Riemann formulation only), or end the \
                 run before the current sets in"
            .into(),
        Some(s) if s.ratio.to_f64() >= crate::boundary::sink::EMPTIED_SPACING => format!(
            "`{}={}` lets a particle stretch beyond the limit before it splits: lower it (1.5)",
            if s.layers_only {
                "layer_split_spacing"
            } else {
                "split_spacing"
            },
            s.ratio
        ),
        Some(s) => format!(
            "particle splitting stopped at its cap (`max_particles={}`): raise it, or end the \
             run before the current sets in",
            s.max_particles
        ),
    }
}

/// One leapfrog step that leaves the state as it was if the step diverges (when `rollback`
/// is kept: `Some` after the first step, or `None` and `e.config.rollback`).
fn step<R: Real, const D: usize>(
    e: &mut Engine<R, D>,
    scheme: &impl Scheme<R, D>,
    rollback: &mut Option<Checkpoint<R, D>>,
    dt: R,
) -> Result<()> {
    if !e.config.rollback {
        return leapfrog(e, scheme, dt);
    }
    match rollback {
        // Reuse the allocations of the previous copy.
        Some(saved) => e.save_into(saved),
        None => *rollback = Some(e.checkpoint()),
    }
    let result = leapfrog(e, scheme, dt);
    if result.is_err() {
        let saved = rollback.take().expect("saved above");
        e.resume(saved);
        scheme.rebuild(e)?;
    }
    result
}

/// One leapfrog kick-drift-kick step of length `dt`.
///
/// With absorbing layers the sink is folded in as an integrating factor: for a constant
/// sigma, (eta, v) e^{sigma t} obey the undamped equations, so the leapfrog of those is exact
/// in its damping. In the original variables that places half a sink on the velocity after
/// the first kick and half before the second, and half on the depth before its drift and half
/// after, all before the forces are evaluated, so the forces see the layer as the sink leaves
/// it (docs/absorbing-layers.md, "Time stepping").
fn leapfrog<R: Real, const D: usize>(
    e: &mut Engine<R, D>,
    scheme: &impl Scheme<R, D>,
    dt: R,
) -> Result<()> {
    let half = R::of(0.5) * dt;
    // Bed friction, split: half here, half after the last kick (nothing without one).
    e.apply_friction(half);
    // The free edge's invariant bound where the front is refined (nothing otherwise), taken
    // just before the drift (after the shift and the overlap relaxation, whose changes it
    // bounds as well) and applied after the last kick; friction's halves lie outside it.
    let bounds;
    match &mut e.absorber {
        None => {
            // Particle shifting and the overlap relaxation, on the last evaluation's cloud
            // (nothing without them).
            crate::engine::shift(&mut e.state, &e.nb, &e.concentration, &e.config, dt);
            crate::engine::relax_overlap(&mut e.state, &e.nb, &e.fill, &e.config, dt);
            bounds = e.invariant_bounds(dt);
            let (domain, st) = (&e.domain, &mut e.state);
            st.x.par_iter_mut()
                .zip(st.v.par_iter_mut())
                .zip(st.accel.par_iter())
                .for_each(|((x, v), a)| {
                    kick_drift(x, v, a, dt);
                    domain.enforce(x, &mut [v]);
                });
        }
        Some(absorber) => {
            let st = &mut e.state;
            st.v.par_iter_mut()
                .zip(st.accel.par_iter())
                .for_each(|(v, a)| *v += *a * half);
            // The first half-sinks cover [t, t + dt/2] (the depth's, the whole step when the
            // scheme takes both halves before its drift): a wave's target at their middle.
            let before = scheme.depth_sink_before_drift(dt);
            let t = e.time;
            absorber.absorb_velocity(st, half, t + 0.5 * half.to_f64())?;
            absorber.absorb_depth(st, before, t + 0.5 * before.to_f64())?;
            // The lattice filter at the step's start, on the last evaluation's cloud.
            absorber.filter(st, &e.nb, &e.kernel, dt);
            crate::engine::shift(st, &e.nb, &e.concentration, &e.config, dt);
            crate::engine::relax_overlap(st, &e.nb, &e.fill, &e.config, dt);
            let inside = Some(absorber.inside.as_slice());
            bounds = crate::engine::invariant_bounds(st, &e.nb, &e.kernel, &e.config, inside, dt);
            let domain = &e.domain;
            st.x.par_iter_mut()
                .zip(st.v.par_iter_mut())
                .for_each(|(x, v)| {
                    *x += *v * dt;
                    domain.enforce(x, &mut [v]);
                });
            // A particle crosses the domain's edge in the drift, with the water it has then:
            // the depth sink's second half (in the scheme's evaluation) already acts on it on
            // its new side. (Counted after the evaluation, the budget was off by that half
            // sink on every particle a mean flow carried into a layer: 3e-5 m^2 in 10 s of
            // a dam break through layers.)
            absorber.track_crossings(&st.x, &st.mass);
        }
    }
    scheme.evaluate(e, dt)?;
    let st = &mut e.state;
    st.v.par_iter_mut()
        .zip(st.accel.par_iter())
        .for_each(|(v, a)| *v += *a * half);
    if let Some(switch) = e.config.switch {
        switch.advance_all(st, e.config.gravity, dt);
    }
    e.clip_invariants(&bounds);
    e.apply_friction(half);
    if let Some(absorber) = &mut e.absorber {
        absorber.end_step();
    }
    e.check_state()
}

/// First half kick and drift of one particle.
/// The error for a time step that no longer advances the clock at the run's time scale
/// (zero, non-finite, or below its resolution): the run would loop forever. Names the particle
/// with the largest acceleration, which is what shrank the step.
fn stalled<R: Real, const D: usize>(e: &Engine<R, D>, dt: f64) -> Error {
    let st = &e.state;
    let particle = (0..st.accel.len())
        .max_by(|&a, &b| {
            let (na, nb) = (st.accel[a].norm(), st.accel[b].norm());
            na.partial_cmp(&nb).unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(0);
    Error::Diverged {
        step: e.steps + 1,
        time: e.time,
        particle,
        quantity: "acceleration",
        value: st
            .accel
            .get(particle)
            .map_or(f64::NAN, |a| a.norm().to_f64()),
        advice: format!(
            "the time step fell to {dt:e} s, which no longer advances the clock at t = {} s \
             (below its resolution for a run of this length), so the run would never end; {}",
            e.time,
            e.divergence_advice()
        ),
    }
}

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
