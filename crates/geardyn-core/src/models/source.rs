//! Building a model from named parameter values: the one seam between a
//! parameter record (the Python `RattleParams`, a dict of its fields) and a
//! model, so that a model reads its own parameters in its own file.

use crate::error::Result;

/// A source of named parameter values (the bindings read them from a dict).
/// A missing or mistyped value is an error naming the key.
pub trait ParamSource {
    /// A real number.
    fn real(&self, key: &str) -> Result<f64>;
    /// A whole number >= 0.
    fn count(&self, key: &str) -> Result<u32>;
}

/// A model built from a [`ParamSource`] (its parameters read and validated).
pub trait FromParams: Sized {
    fn from_params(src: &dyn ParamSource) -> Result<Self>;
}
