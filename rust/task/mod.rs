//! What the robot is asked to do: the pick-and-place task, its door path and the cell it works in.

pub mod cell;
pub mod door;
pub mod pick_place;
