//! Gear trains assembled from a record (docs/systems.md): bodies with a
//! rotation and optional lateral DOFs, bearings, shafts, backlash meshes,
//! planetary stages, torques and a reference speed, assembled once into a
//! [`Train`] of elements ([`elements`]: one file per kind behind one
//! interface), a model of the core trait.
//!
//! The modules, each importing only those above it in this list:
//!
//! - [`ratio`]: exact speed ratios; [`helix`]: a helical mesh's helix (the record's and the
//!   stages'); `checks`: the checks of a record's values;
//! - [`planetary`]: planetary stages (Lin & Parker's model: the element rows
//!   the linearization and the right-hand side share, the mesh phases);
//! - [`record`]: the record and its validation;
//! - [`kinematics`]: the nominal speeds from the tooth counts;
//! - [`elements`]: the element kinds and their interface;
//! - [`clock`]: the run-up a train holds and the excitation clock it reads;
//! - [`assembly`]: the DOF map, the elements and their registrations;
//! - [`facts`]: names, units, periods;
//! - `rhs`: the allocation-free right-hand side and the model trait;
//! - `jacobian`: its closed-form Jacobian-vector product and full Jacobian;
//! - [`statics`]: linearization, static equilibrium, operating point;
//! - [`runup`]: a prescribed run-up (the train's clock, breaks and inertial load).

pub mod assembly;
mod checks;
pub mod clock;
pub mod elements;
pub mod facts;
pub mod helix;
mod jacobian;
pub mod kinematics;
pub mod planetary;
pub mod ratio;
pub mod record;
mod rhs;
pub mod runup;
pub mod statics;
pub mod support_record;

pub use assembly::Train;
pub use record::{Bearing, Body, BodyKind, MeshSpec, Senses, Shaft, TorqueLaw, TorqueSpec, TrainRecord};
pub use planetary::{Central, PlanetSpec, PlanetarySpec, StageMesh};
pub use statics::Linearization;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod test_records;
#[cfg(test)]
mod beam_tests;
#[cfg(test)]
mod support_tests;
#[cfg(test)]
mod energy_tests;
#[cfg(test)]
pub(crate) mod work_tests;
#[cfg(test)]
mod planetary_tests;
#[cfg(test)]
mod rotation_tests;
#[cfg(test)]
mod spatial_tests;
#[cfg(test)]
mod axial_beam_tests;
#[cfg(test)]
mod law_tests;
#[cfg(test)]
mod prescribed_tests;
#[cfg(test)]
mod offset_tests;
#[cfg(test)]
mod held_beam_tests;
#[cfg(test)]
mod senses_tests;
