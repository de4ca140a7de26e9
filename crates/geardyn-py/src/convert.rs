//! Conversions between Python and the core, in one place: a validated
//! parameter dict into a core model (the [`MODELS`] table; every value read by
//! one reader, [`read_opt`], also behind the core's [`ParamSource`] for the
//! models that read their own parameters), the method arguments into the
//! core's [`Method`] ([`method`], the one place a method name is parsed), the
//! integrator statistics and a sampled steady state into dicts, flat
//! row-major values into 2-D arrays.

use crate::check;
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
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::conversion::FromPyObjectOwned;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The one reader of a parameter dict's values, behind the models' own readers
/// (`get_*` here) and the core's [`ParamSource`] ([`DictSource`]): the value of
/// `key` as a `T` (None: the key is absent), or the message "parameter 'NAME'
/// must be WHAT" (`name`: the key as the message shows it).
fn read_opt<'py, T: FromPyObjectOwned<'py>>(d: &Bound<'py, PyDict>, key: &str, name: &str, what: &str) -> Result<Option<T>, String> {
    match d.get_item(key) {
        Ok(Some(v)) => v.extract::<T>().map(Some).map_err(|_| format!("parameter '{name}' must be {what}")),
        Ok(None) => Ok(None),
        Err(e) => Err(format!("parameter '{name}' could not be read: {e}")),
    }
}

/// [`read_opt`] of a required value: absent, the message "parameter 'NAME' is missing".
fn read<'py, T: FromPyObjectOwned<'py>>(d: &Bound<'py, PyDict>, key: &str, name: &str, what: &str) -> Result<T, String> {
    read_opt(d, key, name, what)?.ok_or_else(|| format!("parameter '{name}' is missing"))
}

fn get_f64(d: &Bound<'_, PyDict>, key: &str) -> PyResult<f64> {
    read(d, key, key, "a number").map_err(crate::parameter_error)
}

/// An optional number: `default` where the key is absent.
fn get_f64_or(d: &Bound<'_, PyDict>, key: &str, default: f64) -> PyResult<f64> {
    Ok(read_opt(d, key, key, "a number").map_err(crate::parameter_error)?.unwrap_or(default))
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
    read(d, key, key, "a positive integer").map_err(crate::parameter_error)
}

/// An optional name: `default` where the key is absent.
fn get_str(d: &Bound<'_, PyDict>, key: &str, default: &str) -> PyResult<String> {
    Ok(read_opt(d, key, key, "a string").map_err(crate::parameter_error)?.unwrap_or_else(|| default.to_string()))
}

/// An optional list of numbers: empty where the key is absent.
fn get_vec(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Vec<f64>> {
    Ok(read_opt(d, key, key, "a list of numbers").map_err(crate::parameter_error)?.unwrap_or_default())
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
    let vec = |k: &str| -> PyResult<Vec<f64>> { read(s, k, &format!("{key}.{k}"), "a list of numbers").map_err(crate::parameter_error) };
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
        "speed" => DriveLaw::Speed { ripple: get_f64_or(d, "speed_ripple", 0.0)? },
        "linear" => DriveLaw::Linear { slope: get_f64_or(d, "drive_slope", 0.0)? },
        other => return Err(crate::parameter_error(format!("parameter 'drive' = '{other}': allowed 'torque', 'speed', 'linear'"))),
    };
    let load = match get_str(d, "load", "torque")?.as_str() {
        "torque" => LoadLaw::Torque,
        "linear" => LoadLaw::Linear { slope: get_f64_or(d, "load_slope", 0.0)? },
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
        phi_k: get_f64_or(d, "phi_k", 0.0)?,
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
        read(self.0, key, key, "a number").map_err(GearError::InvalidArgument)
    }
    fn count(&self, key: &str) -> geardyn_core::Result<u32> {
        read(self.0, key, key, "a whole number >= 0").map_err(GearError::InvalidArgument)
    }
}

fn from_params<M: FromParams + Into<AnyModel>>(d: &Bound<'_, PyDict>) -> PyResult<AnyModel> {
    M::from_params(&DictSource(d)).map(Into::into).map_err(crate::to_py_err)
}

/// How a model is built from its parameter dict.
type Build = fn(&Bound<'_, PyDict>) -> PyResult<AnyModel>;

/// The models by name, each built from its parameter dict: one line per model.
const MODELS: &[(&str, Build)] = &[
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

/// How an entry point takes RK4's step.
pub(crate) enum Rk4Arg {
    /// `steps_per_mesh` steps per mesh period (checked whatever the method).
    PerMesh(i64),
    /// A step `dt`, which RK4 needs.
    Dt(Option<f64>),
}

/// The integration method of an entry point's arguments, parsed here and
/// nowhere else: `name` "rk4" with its step (`rk4`) or "dop853" (or "rodas",
/// for stiff trains, or "auto", switching between the two) with `rtol` and optional `atol` (one per state, checked when it is resolved). Each
/// setting is checked as the method reads it ([`rk4_dt`], [`dop853`]).
pub(crate) fn method(name: &str, rk4: Rk4Arg, rtol: f64, atol: Option<Vec<f64>>) -> PyResult<Method> {
    let step = match rk4 {
        Rk4Arg::PerMesh(n) => Some(Rk4Step::PerMeshPeriod(check::count("steps_per_mesh", n, 1, 1_000_000)? as u32)),
        Rk4Arg::Dt(dt) => dt.map(Rk4Step::Dt),
    };
    match name {
        "rk4" => match step {
            Some(Rk4Step::Dt(dt)) => rk4_dt(dt),
            Some(step) => Ok(Method::Rk4 { step }),
            None => Err(crate::parameter_error("invalid argument 'dt': RK4 needs a step dt".to_string())),
        },
        "dop853" => dop853(rtol, atol),
        "rodas" => Ok(Method::Rodas { rtol: check::rtol("rtol", rtol)?, atol }),
        "auto" => Ok(Method::Auto { rtol: check::rtol("rtol", rtol)?, atol }),
        other => Err(crate::parameter_error(format!("invalid argument 'method' = '{other}': allowed 'auto', 'dop853', 'rodas', 'rk4'"))),
    }
}

/// RK4 with the step `dt` (a finite number > 0).
pub(crate) fn rk4_dt(dt: f64) -> PyResult<Method> {
    Ok(Method::rk4(check::positive("dt", dt)?))
}

/// DOP853 at `rtol` (within [`check::RTOL`]), `atol` one per state or None.
pub(crate) fn dop853(rtol: f64, atol: Option<Vec<f64>>) -> PyResult<Method> {
    Ok(Method::Dop853 { rtol: check::rtol("rtol", rtol)?, atol })
}

/// The values of a 1-D float64 array (contiguous), their memory reserved
/// fallibly: too large to copy is geardyn's `OutputTooLarge`, not an abort.
pub(crate) fn values(a: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<f64>> {
    let a = a.as_slice()?;
    let mut v = Vec::new();
    v.try_reserve_exact(a.len()).map_err(|_| crate::to_py_err(GearError::OutOfMemory { bytes: 8 * a.len() as u64 }))?;
    v.extend_from_slice(a);
    Ok(v)
}

/// The [`values`] of an optional array (DOP853's `atol`, one per state).
pub(crate) fn opt_values(a: Option<&PyReadonlyArray1<'_, f64>>) -> PyResult<Option<Vec<f64>>> {
    a.map(values).transpose()
}

/// The output times of a call's `t_eval` (None: none, every step is an output).
pub(crate) fn times(t_eval: Option<&PyReadonlyArray1<'_, f64>>) -> PyResult<Vec<f64>> {
    Ok(opt_values(t_eval)?.unwrap_or_default())
}

/// The integrator statistics of a run and its contact events (sums over the
/// meshes) as a dict.
pub fn stats_dict<'py>(py: Python<'py>, s: &Stats, contacts: &ContactCounter) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", s.steps)?;
    d.set_item("rejected", s.rejected)?;
    d.set_item("rhs_evals", s.rhs_evals)?;
    d.set_item("events", s.events)?;
    d.set_item("implicit_steps", s.implicit_steps)?;
    d.set_item("method_switches", s.switches)?;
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
    let rows = v.len().checked_div(cols).unwrap_or(0);
    PyArray1::from_vec(py, v).reshape([rows, cols])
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
