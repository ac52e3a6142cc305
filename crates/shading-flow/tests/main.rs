//! Integration tests of the shading-flow family (one binary, several modules).

mod conformance;
mod contact;
mod params;
mod passes;
mod projection;
mod rest;
mod segments;
mod shading;
mod support;
