//! Particle splitting where the flow stretches the particles (after Vacondio, Rogers, Stansby
//! & Mignosa 2013), and merging where a current piles them up in an absorbing layer.
//!
//! A particle whose area m / A has grown beyond (ratio dx)^D, dx the scene's
//! lattice spacing, becomes two daughters along the direction the flow stretches it (the
//! leading eigenvector of its strain rate, sym(grad v); the axis in 1D), a quarter of its
//! extent along it either side of it, that extent taken as its area over dx^(D-1) (the
//! stretch of one axis, as in a channel or a layer's outflow). Each daughter has half its
//! water (exactly: a power of two), its depth and depth parts, its smoothing length, and the
//! velocity the flow has where it stands, v -+ (grad v) o for the offset o: with the
//! parent's velocity for both, every split in a sheared flow (a layer feeding a current
//! stretches at du/dx = u / width) left a velocity jump of (grad v) o between the daughters,
//! and the bursts of splits of a uniformly stretching layer sent it into the domain as
//! noise (a bore's current 2.6-7.4 % off at its worst particle over 16-120 s; 0.8-1 % with
//! the gradient). Its smoothing length: shrinking it by 2^(1/D) to the daughters' own
//! spacing left a jump of h beside every split particle, and a strongly stretching 1D flow
//! gained 1.5 % of its wave energy at any dx; with the parent's h and velocity it gained
//! 0.2 % at any dx, and with the gradient's velocities 0.024 % at dx 0.05 and 0.003 % at
//! 0.025, falling with dx (0.05 % in 2D; tests/test_splitting.py).
//! Volume, momentum and the potential energy g/2 sum m A are kept exactly at the split, and
//! so is the centre of mass away from walls; the kinetic energy rises by m |(grad v) o|^2 / 2,
//! the energy of the resolved shear across the parent (second order in its extent).
//!
//! In an absorbing layer that a current flows into, the layer stops the water and its sink
//! takes the water away, but the Lagrangian particles stay: the layer fills with ever
//! thinner, closer particles (the 1D bore's right layer went from 100 to 1800 in 40 s, each
//! keeping its smoothing length, so its neighbours grow with the count). There, and only
//! there, two neighbouring particles whose areas are below [`Splitting::merge_area`] become
//! one at their centre of mass, with their water, their momentum and their area (so its
//! depth is their area-weighted one). The domain's particles are never merged: a merge keeps
//! volume and momentum but not energy, which only a layer may take.
//!
//! A Lagrangian particle stands for its water wherever that is: where a mean current leaves
//! an absorbing layer whose outer edge is a wall, the layer empties of particles, and at a
//! dry front the leading one stands for the whole thin tip of the exact profile. Splitting
//! keeps their spacing bounded (docs/absorbing-layers.md and docs/coast.md say where it helps
//! and where it does not). By default only the layers' particles are split
//! ([`Splitting::layers_only`]): the layers refill, and the domain's scheme is the same with
//! or without them.

use rayon::prelude::*;

use crate::boundary::Domain;
use crate::engine::Engine;
use crate::equations::invariant::Bound;
use crate::equations::riemann::Matrix;
use crate::math::{retain, Real, Vector};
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
    /// Split only the particles in the absorbing layers (the layers refill where a current
    /// draws their particles out; the domain's particles are left as they are).
    pub layers_only: bool,
}

impl<R: Real> Splitting<R> {
    /// Whether particle `i` of `st` is stretched beyond the split limit: its area m / A
    /// exceeds (ratio dx)^D.
    pub fn stretched<const D: usize>(&self, st: &State<R, D>, i: usize) -> bool {
        let (m, a) = (st.mass[i], st.depth[i]);
        a > R::zero() && m / a > (self.ratio * self.dx).powi(D as i32)
    }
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

impl<R: Real> Splitting<R> {
    /// The area (m / A) below which two neighbouring particles in a layer are merged:
    /// (dx / ratio)^D, and at most a quarter of the split limit (ratio dx)^D, so that no
    /// daughter is ever merged again and no merged particle ever split.
    pub fn merge_area(&self, d: usize) -> R {
        let split = (self.ratio * self.dx).powi(d as i32);
        (self.dx / self.ratio)
            .powi(d as i32)
            .min(R::of(0.25) * split)
    }
}

/// Who each particle is once splitting and merging change the count: an id unique over the
/// run (a daughter gets a new one, a merged particle keeps the survivor's), and the particle
/// of the start, or of the last restore, that it descends from (whose still depth it keeps).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Lineage {
    /// Each particle's id.
    pub id: Vec<u64>,
    /// Each particle's ancestor among the particles of the start or the last restore.
    pub origin: Vec<u32>,
    /// The id the next daughter gets.
    pub next_id: u64,
}

impl Lineage {
    /// The lineage of `ids` (at the start, 0..n), each particle its own origin.
    pub fn new(ids: Vec<u64>, next_id: u64) -> Self {
        Self {
            origin: (0..ids.len() as u32).collect(),
            id: ids,
            next_id,
        }
    }

    /// The lineage of `n` particles numbered afresh, 0..n.
    pub fn start(n: usize) -> Self {
        Self::new((0..n as u64).collect(), n as u64)
    }

    /// Records a daughter of particle `parent`, appended after the others.
    pub fn push_daughter(&mut self, parent: usize) {
        self.id.push(self.next_id);
        self.next_id += 1;
        self.origin.push(self.origin[parent]);
    }

    /// Keeps the particles flagged in `keep`.
    pub fn retain(&mut self, keep: &[bool]) {
        retain(&mut self.id, keep);
        retain(&mut self.origin, keep);
    }
}

/// Splits the stretched particles of `e` ([`split_stretched`]) along each one's strain (the
/// last evaluation's velocity gradient), and keeps the engine's books: each daughter's
/// lineage, its side of the absorbing layers' inner edges (a daughter placed across one
/// carries its water over), and its parent's invariant bound, of `bounds`
/// ([`crate::engine::invariant_bounds`] before the particles changed; none unless the
/// domain's particles split over a bed), which parents and daughters are then held to.
/// Returns whether any particle was split.
pub fn split_engine<R: Real, const D: usize>(
    e: &mut Engine<R, D>,
    split: &Splitting<R>,
    mut bounds: Vec<Bound<R>>,
) -> bool {
    let nb = &e.nb;
    let gradient = |i: usize| nb.velocity_gradient(i);
    let inside = e.absorber.as_ref().map(|a| a.inside.as_slice());
    if split.layers_only && inside.is_none() {
        return false;
    }
    let splittable = |i: usize| !split.layers_only || inside.is_some_and(|inside| !inside[i]);
    let n = e.state.len();
    let parents = split_stretched(&mut e.state, &e.domain, split, gradient, splittable);
    if parents.is_empty() {
        return false;
    }
    if !bounds.is_empty() {
        let of: std::collections::HashMap<u32, usize> = bounds
            .iter()
            .enumerate()
            .map(|(b, x)| (x.particle, b))
            .collect();
        for (d, &p) in parents.iter().enumerate() {
            if let Some(&b) = of.get(&(p as u32)) {
                let daughter = Bound {
                    particle: (n + d) as u32,
                    ..bounds[b]
                };
                bounds.push(daughter);
            }
        }
        e.clip_invariants(&bounds);
    }
    let lineage = e.lineage.get_or_insert_with(|| Lineage::start(n));
    parents.iter().for_each(|&p| lineage.push_daughter(p));
    if let Some(a) = &mut e.absorber {
        let sides: Vec<bool> = parents.iter().map(|&p| a.inside[p]).collect();
        a.inside.extend(sides);
        a.track_crossings(&e.state.x, &e.state.mass);
    }
    true
}

/// Merges the particles a current piles up in the absorbing layers ([`merge_thin`]) and
/// keeps the engine's books, the invariant `bounds` of the particles that stay included
/// (renumbered; a merged pair lies in a layer, where no particle has one). Returns whether
/// any particle was merged.
pub fn merge_engine<R: Real, const D: usize>(
    e: &mut Engine<R, D>,
    split: &Splitting<R>,
    bounds: &mut Vec<Bound<R>>,
) -> bool {
    let Some(absorber) = &mut e.absorber else {
        return false;
    };
    let (layers, nb) = (&absorber.layers, &e.nb);
    // Along the flow's compression (the lattice's rows, in a planar flow).
    let direction = |i: usize| stretch_direction(&-nb.velocity_gradient(i));
    let keep = merge_thin(&mut e.state, &absorber.inside, split, direction, |x| {
        layers.in_domain(x)
    });
    let Some(keep) = keep else {
        return false;
    };
    absorber.retain(&keep);
    if !bounds.is_empty() {
        let mut index = Vec::with_capacity(keep.len());
        let mut next = 0u32;
        for &k in &keep {
            index.push(next);
            next += k as u32;
        }
        bounds.retain(|b| keep[b.particle as usize]);
        bounds
            .iter_mut()
            .for_each(|b| b.particle = index[b.particle as usize]);
    }
    retain(&mut e.omega, &keep);
    retain(&mut e.v_eval, &keep);
    retain(&mut e.concentration, &keep);
    retain(&mut e.fill, &keep);
    // The merged particles' cloud entries stay where they were, for the splits that follow.
    retain(&mut e.nb.slot, &keep);
    e.lineage
        .get_or_insert_with(|| Lineage::start(keep.len()))
        .retain(&keep);
    true
}

/// Merges pairs of neighbouring particles of `st` outside the domain (`inside` false) whose
/// areas m / A are both below `split.merge_area`: taken in index order, each with its
/// nearest such neighbour within `split.dx` not yet taken that lies within about 27 degrees
/// of `direction(i)`, the flow's compression (so that a planar flow merges along its rows
/// and stays planar; distances within 1e-9 of each other tie, and ties go to the lower
/// index, so that round-off does not choose), the pair becomes
/// the lower index, at their centre of mass (a pair whose centre would lie in the domain,
/// `in_domain`, is left alone), with their water and momentum, their area (its depth and
/// depth parts area-weighted), their mass-weighted drift, acceleration and bed, and the
/// larger smoothing length (it only grows, `scheme::riemann`). Returns which particles to
/// keep (the merged-away ones are already dropped from `st`; the caller drops them from the
/// engine's other per-particle books), or `None` when nothing was merged.
pub fn merge_thin<R: Real, const D: usize>(
    st: &mut State<R, D>,
    inside: &[bool],
    split: &Splitting<R>,
    direction: impl Fn(usize) -> Vector<R, D>,
    in_domain: impl Fn(&Vector<R, D>) -> bool,
) -> Option<Vec<bool>> {
    let limit = split.merge_area(D);
    let thin: Vec<usize> = (0..st.len())
        .into_par_iter()
        .filter(|&i| !inside[i] && st.mass[i] < limit * st.depth[i])
        .collect();
    if thin.len() < 2 {
        return None;
    }
    let cell_of = |x: &Vector<R, D>| -> [i64; D] {
        std::array::from_fn(|a| (x[a] / split.dx).to_f64().floor() as i64)
    };
    let mut cells: std::collections::HashMap<[i64; D], Vec<usize>> = Default::default();
    for &i in &thin {
        cells.entry(cell_of(&st.x[i])).or_default().push(i);
    }
    let mut taken = vec![false; st.len()];
    let mut pairs = Vec::new();
    let reach2 = split.dx * split.dx;
    for &i in &thin {
        if taken[i] {
            continue;
        }
        let centre = cell_of(&st.x[i]);
        let along = direction(i);
        let mut best: Option<(R, usize)> = None;
        let tie = R::of(1e-9);
        for offset in 0..3usize.pow(D as u32) {
            let mut key = centre;
            let mut o = offset;
            for k in key.iter_mut() {
                *k += (o % 3) as i64 - 1;
                o /= 3;
            }
            for &j in cells.get(&key).map_or(&[][..], |v| v.as_slice()) {
                if j == i || taken[j] {
                    continue;
                }
                let r = st.x[j] - st.x[i];
                let r2 = r.norm_squared();
                if r2 > reach2 {
                    continue;
                }
                // Only along the compression, within about 27 degrees of it: a particle
                // whose row neighbours are taken would otherwise pair across rows.
                let ahead = r.dot(&along).powi(2);
                let across = r2 - ahead;
                if across > R::of(0.25) * ahead {
                    continue;
                }
                let metric = r2;
                let closer = match best {
                    None => true,
                    Some((b, k)) => {
                        metric < b * (R::one() - tie) || (metric <= b * (R::one() + tie) && j < k)
                    }
                };
                if closer {
                    best = Some((metric, j));
                }
            }
        }
        let Some((_, j)) = best else {
            continue;
        };
        let (mi, mj) = (st.mass[i], st.mass[j]);
        let centre_of_mass = (st.x[i] * mi + st.x[j] * mj) / (mi + mj);
        if in_domain(&centre_of_mass) {
            continue;
        }
        taken[i] = true;
        taken[j] = true;
        // The lower index survives (j may be a candidate before i that found no partner).
        pairs.push((i.min(j), i.max(j)));
    }
    if pairs.is_empty() {
        return None;
    }
    let mut keep = vec![true; st.len()];
    for &(i, j) in &pairs {
        let (mi, mj) = (st.mass[i], st.mass[j]);
        let (ai, aj) = (mi / st.depth[i], mj / st.depth[j]);
        let m = mi + mj;
        let by_mass = |a: R, b: R| (a * mi + b * mj) / m;
        let by_mass_v = |a: Vector<R, D>, b: Vector<R, D>| (a * mi + b * mj) / m;
        st.x[i] = by_mass_v(st.x[i], st.x[j]);
        st.v[i] = by_mass_v(st.v[i], st.v[j]);
        st.accel[i] = by_mass_v(st.accel[i], st.accel[j]);
        st.mass[i] = m;
        st.depth[i] = m / (ai + aj);
        st.h[i] = st.h[i].max(st.h[j]);
        if !st.depth_parts.is_empty() {
            st.depth_parts[i] = (st.depth_parts[i] * ai + st.depth_parts[j] * aj) / (ai + aj);
        }
        if !st.drift.is_empty() {
            st.drift[i] = by_mass_v(st.drift[i], st.drift[j]);
        }
        if !st.bed.is_empty() {
            st.bed[i] = by_mass(st.bed[i], st.bed[j]);
        }
        if !st.div_v.is_empty() {
            st.div_v[i] = by_mass(st.div_v[i], st.div_v[j]);
        }
        if !st.alpha.is_empty() {
            st.alpha[i] = st.alpha[i].max(st.alpha[j]);
        }
        keep[j] = false;
    }
    st.retain(&keep);
    Some(keep)
}

/// Splits every particle of `st` for which `splittable(i)` holds and whose area exceeds the
/// limit of `split`, the most stretched first, while the count stays at most
/// `split.max_particles`, along the direction its velocity gradient `grad_v(i)` stretches
/// it most, each daughter with the velocity that gradient gives where it stands. The first
/// daughter takes the particle's place, the other is appended, in the order of the parents'
/// indices (so that the run stays deterministic). Returns the split particles' indices, in that order. A daughter that
/// would fall outside a wall is mirrored back inside, as a particle crossing it is.
pub fn split_stretched<R: Real, const D: usize>(
    st: &mut State<R, D>,
    domain: &Domain<R, D>,
    split: &Splitting<R>,
    grad_v: impl Fn(usize) -> Matrix<R, D>,
    splittable: impl Fn(usize) -> bool + Sync,
) -> Vec<usize> {
    let mut parents: Vec<usize> = (0..st.len())
        .into_par_iter()
        .filter(|&i| split.stretched(st, i) && splittable(i))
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
        let gradient = grad_v(i);
        let offset = stretch_direction(&gradient) * (R::of(0.25) * extent);
        let shear = gradient * offset;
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
        st.v[k] += shear;
        st.v[i] -= shear;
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
            layers_only: false,
        };
        let grad_v = Matrix::<f64, 2>::new(0.8, 0.0, 0.0, -0.1);
        let e = stretch_direction(&grad_v);
        assert!((e - V::new(1.0, 0.0)).norm() < 1e-15);
        // A particle that may not be split (the domain's, where only the layers split)
        // is left as it is.
        let mut kept = st.clone();
        assert!(split_stretched(&mut kept, &domain, &split, |_| grad_v, |i| i != 0).is_empty());
        assert_eq!(
            (kept.len(), &kept.x, &kept.mass),
            (st.len(), &st.x, &st.mass)
        );
        assert_eq!(
            split_stretched(&mut st, &domain, &split, |_| grad_v, |_| true),
            vec![0]
        );
        assert_eq!(st.len(), 3);
        assert!((st.x[0] - V::new(4.9, 5.0)).norm() < 1e-15);
        assert!((st.x[2] - V::new(5.1, 5.0)).norm() < 1e-15);
        // Each daughter has the velocity the gradient gives 0.1 m to its side: 0.8 / s
        // along x, so -+ 0.08 m/s (their mean, and the momentum, is the parent's).
        for (k, side) in [(0, -1.0), (2, 1.0)] {
            assert_eq!((st.mass[k], st.depth[k]), (0.01, 0.5));
            assert!((st.v[k] - V::new(0.3 + side * 0.08, -0.1)).norm() < 1e-15);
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
        let parents = split_stretched(&mut st, &domain, &split, |_| shear, |_| true);
        assert_eq!((parents, st.len()), (vec![0], 4));
    }

    #[test]
    fn thin_particles_in_a_layer_merge_in_pairs_along_the_compression() {
        // 2D, dx = 0.1, a layer beyond x = 1 (in_domain: x <= 1). Particles 0-3 in one row
        // in the layer, 0.03 m apart and 0.1 m across (areas 0.003 m^2 < 0.0044, the merge
        // area (dx / 1.5)^2): 0 pairs with 1, 2 with 3. Particle 4, thin too, sits right
        // above 3 (across the compression) and is left alone; particle 5 is thin but in the
        // domain, and particle 6 in the layer is not thin.
        let split = Splitting::<f64> {
            dx: 0.1,
            ratio: 1.5,
            max_particles: usize::MAX,
            layers_only: false,
        };
        assert!((split.merge_area(2) - 0.01 / 2.25).abs() < 1e-15);
        assert!((split.merge_area(1) - 0.25 * 0.15).abs() < 1e-15);
        let x = [
            V::new(1.50, 0.5),
            V::new(1.53, 0.5),
            V::new(1.56, 0.5),
            V::new(1.59, 0.5),
            V::new(1.59, 0.53),
            V::new(0.90, 0.5),
            V::new(1.80, 0.5),
        ];
        let mut st = State::<f64, 2> {
            x: x.to_vec(),
            v: (0..7).map(|i| V::new(0.1 * i as f64, 0.0)).collect(),
            depth: vec![0.5, 0.6, 0.5, 0.5, 0.5, 0.5, 0.5],
            mass: vec![0.0015, 0.0018, 0.0015, 0.0015, 0.0015, 0.0015, 0.01],
            h: vec![0.13, 0.14, 0.13, 0.13, 0.13, 0.13, 0.13],
            accel: vec![V::zeros(); 7],
            ..State::default()
        };
        let inside: Vec<bool> = x.iter().map(|p| p[0] <= 1.0).collect();
        let (volume, momentum) = (
            st.mass.iter().sum::<f64>(),
            st.mass.iter().zip(&st.v).map(|(m, v)| v * *m).sum::<V>(),
        );
        let area =
            |st: &State<f64, 2>| -> f64 { st.mass.iter().zip(&st.depth).map(|(m, a)| m / a).sum() };
        let before = area(&st);
        let keep = merge_thin(
            &mut st,
            &inside,
            &split,
            |_| V::new(1.0, 0.0),
            |p| p[0] <= 1.0,
        )
        .expect("two pairs");
        assert_eq!(keep, vec![true, false, true, false, true, true, true]);
        assert_eq!(st.len(), 5);
        // 0 + 1: their water, their centre of mass and momentum, their area.
        assert!((st.mass[0] - 0.0033).abs() < 1e-15);
        let centre = (V::new(1.50, 0.5) * 0.0015 + V::new(1.53, 0.5) * 0.0018) / 0.0033;
        assert!((st.x[0] - centre).norm() < 1e-15);
        assert!((st.v[0] - V::new(0.1 * 0.0018 / 0.0033, 0.0)).norm() < 1e-15);
        assert!((st.depth[0] - 0.0033 / (0.003 + 0.003)).abs() < 1e-12);
        assert_eq!(st.h[0], 0.14);
        // Nothing else moved; volume, momentum and area are kept.
        assert!((st.x[1] - V::new(1.575, 0.5)).norm() < 1e-15);
        assert_eq!((st.x[2], st.x[3], st.x[4]), (x[4], x[5], x[6]));
        assert!((st.mass.iter().sum::<f64>() - volume).abs() < 1e-15);
        let after: V = st.mass.iter().zip(&st.v).map(|(m, v)| v * *m).sum();
        assert!((after - momentum).norm() < 1e-15);
        assert!((area(&st) - before).abs() < 1e-12);
        // Alone, the one left over across the row finds no partner.
        let mut lone = State::<f64, 2> {
            x: vec![V::new(1.5, 0.5), V::new(1.5, 0.53)],
            v: vec![V::zeros(); 2],
            depth: vec![0.5; 2],
            mass: vec![0.0015; 2],
            h: vec![0.13; 2],
            accel: vec![V::zeros(); 2],
            ..State::default()
        };
        let none = merge_thin(
            &mut lone,
            &[false, false],
            &split,
            |_| V::new(1.0, 0.0),
            |_| false,
        );
        assert!(none.is_none() && lone.len() == 2);
    }

    #[test]
    fn a_lineage_follows_daughters_and_merges() {
        let mut l = Lineage::new(vec![0, 1, 2], 3);
        l.push_daughter(1);
        l.push_daughter(3);
        assert_eq!(
            (l.id.clone(), l.origin.clone(), l.next_id),
            (vec![0, 1, 2, 3, 4], vec![0, 1, 2, 1, 1], 5)
        );
        l.retain(&[true, false, true, true, false]);
        assert_eq!(
            (l.id.clone(), l.origin.clone(), l.next_id),
            (vec![0, 2, 3], vec![0, 2, 1], 5)
        );
    }
}
