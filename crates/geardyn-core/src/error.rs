//! Errors of the core: numerical failures are reported, never returned as NaNs.
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum GearError {
    #[error("invalid parameter '{field}' = {value}: {allowed}")]
    InvalidParameter { field: String, value: String, allowed: String },
    #[error("non-finite state at t = {t:.9e} s (component {component}): the solution blew up")]
    NonFinite { t: f64, component: usize },
    #[error("step size collapsed to {h:.3e} s at t = {t:.9e} s (tolerance too tight or the vector field is singular)")]
    StepSizeUnderflow { t: f64, h: f64 },
    #[error("more than {max_steps} steps before reaching t_end (stopped at t = {t:.9e} s); raise max_steps or loosen the tolerance")]
    TooManySteps { t: f64, max_steps: u64 },
    #[error("chattering: {events} contact events within {window:.3e} s near t = {t:.9e} s (grazing contact); the event sequence does not resolve")]
    Chattering { t: f64, events: u64, window: f64 },
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    #[error("interrupted at t = {t:.9e} s")]
    Interrupted { t: f64 },
    #[error("the recorded output reached its limit of {limit} outputs (memory budget); record fewer outputs")]
    OutputLimit { limit: u64 },
    #[error("could not allocate {bytes} bytes for the output; record fewer outputs")]
    OutOfMemory { bytes: u64 },
}

pub type Result<T> = std::result::Result<T, GearError>;
