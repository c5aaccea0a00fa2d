//! Plane-curve geometry: the small curve traits and the quintic PH corner transition.

pub mod curve;
pub mod ph;
