//! The planners: the paper's phases and speed laws ([`paper`]) and the time-optimal
//! parameterisation of the same door path ([`optimal`]).

pub mod optimal;
pub mod paper;
