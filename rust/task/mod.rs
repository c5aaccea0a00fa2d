//! What the robot is asked to do: the pick-and-place task, its door path, the cell it works in and
//! the conveyors that move its parts.

pub mod cell;
pub mod conveyor;
pub mod door;
pub mod pick_place;
