//! The finite-element shaft (`geardyn_core::rotor`) from a Python dict, its
//! assembled matrices as numpy arrays. Types are checked here, values by the
//! core (`BeamShaft::validate`, `Material::new`).
//!
//! The record (`geardyn.rotor.BeamShaft.record()` writes it):
//! `{material: {E, G | nu, rho, shear_coefficient?}, elements: [{L, od, id}],
//! discs: [{node, mass, Jp, Id}], bearings: [{node, kxx, kyy, kxy, kyx, cxx,
//! cyy, cxy, cyx, kzz, czz, k_tilt, c_tilt, k_torsion, c_torsion}],
//! options: {shear, rotary_inertia, gyroscopic}}`; absent optional numbers are 0
//! (bearings) or unset (material), absent options true.

use geardyn_core::rotor::beam::shear_parameter;
use geardyn_core::rotor::{BeamOptions, BeamShaft, Bearing, Disc, Material, Section};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn bad(field: &str, what: &str) -> PyErr {
    crate::parameter_error(format!("rotor field '{field}' {what}"))
}

fn opt_f64(d: &Bound<'_, PyDict>, field: &str, key: &str) -> PyResult<Option<f64>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => v.extract::<f64>().map(Some).map_err(|_| bad(&format!("{field}.{key}"), "must be a number")),
        _ => Ok(None),
    }
}

fn f64_of(d: &Bound<'_, PyDict>, field: &str, key: &str) -> PyResult<f64> {
    opt_f64(d, field, key)?.ok_or_else(|| bad(&format!("{field}.{key}"), "is missing"))
}

fn node_of(d: &Bound<'_, PyDict>, field: &str) -> PyResult<usize> {
    let v = d.get_item("node")?.ok_or_else(|| bad(&format!("{field}.node"), "is missing"))?;
    v.extract::<usize>().map_err(|_| bad(&format!("{field}.node"), "must be a node index >= 0"))
}

fn dict<'py>(v: &Bound<'py, PyAny>, field: &str) -> PyResult<Bound<'py, PyDict>> {
    v.cast::<PyDict>().cloned().map_err(|_| bad(field, "must be a dict"))
}

fn list<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Vec<Bound<'py, PyDict>>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => {
            let l = v.cast::<PyList>().map_err(|_| bad(key, "must be a list of dicts"))?;
            l.iter().enumerate().map(|(i, e)| dict(&e, &format!("{key}[{i}]"))).collect()
        }
        _ => Ok(Vec::new()),
    }
}

fn shaft_of(d: &Bound<'_, PyDict>) -> PyResult<BeamShaft> {
    let m = dict(&d.get_item("material")?.ok_or_else(|| bad("material", "is missing"))?, "material")?;
    let material = Material::new(f64_of(&m, "material", "E")?, opt_f64(&m, "material", "G")?, opt_f64(&m, "material", "nu")?,
                                 f64_of(&m, "material", "rho")?, opt_f64(&m, "material", "shear_coefficient")?)
        .map_err(crate::to_py_err)?;
    let mut elements = Vec::new();
    for (i, e) in list(d, "elements")?.iter().enumerate() {
        let f = format!("elements[{i}]");
        elements.push(Section { length: f64_of(e, &f, "L")?, od: f64_of(e, &f, "od")?, id: opt_f64(e, &f, "id")?.unwrap_or(0.0) });
    }
    let mut discs = Vec::new();
    for (i, e) in list(d, "discs")?.iter().enumerate() {
        let f = format!("discs[{i}]");
        discs.push(Disc { node: node_of(e, &f)?, mass: f64_of(e, &f, "mass")?, jp: opt_f64(e, &f, "Jp")?.unwrap_or(0.0),
                          id: opt_f64(e, &f, "Id")?.unwrap_or(0.0) });
    }
    let mut bearings = Vec::new();
    for (i, e) in list(d, "bearings")?.iter().enumerate() {
        let f = format!("bearings[{i}]");
        let g = |k: &str| opt_f64(e, &f, k).map(|v| v.unwrap_or(0.0));
        bearings.push(Bearing { node: node_of(e, &f)?, kxx: g("kxx")?, kyy: g("kyy")?, kxy: g("kxy")?, kyx: g("kyx")?,
                                cxx: g("cxx")?, cyy: g("cyy")?, cxy: g("cxy")?, cyx: g("cyx")?, kzz: g("kzz")?, czz: g("czz")?,
                                k_tilt: g("k_tilt")?, c_tilt: g("c_tilt")?, k_torsion: g("k_torsion")?, c_torsion: g("c_torsion")? });
    }
    let mut options = BeamOptions::default();
    if let Some(o) = d.get_item("options")? {
        let o = dict(&o, "options")?;
        for (key, slot) in [("shear", &mut options.shear), ("rotary_inertia", &mut options.rotary_inertia), ("gyroscopic", &mut options.gyroscopic)] {
            if let Some(v) = o.get_item(key)? {
                *slot = v.extract::<bool>().map_err(|_| bad(&format!("options.{key}"), "must be true or false"))?;
            }
        }
    }
    Ok(BeamShaft { material, elements, discs, bearings, options })
}

/// The matrices of a finite-element shaft record: a dict with `M`, `K`, `C`,
/// `G` (n x n arrays, n = 6 (N + 1), `G` per unit spin speed), `z` (node
/// positions, m), `phi` (each element's shear parameter) and `G_modulus` (Pa).
#[pyfunction]
pub(crate) fn rotor_matrices<'py>(py: Python<'py>, record: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    let shaft = shaft_of(record)?;
    let mats = shaft.matrices().map_err(crate::to_py_err)?;
    let n = mats.n;
    let out = PyDict::new(py);
    for (key, v) in [("M", mats.m), ("K", mats.k), ("C", mats.c), ("G", mats.g)] {
        out.set_item(key, PyArray1::from_vec(py, v).reshape([n, n])?)?;
    }
    out.set_item("z", PyArray1::from_vec(py, shaft.node_positions()))?;
    let phi: Vec<f64> = shaft.elements.iter().map(|e| shear_parameter(e, &shaft.material, &shaft.options)).collect();
    out.set_item("phi", PyArray1::from_vec(py, phi))?;
    out.set_item("G_modulus", shaft.material.g)?;
    Ok(out)
}
