//! Integration tests of the gesture room.
