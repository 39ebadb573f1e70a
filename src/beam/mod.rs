//! The one-dimensional geometrically exact beam: reference geometry, the element, the
//! assembled model and its static solution.

pub mod element;
pub mod geometry;
