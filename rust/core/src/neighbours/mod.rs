//! Neighbour search: a cell grid sorted once per evaluation ([`grid`]), and the particles with
//! their wall images gathered in its order ([`cloud`]).

pub mod cloud;
pub mod grid;

pub use cloud::{Cloud, Columns, Neighbours, Sums};
pub use grid::CellGrid;
