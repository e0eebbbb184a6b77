//! Scalar and vector types shared by the whole crate, so the physics never names `Vector2`.

use nalgebra::{RealField, SVector};
use rayon::prelude::*;

/// Floating-point precision of a simulation (`f32` or `f64`).
///
/// Everything in the solver is generic over it; the choice is made once, at the boundary.
pub trait Real:
    RealField
    + Copy
    + Default
    + Send
    + Sync
    + bytemuck::Pod
    + std::fmt::Debug
    + std::fmt::Display
    + 'static
{
    /// Converts an `f64` constant or parameter to this precision.
    fn of(x: f64) -> Self;
    /// Widens to `f64` (diagnostics and reductions are accumulated in `f64`).
    fn to_f64(self) -> f64;
    /// Relative residual at which the smoothing-length Newton iteration stops during a run:
    /// far below the discretisation error, loose enough that the predicted h usually meets it
    /// at the first evaluation.
    fn newton_tolerance() -> Self;
    /// Tighter residual for calibrating the initial particle volumes (once, at t = 0).
    fn calibration_tolerance() -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    fn newton_tolerance() -> Self {
        1e-8
    }
    fn calibration_tolerance() -> Self {
        1e-13
    }
}

impl Real for f32 {
    #[inline(always)]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn newton_tolerance() -> Self {
        // Tighter does not converge: positions of O(10 m) carry 1e-6 m of round-off, which
        // already moves a kernel sum by ~1e-5 (docs/tradeoffs.md, float32).
        1e-5
    }
    fn calibration_tolerance() -> Self {
        1e-6
    }
}

/// A point or vector in `D` dimensions.
pub type Vector<R, const D: usize> = SVector<R, D>;

/// `x^D` for the spatial dimension `D` (1 or 2); avoids `powi` in hot loops.
#[inline(always)]
pub fn pow_dim<R: Real, const D: usize>(x: R) -> R {
    match D {
        1 => x,
        2 => x * x,
        _ => x.powi(D as i32),
    }
}

/// Keeps the entries of `v` flagged in `keep`, in their order (an empty `v`, an optional
/// column left empty, stays empty).
pub fn retain<T>(v: &mut Vec<T>, keep: &[bool]) {
    if !v.is_empty() {
        let mut k = keep.iter();
        v.retain(|_| *k.next().expect("one flag per entry"));
    }
}

/// Copies `source` into `target` in parallel chunks (a plain copy of a whole state runs on
/// one core, which the other cores wait for); `target` takes the length of `source`.
pub fn par_copy<T: Copy + Send + Sync>(target: &mut Vec<T>, source: &[T]) {
    use rayon::prelude::*;
    if target.len() != source.len() {
        target.clear();
        target.extend_from_slice(source);
        return;
    }
    const CHUNK: usize = 1 << 14;
    target
        .par_chunks_mut(CHUNK)
        .zip(source.par_chunks(CHUNK))
        .for_each(|(t, s)| t.copy_from_slice(s));
}

/// Heap bytes a vector holds (its capacity, not its length).
pub fn heap_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

/// `x^(1/D)` for the spatial dimension `D`.
#[inline(always)]
pub fn root_dim<R: Real, const D: usize>(x: R) -> R {
    match D {
        1 => x,
        2 => x.sqrt(),
        _ => x.powf(R::of(1.0 / D as f64)),
    }
}

/// The entries of an optional per-particle column, one per element of `0..m`: the column's
/// own where it has them, `None` for each where it is empty (a column a scene does not ask
/// for, which holds no memory).
pub fn optional_column<T: Send>(
    column: &mut [T],
    m: usize,
) -> impl IndexedParallelIterator<Item = Option<&mut T>> {
    if column.is_empty() {
        rayon::iter::Either::Right((0..m).into_par_iter().map(|_| None))
    } else {
        rayon::iter::Either::Left(column.par_iter_mut().map(Some))
    }
}
