//! geardyn-core: nonlinear dynamics of geared rotor-bearing systems.
//!
//! Models implement [`model::Model`]; integrators in [`integrate`] drive
//! observers; analyses (Poincare maps, Lyapunov exponents, sweeps) are built on
//! top and never depend on a particular model.

pub mod analysis;
pub mod error;
pub mod facts;
pub mod integrate;
pub mod model;
pub mod models;
pub mod rotor;
pub mod solve;
pub mod train;
pub mod trig;

pub use error::{GearError, Result};
pub use facts::{ModelFacts, Quantity};
pub use model::{Mode, Model};
