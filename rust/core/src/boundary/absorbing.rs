//! Absorbing layers (Molteni, Grammauta & Vitanza 2013, after Modave et al. 2010): in a strip
//! added outside the physical domain the shallow-water equations get the sink
//!
//! ```text
//! dc/dt = ... - sigma(x) (c - c_out),    dv/dt = ... - sigma(x) (v - v_out),    c = sqrt(g A)
//! ```
//!
//! Damping both fields with the same sigma is the matched form: the characteristic variables
//! v_n +- 2c decouple and each decays as exp(-int sigma dx / |v_n +- c|) without feeding the
//! other (docs/absorbing-layers.md). To first order in A - A_out the depth's sink is the
//! paper's, dA/dt = -sigma (A - A_out); relaxing the wave speed rather than the depth keeps
//! the invariants apart at any amplitude, so a bore or a rarefaction (a simple wave) enters
//! the layer without a reflected wave of second order. The sink is integrated exactly over
//! a step, (c - c_out) <- (c - c_out) exp(-sigma dt), so no sigma, however large, limits dt.

use super::incident::{Field, Incident, WaveState};
use crate::error::{Error, Result};
use crate::math::{Real, Vector};

/// The factor on the depth's decayed deviation that makes the sink relax the wave speed
/// c = sqrt(g A) at the velocity's rate instead of the depth: with `decay` = exp(-sigma dt),
/// sqrt(A') - sqrt(A_t) = (sqrt(A) - sqrt(A_t)) decay, that is
/// A' - A_t = (A - A_t) decay (sqrt(A') + sqrt(A_t)) / (sqrt(A) + sqrt(A_t)).
/// The Riemann invariants v_n +- 2c then relax each at its own rate without feeding the
/// other, at any amplitude (docs/absorbing-layers.md, the invariant form); to first order
/// in A - A_t the factor is 1, the paper's sink.
#[inline]
fn celerity_factor<R: Real>(depth: R, target: R, decay: R) -> R {
    let (s, t) = (depth.max(R::zero()).sqrt(), target.max(R::zero()).sqrt());
    if s + t <= R::zero() {
        return R::one();
    }
    let relaxed = t + (s - t) * decay;
    (relaxed + t) / (s + t)
}

/// Damping coefficient sigma(xi) across a layer of width L; xi is the distance into it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile<R> {
    /// sigma = sigma_max.
    Constant {
        /// [1/s]
        sigma_max: R,
    },
    /// sigma = sigma_max (xi/L)^order (order 1 = linear).
    Polynomial {
        /// Exponent n >= 0.
        order: R,
        /// [1/s]
        sigma_max: R,
    },
    /// sigma = c / (L - xi) (Bermudez et al. 2007); infinite integral, singular at the wall.
    Hyperbolic {
        /// Wave speed sqrt(g H_out) [m/s].
        c: R,
    },
    /// sigma = c / (L - xi) - c / L (Modave et al. 2010, 2014): zero at the inner edge.
    ShiftedHyperbolic {
        /// Wave speed sqrt(g H_out) [m/s].
        c: R,
    },
}

impl<R: Real> Profile<R> {
    /// sigma at depth `xi` into a layer of `width` [1/s]; the hyperbolas are capped where
    /// L - xi < 1e-9 L (the value there is already 1e9 c/L: the sink is complete).
    #[inline]
    pub fn sigma(&self, xi: R, width: R) -> R {
        let xi = xi.max(R::zero()).min(width);
        match *self {
            Profile::Constant { sigma_max } => sigma_max,
            Profile::Polynomial { order, sigma_max } => sigma_max * (xi / width).powf(order),
            Profile::Hyperbolic { c } => c / (width - xi).max(R::of(1e-9) * width),
            Profile::ShiftedHyperbolic { c } => {
                c / (width - xi).max(R::of(1e-9) * width) - c / width
            }
        }
    }
}

/// How sigma combines where two layers overlap (2D corners).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CornerRule {
    /// sigma = sigma_x + sigma_y: a diagonal ray is damped by both layers.
    Sum,
    /// sigma = max(sigma_x, sigma_y).
    Max,
}

/// One absorbing layer on one side of the box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layer<R: Real, const D: usize> {
    /// Axis normal to the layer.
    pub axis: usize,
    /// Whether it is on the high side of the axis.
    pub high: bool,
    /// Coordinate of the inner edge (the physical domain's side) [m].
    pub inner: R,
    /// Width L [m]; the outer edge, at `inner +- width`, is a wall.
    pub width: R,
    /// sigma across the layer.
    pub profile: Profile<R>,
    /// Depth the sink relaxes to, A_out [m].
    pub depth_out: R,
    /// Velocity the sink relaxes to, v_out [m/s].
    pub velocity_out: Vector<R, D>,
    /// Whether the sink acts on the depth.
    pub damp_depth: bool,
    /// Whether the sink acts on the velocity.
    pub damp_velocity: bool,
}

impl<R: Real, const D: usize> Layer<R, D> {
    /// Distance of `x` into the layer (negative outside it) [m].
    #[inline(always)]
    pub fn depth_into(&self, x: &Vector<R, D>) -> R {
        if self.high {
            x[self.axis] - self.inner
        } else {
            self.inner - x[self.axis]
        }
    }
}

/// The layers of a scene and the physical domain they surround.
#[derive(Clone, Debug, PartialEq)]
pub struct Layers<R: Real, const D: usize> {
    /// The layers (at most one per side).
    pub layers: Vec<Layer<R, D>>,
    /// How overlapping layers combine.
    pub corners: CornerRule,
    /// Low corner of the physical domain [m].
    pub lo: Vector<R, D>,
    /// High corner of the physical domain [m].
    pub hi: Vector<R, D>,
    /// Split-field (Berenger) form: the layer normal to axis a damps only the velocity
    /// component a and the part of the depth fed by d(v_a)/d(x_a). Matched at every angle of
    /// incidence in the continuum; the unsplit sponge is matched only at normal incidence.
    pub split: bool,
    /// Split form only: the fraction beta of a layer's sigma that also damps the other axes'
    /// depth parts and velocity components. 0 is Berenger's split layer, which is only weakly
    /// well-posed (in 2D its tangential parts slowly grow noise); 1 is the unsplit sponge with
    /// summed corners.
    pub tangential: R,
    /// The lattice filter's rate as a share beta of the layers' own sigma (0: none): in a
    /// layer each particle's velocity and surface relax to their kernel mean over its
    /// neighbours at beta sigma ([`crate::boundary::filter`]). It damps the lattice's
    /// shortest waves, which grew in the pure split layer over long 2D runs, and a long
    /// wave by O((k h)^2) of beta sigma only.
    pub filter: R,
    /// Split form only: the share beta of the layers' own sigma that damps the slowly
    /// varying part of the velocity along a layer (0: none). An absorbed oblique wave hands
    /// the layer its along-layer momentum, which the split layer (damping only the normal
    /// velocity) kept as a mean current growing with a^2 over long runs. Each particle's
    /// along-layer deviation from the target is low-passed over `drift_time` (the state's
    /// `drift` column) and the sink acts on that: the mean current decays, a wave of period
    /// T feels beta sigma T / (2 pi drift_time) of it, out of phase.
    pub drift: R,
    /// The low-pass time of the drift sink [s] (used when `drift` > 0).
    pub drift_time: R,
    /// Over a bed, the still-water level [m]: each particle's sink then relaxes to its own
    /// still depth, level - z_b, and its sigma scales with its wave speed there,
    /// sigma sqrt((level - z_b) / depth_out) (the profile is resolved for depth_out, the
    /// still depth at the layer's inner edge). None over a flat bed.
    pub level: Option<R>,
    /// The incident wave each layer generates (by index into `layers`), or none: a
    /// generating layer relaxes to still water plus its wave (see [`Incident`]). Empty when
    /// no layer generates.
    pub incident: Vec<Option<Incident<R, D>>>,
    /// The wave field each layer generates from instead (by index into `layers`; see
    /// [`Field`]), sampled at its particles for each sink. Empty when no layer has one.
    pub fields: Vec<Option<Field<R, D>>>,
}

/// What a generating layer relaxes to during one sink: the time [s] at the middle of the
/// interval it covers, and the layers' wave fields sampled then (by layer, at each particle;
/// empty for a layer without a field).
#[derive(Clone, Copy, Debug)]
pub struct Target<'a, R: Real, const D: usize> {
    /// The time [s].
    pub time: f64,
    /// Sampled fields, by layer then particle.
    pub sampled: &'a [Vec<WaveState<R, D>>],
}

impl<R: Real, const D: usize> Target<'_, R, D> {
    /// Analytic waves only, at `time` [s].
    pub fn at_time(time: f64) -> Self {
        Target { time, sampled: &[] }
    }
}

/// The sink at one point: combined sigma and the dominant layer's outer state.
#[derive(Clone, Copy, Debug)]
pub struct Sink<R: Real, const D: usize> {
    /// Combined sigma [1/s].
    pub sigma: R,
    /// The layer with the largest sigma here.
    pub layer: usize,
}

impl<R: Real, const D: usize> Layers<R, D> {
    /// Checks widths, profiles and outer states.
    pub fn validate(&self) -> Result<()> {
        for (k, l) in self.layers.iter().enumerate() {
            let name = crate::boundary::SIDE_NAMES[l.axis][l.high as usize];
            let arg = |what: &str| format!("boundaries['{name}'].{what}");
            if !(l.width.is_finite() && l.width > R::zero()) {
                return Err(Error::invalid(
                    arg("width"),
                    format!("must be > 0, got {}", l.width),
                ));
            }
            if self.layers[..k]
                .iter()
                .any(|o| o.axis == l.axis && o.high == l.high)
            {
                return Err(Error::invalid(arg("width"), "two layers on one side"));
            }
            let ok = match l.profile {
                Profile::Constant { sigma_max } => sigma_max.is_finite() && sigma_max >= R::zero(),
                Profile::Polynomial { order, sigma_max } => {
                    sigma_max.is_finite() && sigma_max >= R::zero() && order >= R::zero()
                }
                Profile::Hyperbolic { c } | Profile::ShiftedHyperbolic { c } => {
                    c.is_finite() && c > R::zero()
                }
            };
            if !ok {
                return Err(Error::invalid(
                    arg("sigma_max"),
                    format!(
                        "sigma_max and order must be finite and >= 0: {:?}",
                        l.profile
                    ),
                ));
            }
            if !(l.depth_out.is_finite() && l.depth_out > R::zero()) {
                return Err(Error::invalid(
                    arg("depth_out"),
                    format!("must be > 0, got {}", l.depth_out),
                ));
            }
            if !l.velocity_out.iter().all(|v| v.is_finite()) {
                return Err(Error::invalid(arg("velocity_out"), "must be finite"));
            }
            if l.velocity_out[l.axis] != R::zero() {
                return Err(Error::invalid(
                    arg("velocity_out"),
                    "the component normal to the layer must be 0: the layer's outer edge is \
                     a wall, which no current can cross; a current along the layer is allowed",
                ));
            }
            if let Some(Some(wave)) = self.incident.get(k) {
                wave.validate().map_err(|e| match e {
                    Error::InvalidArgument { message, .. } => {
                        Error::invalid(arg("incident"), message)
                    }
                    other => other,
                })?;
            }
        }
        if !(self.filter.is_finite() && self.filter >= R::zero()) {
            return Err(Error::invalid(
                "filter",
                format!(
                    "must be finite and >= 0 (a share of sigma), got {}",
                    self.filter
                ),
            ));
        }
        if !(self.drift.is_finite() && self.drift >= R::zero()) {
            return Err(Error::invalid(
                "drift",
                format!(
                    "must be finite and >= 0 (a share of sigma), got {}",
                    self.drift
                ),
            ));
        }
        if self.drift > R::zero() && !(self.drift_time.is_finite() && self.drift_time > R::zero()) {
            return Err(Error::invalid(
                "drift_time",
                format!(
                    "must be a finite time > 0 [s] for the drift sink, got {}",
                    self.drift_time
                ),
            ));
        }
        if !self.incident.is_empty() && self.incident.len() != self.layers.len() {
            return Err(Error::invalid(
                "incident",
                "needs one entry (a wave or none) per layer",
            ));
        }
        if !self.fields.is_empty() && self.fields.len() != self.layers.len() {
            return Err(Error::invalid(
                "incident",
                "needs one wave field entry (a field or none) per layer",
            ));
        }
        for (k, field) in self.fields.iter().enumerate() {
            if field.is_some() && matches!(self.incident.get(k), Some(Some(_))) {
                return Err(Error::invalid(
                    "incident",
                    format!("layer {k} has both a wave and a wave field; give one"),
                ));
            }
        }
        Ok(())
    }

    /// Whether `x` lies in the physical domain (not in a layer).
    #[inline(always)]
    pub fn in_domain(&self, x: &Vector<R, D>) -> bool {
        (0..D).all(|a| x[a] >= self.lo[a] && x[a] <= self.hi[a])
    }

    /// Whether `x` is in a layer or within `margin` of one.
    #[inline(always)]
    pub fn near(&self, x: &Vector<R, D>, margin: R) -> bool {
        self.layers.iter().any(|l| l.depth_into(x) > -margin)
    }

    /// The sink at `x`, or `None` outside every layer.
    #[inline]
    pub fn sink(&self, x: &Vector<R, D>) -> Option<Sink<R, D>> {
        let mut out: Option<Sink<R, D>> = None;
        let mut strongest = R::zero();
        for (k, l) in self.layers.iter().enumerate() {
            let xi = l.depth_into(x);
            if xi <= R::zero() {
                continue;
            }
            let s = l.profile.sigma(xi, l.width);
            let combined = match (out, self.corners) {
                (None, _) => s,
                (Some(o), CornerRule::Sum) => o.sigma + s,
                (Some(o), CornerRule::Max) => o.sigma.max(s),
            };
            let layer = if out.is_none() || s > strongest {
                strongest = s;
                k
            } else {
                out.map_or(k, |o| o.layer)
            };
            out = Some(Sink {
                sigma: combined,
                layer,
            });
        }
        out
    }

    /// The layer whose sink is strongest at `x` (on the bed `bed`) and the still depth it
    /// relaxes to there, or `None` outside every layer.
    pub fn still_depth(&self, x: &Vector<R, D>, bed: Option<R>) -> Option<(usize, R)> {
        let sink = self.sink(x)?;
        Some((sink.layer, self.local(&self.layers[sink.layer], bed).0))
    }

    /// Per-axis sigma at `x` for the split form (with the `tangential` share of the other
    /// axes' sigma), and which layer sets each axis' outer state.
    #[inline]
    pub fn sigma_axes(&self, x: &Vector<R, D>) -> ([R; D], [usize; D]) {
        self.sigma_axes_with(x, self.tangential)
    }

    /// [`Layers::sigma_axes`] with a given tangential share.
    #[inline]
    pub fn sigma_axes_with(&self, x: &Vector<R, D>, tangential: R) -> ([R; D], [usize; D]) {
        let mut own = [R::zero(); D];
        let mut layer = [usize::MAX; D];
        for (k, l) in self.layers.iter().enumerate() {
            let xi = l.depth_into(x);
            if xi > R::zero() {
                own[l.axis] += l.profile.sigma(xi, l.width);
                layer[l.axis] = k;
            }
        }
        if D == 1 || tangential == R::zero() {
            return (own, layer);
        }
        let mut sigma = own;
        let mut outer = layer;
        for b in 0..D {
            let mut strongest = R::zero();
            for a in 0..D {
                if a != b && layer[a] != usize::MAX {
                    sigma[b] += tangential * own[a];
                    if layer[b] == usize::MAX && own[a] > strongest {
                        strongest = own[a];
                        outer[b] = layer[a];
                    }
                }
            }
        }
        (sigma, outer)
    }

    /// The depth sink over `dt` on one particle, integrated exactly; returns its new water
    /// volume (the particle keeps its area, so its volume follows its depth). With split
    /// layers `parts` are its depth parts (summing to the depth): each part relaxes with its
    /// own axis' sigma. Outside every layer the parts are rebalanced, which changes nothing
    /// there (only their sum enters the dynamics) and lets a particle enter a layer with the
    /// split its flow gives ([`Layers::rebalanced`]).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn apply_depth(
        &self,
        x: &Vector<R, D>,
        v: &Vector<R, D>,
        depth: &mut R,
        parts: Option<&mut Vector<R, D>>,
        mass: R,
        dt: R,
        bed: Option<R>,
        target: &Target<'_, R, D>,
        i: usize,
    ) -> R {
        let new_depth = match parts {
            Some(q) => {
                let (sigma, layer) = self.sigma_axes(x);
                let share = R::one() / R::of(D as f64);
                if layer.iter().all(|&k| k == usize::MAX) {
                    *q = self.rebalanced(x, v, *depth, bed);
                    return mass;
                }
                // The axes of one layer share its wave: evaluated once per layer.
                let mut last = (usize::MAX, None);
                for a in 0..D {
                    if layer[a] != usize::MAX && self.layers[layer[a]].damp_depth {
                        let l = &self.layers[layer[a]];
                        let (still, scale) = self.local(l, bed);
                        let wave = self.wave_cached(&mut last, layer[a], x, target, i, still);
                        let part = still * share + wave.map_or(R::zero(), |w| w.parts[a]);
                        let whole = still + wave.map_or(R::zero(), |w| w.eta);
                        let decay = (-sigma[a] * scale * dt).exp();
                        q[a] = part + (q[a] - part) * decay * celerity_factor(*depth, whole, decay);
                    }
                }
                q.sum()
            }
            None => {
                let Some(sink) = self.sink(x) else {
                    return mass;
                };
                let l = &self.layers[sink.layer];
                if !l.damp_depth {
                    return mass;
                }
                let (still, scale) = self.local(l, bed);
                let wave = self.wave(sink.layer, x, target, i, still);
                let target = still + wave.map_or(R::zero(), |w| w.eta);
                let decay = (-sink.sigma * scale * dt).exp();
                target + (*depth - target) * decay * celerity_factor(*depth, target, decay)
            }
        };
        let new_mass = mass * (new_depth / *depth);
        *depth = new_depth;
        new_mass
    }

    /// The depth parts of a particle outside every layer, at `x` with velocity `v` and depth
    /// `depth` over the bed `bed`: the still depth H of the nearest layer shared equally, and
    /// the disturbance A - H along the flow, q_a = H / D + (A - H) v_a^2 / |v|^2 (equally at
    /// rest). A plane wave of direction n has exactly these parts, n_a^2 of its disturbance
    /// each (its parts evolve by -H d(v_a)/d(x_a)); a bore or a current entering a layer
    /// brings its rise in the part its layer damps, where an equal split left the rest to
    /// the weak tangential share and the layer reflected (8 % of a 2D planar bore).
    fn rebalanced(
        &self,
        x: &Vector<R, D>,
        v: &Vector<R, D>,
        depth: R,
        bed: Option<R>,
    ) -> Vector<R, D> {
        let share = R::one() / R::of(D as f64);
        let nearest = self.layers.iter().max_by(|a, b| {
            a.depth_into(x)
                .to_f64()
                .total_cmp(&b.depth_into(x).to_f64())
        });
        let Some(l) = nearest else {
            return Vector::from_element(depth * share);
        };
        let still = self.local(l, bed).0;
        let speed2 = v.norm_squared();
        let along = if speed2 > R::zero() {
            v.component_mul(v) / speed2
        } else {
            Vector::from_element(share)
        };
        Vector::from_element(still * share) + along * (depth - still)
    }

    /// Whether the particles carry a `drift` column: split layers in 2D with a drift sink.
    pub fn tracks_drift(&self) -> bool {
        self.split && D > 1 && self.drift > R::zero()
    }

    /// The velocity sink over `dt` on one particle, integrated exactly: the split form damps
    /// each component with its own axis' sigma, the unsplit form the whole vector. A
    /// generating layer relaxes to its outer current plus its wave's velocity at `time` [s].
    /// With a drift sink, `drift` is the particle's low-passed deviation (see
    /// [`Layers::drift`]), advanced here.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn apply_velocity(
        &self,
        x: &Vector<R, D>,
        v: &mut Vector<R, D>,
        drift: Option<&mut Vector<R, D>>,
        dt: R,
        bed: Option<R>,
        target: &Target<'_, R, D>,
        i: usize,
    ) {
        if self.split {
            let (sigma, layer) = self.sigma_axes(x);
            let mut last = (usize::MAX, None);
            for a in 0..D {
                if layer[a] != usize::MAX && self.layers[layer[a]].damp_velocity {
                    let l = &self.layers[layer[a]];
                    let (still, scale) = self.local(l, bed);
                    let wave = self.wave_cached(&mut last, layer[a], x, target, i, still);
                    let out = l.velocity_out[a] + wave.map_or(R::zero(), |w| w.velocity[a]);
                    v[a] = out + (v[a] - out) * (-sigma[a] * scale * dt).exp();
                }
            }
            if let Some(w) = drift {
                self.apply_drift(x, v, w, dt, bed, target, i, &mut last);
            }
        } else if let Some(sink) = self.sink(x) {
            let l = &self.layers[sink.layer];
            if l.damp_velocity {
                let (still, scale) = self.local(l, bed);
                let wave = self.wave(sink.layer, x, target, i, still);
                let out = l.velocity_out + wave.map_or(Vector::zeros(), |w| w.velocity);
                *v = out + (*v - out) * (-sink.sigma * scale * dt).exp();
            }
        }
    }

    /// The drift sink over `dt`: on the axes no layer here is normal to, the deviation of the
    /// velocity from the strongest layer's target is low-passed into `w`, w' = u + (w - u)
    /// exp(-dt / drift_time), and `w` is taken off the velocity at drift x (the own sigmas'
    /// sum), v -= w (1 - exp(-drift sigma dt)). On the normal axes (and outside every
    /// layer) `w` is 0: the split sink damps them.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn apply_drift(
        &self,
        x: &Vector<R, D>,
        v: &mut Vector<R, D>,
        w: &mut Vector<R, D>,
        dt: R,
        bed: Option<R>,
        target: &Target<'_, R, D>,
        i: usize,
        last: &mut (usize, Option<WaveState<R, D>>),
    ) {
        let (own, layer) = self.sigma_axes_with(x, R::zero());
        let (mut total, mut strongest, mut k) = (R::zero(), R::zero(), usize::MAX);
        for a in 0..D {
            if layer[a] != usize::MAX {
                total += own[a];
                if k == usize::MAX || own[a] > strongest {
                    strongest = own[a];
                    k = layer[a];
                }
            }
        }
        if k == usize::MAX || !self.layers[k].damp_velocity {
            *w = Vector::zeros();
            return;
        }
        let l = &self.layers[k];
        let (still, scale) = self.local(l, bed);
        let wave = self.wave_cached(last, k, x, target, i, still);
        let keep = (-dt / self.drift_time).exp();
        let take = R::one() - (-self.drift * total * scale * dt).exp();
        for b in 0..D {
            if layer[b] != usize::MAX {
                w[b] = R::zero();
                continue;
            }
            let out = l.velocity_out[b] + wave.map_or(R::zero(), |s| s.velocity[b]);
            let u = v[b] - out;
            w[b] = u + (w[b] - u) * keep;
            v[b] -= w[b] * take;
        }
    }

    /// Layer `k`'s incident wave at particle `i` (at `x`, over the still depth `still`) for
    /// `target`, if it generates one: its analytic wave, or its field as sampled.
    #[inline]
    fn wave(
        &self,
        k: usize,
        x: &Vector<R, D>,
        target: &Target<'_, R, D>,
        i: usize,
        still: R,
    ) -> Option<WaveState<R, D>> {
        match self.incident.get(k) {
            Some(Some(wave)) => Some(wave.at(x, target.time, still)),
            _ => target.sampled.get(k).and_then(|s| s.get(i)).copied(),
        }
    }

    /// [`Layers::wave`], reusing `last` (the layer it was taken for, and the wave) when `k`
    /// is that layer.
    #[inline]
    fn wave_cached(
        &self,
        last: &mut (usize, Option<WaveState<R, D>>),
        k: usize,
        x: &Vector<R, D>,
        target: &Target<'_, R, D>,
        i: usize,
        still: R,
    ) -> Option<WaveState<R, D>> {
        if last.0 != k {
            *last = (k, self.wave(k, x, target, i, still));
        }
        last.1
    }

    /// The lattice filter's rate at `x` over the bed `bed` [1/s]: `filter` times the sum of
    /// the layers' own sigmas there (no tangential share), each scaled as its sink is over
    /// a bed; 0 outside every layer.
    #[inline]
    pub fn filter_rate(&self, x: &Vector<R, D>, bed: Option<R>) -> R {
        if self.filter == R::zero() {
            return R::zero();
        }
        let mut rate = R::zero();
        for l in &self.layers {
            let xi = l.depth_into(x);
            if xi > R::zero() {
                rate += l.profile.sigma(xi, l.width) * self.local(l, bed).1;
            }
        }
        self.filter * rate
    }

    /// The still depth a particle on the bed `bed` relaxes to in layer `l`, and the factor
    /// on sigma for its wave speed there: over a bed (a level and the particle's bed
    /// elevation), level - z_b and sqrt((level - z_b) / depth_out); else depth_out and 1. A
    /// particle on ground above the level is not damped.
    #[inline]
    fn local(&self, l: &Layer<R, D>, bed: Option<R>) -> (R, R) {
        match (self.level, bed) {
            (Some(level), Some(z)) => {
                let still = (level - z).max(R::zero());
                (still, (still / l.depth_out).sqrt())
            }
            _ => (l.depth_out, R::one()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer(profile: Profile<f64>) -> Layer<f64, 2> {
        Layer {
            axis: 0,
            high: true,
            inner: 10.0,
            width: 2.0,
            profile,
            depth_out: 1.0,
            velocity_out: Vector::<f64, 2>::zeros(),
            damp_depth: true,
            damp_velocity: true,
        }
    }

    /// `layers` around the box [0, 10]^2, corners summed, no tangential damping.
    fn in_box(layers: Vec<Layer<f64, 2>>, split: bool) -> Layers<f64, 2> {
        Layers {
            layers,
            corners: CornerRule::Sum,
            lo: Vector::<f64, 2>::zeros(),
            hi: Vector::<f64, 2>::new(10.0, 10.0),
            split,
            tangential: 0.0,
            filter: 0.0,
            drift: 0.0,
            drift_time: 0.0,
            level: None,
            incident: Vec::new(),
            fields: Vec::new(),
        }
    }

    #[test]
    fn profiles_follow_their_formulas() {
        let c = 3.0_f64;
        assert_eq!(
            Profile::Constant { sigma_max: 5.0_f64 }.sigma(1.0, 2.0),
            5.0
        );
        let p = Profile::Polynomial {
            order: 2.0_f64,
            sigma_max: 8.0,
        };
        assert!((p.sigma(1.0, 2.0) - 2.0).abs() < 1e-14);
        assert!((Profile::Hyperbolic { c }.sigma(1.0, 2.0) - 3.0).abs() < 1e-14);
        let s = Profile::ShiftedHyperbolic { c };
        assert_eq!(s.sigma(0.0, 2.0), 0.0);
        assert!((s.sigma(1.0, 2.0) - 1.5).abs() < 1e-14);
        assert!(s.sigma(2.0, 2.0).is_finite() && s.sigma(2.0, 2.0) > 1e8);
    }

    #[test]
    fn sink_decays_exactly_and_never_overshoots() {
        let layers = in_box(vec![layer(Profile::Constant { sigma_max: 1e8 })], false);
        let x = Vector::<f64, 2>::new(11.0, 5.0);
        let mut v = Vector::<f64, 2>::new(0.3, -0.2);
        let mut depth = 1.2;
        let m = layers.apply_depth(
            &x,
            &Vector::zeros(),
            &mut depth,
            None,
            0.12,
            0.01,
            None,
            &Target::at_time(0.0),
            0,
        );
        layers.apply_velocity(&x, &mut v, None, 0.01, None, &Target::at_time(0.0), 0);
        assert_eq!(depth, 1.0);
        assert_eq!(v, Vector::<f64, 2>::zeros());
        assert!((m - 0.1).abs() < 1e-15);
        // Outside the layer nothing changes.
        let inside = Vector::<f64, 2>::new(9.0, 5.0);
        let mut depth = 1.2;
        assert_eq!(
            layers.apply_depth(
                &inside,
                &Vector::zeros(),
                &mut depth,
                None,
                0.12,
                0.01,
                None,
                &Target::at_time(0.0),
                0
            ),
            0.12
        );
        assert_eq!(depth, 1.2);
    }

    #[test]
    fn corners_sum_or_max() {
        let mut y = layer(Profile::Constant { sigma_max: 2.0 });
        y.axis = 1;
        let mut layers = in_box(vec![layer(Profile::Constant { sigma_max: 3.0 }), y], false);
        let corner = Vector::<f64, 2>::new(11.0, 11.0);
        assert_eq!(layers.sink(&corner).unwrap().sigma, 5.0);
        assert_eq!(layers.sink(&corner).unwrap().layer, 0);
        layers.corners = CornerRule::Max;
        assert_eq!(layers.sink(&corner).unwrap().sigma, 3.0);
        assert!(layers.sink(&Vector::<f64, 2>::new(5.0, 5.0)).is_none());
    }

    #[test]
    fn sink_relaxes_the_wave_speed_at_the_velocity_rate() {
        // A large disturbance (twice the outer depth): sqrt(A) and v relax by the same
        // factor, so v +- 2c do too, and the particle's volume follows its depth.
        let layers = in_box(vec![layer(Profile::Constant { sigma_max: 3.0 })], false);
        let x = Vector::<f64, 2>::new(11.0, 5.0);
        let decay = (-3.0_f64 * 0.1).exp();
        let mut v = Vector::<f64, 2>::new(0.5, 0.2);
        let mut depth = 2.0;
        let m = layers.apply_depth(
            &x,
            &Vector::zeros(),
            &mut depth,
            None,
            0.2,
            0.1,
            None,
            &Target::at_time(0.0),
            0,
        );
        layers.apply_velocity(&x, &mut v, None, 0.1, None, &Target::at_time(0.0), 0);
        assert!((depth.sqrt() - 1.0 - (2.0_f64.sqrt() - 1.0) * decay).abs() < 1e-15);
        assert!((v - Vector::<f64, 2>::new(0.5, 0.2) * decay).norm() < 1e-15);
        assert!((m - 0.1 * depth).abs() < 1e-15);
        // The split form gives a 1D layer the same law (its one part is the depth).
        let l1 = Layer::<f64, 1> {
            axis: 0,
            high: true,
            inner: 10.0,
            width: 2.0,
            profile: Profile::Constant { sigma_max: 3.0 },
            depth_out: 1.0,
            velocity_out: Vector::<f64, 1>::zeros(),
            damp_depth: true,
            damp_velocity: true,
        };
        let layers1 = Layers::<f64, 1> {
            layers: vec![l1],
            corners: CornerRule::Sum,
            lo: Vector::<f64, 1>::zeros(),
            hi: Vector::<f64, 1>::new(10.0),
            split: true,
            tangential: 0.0,
            filter: 0.0,
            drift: 0.0,
            drift_time: 0.0,
            level: None,
            incident: Vec::new(),
            fields: Vec::new(),
        };
        let (x1, mut parts, mut depth1) = (
            Vector::<f64, 1>::new(11.0),
            Vector::<f64, 1>::new(0.25),
            0.25,
        );
        layers1.apply_depth(
            &x1,
            &Vector::zeros(),
            &mut depth1,
            Some(&mut parts),
            0.025,
            0.1,
            None,
            &Target::at_time(0.0),
            0,
        );
        assert!((depth1.sqrt() - 1.0 + 0.5 * decay).abs() < 1e-15 && parts[0] == depth1);
    }

    #[test]
    fn split_form_damps_only_its_own_axis() {
        let layers = in_box(vec![layer(Profile::Constant { sigma_max: 1e8 })], true);
        let x = Vector::<f64, 2>::new(11.0, 5.0);
        let mut v = Vector::<f64, 2>::new(0.3, -0.2);
        let mut parts = Vector::<f64, 2>::new(0.7, 0.6);
        let mut depth = 1.3;
        let m = layers.apply_depth(
            &x,
            &Vector::zeros(),
            &mut depth,
            Some(&mut parts),
            0.13,
            0.01,
            None,
            &Target::at_time(0.0),
            0,
        );
        layers.apply_velocity(&x, &mut v, None, 0.01, None, &Target::at_time(0.0), 0);
        // The x-layer removes the x part of the disturbance and the normal velocity only.
        assert_eq!(v, Vector::<f64, 2>::new(0.0, -0.2));
        assert_eq!(parts, Vector::<f64, 2>::new(0.5, 0.6));
        assert!((depth - 1.1).abs() < 1e-15 && (m - 0.11).abs() < 1e-15);
        // Outside, the parts are rebalanced and nothing else changes.
        let inside = Vector::<f64, 2>::new(9.0, 5.0);
        let mut depth = 1.3;
        assert_eq!(
            layers.apply_depth(
                &inside,
                &Vector::zeros(),
                &mut depth,
                Some(&mut parts),
                0.13,
                0.01,
                None,
                &Target::at_time(0.0),
                0
            ),
            0.13
        );
        assert_eq!(parts, Vector::<f64, 2>::new(0.65, 0.65));
    }

    #[test]
    fn the_drift_sink_takes_a_mean_current_out_and_hardly_touches_a_wave() {
        // One particle in an x-layer, sigma constant: dv/dt = -r w, dw/dt = (v - w) / tau on
        // the along-layer component, r = drift sigma. A mean current decays (an underdamped
        // pair for r tau > 1/4, at the rate 1 / (2 tau)); a wave of frequency omega
        // prescribed on the velocity loses r |w| ~ r / (omega tau) of it per unit time, where
        // a sink on the velocity itself would take r.
        let (sigma, drift, tau, dt) = (4.0, 0.5, 20.0, 1e-3);
        let mut layers = in_box(vec![layer(Profile::Constant { sigma_max: sigma })], true);
        (layers.drift, layers.drift_time) = (drift, tau);
        assert!(layers.validate().is_ok() && layers.tracks_drift());
        let x = Vector::<f64, 2>::new(11.0, 5.0);
        let step = |v: &mut Vector<f64, 2>, w: &mut Vector<f64, 2>| {
            layers.apply_velocity(&x, v, Some(w), dt, None, &Target::at_time(0.0), 0)
        };
        let (mut v, mut w) = (Vector::<f64, 2>::new(0.0, 0.01), Vector::zeros());
        let until = 10.0 * tau;
        for _ in 0..(until / dt) as usize {
            step(&mut v, &mut w);
        }
        // |v| <= (1 + 1 / (2 Omega tau)) exp(-t / (2 tau)) of its start (Omega^2 = r / tau - 1 / (4 tau^2)).
        let r = drift * sigma;
        let omega = (r / tau - 0.25 / (tau * tau)).sqrt();
        let bound = (1.0 + 0.5 / (omega * tau)) * (-until / (2.0 * tau)).exp() * 0.01;
        assert!(v[1].abs() <= bound, "{} > {bound}", v[1]);
        // A wave: the sink's mean rate on a prescribed v = cos(omega t), over its 10th period
        // (w settled), against the bound r / (omega tau) (1 + 1 / (omega tau)).
        let omega = 2.0 * std::f64::consts::PI;
        let (mut w, mut taken, mut t) = (Vector::<f64, 2>::zeros(), 0.0, 0.0);
        let n = (1.0 / dt) as usize;
        for k in 0..10 * n {
            let mut v = Vector::<f64, 2>::new(0.0, (omega * t).cos());
            let before = v[1];
            step(&mut v, &mut w);
            if k >= 9 * n {
                taken += (before - v[1]).abs() / dt / n as f64;
            }
            t += dt;
        }
        let bound = r / (omega * tau) * (1.0 + 1.0 / (omega * tau));
        assert!(taken <= bound && taken < 0.02 * r, "{taken} > {bound}");
        // The normal component is the split sink's alone, and outside every layer the memory
        // is cleared.
        let mut v = Vector::<f64, 2>::new(0.3, 0.0);
        let mut w = Vector::<f64, 2>::new(0.1, 0.0);
        step(&mut v, &mut w);
        assert_eq!(w[0], 0.0);
        assert!((v[0] - 0.3 * (-sigma * dt).exp()).abs() < 1e-15);
        let mut w = Vector::<f64, 2>::new(0.0, 0.2);
        let mut v = Vector::<f64, 2>::new(0.0, 0.3);
        let inside = Vector::<f64, 2>::new(5.0, 5.0);
        layers.apply_velocity(
            &inside,
            &mut v,
            Some(&mut w),
            dt,
            None,
            &Target::at_time(0.0),
            0,
        );
        assert_eq!((v, w), (Vector::<f64, 2>::new(0.0, 0.3), Vector::zeros()));
        layers.drift_time = 0.0;
        assert!(layers
            .validate()
            .unwrap_err()
            .to_string()
            .contains("drift_time"));
        layers.drift = -1.0;
        assert!(layers.validate().unwrap_err().to_string().contains("drift"));
    }

    #[test]
    fn normal_outer_current_is_refused() {
        let mut l = layer(Profile::Constant { sigma_max: 1.0 });
        l.velocity_out[0] = 0.5;
        let layers = in_box(vec![l], false);
        assert!(layers
            .validate()
            .unwrap_err()
            .to_string()
            .contains("velocity_out"));
    }
}
