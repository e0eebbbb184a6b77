//! The stepper, tested in Rust: conservation, restart, determinism and rollback.
//!
//! Each property has a 1D case and a 2D case; the tolerances follow from the arithmetic
//! (exact sums, or round-off of a sum of N terms), not from today's output.

use shallowsph_core::refinement::Splitting;
use shallowsph_core::{
    Config, Domain, Error, Formulation, InitialState, Layer, Layers, PressureForm, Profile, Side,
    Simulation, SmoothingLength, Vector,
};

/// A lattice of spacing `dx` filling [0, len]^D, with depth `depth(x)` and velocity `vel(x)`.
fn lattice<const D: usize>(
    len: f64,
    dx: f64,
    depth: impl Fn(&Vector<f64, D>) -> f64,
    vel: impl Fn(&Vector<f64, D>) -> Vector<f64, D>,
) -> InitialState<f64, D> {
    lattice_box(Vector::from_element(len), dx, depth, vel)
}

/// Particles on a square lattice of spacing `dx` filling the box [0, len].
fn lattice_box<const D: usize>(
    len: Vector<f64, D>,
    dx: f64,
    depth: impl Fn(&Vector<f64, D>) -> f64,
    vel: impl Fn(&Vector<f64, D>) -> Vector<f64, D>,
) -> InitialState<f64, D> {
    let n: [usize; D] = std::array::from_fn(|a| (len[a] / dx).round() as usize);
    let count = n.iter().product();
    let position: Vec<Vector<f64, D>> = (0..count)
        .map(|mut k| {
            Vector::<f64, D>::from_fn(|a, _| {
                let i = k % n[a];
                k /= n[a];
                (i as f64 + 0.5) * dx
            })
        })
        .collect();
    InitialState {
        velocity: position.iter().map(&vel).collect(),
        depth: position.iter().map(&depth).collect(),
        area: vec![dx.powi(D as i32); count],
        position,
    }
}

fn domain<const D: usize>(len: f64, side: Side) -> Domain<f64, D> {
    Domain {
        lo: Vector::<f64, D>::zeros(),
        hi: Vector::<f64, D>::from_element(len),
        sides: [[side; 2]; D],
    }
}

/// A Gaussian hump of amplitude `a` centred in the box.
fn hump<const D: usize>(len: f64, a: f64) -> impl Fn(&Vector<f64, D>) -> f64 {
    move |x| 1.0 + a * (-(x - Vector::<f64, D>::from_element(0.5 * len)).norm_squared()).exp()
}

fn still<const D: usize>(_: &Vector<f64, D>) -> Vector<f64, D> {
    Vector::zeros()
}

fn config(formulation: Formulation, threads: usize) -> Config<f64> {
    Config {
        formulation,
        threads: Some(threads),
        ..Config::default()
    }
}

const SUMMATION: Formulation = Formulation::Summation(SmoothingLength::Variable);
const CONTINUITY: Formulation = Formulation::Continuity(PressureForm::Difference);
const CONSERVATIVE: Formulation = Formulation::Continuity(PressureForm::Symmetric);
const RIEMANN: Formulation = Formulation::Riemann(PressureForm::Symmetric);
const DEFAULT: Formulation = Formulation::Riemann(PressureForm::Blended);
const RIEMANN_CONSISTENT: Formulation = Formulation::Riemann(PressureForm::Difference);

/// The default scheme (Python's `formulation="auto"`): the Riemann scheme with the blended
/// pressure form and the background pressure of a 1 m lake.
fn default_scheme(threads: usize) -> Config<f64> {
    Config {
        background_depth: 1.0,
        // python/shallowsph/options.py SHIFTING (the Riemann scheme over a flat bed).
        shifting: 0.03,
        ..config(DEFAULT, threads)
    }
}

fn run<const D: usize>(
    initial: InitialState<f64, D>,
    domain: Domain<f64, D>,
    config: Config<f64>,
    until: f64,
) -> Simulation<f64, D> {
    let mut sim = Simulation::new(domain, initial, config).unwrap();
    sim.advance(until, None).unwrap();
    assert_eq!(sim.time(), until, "the run lands exactly on its end time");
    sim
}

/// Bitwise equality of two simulations' states and clocks.
fn assert_same<const D: usize>(a: &Simulation<f64, D>, b: &Simulation<f64, D>) {
    assert_eq!(a.time(), b.time());
    assert_eq!(a.steps(), b.steps());
    let (sa, sb) = (a.state(), b.state());
    assert_eq!(sa.x, sb.x);
    assert_eq!(sa.v, sb.v);
    assert_eq!(sa.depth, sb.depth);
    assert_eq!(sa.mass, sb.mass);
    assert_eq!(sa.h, sb.h);
    assert_eq!(sa.alpha, sb.alpha);
    assert_eq!(a.next_dt(), b.next_dt());
}

#[test]
fn volume_is_conserved_exactly() {
    // Particles carry their water volumes: without layers the total is the same sum of the
    // same numbers at every step, in 1D and 2D, for both formulations.
    for formulation in [SUMMATION, CONTINUITY, RIEMANN, RIEMANN_CONSISTENT] {
        let sim = run(
            lattice::<1>(20.0, 0.1, hump(20.0, 0.05), still),
            domain(20.0, Side::Wall),
            config(formulation, 2),
            2.0,
        );
        let start = Simulation::new(
            domain(20.0, Side::Wall),
            lattice::<1>(20.0, 0.1, hump(20.0, 0.05), still),
            config(formulation, 2),
        )
        .unwrap()
        .diagnostics()
        .volume;
        assert_eq!(sim.diagnostics().volume, start, "{formulation:?} 1D");
        assert!(sim.steps() > 50);
        let start2 = Simulation::new(
            domain(6.0, Side::Wall),
            lattice::<2>(6.0, 0.2, hump(6.0, 0.05), still),
            config(formulation, 2),
        )
        .unwrap()
        .diagnostics()
        .volume;
        let sim2 = run(
            lattice::<2>(6.0, 0.2, hump(6.0, 0.05), still),
            domain(6.0, Side::Wall),
            config(formulation, 2),
            1.0,
        );
        assert_eq!(sim2.diagnostics().volume, start2, "{formulation:?} 2D");
    }
}

/// Runs `initial` on a periodic box for 1 s and checks the total momentum drifted only by
/// round-off, a few ulps of the largest pair force summed over every particle and step
/// (|momentum| is bounded by the volume times a velocity of 1 m/s); returns the final totals.
fn assert_momentum_conserved<const D: usize>(
    initial: InitialState<f64, D>,
    len: f64,
    config: Config<f64>,
    until: f64,
    label: &str,
) -> (
    shallowsph_core::Diagnostics<D>,
    shallowsph_core::Diagnostics<D>,
) {
    let mut sim = Simulation::new(domain(len, Side::Periodic), initial, config).unwrap();
    let before = sim.diagnostics();
    sim.advance(until, None).unwrap();
    let after = sim.diagnostics();
    let steps = sim.steps() as f64;
    for a in 0..D {
        let drift = (after.momentum[a] - before.momentum[a]).abs();
        assert!(
            drift <= 1e-13 * before.volume * steps,
            "{label}: momentum[{a}] drifted by {drift:e} over {steps} steps"
        );
    }
    (before, after)
}

#[test]
fn momentum_is_conserved_on_periodic_domains() {
    // Pairwise antisymmetric forces: on a periodic box the total momentum changes only by
    // round-off.
    let flow = |x: &Vector<f64, 2>| Vector::<f64, 2>::new(0.1 + 0.02 * x[1].sin(), 0.05);
    let initial = || lattice::<2>(6.0, 0.2, hump(6.0, 0.05), flow);
    for formulation in [SUMMATION, CONSERVATIVE, RIEMANN] {
        let label = format!("{formulation:?}");
        let (before, after) =
            assert_momentum_conserved(initial(), 6.0, config(formulation, 2), 1.0, &label);
        // The flow did move: the check is not vacuous.
        assert!(after.momentum[0].abs() > 0.05 * before.volume);
    }
    // A background pressure keeps the pair terms symmetric (the pair's mean moment), so the
    // symmetric form with it conserves too.
    let background = Config {
        background_depth: 1.0,
        ..config(CONSERVATIVE, 2)
    };
    assert_momentum_conserved(initial(), 6.0, background, 1.0, "background");
    // Riemann with the symmetric form, a background pressure and fourth-order pair
    // differences. (The default blends in the consistent, non-conservative form in smooth
    // flow: its drift falls with dx, tests/test_conservation.py.)
    let symmetric = Config {
        background_depth: 1.0,
        ..config(RIEMANN, 2)
    };
    assert_momentum_conserved(initial(), 6.0, symmetric, 1.0, "riemann symmetric");
    // The reconstructed viscosity's jump is antisymmetric in the pair, so it conserves too.
    let reconstructed = Config {
        reconstruct: true,
        switch: None,
        ..config(SUMMATION, 2)
    };
    assert_momentum_conserved(initial(), 6.0, reconstructed, 1.0, "reconstructed");
    let len = 2.0 * std::f64::consts::PI * 3.0;
    let flow1 = |x: &Vector<f64, 1>| Vector::<f64, 1>::new(0.1 + 0.05 * x[0].sin());
    let initial = lattice::<1>(len, 0.05 * std::f64::consts::PI, hump(18.85, 0.05), flow1);
    assert_momentum_conserved(initial, len, config(SUMMATION, 2), 3.0, "1D");
}

#[test]
fn results_are_bitwise_the_same_for_any_thread_count() {
    // (the reconstructed viscosity is covered in `reconstructed_viscosity_is_deterministic`)
    for formulation in [SUMMATION, CONTINUITY, RIEMANN_CONSISTENT, RIEMANN] {
        let one = run(
            lattice::<2>(6.0, 0.2, hump(6.0, 0.05), still),
            domain(6.0, Side::Wall),
            config(formulation, 1),
            0.5,
        );
        let two = run(
            lattice::<2>(6.0, 0.2, hump(6.0, 0.05), still),
            domain(6.0, Side::Wall),
            config(formulation, 2),
            0.5,
        );
        let three = run(
            lattice::<2>(6.0, 0.2, hump(6.0, 0.05), still),
            domain(6.0, Side::Wall),
            config(formulation, 3),
            0.5,
        );
        assert_same(&one, &two);
        assert_same(&one, &three);
    }
}

/// Unsplit sponge layers 1 m wide at both ends of each axis in `axes` of an 8 m box, its
/// physical domain [1, 7] along those axes (the whole box along the others), sigma
/// 10 (x/L)^2 /s, relaxing to still water 1 m deep.
fn sponges<const D: usize>(axes: &[usize]) -> Layers<f64, D> {
    let layer = |axis: usize, high: bool| Layer {
        axis,
        high,
        inner: if high { 7.0 } else { 1.0 },
        width: 1.0,
        profile: Profile::Polynomial {
            order: 2.0,
            sigma_max: 10.0,
        },
        depth_out: 1.0,
        velocity_out: Vector::zeros(),
        damp_depth: true,
        damp_velocity: true,
    };
    let bounded = |a: usize| axes.contains(&a);
    Layers {
        layers: axes
            .iter()
            .flat_map(|&a| [layer(a, false), layer(a, true)])
            .collect(),
        corners: shallowsph_core::CornerRule::Sum,
        lo: Vector::from_fn(|a, _| if bounded(a) { 1.0 } else { 0.0 }),
        hi: Vector::from_fn(|a, _| if bounded(a) { 7.0 } else { 8.0 }),
        split: false,
        tangential: 1.0,
        filter: 0.0,
        drift: 0.0,
        drift_time: 0.0,
        level: None,
        incident: Vec::new(),
        fields: Vec::new(),
    }
}

/// Unsplit sponge layers 1 m wide on every side of a 6 m physical domain.
fn layered_2d() -> (Domain<f64, 2>, Layers<f64, 2>) {
    (domain(8.0, Side::Wall), sponges(&[0, 1]))
}

/// Berenger's split layers (no tangential share) 1 m wide on every side of a 6 m physical
/// domain, sigma constant at `sigma` [1/s], with the lattice filter at `filter` times it.
fn split_layered_2d(sigma: f64, filter: f64) -> (Domain<f64, 2>, Layers<f64, 2>) {
    let (d, mut layers) = layered_2d();
    for l in &mut layers.layers {
        l.profile = Profile::Constant { sigma_max: sigma };
    }
    layers.split = true;
    layers.tangential = 0.0;
    layers.filter = filter;
    (d, layers)
}

#[test]
fn the_lattice_filter_takes_a_checkerboard_out_of_the_layers_and_leaves_a_lake_at_rest() {
    // A checkerboard of 1e-4 m on the depth in the layers: the sink relaxes it at sigma, the
    // filter adds beta sigma (1 - mu), mu = 0.04 being the checkerboard's kernel mean on
    // its lattice (Wendland C2, h = 1.3 dx), so with beta = 1 what is left after t is at
    // most exp(-0.9 sigma t) of what the layer alone leaves (the scheme's own dynamics
    // only mix the mode with longer ones, which the filter takes less of).
    let (sigma, until) = (5.0, 0.2);
    let in_layer = |x: &Vector<f64, 2>| x.iter().any(|&c| !(1.0..=7.0).contains(&c));
    let checker = |x: &Vector<f64, 2>| {
        let parity = ((x[0] / 0.2).floor() + (x[1] / 0.2).floor()) as i64 % 2;
        1.0 + if in_layer(x) {
            1e-4 * (2 * parity - 1) as f64
        } else {
            0.0
        }
    };
    let left = |filter: f64| {
        let (d, layers) = split_layered_2d(sigma, filter);
        let initial = lattice::<2>(8.0, 0.2, checker, still);
        let mut sim = Simulation::with_layers(d, initial, default_scheme(2), Some(layers)).unwrap();
        sim.advance(until, None).unwrap();
        let st = sim.state();
        let (mut sum, mut n) = (0.0, 0);
        for (x, a) in st.x.iter().zip(&st.depth) {
            if in_layer(x) {
                sum += (a - 1.0).powi(2);
                n += 1;
            }
        }
        (sum / n as f64).sqrt()
    };
    let (without, with) = (left(0.0), left(1.0));
    assert!(
        with <= (-0.9 * sigma * until).exp() * without,
        "rms checkerboard left in the layers: {without:e} without the filter, {with:e} with it"
    );
    // Still water with the filter stays still: the kernel mean of a uniform field is itself.
    let (d, layers) = split_layered_2d(sigma, 1.0);
    let initial = lattice::<2>(8.0, 0.2, |_| 1.0, still);
    let mut sim = Simulation::with_layers(d, initial, default_scheme(2), Some(layers)).unwrap();
    sim.advance(2.0, None).unwrap();
    let st = sim.state();
    let speed = st.v.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let rise = st.depth.iter().map(|a| (a - 1.0).abs()).fold(0.0, f64::max);
    assert!(
        speed <= 1e-13 && rise <= 1e-13,
        "max |v| {speed:e} m/s, max |A - 1| {rise:e} m"
    );
}

#[test]
fn a_restart_continues_bitwise() {
    // Straight to t = 1 against 20 steps towards it, checkpoint, restore, then on to t = 1:
    // with layers (the water budget and the domain flags are part of the checkpoint) and
    // without.
    for (layered, split, scheme) in [
        (false, false, config(CONTINUITY, 2)),
        (true, false, config(CONTINUITY, 2)),
        (false, false, default_scheme(2)),
        (true, false, default_scheme(2)),
        (true, true, default_scheme(2)),
    ] {
        // Split layers with the lattice filter, which reads the last evaluation's cloud, and
        // the drift sink, whose memory is a state column.
        let layered_2d = || {
            if split {
                let (d, mut layers) = split_layered_2d(5.0, 0.2);
                (layers.drift, layers.drift_time) = (0.5, 2.0);
                (d, layers)
            } else {
                layered_2d()
            }
        };
        let build = || {
            let (d, layers) = layered_2d();
            let initial = lattice::<2>(8.0, 0.2, hump(8.0, 0.05), still);
            let layers = layered.then_some(layers);
            Simulation::with_layers(d, initial, scheme.clone(), layers).unwrap()
        };
        let mut straight = build();
        straight.advance(1.0, None).unwrap();
        let mut first = build();
        assert!(!first.advance_limited(1.0, None, Some(20)).unwrap());
        let checkpoint = first.checkpoint();
        if split {
            let drift = &checkpoint.state.drift;
            assert!(drift.len() == checkpoint.state.len() && drift.iter().any(|w| w[1] != 0.0));
        }
        let (d, layers) = layered_2d();
        let mut resumed = Simulation::restore(
            d,
            scheme.clone(),
            layered.then_some(layers),
            Default::default(),
            checkpoint,
        )
        .unwrap();
        resumed.advance(1.0, None).unwrap();
        assert_same(&straight, &resumed);
        assert_eq!(straight.diagnostics(), resumed.diagnostics());
    }
    // 1D, summation: stopping at any step boundary changes nothing either.
    let build = || {
        Simulation::new(
            domain(20.0, Side::Wall),
            lattice::<1>(20.0, 0.1, hump(20.0, 0.05), still),
            config(SUMMATION, 2),
        )
        .unwrap()
    };
    let mut straight = build();
    straight.advance(1.0, None).unwrap();
    let mut stepped = build();
    while !stepped.advance_limited(1.0, None, Some(7)).unwrap() {}
    assert_same(&straight, &stepped);
}

#[test]
fn the_riemann_scheme_holds_no_viscosity_columns_and_reads_older_checkpoints() {
    // The default has no artificial viscosity: no particle holds an alpha or a div v (nor a
    // copy of them in the rollback). A checkpoint written when it still did (full columns)
    // resumes bitwise the same; one without them cannot resume a viscous formulation.
    let build = || {
        let initial = lattice::<2>(8.0, 0.2, hump(8.0, 0.05), still);
        Simulation::new(domain(8.0, Side::Wall), initial, default_scheme(2)).unwrap()
    };
    let mut straight = build();
    straight.advance(1.0, None).unwrap();
    assert!(straight.state().alpha.is_empty() && straight.state().div_v.is_empty());
    let mut first = build();
    assert!(!first.advance_limited(1.0, None, Some(20)).unwrap());
    let mut older = first.checkpoint();
    let n = older.state.len();
    (older.state.alpha, older.state.div_v) = (vec![0.3; n], vec![0.1; n]);
    let mut resumed = Simulation::restore(
        domain(8.0, Side::Wall),
        default_scheme(2),
        None,
        Default::default(),
        older,
    )
    .unwrap();
    assert!(resumed.state().alpha.is_empty() && resumed.state().div_v.is_empty());
    resumed.advance(1.0, None).unwrap();
    assert_same(&straight, &resumed);
    let refused = Simulation::restore(
        domain(8.0, Side::Wall),
        config(CONTINUITY, 2),
        None,
        Default::default(),
        first.checkpoint(),
    );
    let Err(err) = refused else {
        panic!("a Riemann checkpoint resumed a viscous formulation");
    };
    assert!(err.to_string().contains("formulation='riemann'"), "{err}");
}

#[test]
fn a_diverging_step_is_rolled_back() {
    // A violent dam break at the largest Courant number without viscosity blows up; the
    // error names the step, and the state is the last good one (finite, positive depths),
    // from which the run can be checkpointed and resumed.
    let initial = lattice::<1>(10.0, 0.1, |x| if x[0] < 5.0 { 5.1 } else { 0.1 }, still);
    let cfg = Config {
        cfl: 1.0,
        viscosity: shallowsph_core::ViscosityKind::None,
        ..config(SUMMATION, 2)
    };
    let mut sim = Simulation::new(domain(10.0, Side::Wall), initial.clone(), cfg.clone()).unwrap();
    let err = sim.advance(50.0, None).unwrap_err();
    let Error::Diverged { step, time, .. } = err else {
        panic!("expected a divergence, got {err}");
    };
    assert_eq!(
        step,
        sim.steps() + 1,
        "the state is the one before the failing step"
    );
    assert_eq!(time, sim.time());
    let st = sim.state();
    assert!(st.depth.iter().all(|a| a.is_finite() && *a > 0.0));
    assert!(st.x.iter().chain(&st.v).all(|v| v[0].is_finite()));
    // The same run without the rollback copy fails at the same step, left as it diverged.
    let mut bare = Simulation::new(
        domain(10.0, Side::Wall),
        initial,
        Config {
            rollback: false,
            ..cfg
        },
    )
    .unwrap();
    assert_eq!(bare.advance(50.0, None).unwrap_err(), err);
    assert_ne!(bare.state().x, sim.state().x);
}

#[test]
fn still_water_with_walls_stays_exactly_still_in_1d() {
    // A uniform lattice between walls: every particle's forces cancel by symmetry up to
    // round-off, so the velocities stay at round-off over many steps.
    let sim = run(
        lattice::<1>(10.0, 0.1, |_| 1.0, still),
        domain(10.0, Side::Wall),
        config(SUMMATION, 2),
        5.0,
    );
    let vmax = sim.state().v.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(vmax < 1e-10, "max |v| = {vmax:e}");
}

#[test]
fn reconstructed_viscosity_is_deterministic_and_keeps_volume() {
    let cfg = |threads| Config {
        reconstruct: true,
        switch: None,
        ..config(SUMMATION, threads)
    };
    let initial = || lattice::<2>(6.0, 0.2, hump(6.0, 0.05), still);
    let start = Simulation::new(domain(6.0, Side::Wall), initial(), cfg(1))
        .unwrap()
        .diagnostics()
        .volume;
    let one = run(initial(), domain(6.0, Side::Wall), cfg(1), 0.5);
    let two = run(initial(), domain(6.0, Side::Wall), cfg(2), 0.5);
    assert_same(&one, &two);
    assert_eq!(one.diagnostics().volume, start);
}

#[test]
fn the_default_keeps_a_lake_above_its_background_depth_at_rest() {
    // A lake 0.727 m deep over the background depth 0.5 m (a 1.0 | 0.5 dam break's middle
    // state), periodic, with a 1e-9 m/s perturbation: it may only stay or decay. The
    // conservative pressure sum's geometric part, (P - P0) sum_j V_j B-bar grad W, buckles
    // the square lattice under a gauge pressure (2D: 1e-9 -> 1.3e-6 m/s in 20 s even with
    // finding 8's damping), and with the kernel corrections of the previous depths in the
    // force every wave grew (1D: 1.8e-9 -> 4e-4 m/s in 40 s); docs/scheme.md, finding 9.
    let lake = lattice::<1>(4.0, 0.05, |_| 0.727, kick::<1>);
    assert_stays_at_rest_over_background(lake, 4.0, 40.0);
    let lake = lattice::<2>(1.6, 0.05, |_| 0.727, kick::<2>);
    assert_stays_at_rest_over_background(lake, 1.6, 20.0);
}

/// A 1e-9 m/s perturbation of a lake at rest.
fn kick<const D: usize>(x: &Vector<f64, D>) -> Vector<f64, D> {
    let u = |a: f64| 1e-9 * ((a * 7919.0).sin() * 104_729.0).fract();
    Vector::<f64, D>::from_fn(|a, _| u(x[a] + 3.0 * x[(a + 1) % D] + a as f64))
}

/// Runs `initial` (a lake 0.727 m deep) in a periodic box `len` wide with the background
/// depth 0.5 m until `until`: its largest speed may only stay or decay.
fn assert_stays_at_rest_over_background<const D: usize>(
    initial: InitialState<f64, D>,
    len: f64,
    until: f64,
) {
    let (start, end) = at_rest_over_background(initial, len, until, 0.03);
    assert!(
        start > 0.0 && end <= 2.0 * start,
        "{D}D: max |v| {start:e} -> {end:e} m/s"
    );
}

/// The largest speed of that lake at the start and at `until`, with particle shifting's
/// coefficient `shifting`.
fn at_rest_over_background<const D: usize>(
    initial: InitialState<f64, D>,
    len: f64,
    until: f64,
    shifting: f64,
) -> (f64, f64) {
    let max = |v: &[Vector<f64, D>]| v.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let start = max(&initial.velocity);
    let config = Config {
        background_depth: 0.5,
        shifting,
        ..default_scheme(2)
    };
    let sim = run(initial, domain(len, Side::Periodic), config, until);
    (start, max(&sim.state().v))
}

/// The lake on a lattice `len` wide at spacing `dx`, each particle moved at random by up to
/// `jitter` dx per axis (a linear congruential generator, Knuth's MMIX constants, its top 53
/// bits in [0, 1)).
fn jittered_lake<const D: usize>(len: f64, dx: f64, jitter: f64) -> InitialState<f64, D> {
    let mut initial = lattice::<D>(len, dx, |_| 0.727, kick::<D>);
    let mut state: u64 = 3;
    let mut uniform = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for x in initial.position.iter_mut() {
        for a in 0..D {
            x[a] = (x[a] + 2.0 * jitter * dx * (uniform() - 0.5)).rem_euclid(len);
        }
    }
    initial
}

#[test]
fn particle_shifting_keeps_a_1d_jittered_lake_at_rest() {
    // In 1D the adjoint coupling only slows what a jitter feeds (1e-9 -> 1e-3 m/s in 40 s at
    // 0.1 dx): shifting relaxes the arrangement (equations::shifting; docs/scheme.md,
    // finding 13). 200 particles at dx = 0.02, 0.3 dx, 20 s (1e4 steps); and the same lake
    // without the shift grows, so it is the shift that holds it.
    let (len, dx) = (4.0, 0.02);
    assert_stays_at_rest_over_background(jittered_lake::<1>(len, dx, 0.3), len, 20.0);
    let (start, end) = at_rest_over_background(jittered_lake::<1>(len, dx, 0.3), len, 10.0, 0.0);
    assert!(
        end > 10.0 * start,
        "without shifting: {start:e} -> {end:e} m/s"
    );
}

#[test]
fn the_default_keeps_a_2d_lake_above_its_background_depth_at_rest_on_a_jittered_lattice() {
    // The lake above, its particles moved off the lattice at random by up to 0.3 dx per
    // axis: on a disordered arrangement the consistent pressure sum and the corrected
    // divergence are not adjoint, and without the adjoint coupling
    // (equations::riemann::adjoint_coupling) such a perturbation grew 1e-9 -> 0.13 m/s in 2 s
    // and diverged; docs/scheme.md, finding 12 (which also has the arrangements it only
    // slows: a structured jitter with pairs 0.4 dx apart, and 1D).
    let (len, dx) = (1.2, 0.05);
    let initial = jittered_lake::<2>(len, dx, 0.3);
    assert_stays_at_rest_over_background(initial, len, 10.0);
}

#[test]
fn the_default_keeps_a_lake_at_rest_on_any_arrangement() {
    // With the background pressure of the lake, every pair term of the default scheme is
    // zero on still water wherever the particles sit: a jittered lattice in a walled 2D box
    // (and a 1D one) stays exactly at rest, with no lattice to relax.
    fn jittered<const D: usize>(len: f64, dx: f64) -> InitialState<f64, D> {
        let mut s = lattice::<D>(len, dx, |_| 1.0, still);
        for (k, x) in s.position.iter_mut().enumerate() {
            for a in 0..D {
                // A deterministic jitter of up to 0.3 dx per axis.
                let u = ((k * 7919 + a * 104_729) % 1000) as f64 / 1000.0 - 0.5;
                x[a] += 0.6 * dx * u;
            }
        }
        s
    }
    let sim = run(
        jittered::<2>(4.0, 0.2),
        domain(4.0, Side::Wall),
        default_scheme(2),
        5.0,
    );
    assert!(sim.steps() > 50, "the run took {} steps", sim.steps());
    assert!(sim.state().v.iter().all(|v| v.norm() == 0.0));
    assert!(sim.state().depth.iter().all(|&a| a == 1.0));
    let sim = run(
        jittered::<1>(4.0, 0.05),
        domain(4.0, Side::Wall),
        default_scheme(1),
        5.0,
    );
    assert!(sim.state().v.iter().all(|v| v.norm() == 0.0));
}

#[test]
fn a_step_that_no_longer_advances_the_clock_is_an_error_not_a_hang() {
    // cfl = 1e-300 makes dt ~ 1e-302 s: t + dt == t, and the loop would spin at t = 0 for
    // ever (issue 14). The run must stop with a divergence that says so.
    let config = Config {
        cfl: 1e-300,
        ..default_scheme(1)
    };
    let mut sim = Simulation::new(
        domain(1.0, Side::Wall),
        lattice::<1>(1.0, 0.1, hump(1.0, 0.01), still),
        config,
    )
    .unwrap();
    let err = sim.advance(1.0, None).unwrap_err();
    assert!(
        matches!(&err, Error::Diverged { advice, .. } if advice.contains("no longer advances")),
        "{err}"
    );
    assert_eq!(sim.time(), 0.0);
}

#[test]
fn splitting_keeps_volume_and_momentum_and_stays_deterministic() {
    // A periodic flow v_a = sin(2 pi x_a / L) m/s stretches the particles about x = 0;
    // with splitting at 1.2 dx they are split there. Splitting halves volumes, which is
    // exact, and keeps each velocity: the volume stays the same sum up to the round-off of
    // a reordered sum, and the symmetric scheme's momentum up to the usual round-off.
    fn case<const D: usize>(threads: usize) -> Simulation<f64, D> {
        let (len, dx) = (6.0, if D == 1 { 0.05 } else { 0.2 });
        let flow = move |x: &Vector<f64, D>| {
            Vector::<f64, D>::from_fn(|a, _| (2.0 * std::f64::consts::PI * x[a] / len).sin())
        };
        let config = Config {
            background_depth: 1.0,
            split: Some(Splitting {
                dx,
                ratio: 1.2,
                max_particles: usize::MAX,
                layers_only: false,
            }),
            ..config(RIEMANN, threads)
        };
        let initial = lattice::<D>(len, dx, |_| 1.0, flow);
        let mut sim = Simulation::new(domain(len, Side::Periodic), initial, config).unwrap();
        let (volume, momentum) = (sim.diagnostics().volume, sim.diagnostics().momentum);
        let n = sim.len();
        sim.advance(1.5, None).unwrap();
        assert!(sim.len() > n, "{D}D: nothing was split");
        let after = sim.diagnostics();
        let round_off = f64::EPSILON * sim.len() as f64 * volume;
        assert!((after.volume - volume).abs() <= round_off, "{D}D volume");
        for (after, before) in after.momentum.iter().zip(momentum) {
            let drift = (after - before).abs();
            assert!(
                drift <= 1e-13 * volume * sim.steps() as f64,
                "{D}D momentum {drift:e}"
            );
        }
        sim
    }
    assert_same(&case::<1>(1), &case::<1>(2));
    assert_same(&case::<2>(1), &case::<2>(2));
}

#[test]
fn splitting_stops_at_the_particle_cap() {
    let (len, dx) = (6.0, 0.05);
    let flow = move |x: &Vector<f64, 1>| {
        Vector::<f64, 1>::new((2.0 * std::f64::consts::PI * x[0] / len).sin())
    };
    let n = (len / dx).round() as usize;
    let config = Config {
        background_depth: 1.0,
        split: Some(Splitting {
            dx,
            ratio: 1.2,
            max_particles: n + 3,
            layers_only: false,
        }),
        ..config(RIEMANN, 2)
    };
    let initial = lattice::<1>(len, dx, |_| 1.0, flow);
    let mut sim = Simulation::new(domain(len, Side::Periodic), initial, config).unwrap();
    sim.advance(1.5, None).unwrap();
    assert_eq!(sim.len(), n + 3);
}

/// Sponge layers at both ends of x over a box 8 m long, periodic across y in 2D.
/// A channel 8 m long between walls with a sponge at each end, periodic and 1 m wide across
/// (a uniform current or a plane wave along x needs no more width: the supports reach
/// 0.26 m), and its lattice.
fn x_layers<const D: usize>(
    dx: f64,
    depth: impl Fn(&Vector<f64, D>) -> f64,
    vel: impl Fn(&Vector<f64, D>) -> Vector<f64, D>,
) -> (Domain<f64, D>, Layers<f64, D>, InitialState<f64, D>) {
    let len = Vector::<f64, D>::from_fn(|a, _| if a == 0 { 8.0 } else { 1.0 });
    let mut d = domain::<D>(8.0, Side::Periodic);
    d.hi = len;
    d.sides[0] = [Side::Wall, Side::Wall];
    let mut layers = sponges(&[0]);
    layers.hi = Vector::from_fn(|a, _| if a == 0 { 7.0 } else { len[a] });
    (d, layers, lattice_box(len, dx, depth, vel))
}

fn an_emptied_layer_stops_the_run<const D: usize>() {
    // A current of 0.5 m/s along x everywhere: the x- layer's particles leave with it and the
    // sink refills those left behind, until one carries three lattice particles' water.
    let dx = 0.1;
    let config = Config {
        dx,
        ..default_scheme(2)
    };
    let current =
        |_: &Vector<f64, D>| Vector::<f64, D>::from_fn(|a, _| 0.5 * (a == 0) as u8 as f64);
    let (d, layers, initial) = x_layers::<D>(dx, |_| 1.0, current);
    let mut sim = Simulation::with_layers(d, initial, config.clone(), Some(layers)).unwrap();
    match sim.advance(30.0, None) {
        Err(Error::LayerEmptied(emptied)) => {
            let shallowsph_core::error::Emptied {
                side,
                time,
                spacing,
                advice,
                ..
            } = *emptied;
            assert_eq!(side, "x-");
            assert!(
                time < 30.0 && time == sim.time(),
                "stopped at {time} s, the state is there"
            );
            assert!(spacing > 3.0, "{spacing}");
            assert!(advice.contains("split_spacing"), "{advice}");
            assert!(sim.state().first_bad().is_none());
        }
        other => panic!("expected LayerEmptied, got {other:?}"),
    }
    // Still water in the same layers with a wave through them, for as long: no layer empties.
    let hump = |x: &Vector<f64, D>| 1.0 + 0.05 * (-(x[0] - 4.0).powi(2)).exp();
    let (d, layers, initial) = x_layers::<D>(dx, hump, still);
    let mut sim = Simulation::with_layers(d, initial, config, Some(layers)).unwrap();
    sim.advance(30.0, None).unwrap();
}

#[test]
fn an_emptied_layer_stops_the_run_1d() {
    an_emptied_layer_stops_the_run::<1>();
}

#[test]
fn an_emptied_layer_stops_the_run_2d() {
    an_emptied_layer_stops_the_run::<2>();
}

fn a_current_through_layers_keeps_its_particles<const D: usize>(
    threads: usize,
) -> Simulation<f64, D> {
    // The current of `an_emptied_layer_stops_the_run` with the layers' splitting (the
    // default, which splits no particle of the domain): the x- layer splits the particles
    // the current draws apart (and the x+ layer would merge those it piled
    // up; merging itself is tested in `refinement`), and the run goes on past the time the
    // layer emptied, with the count bounded, each particle's id unique, the water budget
    // closed to round-off, and the result bitwise the same on any thread count.
    let dx = 0.1;
    let config = Config {
        dx,
        split: Some(Splitting {
            dx,
            ratio: 1.5,
            max_particles: usize::MAX,
            layers_only: true,
        }),
        threads: Some(threads),
        ..default_scheme(threads)
    };
    let current =
        |_: &Vector<f64, D>| Vector::<f64, D>::from_fn(|a, _| 0.5 * (a == 0) as u8 as f64);
    let (d, layers, initial) = x_layers::<D>(dx, |_| 1.0, current);
    let mut sim = Simulation::with_layers(d, initial, config, Some(layers)).unwrap();
    let n = sim.len();
    let start = sim.diagnostics();
    let mut made = 0;
    for t in [10.0, 20.0, 30.0] {
        sim.advance(t, None).unwrap();
        let ids = sim.ids();
        let mut sorted = ids.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), ids.len(), "{D}D: ids unique");
        made = ids.iter().max().map_or(0, |&m| m as usize + 1);
        let count = sim.len() as f64 / n as f64;
        assert!(
            (0.8..=1.25).contains(&count),
            "{D}D at {t} s: {count} x the start"
        );
    }
    assert!(made > n, "{D}D: the x- layer split ({made} ids for {n})");
    // Splits and merges move water between particles, never in or out: the total is the
    // start's plus what the sinks added, to the round-off of the sums.
    let d = sim.diagnostics();
    let expected = start.volume + d.volume_sink;
    let round_off = 1e-14 * sim.steps() as f64 * start.volume;
    assert!(
        (d.volume - expected).abs() <= round_off,
        "{D}D volume {} vs {expected}",
        d.volume
    );
    sim
}

#[test]
fn a_current_through_layers_keeps_its_particles_with_splitting_and_merging() {
    assert_same(
        &a_current_through_layers_keeps_its_particles::<1>(1),
        &a_current_through_layers_keeps_its_particles::<1>(2),
    );
    a_current_through_layers_keeps_its_particles::<2>(2);
}
