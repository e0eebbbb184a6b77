//! Benchmarks and diagnostics of the core, kept out of its crate so that `cargo test` never
//! compiles Criterion. The benchmark lattice shared by `benches/pieces.rs` and
//! `examples/memory.rs` is the scene of `bench/run.py` and `sph_limit.c` (dx = 1, a Gaussian
//! bump of 0.1 m on 1 m of still water, walls).

use shallowsph_core::{Domain, InitialState, Side, Vector};

/// A `side` x `side` lattice at dx = 1 in a walled box.
pub fn lattice(side: usize) -> (Domain<f64, 2>, InitialState<f64, 2>) {
    let length = side as f64;
    let centre = 0.5 * length;
    let position: Vec<Vector<f64, 2>> = (0..side * side)
        .map(|k| Vector::<f64, 2>::new((k % side) as f64 + 0.5, (k / side) as f64 + 0.5))
        .collect();
    let depth = position
        .iter()
        .map(|x| 1.0 + 0.1 * (-(x - Vector::from_element(centre)).norm_squared() / 25.0).exp())
        .collect();
    let n = position.len();
    let domain = Domain {
        lo: Vector::zeros(),
        hi: Vector::from_element(length),
        sides: [[Side::Wall; 2]; 2],
    };
    let initial = InitialState {
        position,
        velocity: vec![Vector::zeros(); n],
        depth,
        area: vec![1.0; n],
    };
    (domain, initial)
}
