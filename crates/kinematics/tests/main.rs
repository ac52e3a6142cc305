//! Integration tests of the kinematics room (one binary, several modules).

mod bad_input;
mod dynamics;
mod fk_invariants;
mod golden;
mod jacobians;
mod limits;
mod ros_descriptions;
