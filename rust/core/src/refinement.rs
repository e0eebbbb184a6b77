//! Particle splitting where the flow stretches the particles (after Vacondio, Rogers, Stansby
//! & Mignosa 2013). A particle whose area m / A has grown beyond (ratio dx)^D, dx the scene's
//! lattice spacing, becomes two daughters along the direction the flow stretches it (the
//! leading eigenvector of its strain rate, sym(grad v); the axis in 1D), a quarter of its
//! extent along it either side of it, that extent taken as its area over dx^(D-1) (the
//! stretch of one axis, as in a channel or a layer's outflow). Each daughter has half its
//! water (exactly: a power of two), its velocity, depth and depth parts, and its smoothing
//! length: shrinking it by 2^(1/D) to the daughters' own spacing left a jump of h beside
//! every split particle, and a strongly stretching 1D flow gained 1.5 % of its wave energy
//! at any dx; with the parent's h it gains 0.2 % (in 2D it loses 1e-4; tests/test_splitting.py).
//! Volume, momentum, the kinetic and the potential energy g/2 sum m A are kept exactly at
//! the split, and so is the centre of mass away from walls.
//!
//! A Lagrangian particle stands for its water wherever that is: where a mean current leaves
//! an absorbing layer whose outer edge is a wall, the layer empties of particles, and at a
//! dry front the leading one stands for the whole thin tip of the exact profile. Splitting
//! keeps their spacing bounded (docs/absorbing-layers.md and docs/coast.md say where it helps
//! and where it does not).

use rayon::prelude::*;

use crate::boundary::Domain;
use crate::engine::Engine;
use crate::equations::riemann::Matrix;
use crate::math::{Real, Vector};
use crate::particles::State;

/// When to split: beyond a spacing of `ratio` times the lattice's `dx`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Splitting<R: Real> {
    /// The scene's lattice spacing [m].
    pub dx: R,
    /// A particle is split when its area exceeds (ratio dx)^D (> 1).
    pub ratio: R,
    /// The most particles splitting may make.
    pub max_particles: usize,
}

/// The unit direction the strain rate sym(`grad_v`) stretches most (the axis in 1D).
pub fn stretch_direction<R: Real, const D: usize>(grad_v: &Matrix<R, D>) -> Vector<R, D> {
    let mut e = Vector::<R, D>::zeros();
    e[0] = R::one();
    if D == 2 {
        let (a, b, d) = (
            grad_v[(0, 0)],
            R::of(0.5) * (grad_v[(0, 1)] + grad_v[(1, 0)]),
            grad_v[(1, 1)],
        );
        let angle = R::of(0.5) * (R::of(2.0) * b).atan2(a - d);
        (e[0], e[1]) = (angle.cos(), angle.sin());
    }
    e
}

/// Splits the stretched particles of `e` ([`split_stretched`]) along each one's strain (the
/// last evaluation's velocity gradient), and keeps the engine's books: each daughter's
/// parent, and its side of the absorbing layers' inner edges (a daughter placed across one
/// carries its water over). Returns whether any particle was split.
pub fn split_engine<R: Real, const D: usize>(e: &mut Engine<R, D>, split: &Splitting<R>) -> bool {
    let grad_v = &e.grad_v;
    let direction = |i: usize| stretch_direction(grad_v.get(i).unwrap_or(&Matrix::zeros()));
    let parents = split_stretched(&mut e.state, &e.domain, split, direction);
    if parents.is_empty() {
        return false;
    }
    e.split_parents.extend(parents.iter().map(|&p| p as u32));
    if let Some(a) = &mut e.absorber {
        let sides: Vec<bool> = parents.iter().map(|&p| a.inside[p]).collect();
        a.inside.extend(sides);
        a.track_crossings(&e.state.x, &e.state.mass);
    }
    true
}

/// Splits every particle of `st` whose area exceeds the limit of `split`, the most stretched
/// first, while the count stays at most `split.max_particles`; `direction(i)` is the unit
/// direction to split particle `i` along. The first daughter takes the particle's place,
/// the other is appended, in the order of the parents' indices (so that the run stays
/// deterministic). Returns the split particles' indices, in that order. A daughter that
/// would fall outside a wall is mirrored back inside, as a particle crossing it is.
pub fn split_stretched<R: Real, const D: usize>(
    st: &mut State<R, D>,
    domain: &Domain<R, D>,
    split: &Splitting<R>,
    direction: impl Fn(usize) -> Vector<R, D>,
) -> Vec<usize> {
    let limit = (split.ratio * split.dx).powi(D as i32);
    let mut parents: Vec<usize> = st
        .mass
        .par_iter()
        .zip(st.depth.par_iter())
        .enumerate()
        .filter(|(_, (&m, &a))| a > R::zero() && m / a > limit)
        .map(|(i, _)| i)
        .collect();
    let room = split.max_particles.saturating_sub(st.x.len());
    if parents.len() > room {
        // The most stretched first (ties by index).
        let area = |i: usize| (st.mass[i] / st.depth[i]).to_f64();
        parents.sort_by(|&a, &b| area(b).total_cmp(&area(a)).then(a.cmp(&b)));
        parents.truncate(room);
        parents.sort_unstable();
    }
    let half = R::of(0.5);
    for &i in &parents {
        let extent = st.mass[i] / st.depth[i] / split.dx.powi(D as i32 - 1);
        let offset = direction(i) * (R::of(0.25) * extent);
        let centre = st.x[i];
        let place = |offset: Vector<R, D>| {
            let mut x = centre + offset;
            domain.enforce(&mut x, &mut []);
            x
        };
        st.mass[i] *= half;
        st.push_copy(i);
        let k = st.x.len() - 1;
        st.x[k] = place(offset);
        st.x[i] = place(-offset);
    }
    parents
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::Side;

    type V = Vector<f64, 2>;

    #[test]
    fn daughters_share_their_parent_along_its_stretch() {
        let domain = Domain {
            lo: V::zeros(),
            hi: V::new(10.0, 10.0),
            sides: [[Side::Wall, Side::Wall], [Side::Wall, Side::Wall]],
        };
        // Particle 0 is stretched along x to an area of 0.04 m^2 at dx = 0.1 (extent 0.4 m);
        // particle 1 is not.
        let mut st = State::<f64, 2> {
            x: vec![V::new(5.0, 5.0), V::new(2.0, 2.0)],
            v: vec![V::new(0.3, -0.1), V::zeros()],
            depth: vec![0.5, 1.0],
            mass: vec![0.02, 0.01],
            h: vec![0.26, 0.13],
            accel: vec![V::new(1.0, 2.0), V::zeros()],
            ..State::default()
        };
        let mut split = Splitting {
            dx: 0.1,
            ratio: 1.5,
            max_particles: usize::MAX,
        };
        let grad_v = Matrix::<f64, 2>::new(0.8, 0.0, 0.0, -0.1);
        let e = stretch_direction(&grad_v);
        assert!((e - V::new(1.0, 0.0)).norm() < 1e-15);
        assert_eq!(split_stretched(&mut st, &domain, &split, |_| e), vec![0]);
        assert_eq!(st.len(), 3);
        assert!((st.x[0] - V::new(4.9, 5.0)).norm() < 1e-15);
        assert!((st.x[2] - V::new(5.1, 5.0)).norm() < 1e-15);
        for k in [0, 2] {
            assert_eq!(
                (st.mass[k], st.depth[k], st.v[k]),
                (0.01, 0.5, V::new(0.3, -0.1))
            );
            assert_eq!(st.h[k], 0.26);
            assert_eq!(st.accel[k], V::new(1.0, 2.0));
        }
        assert_eq!(
            (st.x[1], st.mass[1], st.h[1]),
            (V::new(2.0, 2.0), 0.01, 0.13)
        );
        // A shear stretches along the diagonal; the cap leaves room for one daughter.
        let shear = Matrix::<f64, 2>::new(0.0, 1.0, 0.0, 0.0);
        let d = stretch_direction(&shear);
        assert!((d - V::new(1.0, 1.0) / 2.0_f64.sqrt()).norm() < 1e-15);
        split.ratio = 0.5;
        split.max_particles = 4;
        let parents = split_stretched(&mut st, &domain, &split, |_| d);
        assert_eq!((parents, st.len()), (vec![0], 4));
    }
}
