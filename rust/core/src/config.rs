//! The options a user sets, declared once on the Rust side: [`Config`] and its enums, the
//! absorbing-layer spec, and how each is read from [`Options`], a table of named values (the
//! Python binding fills one from a dict; nothing else parses option strings).
//!
//! Every enum a user names has one spelling, given by [`names!`]: `name()`, `NAMES` and
//! `FromStr` come from the same list.

use std::str::FromStr;

use crate::boundary::absorbing::{CornerRule, Layer, Layers, Profile};
use crate::boundary::incident::Incident;
use crate::boundary::{Side, SIDE_NAMES};
use crate::equations::pressure::PressureForm;
use crate::equations::viscosity::MorrisMonaghan;
use crate::error::{Error, Result};
use crate::kernels::KernelKind;
use crate::math::{Real, Vector};

/// `name()`, `NAMES` and `FromStr` of a user-facing enum from one list of spellings.
macro_rules! names {
    ($ty:ident { $($variant:ident => $name:literal),* $(,)? }) => {
        impl $ty {
            /// Every variant with the name the options use for it.
            pub const NAMES: &'static [(&'static str, $ty)] = &[$(($name, $ty::$variant)),*];

            /// The name the options use.
            pub fn name(self) -> &'static str {
                match self { $($ty::$variant => $name),* }
            }
        }

        impl FromStr for $ty {
            type Err = String;
            fn from_str(s: &str) -> std::result::Result<Self, String> {
                Self::NAMES
                    .iter()
                    .find(|(n, _)| *n == s)
                    .map(|(_, v)| *v)
                    .ok_or_else(|| one_of(Self::NAMES.iter().map(|(n, _)| *n), s))
            }
        }
    };
}

fn one_of<'a>(names: impl Iterator<Item = &'a str>, got: &str) -> String {
    let names: Vec<String> = names.map(|n| format!("'{n}'")).collect();
    format!("must be one of {}, got {got:?}", names.join(", "))
}

/// How the summation formulation chooses each particle's smoothing length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SmoothingLength {
    /// h_i = eta (m_i / A_i)^(1/D), solved with the depth by Newton-Raphson each step, with
    /// grad-h terms: the kernel follows the water as it spreads or piles up (bores, dam breaks).
    Variable,
    /// h_i fixed at its initial value: one kernel sum per particle and one kernel gradient per
    /// pair (at the pair's mean h), with the pressure gradient in the given form (see
    /// [`crate::equations::pressure::summation_fixed`]). Cheaper; the resolution does not adapt.
    Fixed(PressureForm),
}

/// How the water depth is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// Depth by kernel summation. Conserves water volume exactly and momentum to round-off;
    /// the standard for scenes without layers (with a variable smoothing length).
    Summation(SmoothingLength),
    /// Depth evolved by the continuity equation with a fixed smoothing length; the depth is a
    /// state variable an absorbing layer's sink can act on. Volume is conserved exactly, and
    /// momentum too with [`PressureForm::Symmetric`].
    Continuity(PressureForm),
    /// Depth evolved by the continuity equation with Riemann-solver fluxes between particle
    /// pairs (MUSCL depth reconstruction, limited compression dissipation, kernel-corrected
    /// gradients); see [`crate::scheme::Riemann`].
    Riemann(PressureForm),
}

/// Artificial viscosity form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViscosityKind {
    /// None at all (smooth linear waves only).
    None,
    /// Monaghan (1992), coefficient alpha.
    Monaghan,
    /// Lax-Friedrichs, PySPH's default for shallow water (alpha scales it; 1 is the plain form).
    LaxFriedrichs,
}

/// What an absorbing layer's sink acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Damp {
    /// Depth and velocity (the matched layer).
    Both,
    /// The depth only.
    Depth,
    /// The velocity only.
    Velocity,
}

/// The shape of an absorbing layer's sigma, by name (its parameters come separately).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProfileKind {
    /// [`Profile::Constant`].
    Constant,
    /// [`Profile::Polynomial`].
    Polynomial,
    /// [`Profile::Hyperbolic`].
    Hyperbolic,
    /// [`Profile::ShiftedHyperbolic`].
    ShiftedHyperbolic,
}

names!(KernelKind { CubicSpline => "cubic_spline", WendlandC2 => "wendland_c2", WendlandC4 => "wendland_c4" });
names!(PressureForm { Symmetric => "symmetric", Difference => "difference", Blended => "blended" });
names!(ViscosityKind { Monaghan => "monaghan", LaxFriedrichs => "lax_friedrichs", None => "none" });
names!(Side { Wall => "wall", Periodic => "periodic" });
names!(CornerRule { Sum => "sum", Max => "max" });
names!(Damp { Both => "both", Depth => "depth", Velocity => "velocity" });
names!(ProfileKind {
    Constant => "constant",
    Polynomial => "polynomial",
    Hyperbolic => "hyperbolic",
    ShiftedHyperbolic => "shifted_hyperbolic",
});

/// Numerical options; every field has a documented default in [`Config::default`].
#[derive(Clone, Debug, PartialEq)]
pub struct Config<R: Real> {
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// Smoothing length over initial particle spacing, h = smoothing * dx.
    pub smoothing: R,
    /// Courant number of dt = cfl * min_i h_i / (c_i + |v_i|).
    pub cfl: R,
    /// Gravitational acceleration g [m/s^2].
    pub gravity: R,
    /// Depth formulation.
    pub formulation: Formulation,
    /// Artificial viscosity form.
    pub viscosity: ViscosityKind,
    /// Viscosity coefficient alpha (the initial value when a switch is on).
    pub alpha: R,
    /// Morris-Monaghan switch for alpha, or `None` for a constant alpha.
    pub switch: Option<MorrisMonaghan<R>>,
    /// Whether the viscosity sees the velocity jump between linear reconstructions at each
    /// pair's midpoint (limited by minmod) instead of the plain difference: smooth flow then
    /// goes undamped while grid-scale noise and bores are damped in full (summation scheme).
    pub reconstruct: bool,
    /// A depth H0 [m] whose pressure P0 = g H0^2 / 2 the conservative evolved-depth forms take
    /// out of their pair sums (0: none). A constant changes no force in the continuum, but in
    /// the discrete sum it removes the zero-order error P0 sum_j V_j grad W_ij, which for
    /// shallow water (P / A^2 = g / 2) is what sets the wave speed of the symmetric form:
    /// with H0 the still depth, still water is exactly at rest on any arrangement and the
    /// linear force is -g grad A of the evolved depth, while momentum stays conserved.
    pub background_depth: R,
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Keep a copy of the state before each step, put back if the step diverges (one more
    /// state's worth of memory: 72 B per particle in 2D at f64 under the Riemann scheme, 88 B
    /// under the others). Without it a diverged run is left in its diverged state.
    pub rollback: bool,
    /// Particle splitting where the flow stretches the particles, everywhere or in the
    /// absorbing layers only, and merging in the layers ([`crate::refinement`]); `None`:
    /// never (the particle count stays).
    pub split: Option<crate::refinement::Splitting<R>>,
    /// The scene's lattice spacing [m], for the checks that compare a particle's extent with
    /// it (an emptied absorbing layer); 0: unknown, nothing checked.
    pub dx: R,
    /// Particle shifting's coefficient kappa ([`crate::equations::shifting`]; the Riemann
    /// scheme over a flat bed): each step moves a particle by -kappa h c dt grad C. 0: none.
    pub shifting: R,
    /// The overlap relaxation's coefficient kappa ([`crate::equations::overlap`]; the Riemann
    /// scheme over a bed): where the particles' concentration exceeds 1 + its tolerance, the
    /// depth rises toward what their water fills at the rate kappa c / h. 0: none.
    pub overlap: R,
}

impl<R: Real> Default for Config<R> {
    fn default() -> Self {
        Self {
            kernel: KernelKind::WendlandC2,
            smoothing: R::of(1.3),
            cfl: R::of(0.3),
            gravity: R::of(9.81),
            formulation: Formulation::Summation(SmoothingLength::Variable),
            viscosity: ViscosityKind::Monaghan,
            alpha: R::one(),
            switch: Some(MorrisMonaghan {
                alpha_min: R::zero(),
                alpha_max: R::one(),
                decay: R::of(0.2),
            }),
            reconstruct: false,
            background_depth: R::zero(),
            threads: None,
            rollback: true,
            split: None,
            dx: R::zero(),
            shifting: R::zero(),
            overlap: R::zero(),
        }
    }
}

/// Most worker threads per available core (as `python/shallowsph/options.py`'s
/// `THREADS_PER_CORE`): a thousand threads on two cores made a 17-step run take 40 s.
pub const THREADS_PER_CORE: usize = 8;

impl<R: Real> Config<R> {
    /// P0 = g H0^2 / 2 of [`Config::background_depth`].
    pub fn background_pressure(&self) -> R {
        R::of(0.5) * self.gravity * self.background_depth * self.background_depth
    }

    /// Whether the formulation carries a per-particle artificial viscosity (its coefficient
    /// alpha, advanced by the switch): every one but the Riemann scheme, whose dissipation is
    /// its Riemann solver's. Without it no particle holds an alpha.
    pub fn artificial_viscosity(&self) -> bool {
        !matches!(self.formulation, Formulation::Riemann(_))
    }

    /// Whether the formulation holds a per-particle factor between its depth and its force
    /// pass (the grad-h factor of summation, the first moment M1 of continuity): every one
    /// but the Riemann scheme.
    pub fn depth_factor(&self) -> bool {
        !matches!(self.formulation, Formulation::Riemann(_))
    }

    /// Reads the options from `o` (keys as the Python API names them; see
    /// `python/shallowsph/options.py`) and checks them.
    pub fn from_options(o: &Options) -> Result<Self> {
        let pressure: PressureForm = o.choice("pressure")?;
        if pressure == PressureForm::Blended && o.text("formulation")? != "riemann" {
            return Err(Error::invalid(
                "pressure",
                "'blended' weights the Riemann scheme's two forms by its shock sensor: it \
                 needs formulation='riemann' (or pressure='symmetric' or 'difference')",
            ));
        }
        let formulation = match o.text("formulation")? {
            "summation" => Formulation::Summation(match o.text("smoothing_length")? {
                "variable" => SmoothingLength::Variable,
                "fixed" => SmoothingLength::Fixed(pressure),
                other => return Err(o.bad("smoothing_length", ["variable", "fixed"], other)),
            }),
            "continuity" => Formulation::Continuity(pressure),
            "riemann" => Formulation::Riemann(pressure),
            other => {
                return Err(o.bad("formulation", ["summation", "continuity", "riemann"], other))
            }
        };
        let switch = match o.optional_text("switch")? {
            None => None,
            Some("morris_monaghan") => Some(MorrisMonaghan {
                alpha_min: o.real("alpha_min")?,
                alpha_max: o.real("alpha_max")?,
                decay: o.real("switch_decay")?,
            }),
            Some(other) => return Err(o.bad("switch", ["morris_monaghan"], other)),
        };
        let config = Self {
            kernel: o.choice("kernel")?,
            smoothing: o.real("smoothing")?,
            cfl: o.real("cfl")?,
            gravity: o.real("gravity")?,
            formulation,
            viscosity: o.choice("viscosity")?,
            alpha: o.real("alpha")?,
            switch,
            reconstruct: o.flag("reconstruct")?,
            background_depth: o.real("background_depth")?,
            threads: o.optional_count("threads")?,
            rollback: o.flag("rollback")?,
            dx: o.optional_real("dx")?.unwrap_or(R::zero()),
            shifting: o.optional_real("shifting")?.unwrap_or(R::zero()),
            overlap: o.optional_real("overlap")?.unwrap_or(R::zero()),
            split: match (
                o.optional_real("split_spacing")?,
                o.optional_real("layer_split_spacing")?,
            ) {
                (None, None) => None,
                (everywhere, in_layers) => Some(crate::refinement::Splitting {
                    ratio: everywhere.or(in_layers).expect("one is given"),
                    dx: o.real("dx")?,
                    max_particles: o.count("max_particles")?,
                    layers_only: everywhere.is_none(),
                }),
            },
        };
        config.validate()?;
        Ok(config)
    }

    /// Checks every option is in range.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, x: R| {
            if x.is_finite() && x > R::zero() {
                Ok(())
            } else {
                Err(Error::invalid(
                    name,
                    format!("must be a finite number > 0, got {x}"),
                ))
            }
        };
        positive("smoothing", self.smoothing)?;
        positive("cfl", self.cfl)?;
        positive("gravity", self.gravity)?;
        if self.smoothing < R::of(0.8) || self.smoothing > R::of(4.0) {
            return Err(Error::invalid(
                "smoothing",
                format!(
                    "h/dx = {} is outside [0.8, 4]: below, a kernel sees too few neighbours to \
                     be consistent; above, it costs (h/dx)^D times more for nothing",
                    self.smoothing
                ),
            ));
        }
        if self.cfl > R::one() {
            return Err(Error::invalid(
                "cfl",
                format!("leapfrog is unstable for cfl > 1, got {}", self.cfl),
            ));
        }
        if !(self.alpha.is_finite() && self.alpha >= R::zero()) {
            return Err(Error::invalid(
                "alpha",
                format!("must be >= 0, got {}", self.alpha),
            ));
        }
        if let Some(s) = self.switch {
            if !(s.alpha_min >= R::zero() && s.alpha_min <= s.alpha_max && s.alpha_max.is_finite())
            {
                return Err(Error::invalid(
                    "alpha_min, alpha_max",
                    format!(
                        "need 0 <= alpha_min <= alpha_max, got {} and {}",
                        s.alpha_min, s.alpha_max
                    ),
                ));
            }
            positive("switch decay", s.decay)?;
        }
        if !(self.background_depth.is_finite() && self.background_depth >= R::zero()) {
            return Err(Error::invalid(
                "background_depth",
                format!(
                    "must be a finite depth >= 0 [m], got {}",
                    self.background_depth
                ),
            ));
        }
        if self.threads == Some(0) {
            return Err(Error::invalid(
                "threads",
                "must be at least 1 (or None for all cores)",
            ));
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        if let Some(t) = self.threads.filter(|&t| t > THREADS_PER_CORE * cores) {
            return Err(Error::invalid(
                "threads",
                format!(
                    "{t} is more than {THREADS_PER_CORE} per core on this machine ({cores} \
                     cores): extra threads only cost (each spins for work); leave it out to use \
                     all cores"
                ),
            ));
        }
        // The coefficients of the terms that act on the Riemann scheme's evolved depth.
        let riemann = matches!(self.formulation, Formulation::Riemann(_));
        for (name, value, what) in [
            (
                "shifting",
                self.shifting,
                "particle shifting carries the depth with the Riemann scheme's corrected gradient",
            ),
            (
                "overlap",
                self.overlap,
                "the overlap relaxation acts on the Riemann scheme's evolved depth",
            ),
        ] {
            if !(value.is_finite() && value >= R::zero()) {
                return Err(Error::invalid(
                    name,
                    format!("must be a finite number >= 0, got {value}"),
                ));
            }
            if value > R::zero() && !riemann {
                return Err(Error::invalid(
                    name,
                    format!(
                        "{what}: it needs formulation='riemann' (the default); use {name}=0 \
                         with the others"
                    ),
                ));
            }
        }
        if let Some(split) = self.split {
            positive("dx", split.dx)?;
            let name = if split.layers_only {
                "layer_split_spacing"
            } else {
                "split_spacing"
            };
            if !(split.ratio.is_finite() && split.ratio > R::one()) {
                return Err(Error::invalid(
                    name,
                    format!(
                        "must be a finite number > 1 (a spacing in units of dx beyond which \
                         a particle is split), got {}",
                        split.ratio
                    ),
                ));
            }
            if !matches!(self.formulation, Formulation::Riemann(_)) {
                return Err(Error::invalid(
                    name,
                    "particle splitting needs the Riemann formulation (the default), whose \
                     depth is a state the daughters keep; the summation and continuity \
                     formulations re-space their particles through h",
                ));
            }
        }
        Ok(())
    }
}

impl<R: Real, const D: usize> Layer<R, D> {
    /// One layer from its spec (keys as `python/shallowsph/layers.py` writes them): `axis`,
    /// `high`, `inner`, `width`, `profile`, `order`, `sigma_max`, `c`, `depth_out`,
    /// `velocity_out` (D numbers) and `damp`.
    pub fn from_options(o: &Options) -> Result<Self> {
        let profile = match o.choice::<ProfileKind>("profile")? {
            ProfileKind::Constant => Profile::Constant {
                sigma_max: o.real("sigma_max")?,
            },
            ProfileKind::Polynomial => Profile::Polynomial {
                order: o.real("order")?,
                sigma_max: o.real("sigma_max")?,
            },
            ProfileKind::Hyperbolic => Profile::Hyperbolic { c: o.real("c")? },
            ProfileKind::ShiftedHyperbolic => Profile::ShiftedHyperbolic { c: o.real("c")? },
        };
        let (damp_depth, damp_velocity) = match o.choice::<Damp>("damp")? {
            Damp::Both => (true, true),
            Damp::Depth => (true, false),
            Damp::Velocity => (false, true),
        };
        let axis = o.count("axis")?;
        if axis >= D {
            return Err(o.invalid(
                "axis",
                format!("must be below the dimension {D}, got {axis}"),
            ));
        }
        Ok(Self {
            axis,
            high: o.flag("high")?,
            inner: o.real("inner")?,
            width: o.real("width")?,
            profile,
            depth_out: o.real("depth_out")?,
            velocity_out: o.vector("velocity_out")?,
            damp_depth,
            damp_velocity,
        })
    }
}

impl<R: Real, const D: usize> Incident<R, D> {
    /// A generating layer's wave from its spec (keys as `python/shallowsph/waves.py` writes
    /// them): `amplitude`, `omega`, `phase` (one number per component), `direction` (D numbers
    /// per component, one after the other), `origin` (D numbers), `ramp` and `gravity`.
    pub fn from_options(o: &Options) -> Result<Self> {
        let flat = o.numbers("direction")?;
        if flat.len() % D != 0 {
            return Err(o.invalid(
                "direction",
                format!("must hold {D} numbers per component, got {}", flat.len()),
            ));
        }
        let direction = flat
            .chunks(D)
            .map(|c| Vector::from_fn(|a, _| R::of(c[a])))
            .collect();
        let wave = Self {
            amplitude: o.numbers("amplitude")?,
            omega: o.numbers("omega")?,
            direction,
            phase: o.numbers("phase")?,
            origin: o.vector("origin")?,
            ramp: o.number("ramp")?,
            gravity: o.number("gravity")?,
        };
        wave.validate()?;
        Ok(wave)
    }
}

impl<R: Real, const D: usize> Layers<R, D> {
    /// The layers of a scene from their spec: `layers` (a table per layer, see
    /// [`Layer::from_options`]), `corners`, the physical domain's `lo` and `hi`, `split`,
    /// `tangential`, `filter`, `drift` and `drift_time`; checked.
    pub fn from_options(o: &Options) -> Result<Self> {
        let layers = o
            .tables("layers")?
            .iter()
            .map(|spec| {
                let side = match (spec.count("axis"), spec.flag("high")) {
                    (Ok(a), Ok(high)) if a < D => SIDE_NAMES[a][high as usize].to_string(),
                    _ => "?".to_string(),
                };
                Layer::from_options(&spec.within(&format!("boundaries['{side}']")))
            })
            .collect::<Result<Vec<_>>>()?;
        // A generating layer's wave (a key added after older checkpoints were written).
        let incident = o
            .tables("layers")?
            .iter()
            .map(|spec| {
                spec.optional_table("incident")?
                    .map(|w| Incident::from_options(&w))
                    .transpose()
            })
            .collect::<Result<Vec<_>>>()?;
        let incident = if incident.iter().any(|w| w.is_some()) {
            incident
        } else {
            Vec::new()
        };
        let layers = Self {
            layers,
            incident,
            fields: Vec::new(),
            corners: o.choice("corners")?,
            lo: o.vector("lo")?,
            hi: o.vector("hi")?,
            split: o.flag("split")?,
            tangential: o.real("tangential")?,
            // Absent from checkpoints written before the filter: their runs had none.
            filter: o.optional_real("filter")?.unwrap_or(R::zero()),
            // Absent from checkpoints written before the drift sink: their runs had none.
            drift: o.optional_real("drift")?.unwrap_or(R::zero()),
            drift_time: o.optional_real("drift_time")?.unwrap_or(R::zero()),
            level: o.optional_real("level")?,
        };
        layers.validate()?;
        Ok(layers)
    }
}

/// One option's value, as a caller hands it over.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// No value (Python's `None`).
    Absent,
    /// `true` or `false`.
    Flag(bool),
    /// A whole number.
    Integer(i64),
    /// Any other number.
    Number(f64),
    /// A name.
    Text(String),
    /// A list of numbers.
    Numbers(Vec<f64>),
    /// A list of tables.
    Tables(Vec<Options>),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Absent => write!(f, "None"),
            Value::Flag(b) => write!(f, "{}", if *b { "True" } else { "False" }),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Number(x) => write!(f, "{x}"),
            Value::Text(s) => write!(f, "{s:?}"),
            Value::Numbers(x) => write!(f, "{x:?}"),
            Value::Tables(t) => write!(f, "a list of {} tables", t.len()),
        }
    }
}

/// A table of named option values, read with typed getters whose errors name the key (with
/// the table's prefix, e.g. `boundaries['x+'].width`) and say what was expected.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    entries: Vec<(String, Value)>,
    prefix: String,
}

impl Options {
    /// A table of `entries`.
    pub fn new(entries: Vec<(String, Value)>) -> Self {
        Self {
            entries,
            prefix: String::new(),
        }
    }

    /// Sets `key` (replacing an earlier value).
    pub fn set(&mut self, key: &str, value: Value) {
        self.entries.retain(|(k, _)| k != key);
        self.entries.push((key.to_string(), value));
    }

    /// The same table, its keys reported as `prefix.key`.
    pub fn within(&self, prefix: &str) -> Self {
        Self {
            entries: self.entries.clone(),
            prefix: format!("{prefix}."),
        }
    }

    fn invalid(&self, key: &str, message: impl Into<String>) -> Error {
        Error::invalid(format!("{}{key}", self.prefix), message)
    }

    fn bad<const N: usize>(&self, key: &str, allowed: [&str; N], got: &str) -> Error {
        self.invalid(key, one_of(allowed.into_iter(), got))
    }

    fn get(&self, key: &str) -> Result<&Value> {
        self.entries
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v)
            .ok_or_else(|| self.invalid(key, "is missing"))
    }

    fn expected(&self, key: &str, what: &str, got: &Value) -> Error {
        self.invalid(key, format!("must be {what}, got {got}"))
    }

    /// A number.
    pub fn number(&self, key: &str) -> Result<f64> {
        match self.get(key)? {
            Value::Number(x) => Ok(*x),
            Value::Integer(i) => Ok(*i as f64),
            other => Err(self.expected(key, "a number", other)),
        }
    }

    /// A number at precision `R`.
    pub fn real<R: Real>(&self, key: &str) -> Result<R> {
        self.number(key).map(R::of)
    }

    /// `D` numbers as a vector.
    pub fn vector<R: Real, const D: usize>(&self, key: &str) -> Result<Vector<R, D>> {
        match self.get(key)? {
            Value::Numbers(x) if x.len() == D => Ok(Vector::from_fn(|a, _| R::of(x[a]))),
            other => Err(self.expected(key, &format!("a list of {D} numbers"), other)),
        }
    }

    /// `true` or `false`.
    pub fn flag(&self, key: &str) -> Result<bool> {
        match self.get(key)? {
            Value::Flag(b) => Ok(*b),
            other => Err(self.expected(key, "True or False", other)),
        }
    }

    /// A whole number >= 0 that fits the machine's `usize`.
    pub fn count(&self, key: &str) -> Result<usize> {
        match self.get(key)? {
            Value::Integer(i) if *i >= 0 => {
                usize::try_from(*i).map_err(|_| self.invalid(key, format!("{i} is too large")))
            }
            other => Err(self.expected(key, "a whole number >= 0", other)),
        }
    }

    /// [`Options::real`], or `None` when absent or not given at all (a key added after
    /// older option tables, such as a checkpoint's, were written).
    pub fn optional_real<R: Real>(&self, key: &str) -> Result<Option<R>> {
        match self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v) {
            None | Some(Value::Absent) => Ok(None),
            Some(_) => self.real(key).map(Some),
        }
    }

    /// [`Options::count`], or `None` when absent.
    pub fn optional_count(&self, key: &str) -> Result<Option<usize>> {
        match self.get(key)? {
            Value::Absent => Ok(None),
            _ => self.count(key).map(Some),
        }
    }

    /// A name.
    pub fn text(&self, key: &str) -> Result<&str> {
        match self.get(key)? {
            Value::Text(s) => Ok(s),
            other => Err(self.expected(key, "a name (a string)", other)),
        }
    }

    /// [`Options::text`], or `None` when absent.
    pub fn optional_text(&self, key: &str) -> Result<Option<&str>> {
        match self.get(key)? {
            Value::Absent => Ok(None),
            _ => self.text(key).map(Some),
        }
    }

    /// One of an enum's names (see [`names!`]).
    pub fn choice<T: FromStr<Err = String>>(&self, key: &str) -> Result<T> {
        self.text(key)?
            .parse()
            .map_err(|message: String| self.invalid(key, message))
    }

    /// A list of tables.
    pub fn tables(&self, key: &str) -> Result<&[Options]> {
        match self.get(key)? {
            Value::Tables(t) => Ok(t),
            other => Err(self.expected(key, "a list of tables", other)),
        }
    }

    /// The one table of `key`, or `None` when absent or not given at all.
    pub fn optional_table(&self, key: &str) -> Result<Option<Options>> {
        match self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v) {
            None | Some(Value::Absent) => Ok(None),
            Some(Value::Tables(t)) if t.len() == 1 => {
                Ok(Some(t[0].within(&format!("{}{key}", self.prefix))))
            }
            Some(other) => Err(self.expected(key, "one table", other)),
        }
    }

    /// A list of numbers (a single number is a list of one).
    pub fn numbers(&self, key: &str) -> Result<Vec<f64>> {
        match self.get(key)? {
            Value::Numbers(x) => Ok(x.clone()),
            Value::Number(x) => Ok(vec![*x]),
            Value::Integer(i) => Ok(vec![*i as f64]),
            other => Err(self.expected(key, "a list of numbers", other)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn defaults() -> Options {
        let text = |s: &str| Value::Text(s.to_string());
        Options::new(vec![
            ("kernel".into(), text("wendland_c2")),
            ("smoothing".into(), Value::Number(1.3)),
            ("cfl".into(), Value::Number(0.3)),
            ("gravity".into(), Value::Number(9.81)),
            ("formulation".into(), text("summation")),
            ("smoothing_length".into(), text("variable")),
            ("pressure".into(), text("symmetric")),
            ("viscosity".into(), text("monaghan")),
            ("alpha".into(), Value::Integer(1)),
            ("switch".into(), text("morris_monaghan")),
            ("alpha_min".into(), Value::Number(0.0)),
            ("alpha_max".into(), Value::Number(1.0)),
            ("switch_decay".into(), Value::Number(0.2)),
            ("reconstruct".into(), Value::Flag(false)),
            ("background_depth".into(), Value::Number(0.0)),
            ("threads".into(), Value::Absent),
            ("rollback".into(), Value::Flag(true)),
        ])
    }

    #[test]
    fn the_default_options_read_as_the_default_config() {
        assert_eq!(
            Config::<f64>::from_options(&defaults()).unwrap(),
            Config::default()
        );
    }

    #[test]
    fn names_round_trip_and_errors_name_the_key() {
        for (name, kind) in KernelKind::NAMES {
            assert_eq!(name.parse::<KernelKind>().unwrap(), *kind);
            assert_eq!(kind.name(), *name);
        }
        let mut o = defaults();
        o.set("kernel", Value::Text("gauss".into()));
        let e = Config::<f64>::from_options(&o).unwrap_err().to_string();
        assert!(
            e.contains("`kernel`") && e.contains("'wendland_c2'") && e.contains("gauss"),
            "{e}"
        );
        let mut o = defaults();
        o.set("threads", Value::Integer(-1));
        let e = Config::<f64>::from_options(&o).unwrap_err().to_string();
        assert!(e.contains("`threads`"), "{e}");
        let mut o = defaults();
        o.set("cfl", Value::Text("fast".into()));
        assert!(Config::<f64>::from_options(&o)
            .unwrap_err()
            .to_string()
            .contains("`cfl`"));
    }

    #[test]
    fn a_layer_spec_errors_name_its_side() {
        let layer = Options::new(vec![
            ("axis".into(), Value::Integer(0)),
            ("high".into(), Value::Flag(true)),
            ("inner".into(), Value::Number(10.0)),
            ("width".into(), Value::Number(2.0)),
            ("profile".into(), Value::Text("cubic".into())),
            ("order".into(), Value::Number(2.0)),
            ("sigma_max".into(), Value::Number(5.0)),
            ("c".into(), Value::Number(3.0)),
            ("depth_out".into(), Value::Number(1.0)),
            ("velocity_out".into(), Value::Numbers(vec![0.0])),
            ("damp".into(), Value::Text("both".into())),
        ]);
        let o = Options::new(vec![
            ("layers".into(), Value::Tables(vec![layer])),
            ("corners".into(), Value::Text("sum".into())),
            ("lo".into(), Value::Numbers(vec![0.0])),
            ("hi".into(), Value::Numbers(vec![10.0])),
            ("split".into(), Value::Flag(false)),
            ("tangential".into(), Value::Number(1.0)),
        ]);
        let e = Layers::<f64, 1>::from_options(&o).unwrap_err().to_string();
        assert!(
            e.contains("boundaries['x+'].profile") && e.contains("'polynomial'"),
            "{e}"
        );
    }
}
