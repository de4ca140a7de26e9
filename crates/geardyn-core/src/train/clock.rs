//! The excitation clock of a train: the run-up a train may hold ([`Runup`]: the
//! profile of its reference speed) and what it reads at one instant ([`Clock`]).
//! The run-up itself (`Train::with_runup`, the train's clock, its time breaks and
//! inertial load) is `runup.rs`; this file knows no train, so that the assembled
//! train can hold its run-up without the assembly and the run-up naming each other.

use crate::models::drive::SpeedProfile;

/// The bit of a mode's time phase that holds the run-up profile's piece (set on the ramp).
pub const RUNUP_BIT: u32 = 1 << 31;

/// A train's run-up: the profile of its reference speed.
#[derive(Clone, Debug)]
pub struct Runup {
    pub profile: SpeedProfile,
    /// `1 / w_ref` (s/rad): the excitation time is `theta / w_ref`.
    pub(super) inv_w: f64,
    /// The reference body's index among the bodies (None: a stage member is the reference).
    pub(super) body: Option<usize>,
}

/// The excitation clock at one instant: the excitation time `tau`, its rate
/// `tau'` and the reference acceleration `alpha` (rad/s^2) of the frozen piece.
#[derive(Clone, Copy, Debug)]
pub(super) struct Clock {
    pub tau: f64,
    pub rate: f64,
    pub alpha: f64,
}
