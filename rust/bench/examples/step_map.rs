//! The Jacobian of one leapfrog step about a lake at rest around a 2D island, by central
//! differences on a checkpoint: for the linear stability of the scheme at a shoreline.
//!
//!     cargo run --release -p shallowsph-bench --example step_map -- DX CFL OUT [MODE AMPLITUDE]
//!
//! writes OUT.bin (the n x n Jacobian, f64 little-endian, row-major, state ordered
//! x, v, depth, accel per particle) and OUT.txt (x y depth bed dt per particle). With MODE (a
//! file of n f64) it instead runs from the lake plus AMPLITUDE x MODE and prints max |v|.
//! `bench/shoreline_modes.py` drives it and reads the eigenvalues.

use std::io::Write;

use shallowsph_core::{
    Config, Domain, Formulation, InitialState, PressureForm, Raster, Side, Simulation, Terrain,
    Vector,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dx: f64 = args[1].parse().unwrap();
    let cfl: f64 = args[2].parse().unwrap();
    let out = &args[3];
    let len = 3.0;
    let level = 0.5;
    let bed_fn =
        |x: &Vector<f64, 2>| 0.8 * (-((x[0] - 1.5).powi(2) + (x[1] - 1.5).powi(2)) / 0.8).exp();
    let spacing = 0.5 * dx;
    let nodes = (len / spacing).round() as usize + 1;
    let mut values = Vec::with_capacity(nodes * nodes);
    for j in 0..nodes {
        for i in 0..nodes {
            values.push(bed_fn(&Vector::<f64, 2>::from([
                i as f64 * spacing,
                j as f64 * spacing,
            ])));
        }
    }
    let bed = Raster {
        origin: Vector::zeros(),
        spacing: Vector::from_element(spacing),
        shape: [nodes; 2],
        values,
    };
    let n = (len / dx).round() as usize;
    let rise = |x: &Vector<f64, 2>| {
        (0..2)
            .map(|a| {
                let mut s = Vector::<f64, 2>::zeros();
                s[a] = 0.5 * dx;
                (bed.at(&(x + s)) - bed.at(&(x - s))).powi(2)
            })
            .sum::<f64>()
            .sqrt()
    };
    let position: Vec<Vector<f64, 2>> = (0..n * n)
        .map(|k| {
            Vector::<f64, 2>::from([
                (k % n) as f64 * dx + 0.5 * dx,
                (k / n) as f64 * dx + 0.5 * dx,
            ])
        })
        .filter(|x| level - bed.at(x) > 0.1 * rise(x))
        .collect();
    let count = position.len();
    let initial = InitialState {
        velocity: vec![Vector::zeros(); count],
        depth: position.iter().map(|x| level - bed.at(x)).collect(),
        area: vec![dx * dx; count],
        position,
    };
    let domain = Domain {
        lo: Vector::zeros(),
        hi: Vector::from_element(len),
        sides: [[Side::Wall; 2]; 2],
    };
    let config = Config {
        formulation: Formulation::Riemann(PressureForm::Blended),
        background_depth: 0.0,
        threads: Some(1),
        cfl,
        ..Config::default()
    };
    let terrain = || Terrain {
        bed: Some(bed.clone()),
        manning: None,
        max_smoothing: Some(16.0 * 1.3 * dx),
    };
    let sim = Simulation::build(domain.clone(), initial, config.clone(), None, terrain()).unwrap();
    // One step first, so that dt_next is the running one and the state is a running state.
    let mut sim = sim;
    sim.advance_limited(f64::MAX, None, Some(1)).unwrap();
    let base = sim.checkpoint();
    let dt = base.dt_next;
    eprintln!("N = {count}, dt = {dt}");
    let dim = 7 * count;
    let get = |c: &shallowsph_core::Checkpoint<f64, 2>, k: usize| -> f64 {
        let (i, f) = (k / 7, k % 7);
        let s = &c.state;
        match f {
            0 | 1 => s.x[i][f],
            2 | 3 => s.v[i][f - 2],
            4 => s.depth[i],
            _ => s.accel[i][f - 5],
        }
    };
    let set = |c: &mut shallowsph_core::Checkpoint<f64, 2>, k: usize, value: f64| {
        let (i, f) = (k / 7, k % 7);
        let s = &mut c.state;
        match f {
            0 | 1 => s.x[i][f] = value,
            2 | 3 => s.v[i][f - 2] = value,
            4 => s.depth[i] = value,
            _ => s.accel[i][f - 5] = value,
        }
    };
    let step = |c: shallowsph_core::Checkpoint<f64, 2>| {
        let mut s =
            Simulation::restore(domain.clone(), config.clone(), None, terrain(), c).unwrap();
        s.advance_limited(f64::MAX, None, Some(1)).unwrap();
        s.checkpoint()
    };
    if args.len() > 4 {
        // Run from the base state plus AMP times the mode in file args[4].
        let amp: f64 = args[5].parse().unwrap();
        let bytes = std::fs::read(&args[4]).unwrap();
        let mode: Vec<f64> = bytes
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        let mut c = base.clone();
        for (k, m) in mode.iter().enumerate().take(dim) {
            set(&mut c, k, get(&base, k) + amp * m);
        }
        let mut s =
            Simulation::restore(domain.clone(), config.clone(), None, terrain(), c).unwrap();
        for block in 0..20 {
            s.advance_limited(f64::MAX, None, Some(50)).unwrap();
            let vmax = s.state().v.iter().map(|v| v.norm()).fold(0.0, f64::max);
            println!("{} {:.4} {:.3e}", (block + 1) * 50, s.time(), vmax);
        }
        return;
    }
    let mut jac = vec![0.0f64; dim * dim];
    for k in 0..dim {
        let scale = match k % 7 {
            0 | 1 => 1e-7 * dx,
            2 | 3 => 1e-7,
            4 => 1e-7,
            _ => 1e-5,
        };
        let mut plus = base.clone();
        let mut minus = base.clone();
        set(&mut plus, k, get(&base, k) + scale);
        set(&mut minus, k, get(&base, k) - scale);
        let (p, m) = (step(plus), step(minus));
        for r in 0..dim {
            jac[r * dim + k] = (get(&p, r) - get(&m, r)) / (2.0 * scale);
        }
    }
    let mut f = std::fs::File::create(format!("{out}.bin")).unwrap();
    for v in &jac {
        f.write_all(&v.to_le_bytes()).unwrap();
    }
    let mut t = std::fs::File::create(format!("{out}.txt")).unwrap();
    for i in 0..count {
        let s = &base.state;
        writeln!(
            t,
            "{} {} {} {} {}",
            s.x[i][0], s.x[i][1], s.depth[i], s.bed[i], dt
        )
        .unwrap();
    }
}
