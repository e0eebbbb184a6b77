//! The free edge's invariant bound: where particles are split at a front running onto dry
//! ground, no particle's u . n + 2 c may rise above what its neighbours had at the start of
//! the step (Guermond & Popov 2016's invariant domain, applied to the particles near a free
//! edge).
//!
//! In a 1D simple wave the Riemann invariant u + 2 c is carried unchanged, and the water
//! running onto a dry bed (Ritter's fan) has u + 2 c = 2 c0 everywhere: no water may run
//! faster than that. The edge's one-sided sums break it. A split tip, whose daughters carry
//! their parent's depth, ran at 1.12-1.14 of 2 c0 in 1D and 1.24 in 2D, faster than any water
//! can, and by more as dx fell (docs/coast.md, "What the tip does wrong").
//!
//! For each direction n (two in 1D, eight in 2D) a particle takes, at the step's start (just
//! before the drift: after the particle shift and the overlap relaxation, and where there are
//! layers after the first half kick and their sinks too, which act on the particles in them
//! alone),
//!
//! ```text
//! b_n = max_j (v_j . n + 2 c_j) + g max(0, -grad z_b . n) dt
//! ```
//!
//! over its support (itself and wall images included; the bed's pull along n over the step
//! is what may legitimately raise it), and after the step lowers its depth until
//! v . n + 2 c <= b_n for every n. Only the depth changes: the particle's water and momentum
//! stay, so volume and momentum are exact, and the energy can only fall. A split gives each
//! daughter its parent's bound (with them, a daughter set ahead of its parent with the
//! flow's faster velocity started the overshoot).
//!
//! It acts only near a free edge (a particle whose support a dry side cuts, or one of its
//! neighbours): a maximum principle on the invariants is no property of 2D flow (a focusing
//! wave grows), and on every particle it cost smooth waves their accuracy (the 1D pulse 0.30
//! -> 1.43 %, the 2D Gaussian 0.97 -> 24 %).

use crate::math::{Real, Vector};

/// The most directions a bound holds (2D; 1D takes two).
pub const DIRECTIONS: usize = 8;

/// The directions the bound is taken along: +-x in 1D; eight, 45 degrees apart, in 2D.
pub fn directions<R: Real, const D: usize>() -> ([Vector<R, D>; DIRECTIONS], usize) {
    debug_assert!(D == 1 || D == 2, "the engine runs in 1D and 2D");
    let mut n = [Vector::<R, D>::zeros(); DIRECTIONS];
    if D == 1 {
        n[0][0] = R::one();
        n[1][0] = -R::one();
        return (n, 2);
    }
    for (a, n) in n.iter_mut().enumerate() {
        let angle = a as f64 * std::f64::consts::FRAC_PI_4;
        n[0] = R::of(angle.cos());
        n[1] = R::of(angle.sin());
    }
    (n, DIRECTIONS)
}

/// One particle's bound b_n per direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound<R: Real> {
    /// The particle (state index).
    pub particle: u32,
    /// b_n for each of the first `count` directions [m/s].
    pub b: [R; DIRECTIONS],
}

/// The invariant v . n + 2 sqrt(g A) of velocity `v` and depth `depth` along `n`.
#[inline]
pub fn invariant<R: Real, const D: usize>(v: &Vector<R, D>, depth: R, n: &Vector<R, D>, g: R) -> R {
    v.dot(n) + R::of(2.0) * (g * depth).sqrt()
}

/// Lowers `depth` so that v . n + 2 c <= b_n along each of the `count` directions `n`;
/// returns whether it changed. A bound below v . n leaves no depth: the particle keeps its
/// own (the bound is then no longer a state water can have, and the depth must stay > 0).
pub fn clip<R: Real, const D: usize>(
    depth: &mut R,
    v: &Vector<R, D>,
    bound: &[R; DIRECTIONS],
    (n, count): &([Vector<R, D>; DIRECTIONS], usize),
    g: R,
) -> bool {
    let mut c_max = R::of(f64::INFINITY);
    for (n, &b) in n.iter().zip(bound).take(*count) {
        c_max = c_max.min(R::of(0.5) * (b - v.dot(n)));
    }
    if !(c_max > R::zero() && c_max.is_finite()) {
        return false;
    }
    let highest = c_max * c_max / g;
    if *depth > highest {
        *depth = highest;
        true
    } else {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_depth_falls_until_no_invariant_exceeds_its_bound() {
        let g: f64 = 9.81;
        let dirs = directions::<f64, 1>();
        // At rest, 1 m deep, bounded by 2 c0 to the right and 2 c0 to the left: unchanged.
        let c0 = g.sqrt();
        let mut depth = 1.0;
        let mut b = [0.0; DIRECTIONS];
        (b[0], b[1]) = (2.0 * c0, 2.0 * c0);
        assert!(!clip(&mut depth, &Vector::<f64, 1>::new(0.0), &b, &dirs, g));
        assert_eq!(depth, 1.0);
        // Moving right at 0.63 m/s at that depth: u + 2 c is 1.1 of 2 c0; it falls to
        // c = (2 c0 - u) / 2.
        let v = Vector::<f64, 1>::new(0.63);
        assert!(clip(&mut depth, &v, &b, &dirs, g));
        assert!((invariant(&v, depth, &dirs.0[0], g) - 2.0 * c0).abs() < 1e-12);
        assert!(invariant(&v, depth, &dirs.0[1], g) <= 2.0 * c0);
    }

    #[test]
    fn the_2d_directions_are_unit_vectors_45_degrees_apart() {
        let (n, count) = directions::<f64, 2>();
        assert_eq!(count, 8);
        for a in 0..count {
            assert!((n[a].norm() - 1.0).abs() < 1e-15);
            let next = n[(a + 1) % count];
            assert!((n[a].dot(&next) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        }
    }
}
