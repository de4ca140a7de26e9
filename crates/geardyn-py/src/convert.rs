//! Conversions between Python and the core, in one place: a validated
//! parameter dict into a core model, the method arguments into the core's
//! [`Method`] (the one place they are converted), the
//! integrator statistics and a sampled steady state into dicts, flat
//! row-major values into 2-D arrays.

use geardyn_core::analysis::shoot::Fallback;
use geardyn_core::analysis::sweep::{FinishUsed, PointResult};
use geardyn_core::integrate::Stats;
use geardyn_core::models::mesh::ContactCounter;
pub use geardyn_core::models::AnyModel;
use geardyn_core::models::{
    DriveLaw, FromParams, Gear8, Gear8Params, Interpolation, LoadLaw, MeshDamping, ParamSource, Rattle, Sdof, SdofParams, SeriesSpec, StiffnessShape, Torsional2,
};
use geardyn_core::solve::{Method, Rk4Step};
use geardyn_core::GearError;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn get_f64(d: &Bound<'_, PyDict>, key: &str) -> PyResult<f64> {
    match d.get_item(key)? {
        Some(v) => v.extract::<f64>().map_err(|_| crate::parameter_error(format!("parameter '{key}' must be a number"))),
        None => Err(crate::parameter_error(format!("parameter '{key}' is missing"))),
    }
}

/// A parameter that must be a finite number > 0 (a mass, an inertia, a radius).
fn get_pos(d: &Bound<'_, PyDict>, key: &str) -> PyResult<f64> {
    let v = get_f64(d, key)?;
    if !(v.is_finite() && v > 0.0) {
        return Err(crate::parameter_error(format!("invalid parameter '{key}' = {v}: allowed a finite number > 0")));
    }
    Ok(v)
}

fn get_u32(d: &Bound<'_, PyDict>, key: &str) -> PyResult<u32> {
    match d.get_item(key)? {
        Some(v) => v.extract::<u32>().map_err(|_| crate::parameter_error(format!("parameter '{key}' must be a positive integer"))),
        None => Err(crate::parameter_error(format!("parameter '{key}' is missing"))),
    }
}

fn get_str(d: &Bound<'_, PyDict>, key: &str, default: &str) -> PyResult<String> {
    match d.get_item(key)? {
        Some(v) => v.extract::<String>(),
        None => Ok(default.to_string()),
    }
}

fn get_vec(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Vec<f64>> {
    match d.get_item(key)? {
        Some(v) => v.extract::<Vec<f64>>(),
        None => Ok(Vec::new()),
    }
}

/// A measured torque history of a parameter set, `key` = `{time, value, interpolation}`
/// (the samples read and checked by Python, `GearParams.core_dict`); None (or absent): none.
fn get_series(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<SeriesSpec>> {
    let v = match d.get_item(key)? {
        Some(v) if !v.is_none() => v,
        _ => return Ok(None),
    };
    let s = v.cast::<PyDict>().map_err(|_| crate::parameter_error(format!("parameter '{key}' must be a dict {{time, value, interpolation}} in the core record")))?;
    let interpolation = match get_str(s, "interpolation", "linear")?.as_str() {
        "linear" => Interpolation::Linear,
        "cubic" => Interpolation::Cubic,
        other => return Err(crate::parameter_error(format!("parameter '{key}.interpolation' = '{other}': allowed 'linear', 'cubic'"))),
    };
    let vec = |k: &str| -> PyResult<Vec<f64>> {
        match s.get_item(k)? {
            Some(v) => v.extract::<Vec<f64>>().map_err(|_| crate::parameter_error(format!("parameter '{key}.{k}' must be a list of numbers"))),
            None => Err(crate::parameter_error(format!("parameter '{key}.{k}' is missing"))),
        }
    };
    Ok(Some(SeriesSpec { time: vec("time")?, value: vec("value")?, interpolation }))
}

fn gear8_params(d: &Bound<'_, PyDict>) -> PyResult<Gear8Params> {
    let stiffness = match get_str(d, "stiffness", "rectangular")?.as_str() {
        "rectangular" => StiffnessShape::Rectangular { eps: get_f64(d, "eps")?, kd_ks: get_f64(d, "kd_ks")? },
        "harmonic" => StiffnessShape::Harmonic { amplitude: get_f64(d, "k_amp")? },
        "fourier" => StiffnessShape::Fourier { cos: get_vec(d, "k_cos")?, sin: get_vec(d, "k_sin")? },
        "constant" => StiffnessShape::Constant,
        other => {
            return Err(crate::parameter_error(format!(
                "parameter 'stiffness' = '{other}': allowed 'rectangular', 'harmonic', 'fourier', 'constant'"
            )))
        }
    };
    let damping = match get_str(d, "mesh_damping", "contact")?.as_str() {
        "contact" => MeshDamping::ContactOnly,
        "always" => MeshDamping::Always,
        other => return Err(crate::parameter_error(format!("parameter 'mesh_damping' = '{other}': allowed 'contact', 'always'"))),
    };
    let drive = match get_str(d, "drive", "torque")?.as_str() {
        "torque" => DriveLaw::Torque,
        "speed" => DriveLaw::Speed { ripple: get_f64(d, "speed_ripple").unwrap_or(0.0) },
        "linear" => DriveLaw::Linear { slope: get_f64(d, "drive_slope").unwrap_or(0.0) },
        other => return Err(crate::parameter_error(format!("parameter 'drive' = '{other}': allowed 'torque', 'speed', 'linear'"))),
    };
    let load = match get_str(d, "load", "torque")?.as_str() {
        "torque" => LoadLaw::Torque,
        "linear" => LoadLaw::Linear { slope: get_f64(d, "load_slope").unwrap_or(0.0) },
        "quadratic" => LoadLaw::Quadratic,
        other => return Err(crate::parameter_error(format!("parameter 'load' = '{other}': allowed 'torque', 'linear', 'quadratic'"))),
    };
    Ok(Gear8Params {
        drive,
        load,
        z1: get_u32(d, "z1")?,
        z2: get_u32(d, "z2")?,
        rb1: get_pos(d, "rb1")?,
        rb2: get_pos(d, "rb2")?,
        m1: get_pos(d, "m1")?,
        m2: get_pos(d, "m2")?,
        J1: get_pos(d, "J1")?,
        J2: get_pos(d, "J2")?,
        Jd: get_pos(d, "Jd")?,
        Jl: get_pos(d, "Jl")?,
        alpha_deg: get_f64(d, "alpha_deg")?,
        km: get_f64(d, "km")?,
        cm: get_f64(d, "cm")?,
        rho1: get_f64(d, "rho1")?,
        rho2: get_f64(d, "rho2")?,
        kt1: get_f64(d, "kt1")?,
        kt2: get_f64(d, "kt2")?,
        ct1: get_f64(d, "ct1")?,
        ct2: get_f64(d, "ct2")?,
        kx1: get_f64(d, "kx1")?,
        ky1: get_f64(d, "ky1")?,
        kx2: get_f64(d, "kx2")?,
        ky2: get_f64(d, "ky2")?,
        cx1: get_f64(d, "cx1")?,
        cy1: get_f64(d, "cy1")?,
        cx2: get_f64(d, "cx2")?,
        cy2: get_f64(d, "cy2")?,
        em: get_f64(d, "em")?,
        er: get_f64(d, "er")?,
        Tdm: get_f64(d, "Tdm")?,
        Tlm: get_f64(d, "Tlm")?,
        Tdr: get_f64(d, "Tdr")?,
        Tlr: get_f64(d, "Tlr")?,
        b: get_f64(d, "b")?,
        g: get_f64(d, "g")?,
        phi_m: get_f64(d, "phi_m")?,
        phi_d: get_f64(d, "phi_d")?,
        phi_l: get_f64(d, "phi_l")?,
        speed_rpm: get_f64(d, "speed_rpm")?,
        stiffness,
        phi_k: get_f64(d, "phi_k").unwrap_or(0.0),
        mesh_damping: damping,
        drive_series: get_series(d, "drive_series")?,
        load_series: get_series(d, "load_series")?,
    })
}

fn gear8(d: &Bound<'_, PyDict>) -> PyResult<AnyModel> {
    Ok(AnyModel::Gear8(Gear8::new(gear8_params(d)?).map_err(crate::to_py_err)?))
}

fn torsional2(d: &Bound<'_, PyDict>) -> PyResult<AnyModel> {
    let p = gear8_params(d)?;
    let m = Torsional2::from_gear8(&p).map_err(crate::to_py_err)?.with_damping(p.mesh_damping);
    Ok(AnyModel::Torsional2(m))
}

fn sdof(d: &Bound<'_, PyDict>) -> PyResult<AnyModel> {
    let p = SdofParams {
        zeta: get_f64(d, "zeta")?,
        fm: get_f64(d, "fm")?,
        omega: get_f64(d, "omega")?,
        b: get_f64(d, "b")?,
        k_cos: get_vec(d, "k_cos")?,
        ft: get_vec(d, "ft")?,
    };
    Ok(AnyModel::Sdof(Sdof::new(p).map_err(crate::to_py_err)?))
}

fn train(d: &Bound<'_, PyDict>) -> PyResult<AnyModel> {
    let r = crate::train_record::train_record(d)?;
    let t = geardyn_core::train::Train::new(r).map_err(crate::to_py_err)?;
    Ok(AnyModel::Train(with_runup(d, t)?))
}

/// The train with the run-up of the record's optional `runup` entry, a dict
/// `{start_rpm, end_rpm, duration, profile}` (r/min, r/min, s, "linear"):
/// the reference speed prescribed (`geardyn_core::train::runup`). Without the
/// entry the train unchanged.
fn with_runup(d: &Bound<'_, PyDict>, t: geardyn_core::train::Train) -> PyResult<geardyn_core::train::Train> {
    use geardyn_core::models::drive::{ProfileShape, SpeedProfile};
    let Some(v) = d.get_item("runup")? else {
        return Ok(t);
    };
    let r = v.cast::<PyDict>().map_err(|_| crate::parameter_error("record field 'runup' must be a dict {start_rpm, end_rpm, duration, profile}".to_string()))?;
    let shape = match get_str(r, "profile", "linear")?.as_str() {
        "linear" => ProfileShape::Linear,
        other => return Err(crate::parameter_error(format!("record field 'runup.profile' = '{other}': allowed 'linear'"))),
    };
    let rpm = std::f64::consts::PI / 30.0;
    let profile = SpeedProfile::new(shape, get_f64(r, "start_rpm")? * rpm, get_f64(r, "end_rpm")? * rpm, get_f64(r, "duration")?)
        .map_err(crate::to_py_err)?;
    t.with_runup(profile).map_err(crate::to_py_err)
}

/// A parameter dict as the core's [`ParamSource`]: a model that reads its own
/// parameters ([`FromParams`]) is built by [`from_params`].
struct DictSource<'a, 'py>(&'a Bound<'py, PyDict>);

impl ParamSource for DictSource<'_, '_> {
    fn real(&self, key: &str) -> geardyn_core::Result<f64> {
        match self.0.get_item(key) {
            Ok(Some(v)) => v.extract::<f64>().map_err(|_| not_a(key, "a number")),
            _ => Err(not_a(key, "given")),
        }
    }
    fn count(&self, key: &str) -> geardyn_core::Result<u32> {
        match self.0.get_item(key) {
            Ok(Some(v)) => v.extract::<u32>().map_err(|_| not_a(key, "a whole number >= 0")),
            _ => Err(not_a(key, "given")),
        }
    }
}

/// "parameter 'key' is missing" / "must be ...", as the other models' readers say.
fn not_a(key: &str, what: &str) -> GearError {
    GearError::InvalidArgument(if what == "given" { format!("parameter '{key}' is missing") } else { format!("parameter '{key}' must be {what}") })
}

fn from_params<M: FromParams + Into<AnyModel>>(d: &Bound<'_, PyDict>) -> PyResult<AnyModel> {
    M::from_params(&DictSource(d)).map(Into::into).map_err(crate::to_py_err)
}

/// The models by name, each built from its parameter dict: one line per model.
const MODELS: &[(&str, fn(&Bound<'_, PyDict>) -> PyResult<AnyModel>)] = &[
    ("gear8", gear8),
    ("torsional2", torsional2),
    ("sdof", sdof),
    ("rattle", from_params::<Rattle>),
    ("train", train),
];

/// Builds the named model from a parameter dict.
pub fn build_model(name: &str, d: &Bound<'_, PyDict>) -> PyResult<AnyModel> {
    match MODELS.iter().find(|(n, _)| *n == name) {
        Some((_, build)) => build(d),
        None => {
            let allowed: Vec<String> = MODELS.iter().map(|(n, _)| format!("'{n}'")).collect();
            Err(crate::parameter_error(format!("unknown model '{name}': allowed {}", allowed.join(", "))))
        }
    }
}

/// The integration method from the Python arguments: `"rk4"` with a step
/// `dt` or else `steps_per_mesh` steps per mesh period; `"dop853"` with `rtol`
/// and optional `atol` (one per state, checked when it is resolved).
pub fn method(name: &str, steps_per_mesh: u32, dt: Option<f64>, rtol: f64, atol: Option<Vec<f64>>) -> PyResult<Method> {
    match name {
        "rk4" => Ok(Method::Rk4 { step: dt.map_or(Rk4Step::PerMeshPeriod(steps_per_mesh), Rk4Step::Dt) }),
        "dop853" => Ok(Method::Dop853 { rtol, atol }),
        other => Err(crate::parameter_error(format!("invalid argument 'method' = '{other}': allowed 'dop853', 'rk4'"))),
    }
}

/// The integrator statistics of a run and its contact events (sums over the
/// meshes) as a dict.
pub fn stats_dict<'py>(py: Python<'py>, s: &Stats, contacts: &ContactCounter) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", s.steps)?;
    d.set_item("rejected", s.rejected)?;
    d.set_item("rhs_evals", s.rhs_evals)?;
    d.set_item("events", s.events)?;
    let c = contacts.total();
    d.set_item("contact_losses", c.contact_losses)?;
    d.set_item("impacts", c.impacts)?;
    d.set_item("back_impacts", c.back_impacts)?;
    // the rolling bearings' elements: contacts lost and regained, summed and per bearing (`_K`: the
    // K-th rolling bearing), all integers as the other counts
    if !contacts.bearings.is_empty() {
        d.set_item("bearing_contact_losses", contacts.bearings.iter().map(|b| b.contact_losses).sum::<u64>())?;
        d.set_item("bearing_impacts", contacts.bearings.iter().map(|b| b.impacts).sum::<u64>())?;
        for (k, b) in contacts.bearings.iter().enumerate() {
            d.set_item(format!("bearing_contact_losses_{k}"), b.contact_losses)?;
            d.set_item(format!("bearing_impacts_{k}"), b.impacts)?;
        }
    }
    Ok(d)
}

/// Row-major values as a 2-D array of `cols` columns (0 columns: no rows).
pub(crate) fn arr2<'py>(py: Python<'py>, v: Vec<f64>, cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = if cols == 0 { 0 } else { v.len() / cols };
    Ok(PyArray1::from_vec(py, v).reshape([rows, cols])?)
}

/// One sampled steady state (of `Model.steady_state` or of a sweep point) as a dict.
pub(crate) fn point_dict<'py>(py: Python<'py>, r: PointResult, dim: usize, nch: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t_start", r.steady.t_start)?;
    d.set_item("period", r.period)?;
    d.set_item("poincare", arr2(py, r.steady.poincare, dim)?)?;
    let range: Vec<f64> = r.steady.state_max.iter().zip(&r.steady.state_min).map(|(hi, lo)| hi - lo).collect();
    d.set_item("state_range", PyArray1::from_vec(py, range))?;
    d.set_item("series", arr2(py, r.steady.series, nch)?)?;
    d.set_item("stats", stats_dict(py, &r.steady.stats, &r.contacts)?)?;
    d.set_item("transient_stats", stats_dict(py, &r.steady.transient_stats, &r.transient_contacts)?)?;
    d.set_item("lyapunov", r.lyapunov)?;
    d.set_item("lyapunov_stderr", r.lyapunov_stderr)?;
    d.set_item("final_state", PyArray1::from_vec(py, r.final_state))?;
    d.set_item("final_time", r.final_time)?;
    d.set_item("finish_used", finish_name(r.finish_used))?;
    d.set_item("orbit_period", r.orbit_period)?;
    d.set_item("max_multiplier", r.max_multiplier)?;
    d.set_item("shoot_stats", stats_dict(py, &r.shoot_stats, &ContactCounter::new(0))?)?;
    d.set_item("tangent_stats", stats_dict(py, &r.tangent_stats, &ContactCounter::new(0))?)?;
    d.set_item("error", r.error)?;
    Ok(d)
}

/// How a sweep point was finished, in words: "brute_force", "shoot",
/// "stationary" (the fast finish's non-periodic path), or "fallback: REASON"
/// after a shooting attempt.
fn finish_name(f: FinishUsed) -> &'static str {
    match f {
        FinishUsed::BruteForce => "brute_force",
        FinishUsed::Shot => "shoot",
        FinishUsed::Stationary => "stationary",
        FinishUsed::Fallback(Fallback::ShortTransient) => "fallback: transient too short",
        FinishUsed::Fallback(Fallback::NoCandidate) => "fallback: no repeating section point",
        FinishUsed::Fallback(Fallback::NoConvergence) => "fallback: Newton did not converge",
        FinishUsed::Fallback(Fallback::Unstable) => "fallback: unstable orbit",
        FinishUsed::Fallback(Fallback::SlowlyAttracting) => "fallback: orbit attracts too slowly",
    }
}
