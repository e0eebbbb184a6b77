//! The bed and its friction, tested on the stepper: a lake at rest stays at rest over any bed
//! (well balanced), and Manning's friction decays a uniform current as the exact solution does.
//! Each property has a 1D and a 2D case.

use shallowsph_core::refinement::Splitting;
use shallowsph_core::{
    Config, Domain, Formulation, InitialState, PressureForm, Raster, Side, Simulation, Terrain,
    Vector,
};

/// The raster of `f` over [0, len]^D at node spacing `spacing`.
fn raster<const D: usize>(
    len: f64,
    spacing: f64,
    f: impl Fn(&Vector<f64, D>) -> f64,
) -> Raster<f64, D> {
    let n = (len / spacing).round() as usize + 1;
    let count = n.pow(D as u32);
    let values = (0..count)
        .map(|mut k| {
            let x = Vector::<f64, D>::from_fn(|_, _| {
                let i = k % n;
                k /= n;
                i as f64 * spacing
            });
            f(&x)
        })
        .collect();
    Raster {
        origin: Vector::zeros(),
        spacing: Vector::from_element(spacing),
        shape: [n; D],
        values,
    }
}

/// The bed's rise over one spacing `dx` at `x`, by central differences (the Python
/// package leaves a point dry when its depth is below a tenth of it).
fn rise<const D: usize>(bed: &Raster<f64, D>, x: &Vector<f64, D>, dx: f64) -> f64 {
    (0..D)
        .map(|a| {
            let mut step = Vector::<f64, D>::zeros();
            step[a] = 0.5 * dx;
            (bed.at(&(x + step)) - bed.at(&(x - step))).powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

/// The wet lattice points of spacing `dx` in [0, len]^D under the level `level` over `bed`
/// (nearer the shoreline than a tenth of a spacing: dry), with velocity `u`.
fn lake<const D: usize>(
    len: f64,
    dx: f64,
    bed: &Raster<f64, D>,
    level: f64,
    u: Vector<f64, D>,
) -> InitialState<f64, D> {
    let n = (len / dx).round() as usize;
    let position: Vec<Vector<f64, D>> = (0..n.pow(D as u32))
        .map(|mut k| {
            Vector::<f64, D>::from_fn(|_, _| {
                let i = k % n;
                k /= n;
                (i as f64 + 0.5) * dx
            })
        })
        .filter(|x| level - bed.at(x) > 0.1 * rise(bed, x, dx))
        .collect();
    let count = position.len();
    InitialState {
        velocity: vec![u; count],
        depth: position.iter().map(|x| level - bed.at(x)).collect(),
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

fn config(background: f64) -> Config<f64> {
    Config {
        formulation: Formulation::Riemann(PressureForm::Blended),
        background_depth: background,
        threads: Some(2),
        ..Config::default()
    }
}

/// The terrain of a frictionless scene over `bed` at spacing `dx`, with the smoothing-length
/// limit a drying particle takes (16 times the lattice's).
fn on_bed<const D: usize>(bed: Raster<f64, D>, dx: f64) -> Terrain<f64, D> {
    Terrain {
        bed: Some(bed),
        manning: None,
        max_smoothing: Some(16.0 * 1.3 * dx),
    }
}

fn max_speed<const D: usize>(sim: &Simulation<f64, D>) -> f64 {
    sim.state().v.iter().map(|v| v.norm()).fold(0.0, f64::max)
}

/// A bed elevation z_b(x) [m].
type Bed<const D: usize> = Box<dyn Fn(&Vector<f64, D>) -> f64>;

/// The SWASHES beds (Delestre et al. 2013), scaled to a box of side `len`: a submerged
/// Gaussian bump, a step, and a bump that rises above the level (an island); and a plane
/// rising toward the high walls (0.1 along x, 0.05 along y), the water 0.05 m deep at the x+
/// wall in 1D and its shoreline crossing the walls near their corner in 2D.
fn beds<const D: usize>(len: f64) -> [(&'static str, Bed<D>, f64); 4] {
    let centre = Vector::<f64, D>::from_element(0.5 * len);
    let r2 = move |x: &Vector<f64, D>| (x - centre).norm_squared();
    [
        ("bump", Box::new(move |x| 0.3 * (-r2(x) / 0.5).exp()), 0.6),
        (
            "step",
            Box::new(move |x| if x[0] > 0.4 * len { 0.25 } else { 0.0 }),
            0.5,
        ),
        ("island", Box::new(move |x| 0.8 * (-r2(x) / 0.8).exp()), 0.5),
        (
            "slope",
            Box::new(|x| 0.1 * x[0] + if D > 1 { 0.05 * x[D - 1] } else { 0.0 }),
            if D == 1 { 0.1 * len - 0.05 } else { 0.14 * len },
        ),
    ]
}

/// `initial` over `bed` in a walled box of side `len`, run for `steps` steps; with the volume
/// it started with.
fn walled_lake<const D: usize>(
    len: f64,
    dx: f64,
    bed: Raster<f64, D>,
    initial: InitialState<f64, D>,
    steps: u64,
) -> (Simulation<f64, D>, f64) {
    let mut sim = Simulation::build(
        domain(len, Side::Wall),
        initial,
        config(0.0),
        None,
        on_bed(bed, dx),
    )
    .unwrap();
    let volume = sim.diagnostics().volume;
    sim.advance_limited(f64::MAX, None, Some(steps)).unwrap();
    assert_eq!(sim.steps(), steps);
    (sim, volume)
}

fn lake_stays_at_rest<const D: usize>(len: f64, dx: f64, steps: u64, only: &[&str]) {
    for (name, bed, level) in beds::<D>(len) {
        if !only.contains(&name) {
            continue;
        }
        // At half the particle spacing the step's ramp is one raster cell, and the particles
        // sit on nodes: the case that grew without the bed's dissipation weight.
        let bed = raster::<D>(len, 0.5 * dx, bed);
        let initial = lake(len, dx, &bed, level, Vector::zeros());
        let (sim, volume) = walled_lake(len, dx, bed, initial, steps);
        // Round-off only: the pressure and bed sums cancel term by term (1e-16 of g A / h per
        // step, a random walk far below the bound over 1e4 steps).
        let speed = max_speed(&sim);
        assert!(
            speed < 1e-10,
            "{D}D {name}: max |v| = {speed:e} m/s after {steps} steps"
        );
        assert_eq!(sim.diagnostics().volume, volume);
    }
}

#[test]
fn a_lake_at_rest_over_a_bump_a_step_and_an_island_stays_at_rest_in_1d() {
    lake_stays_at_rest::<1>(4.0, 0.02, 10_000, &["bump", "step", "island"]);
}

/// The island's shoreline cuts the lattice in every direction; before the pressure blend had
/// a floor its shallowest ring grew from round-off (docs/scheme.md, finding 10: 1.2e-4 m/s
/// within the first 1000 steps at dx 0.15). In 2D the stepper is checked here over 2000
/// steps; issue 15's 1e4 steps in 2D are tests/test_coast.py's (the same beds through the
/// Python API), which CI runs as well.
#[test]
fn a_lake_at_rest_over_a_bump_a_step_and_an_island_stays_at_rest_in_2d() {
    lake_stays_at_rest::<2>(3.0, 0.25, 2_000, &["bump", "step"]);
    lake_stays_at_rest::<2>(3.0, 0.15, 2_000, &["island"]);
}

/// A wall over a sloping bed: its images mirror the surface and stand on the bed continued
/// through the wall (depth less twice the bed's rise to the wall; dry ones dropped), and the
/// pair terms balance across it as inside.
#[test]
fn a_lake_at_rest_against_walls_up_a_slope_stays_at_rest_in_1d_and_2d() {
    lake_stays_at_rest::<1>(4.0, 0.02, 10_000, &["slope"]);
    // 2000 steps in 2D, as above (tests/test_coast.py runs the 2D slope for 1e4).
    lake_stays_at_rest::<2>(3.0, 0.15, 2_000, &["slope"]);
}

/// Manning's uniform current in a periodic flat channel: u(t) = u0 / (1 + g n^2 u0 t / h^(4/3)).
fn manning_decays_a_current_exactly<const D: usize>() {
    let (len, dx, depth, n, u0, g) = (2.0, 0.1, 0.5, 0.03, 1.0, 9.81);
    let flat = Raster::<f64, D>::uniform(0.0);
    let mut u = Vector::<f64, D>::zeros();
    u[0] = u0;
    let initial = lake(len, dx, &flat, depth, u);
    let terrain = Terrain {
        bed: None,
        manning: Some(Raster::uniform(n)),
        max_smoothing: None,
    };
    let mut sim = Simulation::build(
        domain(len, Side::Periodic),
        initial,
        config(depth),
        None,
        terrain,
    )
    .unwrap();
    let k = g * n * n / f64::powf(depth, 4.0 / 3.0);
    let halving = 1.0 / (k * u0);
    for t in [0.25, 0.5, 0.75, 1.0].map(|f| f * halving) {
        sim.advance(t, None).unwrap();
        let exact = u0 / (1.0 + k * u0 * t);
        for v in &sim.state().v {
            let error = (v[0] - exact).abs() / exact;
            // The split integration is exact for a uniform current (the depth stays uniform).
            assert!(
                error < 1e-9,
                "{D}D at t = {t:.2} s: u = {} against {exact}",
                v[0]
            );
        }
    }
}

#[test]
fn manning_friction_decays_a_uniform_current_as_the_exact_solution_in_1d_and_2d() {
    manning_decays_a_current_exactly::<1>();
    manning_decays_a_current_exactly::<2>();
}

#[test]
fn a_bed_needs_the_riemann_scheme() {
    let bed = raster::<1>(4.0, 0.05, |x| 0.1 * x[0]);
    let initial = lake(4.0, 0.1, &bed, 1.0, Vector::zeros());
    let terrain = Terrain {
        bed: Some(bed),
        manning: None,
        max_smoothing: None,
    };
    let continuity = Config {
        formulation: Formulation::Continuity(PressureForm::Difference),
        ..config(0.0)
    };
    let err = Simulation::build(domain(4.0, Side::Wall), initial, continuity, None, terrain)
        .err()
        .unwrap();
    assert!(err.to_string().contains("riemann"), "{err}");
}

/// A lake over a flat bed (z_b = 0, which takes the wet-dry scheme) on a lattice jittered by
/// up to 0.1 dx per axis, the disorder a run leaves: exactly at rest. Disordered interior
/// particles have a kernel incompleteness as large as an edge's; before the free edge's
/// dry-side push was gated by the moment matrix they took it, with its conservative sum
/// without a background pressure, and the lake moved (7e-2 m/s in 1D, 2.6e-2 in 2D).
#[test]
fn a_lake_at_rest_on_a_disordered_arrangement_over_a_flat_bed_stays_at_rest() {
    fn check<const D: usize>(len: f64, dx: f64, steps: u64) {
        let bed = raster::<D>(len, dx, |_| 0.0);
        let mut initial = lake(len, dx, &bed, 0.6, Vector::zeros());
        for (k, x) in initial.position.iter_mut().enumerate() {
            for a in 0..D {
                // A deterministic jitter of up to 0.1 dx per axis.
                let u = ((k * 7919 + a * 104_729) % 1000) as f64 / 1000.0 - 0.5;
                x[a] += 0.2 * dx * u;
            }
        }
        let speed = max_speed(&walled_lake(len, dx, bed, initial, steps).0);
        assert!(
            speed < 1e-10,
            "{D}D: max |v| = {speed:e} m/s after {steps} steps"
        );
    }
    check::<1>(4.0, 0.02, 10_000);
    check::<2>(3.0, 0.1, 3_000);
}

/// A lattice of spacing `dx` whose areas are `packing` dx^D over a flat bed in a walled box:
/// the particles' concentration sum_j V_j W_ij is `packing` everywhere (the wall images fill
/// the edges), and after `time` the depth, `depth` at the start, is returned per particle.
fn packed_lake<const D: usize>(packing: f64, overlap: f64, time: f64) -> Vec<f64> {
    let (len, dx, depth) = (0.16, 0.01, 0.1);
    let flat = Raster::<f64, D>::uniform(0.0);
    let mut initial = lake(len, dx, &flat, depth, Vector::zeros());
    initial.area = vec![packing * dx.powi(D as i32); initial.position.len()];
    let terrain = on_bed(flat, dx);
    let config = Config {
        overlap,
        ..config(0.0)
    };
    let mut sim =
        Simulation::build(domain(len, Side::Wall), initial, config, None, terrain).unwrap();
    let volume = sim.diagnostics().volume;
    sim.advance(time, None).unwrap();
    assert_eq!(sim.diagnostics().volume, volume);
    assert!(max_speed(&sim) < 1e-10, "{D}D: {:e} m/s", max_speed(&sim));
    sim.state().depth.clone()
}

/// The overlap relaxation (crate::equations::overlap) on the stepper: particles whose areas
/// overlap twice over carry twice the water their depth says; the depth rises to A C / 1.25
/// at the rate 0.1 c / h (at least 3.8 /s here), so 4 s leaves e^-15 of the way, and the
/// lattice sum's own error, O(1e-3), is what 1 % bounds. Within the tolerance (C = 1.2) and
/// without the relaxation nothing changes, to the bit; uniform, nothing moves.
fn packed_water_shows_in_the_depth<const D: usize>() {
    for d in packed_lake::<D>(2.0, 0.1, 4.0) {
        assert!(
            (d / (0.1 * 2.0 / 1.25) - 1.0).abs() < 1e-2,
            "{D}D: depth {d}"
        );
    }
    assert!(packed_lake::<D>(1.2, 0.1, 4.0).iter().all(|&d| d == 0.1));
    assert!(packed_lake::<D>(2.0, 0.0, 4.0).iter().all(|&d| d == 0.1));
}

#[test]
fn packed_water_shows_in_the_depth_in_1d() {
    packed_water_shows_in_the_depth::<1>();
}

#[test]
fn packed_water_shows_in_the_depth_in_2d() {
    packed_water_shows_in_the_depth::<2>();
}

/// Ritter's dam break (1 m deep for x < 0, dry beyond) with the domain's particles split as
/// they stretch: no water may run faster than the front, 2 sqrt(g h0), and the front cannot
/// pass 2 sqrt(g h0) t. Without the free edge's invariant bound (`equations::invariant`) the
/// split tip ran at 1.06x that by 0.25 s. In 2D, a walled channel across the flow, which stays
/// planar. On one thread the run is bitwise the one on two.
#[test]
fn a_split_front_onto_a_dry_bed_runs_no_faster_than_the_exact_front() {
    fn check<const D: usize>(dx: f64, width: f64) {
        let one = run::<D>(dx, width, 1);
        let two = run::<D>(dx, width, 2);
        let (a, b) = (one.state(), two.state());
        assert!(a.x == b.x && a.v == b.v && a.depth == b.depth && a.h == b.h);
    }
    fn run<const D: usize>(dx: f64, width: f64, threads: usize) -> Simulation<f64, D> {
        let (lo, hi) = (-4.0, 8.0);
        let mut domain = Domain::<f64, D> {
            lo: Vector::from_element(0.0),
            hi: Vector::from_element(width),
            sides: [[Side::Wall; 2]; D],
        };
        (domain.lo[0], domain.hi[0]) = (lo, hi);
        let rows = (width / dx).round() as usize;
        let columns = (-lo / dx).round() as usize;
        let position: Vec<Vector<f64, D>> = (0..columns * rows.pow(D as u32 - 1))
            .map(|k| {
                let mut x = Vector::<f64, D>::zeros();
                x[0] = lo + ((k % columns) as f64 + 0.5) * dx;
                if D == 2 {
                    x[1] = ((k / columns) as f64 + 0.5) * dx;
                }
                x
            })
            .collect();
        let n = position.len();
        let initial = InitialState {
            velocity: vec![Vector::zeros(); n],
            depth: vec![1.0; n],
            area: vec![dx.powi(D as i32); n],
            position,
        };
        let terrain = on_bed(Raster::uniform(0.0), dx);
        let split = Splitting {
            dx,
            ratio: 2.0,
            max_particles: 4 * n,
            layers_only: false,
        };
        let config = Config {
            split: Some(split),
            dx,
            threads: Some(threads),
            ..config(0.0)
        };
        let mut sim = Simulation::build(domain, initial, config, None, terrain).unwrap();
        let front = 2.0 * 9.81f64.sqrt();
        for t in [0.1, 0.2, 0.3, 0.4, 0.5] {
            sim.advance_limited(t, None, None).unwrap();
            let st = sim.state();
            let fastest = st.v.iter().map(|v| v[0]).fold(f64::MIN, f64::max);
            let ahead = st.x.iter().map(|x| x[0]).fold(f64::MIN, f64::max);
            assert!(fastest <= front, "{D}D, t = {t}: {fastest} m/s");
            assert!(ahead <= front * t, "{D}D, t = {t}: front at {ahead} m");
            if D == 2 {
                let across = st.v.iter().map(|v| v[D - 1].abs()).fold(0.0, f64::max);
                assert!(across < 1e-9, "{D}D: v_y = {across}");
            }
        }
        assert!(sim.state().len() > n, "{D}D: the tip was split");
        sim
    }
    check::<1>(0.01, 0.0);
    check::<2>(0.04, 0.4);
}
