//! The planners: the paper's phases and speed laws ([`paper`]) and the time-optimal
//! parameterisation of the same door path ([`optimal`]), the exact fit both end with ([`fit`]),
//! the interception of parts on moving belts ([`intercept`]), and [`AnyMotion`], any of their
//! motions.

pub mod any;
pub mod fit;
pub mod intercept;
pub mod optimal;
pub mod paper;

pub use any::AnyMotion;
