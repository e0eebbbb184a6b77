//! The ground under the water: the bed elevation and the bed's Manning roughness, each a
//! field over the computational box, sampled where the particles are.
//!
//! A field is a [`Raster`]: values at the nodes of a regular grid, multilinear between them
//! (linear in 1D, bilinear in 2D) and continued flat beyond its edges, as a GIS raster or a
//! sampled function is. A uniform value is a raster of one node. Nothing here calls back into
//! the caller: the Python package samples a callable bed once into a raster.

use crate::error::{Error, Result};
use crate::math::{Real, Vector};

/// Values at the nodes `origin + i * spacing` of a regular grid, the first axis fastest.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster<R: Real, const D: usize> {
    /// Position of node 0 [m].
    pub origin: Vector<R, D>,
    /// Node spacing along each axis [m], > 0.
    pub spacing: Vector<R, D>,
    /// Nodes along each axis, >= 1.
    pub shape: [usize; D],
    /// The value at every node, `values[i0 + shape[0] * i1]`.
    pub values: Vec<R>,
}

impl<R: Real, const D: usize> Raster<R, D> {
    /// The same `value` everywhere.
    pub fn uniform(value: R) -> Self {
        Self {
            origin: Vector::zeros(),
            spacing: Vector::from_element(R::one()),
            shape: [1; D],
            values: vec![value],
        }
    }

    /// Refuses a raster whose shape and values disagree, whose spacing is not positive or
    /// whose values are not finite (`name` is the argument the user gave it as).
    pub fn validate(&self, name: &'static str) -> Result<()> {
        let nodes: usize = self.shape.iter().product();
        if nodes == 0 || nodes != self.values.len() {
            return Err(Error::invalid(
                name,
                format!(
                    "a raster of shape {:?} needs {nodes} > 0 values, got {}",
                    self.shape,
                    self.values.len()
                ),
            ));
        }
        let finite = |v: &Vector<R, D>| v.iter().all(|c| c.is_finite());
        if !finite(&self.origin) || !finite(&self.spacing) || self.spacing.min() <= R::zero() {
            return Err(Error::invalid(
                name,
                "a raster needs a finite origin and a finite spacing > 0 on every axis",
            ));
        }
        if let Some(i) = self.values.iter().position(|v| !v.is_finite()) {
            return Err(Error::invalid(
                name,
                format!("the raster's value at node {i} is not finite"),
            ));
        }
        Ok(())
    }

    /// The value at `x`: multilinear between the nodes, flat beyond the raster's edges.
    #[inline]
    pub fn at(&self, x: &Vector<R, D>) -> R {
        let (base, frac, _) = self.cell(x);
        let mut value = R::zero();
        self.corners(&base, |index, up| {
            let mut weight = R::one();
            for a in 0..D {
                weight *= if up[a] { frac[a] } else { R::one() - frac[a] };
            }
            value += weight * self.values[index];
        });
        value
    }

    /// The gradient at `x` of the multilinear field [`Raster::at`] takes [value/m]: constant
    /// along each axis within a cell (at a node, the cell above it; at the last node, the one
    /// below), zero along an axis beyond the raster's edges, where the field is flat.
    pub fn gradient(&self, x: &Vector<R, D>) -> Vector<R, D> {
        let (base, frac, inside) = self.cell(x);
        let mut grad = Vector::<R, D>::zeros();
        self.corners(&base, |index, up| {
            for b in (0..D).filter(|&b| inside[b]) {
                let mut weight = if up[b] { R::one() } else { -R::one() } / self.spacing[b];
                for a in (0..D).filter(|&a| a != b) {
                    weight *= if up[a] { frac[a] } else { R::one() - frac[a] };
                }
                grad[b] += weight * self.values[index];
            }
        });
        grad
    }

    /// The cell of `x`: its lowest node's index along each axis, `x`'s fraction of the way
    /// across it (clamped to the raster), and whether `x` lies within the raster along each
    /// axis (an axis of one node never does).
    #[inline]
    fn cell(&self, x: &Vector<R, D>) -> ([usize; D], [R; D], [bool; D]) {
        let mut base = [0usize; D];
        let mut frac = [R::zero(); D];
        let mut inside = [false; D];
        for a in 0..D {
            let n = self.shape[a];
            if n == 1 {
                continue;
            }
            let s = (x[a] - self.origin[a]) / self.spacing[a];
            let last = R::of((n - 1) as f64);
            inside[a] = s >= R::zero() && s <= last;
            let s = s.max(R::zero()).min(last);
            let i = (s.to_f64().floor() as usize).min(n - 2);
            base[a] = i;
            frac[a] = s - R::of(i as f64);
        }
        (base, frac, inside)
    }

    /// Calls `f(index, up)` for each node of the cell at `base` (`up[a]`: the node above
    /// along axis `a`); an axis of one node has only the node below.
    #[inline]
    fn corners(&self, base: &[usize; D], mut f: impl FnMut(usize, [bool; D])) {
        'corner: for corner in 0..(1usize << D) {
            let (mut index, mut stride, mut up) = (0, 1, [false; D]);
            for a in 0..D {
                up[a] = corner >> a & 1 == 1;
                if up[a] && self.shape[a] == 1 {
                    continue 'corner;
                }
                index += (base[a] + up[a] as usize) * stride;
                stride *= self.shape[a];
            }
            f(index, up);
        }
    }
}

/// What lies under the water; each part is absent (and costs nothing) unless a scene asks
/// for it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Terrain<R: Real, const D: usize> {
    /// Bed elevation z_b [m], up positive; absent: a flat bed.
    pub bed: Option<Raster<R, D>>,
    /// Manning's roughness n [s/m^(1/3)], >= 0; absent: no bed friction.
    pub manning: Option<Raster<R, D>>,
    /// The largest smoothing length [m] a particle may grow to as its water thins, for
    /// scenes whose water can dry out (a bed): without a limit the leading particle of a
    /// front onto dry ground grew 36-fold in 1 s, and it grows without bound as the water
    /// thins, while the largest smoothing length sets the neighbour grid's cell for all.
    /// Absent: no limit.
    pub max_smoothing: Option<R>,
}

impl<R: Real, const D: usize> Terrain<R, D> {
    /// Refuses rasters that are malformed, and a negative roughness.
    pub fn validate(&self) -> Result<()> {
        if let Some(bed) = &self.bed {
            bed.validate("bed")?;
        }
        if let Some(h) = self.max_smoothing {
            if !(h.is_finite() && h > R::zero()) {
                return Err(Error::invalid(
                    "max_smoothing",
                    format!("must be a finite length > 0 m, got {h}"),
                ));
            }
        }
        if let Some(n) = &self.manning {
            n.validate("friction")?;
            if let Some(i) = n.values.iter().position(|v| *v < R::zero()) {
                return Err(Error::invalid(
                    "friction",
                    format!(
                        "Manning's n is {} at node {i}; a roughness is >= 0 s/m^(1/3) (0.01 \
                         for smooth concrete, 0.03 for a natural channel)",
                        n.values[i]
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raster_is_exact_for_a_bilinear_field_and_flat_beyond_its_edges() {
        let f = |x: f64, y: f64| 1.0 + 2.0 * x - 0.5 * y + 0.25 * x * y;
        let (nx, ny) = (4, 3);
        let values = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| f(-1.0 + 0.5 * i as f64, 2.0 + j as f64)))
            .collect();
        let r = Raster::<f64, 2> {
            origin: Vector::<f64, 2>::new(-1.0, 2.0),
            spacing: Vector::<f64, 2>::new(0.5, 1.0),
            shape: [nx, ny],
            values,
        };
        r.validate("bed").unwrap();
        for (x, y) in [(-1.0, 2.0), (-0.3, 2.7), (0.5, 4.0), (0.1, 3.5)] {
            let v = r.at(&Vector::<f64, 2>::new(x, y));
            assert!((v - f(x, y)).abs() < 1e-14, "{x} {y}: {v}");
        }
        // Beyond the edges: the edge's value.
        let v = r.at(&Vector::<f64, 2>::new(-5.0, 3.5));
        assert!((v - f(-1.0, 3.5)).abs() < 1e-14);
        let v = r.at(&Vector::<f64, 2>::new(9.0, 9.0));
        assert!((v - f(0.5, 4.0)).abs() < 1e-14);
        // The gradient of a bilinear field, exact inside; flat (zero) across an edge.
        for (x, y) in [(-0.3, 2.7), (0.1, 3.5), (0.5, 4.0)] {
            let g = r.gradient(&Vector::<f64, 2>::new(x, y));
            let exact = [2.0 + 0.25 * y, -0.5 + 0.25 * x];
            assert!((g[0] - exact[0]).abs() < 1e-13 && (g[1] - exact[1]).abs() < 1e-13);
        }
        let g = r.gradient(&Vector::<f64, 2>::new(-5.0, 3.5));
        assert!(g[0] == 0.0 && (g[1] - (-0.5 - 0.25)).abs() < 1e-13, "{g}");
        assert_eq!(
            Raster::<f64, 1>::uniform(2.0).gradient(&Vector::<f64, 1>::new(0.3))[0],
            0.0
        );
    }

    #[test]
    fn a_one_node_raster_is_uniform_and_bad_rasters_are_refused() {
        let r = Raster::<f64, 2>::uniform(0.03);
        assert_eq!(r.at(&Vector::<f64, 2>::new(1e3, -7.0)), 0.03);
        let mut bad = Raster::<f64, 1>::uniform(1.0);
        bad.values.push(2.0);
        assert!(bad.validate("bed").is_err());
        let mut bad = Raster::<f64, 1>::uniform(f64::NAN);
        assert!(bad.validate("bed").is_err());
        bad.values[0] = 1.0;
        bad.spacing[0] = 0.0;
        assert!(bad.validate("bed").is_err());
        let t = Terrain::<f64, 1> {
            bed: None,
            manning: Some(Raster::uniform(-0.01)),
            max_smoothing: None,
        };
        assert!(t.validate().is_err());
    }
}
