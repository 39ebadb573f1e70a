//! The one-dimensional geometrically exact beam: reference geometry, the element, supports
//! and loads, and the assembled model.

pub mod assembly;
pub mod build;
pub mod dynamics;
pub mod element;
mod energy;
pub mod equilibrium;
pub mod geometry;
pub mod initial;
pub mod modes;
pub mod output;
pub mod parts;
pub mod spring;
