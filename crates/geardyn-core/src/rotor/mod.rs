//! Flexible rotors: finite-element shafts of Timoshenko beam elements with
//! rigid discs and linear bearings at their nodes, as linear mass, damping,
//! stiffness and gyroscopic matrices (docs/rotors.md).
//!
//! - [`beam`]: the 12-DOF element (6 DOFs per node: x, y, z, rx, ry, rz), its
//!   section, material and options (shear, rotary inertia, gyroscopics);
//! - [`shaft`]: a stepped shaft with discs and bearings, assembled into dense
//!   global matrices.

pub mod beam;
pub mod shaft;

pub use beam::{BeamOptions, Material, Section, DOF_NAMES, NODE_DOFS};
pub use shaft::{BeamShaft, Bearing, Disc, ShaftMatrices};
