//! Criterion benches of the pieces of a step: kernel evaluation, neighbour search, one full
//! step of each formulation, on the 2D lattice `bench/run.py` and `sph_limit.c` use (dx = 1,
//! h = 1.3 dx, a small bump on still water, walls).
//!
//!     cargo bench -p shallowsph-bench                 # everything (about 2 minutes)
//!     cargo bench -p shallowsph-bench -- step         # one group
//!
//! Wall-clock numbers on a shared machine are noisy: compare benches of one run.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use shallowsph_core::kernels::Kernel;
use shallowsph_core::neighbours::CellGrid;
use shallowsph_core::{Config, Formulation, KernelKind, PressureForm, Simulation, SmoothingLength};

use shallowsph_bench::lattice;

fn kernels(c: &mut Criterion) {
    let mut group = c.benchmark_group("kernel");
    let radii: Vec<f64> = (0..1024).map(|i| i as f64 * 2.6 / 1024.0).collect();
    group.throughput(Throughput::Elements(radii.len() as u64));
    for kind in KernelKind::ALL {
        let kernel = Kernel::<f64, 2>::new(kind);
        let inv_h = 1.0 / 1.3;
        group.bench_function(format!("{kind:?} W"), |b| {
            b.iter(|| {
                radii
                    .iter()
                    .map(|&r| kernel.w_inv(black_box(r), inv_h))
                    .sum::<f64>()
            })
        });
        group.bench_function(format!("{kind:?} grad W"), |b| {
            b.iter(|| {
                radii
                    .iter()
                    .map(|&r| kernel.gradient_inv(black_box(r), inv_h))
                    .sum::<f64>()
            })
        });
    }
    group.finish();
}

fn neighbours(c: &mut Criterion) {
    let mut group = c.benchmark_group("neighbours");
    let (domain, initial) = lattice(316);
    let points = initial.position;
    let radius = 2.6;
    group.throughput(Throughput::Elements(points.len() as u64));
    let mut grid = CellGrid::new(domain.lo, domain.hi, radius, [false; 2]);
    let mut order = Vec::new();
    group.bench_function("sort 1e5", |b| {
        b.iter(|| grid.sort(black_box(&points), &mut order))
    });
    grid.sort(&points, &mut order);
    let sorted: Vec<_> = order.iter().map(|&i| points[i as usize]).collect();
    group.bench_function("query all 1e5 (count pairs)", |b| {
        b.iter(|| {
            let mut pairs = 0usize;
            for x in &sorted {
                grid.for_each_neighbor(x, radius, &sorted, |_, _, _| pairs += 1);
            }
            pairs
        })
    });
    group.finish();
}

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    let (domain, initial) = lattice(316);
    group.throughput(Throughput::Elements(initial.position.len() as u64));
    let formulations = [
        (
            "summation, variable h",
            Formulation::Summation(SmoothingLength::Variable),
        ),
        (
            "summation, fixed h",
            Formulation::Summation(SmoothingLength::Fixed(PressureForm::Symmetric)),
        ),
        (
            "continuity, difference",
            Formulation::Continuity(PressureForm::Difference),
        ),
    ];
    for threads in [1, 2] {
        for (name, formulation) in formulations {
            let config = Config {
                formulation,
                threads: Some(threads),
                ..Config::default()
            };
            let mut sim =
                Simulation::new(domain.clone(), initial.clone(), config).expect("valid scene");
            group.bench_function(format!("1e5 2D {name}, {threads} threads"), |b| {
                b.iter(|| {
                    // One step: just short of the next step's length, so it is not split.
                    let until = sim.time() + sim.next_dt() * 0.999;
                    sim.advance(until, None).expect("finite")
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, kernels, neighbours, steps);
criterion_main!(benches);
