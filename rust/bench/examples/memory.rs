//! Resident memory of the engine alone, per particle, on the 2D benchmark lattice:
//!
//!     cargo run --release -p shallowsph-bench --example memory -- \
//!         [SIDE] [riemann|summation|fixed|continuity] [rollback|no-rollback]
//!
//! `riemann` is the default scheme (Python's `formulation="auto"`: the blended pressure and
//! the background pressure of the 1 m lake).
//!
//! Reads VmRSS and VmHWM from /proc/self/status (Linux) before building the initial state,
//! after building the simulation and after a few steps; MEMORY_TRACE=1 prints each step's.

use shallowsph_core::{Config, Formulation, PressureForm, Simulation, SmoothingLength};

use shallowsph_bench::lattice;

fn status(key: &str) -> f64 {
    let text = std::fs::read_to_string("/proc/self/status").expect("Linux /proc");
    let line = text.lines().find(|l| l.starts_with(key)).expect("key");
    let kib: f64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    kib * 1024.0
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let side: usize = args.get(1).map_or(1000, |s| s.parse().expect("SIDE"));
    let scheme = args.get(2).map_or("riemann", |s| s.as_str());
    let formulation = match scheme {
        "riemann" => Formulation::Riemann(PressureForm::Blended),
        "summation" => Formulation::Summation(SmoothingLength::Variable),
        "fixed" => Formulation::Summation(SmoothingLength::Fixed(PressureForm::Symmetric)),
        "continuity" => Formulation::Continuity(PressureForm::Difference),
        other => panic!("unknown formulation {other}"),
    };
    let n = side * side;
    let base = status("VmRSS:");
    let (domain, initial) = lattice(side);
    let rollback = args.get(3).map_or("rollback", |s| s.as_str()) == "rollback";
    let config = Config {
        formulation,
        threads: Some(1),
        rollback,
        background_depth: if scheme == "riemann" { 1.0 } else { 0.0 },
        ..Config::default()
    };
    let mut sim = Simulation::new(domain, initial, config).expect("valid scene");
    let built = status("VmRSS:");
    let built_peak = status("VmHWM:");
    for _ in 0..3 {
        let until = sim.time() + sim.next_dt() * 0.999;
        sim.advance(until, None).expect("finite");
        if std::env::var("MEMORY_TRACE").is_ok() {
            eprintln!(
                "  step: rss {:.0} hwm {:.0}",
                (status("VmRSS:") - base) / n as f64,
                (status("VmHWM:") - base) / n as f64
            );
        }
    }
    let stepped = status("VmRSS:");
    let peak = status("VmHWM:");
    let per = |bytes: f64| (bytes - base) / n as f64;
    println!(
        "N = {n}: built {:.0} B/particle (peak {:.0}), after 3 steps {:.0}, peak {:.0}",
        per(built),
        per(built_peak),
        per(stepped),
        per(peak)
    );
}
