//! The checks of a record's values, each error naming the element, the field,
//! the value and what is allowed (`mesh[0].km = -1: allowed > 0`): shared by
//! the record ([`super::record`]) and the planetary stages ([`super::planetary`]),
//! below both.

use crate::error::{GearError, Result};
use crate::models::StiffnessShape;

/// The error `elem.field = value: allowed`.
pub fn invalid(elem: &str, field: &str, value: impl std::fmt::Display, allowed: &str) -> GearError {
    GearError::InvalidParameter {
        field: if elem.is_empty() { field.to_string() } else { format!("{elem}.{field}") },
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

pub(super) fn finite(elem: &str, field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(elem, field, v, "allowed a finite number"))
    }
}

pub(super) fn positive(elem: &str, field: &str, v: f64) -> Result<()> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(invalid(elem, field, v, "allowed > 0"))
    }
}

pub(super) fn non_negative(elem: &str, field: &str, v: f64) -> Result<()> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(invalid(elem, field, v, "allowed >= 0"))
    }
}

/// Checks a mesh's stiffness shape (`elem.eps = 2.5: allowed ...`); a table is
/// checked by the table itself (`MeshStiffness::new`).
pub fn check_stiffness_shape(e: &str, shape: &StiffnessShape) -> Result<()> {
    match shape {
        StiffnessShape::Rectangular { eps, kd_ks } => {
            if !(*eps > 1.0 && *eps < 2.0) {
                return Err(invalid(e, "eps", eps, "allowed a contact ratio strictly between 1 and 2"));
            }
            if !(*kd_ks >= 1.0 && kd_ks.is_finite()) {
                return Err(invalid(e, "kd_ks", kd_ks, "allowed a ratio k_d / k_s >= 1"));
            }
        }
        StiffnessShape::Harmonic { amplitude } => {
            if !(amplitude.abs() < 1.0) {
                return Err(invalid(e, "k_amp", amplitude, "allowed |k_amp| < 1 (a positive stiffness)"));
            }
        }
        StiffnessShape::Fourier { cos, sin } => {
            let s: f64 = cos.iter().chain(sin).map(|a| a.abs()).sum();
            if !(s < 1.0) {
                return Err(invalid(e, "k_cos/k_sin", s, "allowed a sum of |coefficients| < 1 (a positive stiffness)"));
            }
        }
        StiffnessShape::Constant => {}
        StiffnessShape::Table { .. } => {} // checked by the table itself (MeshStiffness::new)
    }
    Ok(())
}
