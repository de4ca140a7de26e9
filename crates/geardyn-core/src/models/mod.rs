//! The gear models of geardyn and small reference systems used in tests.

pub mod drive;
pub mod gear8;
pub mod gear_model;
mod jacobian;
pub mod mesh;
pub mod reference;
pub mod rattle;
pub mod sdof;
pub mod stiffness_table;
pub mod source;
pub mod torsional2;
pub mod torque_series;
pub mod transmission_error;

pub use drive::{DriveLaw, LoadLaw, OperatingPoint};
pub use gear8::{Gear8, Gear8Params};
pub use mesh::{MeshDamping, MeshStiffness, StiffnessShape};
pub use rattle::{Rattle, RattleParams};
pub use sdof::{Sdof, SdofParams};
pub use source::{FromParams, ParamSource};
pub use torsional2::Torsional2;
pub use torque_series::{Interpolation, SeriesSpec, TorqueSeries};
pub use transmission_error::StaticTe;
pub mod any;
pub use any::AnyModel;
pub use gear_model::GearModel;
