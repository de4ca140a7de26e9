//! The gear models of geardyn and small reference systems used in tests.

pub mod gear8;
pub mod mesh;
pub mod reference;

pub use gear8::{Gear8, Gear8Params};
pub use mesh::{MeshDamping, MeshStiffness, StiffnessShape};
