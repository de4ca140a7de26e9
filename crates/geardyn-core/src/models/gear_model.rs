//! [`GearModel`]: what every gear model of geardyn gives beyond [`Model`] (its
//! facts, start state, periods, operating point and contact counting), the
//! trait the analyses that need more than the vector field take (`M: GearModel`).
//! The catalogue (`models/any.rs`) lists the models that implement it; nothing
//! here knows a particular model.

use super::drive::OperatingPoint;
use super::mesh::ContactCounter;
use crate::error::Result;
use crate::facts::ModelFacts;
use crate::model::Model;

/// What every model of the catalogue gives beyond [`Model`]: its facts (names,
/// units, frequencies, periods; see [`crate::facts`]) and its documented start
/// state. The periods default to those of the facts.
pub trait GearModel: Model {
    /// The facts of the model.
    fn facts(&self) -> ModelFacts;
    /// The documented start state (e.g. a static equilibrium).
    fn initial_state(&self) -> Result<Vec<f64>>;
    /// Mesh period (the period the step and sampling options count in).
    fn mesh_period(&self) -> f64 {
        self.facts().mesh_period
    }
    /// Common period of all excitations (the stroboscopic Poincare period).
    fn excitation_period(&self) -> f64 {
        self.facts().poincare_period
    }
    /// The period one revolution stands for.
    fn revolution_period(&self) -> f64 {
        self.facts().revolution_period
    }
    /// The operating point of the drive and load laws (None: the model has none).
    fn operating_point(&self) -> Option<Result<OperatingPoint>> {
        None
    }
    /// Number of backlash meshes, whose contacts [`GearModel::contact_counter`]
    /// counts from switching functions `2j`, `2j + 1` ([`super::mesh`]); other
    /// switching functions, if a model has them, follow those of its meshes.
    /// Default: every switching function belongs to a mesh, two each.
    fn meshes(&self) -> usize {
        self.n_switch() / 2
    }
    /// A counter of contact losses and impacts per mesh (a model with other
    /// contacts, such as a train's rolling bearings, counts them too), to
    /// observe a run with.
    fn contact_counter(&self) -> ContactCounter {
        ContactCounter::new(self.meshes())
    }
}
