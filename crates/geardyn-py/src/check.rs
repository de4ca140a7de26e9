//! The public API's argument checks at the binding's entry: every argument of
//! `geardyn._core` is checked here before any work, with one geardyn
//! `ParameterError` naming the argument, the value and what is allowed (the
//! bounds are those of `geardyn.simulate` and `geardyn.sweep`), instead of a raw
//! `TypeError` / `OverflowError` of the argument conversion, a run that ends in
//! a misleading error ("the solution blew up" for rtol = 0), or one that never
//! ends (100 000 threads).

use crate::parameter_error;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// DOP853 relative tolerances, as `geardyn.simulate.RTOL`.
pub(crate) const RTOL: (f64, f64) = (1e-14, 1e-2);
/// Most step attempts of one run, as `geardyn.simulate.MAX_STEPS`.
pub(crate) const MAX_STEPS: i64 = 1_000_000_000_000;
/// Most threads per core of a sweep, as `geardyn.sweep.run.MAX_WORKERS_PER_CORE`.
pub(crate) const THREADS_PER_CORE: usize = 8;

/// A state (or other vector of `dim` values): a 1-D float64 numpy array (any
/// strides), or a sequence of numbers (a list, a float32 array), all finite.
pub(crate) fn state(obj: &Bound<'_, PyAny>, name: &str, dim: usize) -> PyResult<Vec<f64>> {
    let v = vector(obj, name, &format!("{dim} finite numbers"))?;
    if v.len() != dim {
        return Err(parameter_error(format!("invalid argument '{name}': the state has {} components, the model has {dim} (allowed {dim} finite numbers)", v.len())));
    }
    Ok(v)
}

/// A vector of finite numbers of any length (see [`state`]).
pub(crate) fn vector(obj: &Bound<'_, PyAny>, name: &str, allowed: &str) -> PyResult<Vec<f64>> {
    let bad = |what: String| parameter_error(format!("invalid argument '{name}' ({what}): allowed {allowed} (a 1-D sequence or numpy array)"));
    let v: Vec<f64> = if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        let r = a.readonly();
        match r.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => r.as_array().iter().copied().collect(), // not contiguous: read through its strides
        }
    } else if let Ok(a) = obj.cast::<numpy::PyUntypedArray>() {
        if a.ndim() != 1 {
            return Err(bad(format!("an array of {} dimensions", a.ndim())));
        }
        obj.extract::<Vec<f64>>().map_err(|_| bad(format!("an array of {}", a.dtype())))?
    } else if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(bad("a string".to_string()));
    } else {
        obj.extract::<Vec<f64>>().map_err(|_| bad(format!("a {}", obj.get_type().name().map(|n| n.to_string()).unwrap_or_default())))?
    };
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(parameter_error(format!("invalid argument '{name}': value {i} is {}, allowed {allowed}", v[i])));
    }
    Ok(v)
}

/// A DOP853 relative tolerance in [`RTOL`].
pub(crate) fn rtol(name: &str, v: f64) -> PyResult<f64> {
    let (lo, hi) = RTOL;
    if !(v >= lo && v <= hi) {
        return Err(parameter_error(format!("invalid argument '{name}' = {v}: allowed {lo:e} <= {name} <= {hi:e} (below, the step collapses to round-off; above, the events are not resolved)")));
    }
    Ok(v)
}

/// An integer count in `lo..=hi`.
pub(crate) fn count(name: &str, v: i64, lo: i64, hi: i64) -> PyResult<u64> {
    if v < lo || v > hi {
        return Err(parameter_error(format!("invalid argument '{name}' = {v}: allowed an integer from {lo} to {hi}")));
    }
    Ok(v as u64)
}

/// A finite number > 0.
pub(crate) fn positive(name: &str, v: f64) -> PyResult<f64> {
    if !(v.is_finite() && v > 0.0) {
        return Err(parameter_error(format!("invalid argument '{name}' = {v}: allowed a finite number > 0")));
    }
    Ok(v)
}

/// A finite number.
pub(crate) fn finite(name: &str, v: f64) -> PyResult<f64> {
    if !v.is_finite() {
        return Err(parameter_error(format!("invalid argument '{name}' = {v}: allowed a finite number")));
    }
    Ok(v)
}

/// The cores of this machine.
pub(crate) fn cores() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// Threads of a sweep: 0 (all cores) or 1 to [`THREADS_PER_CORE`] x the cores.
pub(crate) fn threads(v: i64) -> PyResult<usize> {
    let hi = (THREADS_PER_CORE * cores()) as i64;
    if v < 0 || v > hi {
        return Err(parameter_error(format!("invalid argument 'threads' = {v}: allowed 0 (all cores) or an integer from 1 to {hi} ({THREADS_PER_CORE} x the {} cores)", cores())));
    }
    Ok(v as usize)
}

/// Half of this machine's physical memory (bytes), as `geardyn.simulate.memory_limit`.
pub(crate) fn memory_limit() -> u64 {
    let pages = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("MemTotal:")).and_then(|l| l.split_whitespace().nth(1)).and_then(|k| k.parse::<u64>().ok()));
    match pages {
        Some(kb) => kb * 1024 / 2,
        None => 8 << 30,
    }
}

/// The output limit of a recorded run: `max_outputs` (at least 1), or by default
/// as many outputs of `dim` + 1 values as half of this machine's memory holds
/// (never u64::MAX, which a message would print as the limit).
pub(crate) fn max_outputs(v: Option<i64>, dim: usize) -> PyResult<u64> {
    let fit = (memory_limit() / (8 * (dim as u64 + 1))).max(2);
    match v {
        None => Ok(fit),
        Some(n) => count("max_outputs", n, 1, fit.min(i64::MAX as u64) as i64),
    }
}

/// Channel indices of a model: states, then observables.
pub(crate) fn channels(v: &[i64], m: &geardyn_core::models::AnyModel) -> PyResult<Vec<usize>> {
    use geardyn_core::Model;
    let n = m.dim() + m.observable_names().len();
    v.iter()
        .map(|&c| {
            if c < 0 || c as usize >= n {
                Err(parameter_error(format!("invalid argument 'channels': {c}, allowed indices from 0 to {} (the model's {} states, then its {} observables)", n - 1, m.dim(), m.observable_names().len())))
            } else {
                Ok(c as usize)
            }
        })
        .collect()
}

/// `d` state components for the model `m`: its dimension.
pub(crate) fn dim(m: &geardyn_core::models::AnyModel, d: usize) -> PyResult<()> {
    use geardyn_core::Model;
    if d != m.dim() {
        return Err(parameter_error(format!("state has {d} components, the model has {}", m.dim())));
    }
    Ok(())
}

/// The times and the states (row-major) of a request at many points, checked: one time per
/// row of `x`, each row a state of `m`; with the row count and the state size.
pub(crate) fn rows(m: &geardyn_core::models::AnyModel, t: &PyReadonlyArray1<'_, f64>, x: &PyReadonlyArray2<'_, f64>) -> PyResult<(Vec<f64>, Vec<f64>, usize, usize)> {
    let t = t.as_slice()?;
    let xa = x.as_array();
    let (n, d) = (xa.nrows(), xa.ncols());
    dim(m, d)?;
    if t.len() != n {
        return Err(parameter_error(format!("t has {} rows, x has {n}", t.len())));
    }
    Ok((t.to_vec(), xa.iter().copied().collect(), n, d))
}

/// The sampling of a steady state: `samples` section points (1 to 10^8), a
/// series of `series_per_period` values per period (0 to 10^6) of the
/// `channels` of `m` (see [`channels`]).
pub(crate) fn sampling(samples: i64, series_per_period: i64, channels_: &[i64], m: &geardyn_core::models::AnyModel) -> PyResult<(usize, usize, Vec<usize>)> {
    let samples = count("samples", samples, 1, 100_000_000)? as usize;
    let series_per_period = count("series_per_period", series_per_period, 0, 1_000_000)? as usize;
    Ok((samples, series_per_period, channels(channels_, m)?))
}
