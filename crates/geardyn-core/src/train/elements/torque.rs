//! A torque on a body's rotation (record key `[[torque]]`): the harmonic law
//! `h(t) = mean + amplitude sin(order w_of t + phase)` at the excitation time, or a
//! measured history of the whole torque at the run's own time
//! ([`TorqueSeries`]; its samples are time breaks), and its speed law
//! ([`TorqueLaw`]): `h(t)` alone, or with a linear characteristic `- slope (w - w_b)` or
//! a quadratic one `+ mean ((w / w_b) |w / w_b| - 1)` of the body's speed
//! `w = r w_b + th'` (`w_b` its nominal speed, `r` the excitation clock's rate: 1
//! without a run-up). Its mean is its mean load (the nominal speed's); a speed law
//! adds its slope `dT/dth'` to the tangent, the Jacobian and (at the nominal speed, as
//! `-dT/dth'`) to the damping of the linear parts.

use super::{Assembly, Element, Eval, FromRecord, LinearParts, Tangent, ValsMut};
use crate::error::{GearError, Result};
use crate::train::record::TorqueLaw;
use crate::models::mesh::Harmonic;
use crate::models::TorqueSeries;

/// How a torque is evaluated (chosen once at assembly).
#[derive(Clone, Debug)]
pub enum Law {
    /// A constant (no fluctuation): its value.
    Constant(f64),
    /// `mean + amp sin(w t + phase)` through speed group `g`'s (sin, cos) of `w t`:
    /// `mean + amp (sin(w t) cos(phase) + cos(w t) sin(phase))`.
    Group { g: usize },
    /// `mean + amp sin(w t + phase)` on its own.
    Harmonic,
    /// A measured history.
    Series,
}

/// How a torque follows its body's speed (chosen once at assembly from [`TorqueLaw`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// The time law alone.
    Fixed,
    /// `- slope (w - w_b)`.
    Linear { slope: f64 },
    /// `+ mean ((w / w_b) |w / w_b| - 1)`, with `1 / w_b` (1/(rad/s)).
    Quadratic { mean: f64, inv_w: f64 },
    /// A prescribed speed `w_b + ripple sin(w t + phase)` (`w`, `phase` the harmonic's): the
    /// body is kinematic ([`Prescribed`]); the torque itself adds no force.
    Prescribed { ripple: f64 },
}

/// A body whose rotation is prescribed (a torque with `law = 'speed'`): the deviation
/// `th(t) = th(0) + ripple / w (cos(phase) - cos(w t + phase))` from its nominal rotation, at
/// the speed `ripple sin(w t + phase)`; its equation of motion is replaced by that motion
/// (the drive supplies whatever torque holds it). `w = 0` or `ripple = 0`: the nominal
/// speed exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prescribed {
    /// The rotation's index in the position vector, and the body.
    pub th: usize,
    pub body: usize,
    pub ripple: f64,
    pub w: f64,
    pub phase: f64,
}

impl Prescribed {
    /// The prescribed speed deviation at `t` (rad/s).
    #[inline]
    pub fn speed(&self, t: f64) -> f64 {
        if self.ripple == 0.0 || self.w == 0.0 {
            return 0.0;
        }
        self.ripple * (self.w * t + self.phase).sin()
    }

    /// The prescribed acceleration at `t` (rad/s^2).
    #[inline(always)]
    pub fn acceleration(&self, t: f64) -> f64 {
        if self.ripple == 0.0 || self.w == 0.0 {
            return 0.0;
        }
        self.ripple * self.w * (self.w * t + self.phase).cos()
    }
}

/// A torque on a body's rotation.
#[derive(Clone, Debug)]
pub struct TorqueEl {
    /// How it follows the body's speed.
    pub speed: Speed,
    /// The body's nominal speed `w_b` (rad/s).
    pub w_body: f64,
    /// How it is evaluated (from `h`, `group` and `series`).
    pub law: Law,
    pub th: usize,
    pub body: usize,
    pub h: Harmonic,
    /// (cos, sin) of the phase, to use a speed group's `sin_cos` when the
    /// torque's frequency is a body speed (order 1).
    pub cos_phase: f64,
    pub sin_phase: f64,
    pub group: Option<usize>,
    /// A time series of the whole torque (then `h` is its mean, without fluctuation).
    pub series: Option<TorqueSeries>,
}

impl TorqueEl {
    /// The torque: a measured history at the run's own time, a harmonic law at the
    /// excitation time (the same but in a run-up), through its speed group's
    /// (sin, cos) where its frequency is a body speed.
    #[inline(always)]
    pub fn value(&self, cx: &Eval) -> f64 {
        let t = self.time_value(cx);
        match self.speed {
            Speed::Fixed | Speed::Prescribed { .. } => t,
            Speed::Linear { slope } => t - slope * ((cx.rate - 1.0) * self.w_body + cx.v.at(self.th)),
            Speed::Quadratic { mean, inv_w } => {
                let s = cx.rate + cx.v.at(self.th) * inv_w;
                t + mean * (s * s.abs() - 1.0)
            }
        }
    }

    /// `dT / d th'` at `cx` (N m s/rad; 0 for the time law alone).
    #[inline(always)]
    pub fn slope(&self, cx: &Eval) -> f64 {
        match self.speed {
            Speed::Fixed | Speed::Prescribed { .. } => 0.0,
            Speed::Linear { slope } => -slope,
            Speed::Quadratic { mean, inv_w } => 2.0 * mean * (cx.rate + cx.v.at(self.th) * inv_w).abs() * inv_w,
        }
    }

    /// `-dT / d th'` at the nominal speed (N m s/rad; 0 for the time law alone): the damping
    /// the law adds to the linear parts and to the rigid rotation.
    pub fn nominal_damping(&self) -> f64 {
        match self.speed {
            Speed::Fixed | Speed::Prescribed { .. } => 0.0,
            Speed::Linear { slope } => slope,
            Speed::Quadratic { mean, inv_w } => -2.0 * mean * inv_w,
        }
    }

    /// Whether it follows its body's speed with a slope (a linear or quadratic law).
    #[inline(always)]
    pub fn has_slope(&self) -> bool {
        matches!(self.speed, Speed::Linear { .. } | Speed::Quadratic { .. })
    }

    /// Whether it excites at its frequency `h.w`: a fluctuating torque, or a prescribed
    /// speed's ripple (an excitation of the train through the held body).
    pub fn fluctuates(&self) -> bool {
        self.h.w != 0.0 && (self.h.amp != 0.0 || matches!(self.speed, Speed::Prescribed { ripple } if ripple != 0.0))
    }

    /// Its prescribed motion (a torque with `law = 'speed'`), None for any other law.
    pub fn prescribed(&self) -> Option<Prescribed> {
        match self.speed {
            Speed::Prescribed { ripple } => Some(Prescribed { th: self.th, body: self.body, ripple, w: self.h.w, phase: self.h.phase }),
            _ => None,
        }
    }

    /// The time law `h(t)` (or the series) at `cx`.
    #[inline(always)]
    fn time_value(&self, cx: &Eval) -> f64 {
        let h = &self.h;
        match &self.law {
            Law::Group { g } => {
                let (sw, cw) = cx.sg(*g);
                h.mean + h.amp * (sw * self.cos_phase + cw * self.sin_phase)
            }
            Law::Constant(v) => *v,
            Law::Harmonic => h.value(cx.t),
            Law::Series => self.series.as_ref().map_or(h.mean, |s| s.value(cx.t_run)),
        }
    }

    /// The law of a torque with these parts.
    pub fn law_of(h: &Harmonic, group: Option<usize>, series: bool) -> Law {
        match (series, group) {
            (true, _) => Law::Series,
            (false, Some(g)) => Law::Group { g },
            (false, None) if h.amp == 0.0 || h.w == 0.0 => Law::Constant(h.mean + h.amp * h.phase.sin()),
            (false, None) => Law::Harmonic,
        }
    }
}

/// The record's torques: a harmonic law of order 1 shares its body's speed
/// group (one `sin_cos` for the eccentric bodies and the torques of a speed).
impl FromRecord for TorqueEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        let mut out = Vec::with_capacity(a.record.torques.len());
        for (i, t) in a.record.torques.iter().enumerate() {
            let th = a.bodies[t.body].th;
            if let Some(spec) = &t.series {
                // the series' time average is the mean the statics use (no harmonic part)
                let series = TorqueSeries::new(&format!("torque[{i}]"), spec)?;
                let h = Harmonic { mean: series.mean(), amp: 0.0, w: 0.0, phase: 0.0 };
                let (speed, w_body) = speed_of(a, i, t.body, t.law, h.mean)?;
                out.push(TorqueEl { speed, w_body, law: Law::Series, th, body: t.body, h, cos_phase: 1.0, sin_phase: 0.0, group: None, series: Some(series) });
                continue;
            }
            let of_w = a.bodies[t.of].w;
            let w = if t.order == 1.0 { of_w } else { t.order * of_w };
            let group = (t.order == 1.0 && t.amplitude != 0.0).then(|| a.group_of(of_w));
            let (sin_phase, cos_phase) = t.phase.sin_cos();
            let h = Harmonic { mean: t.mean, amp: t.amplitude, w, phase: t.phase };
            let (speed, w_body) = speed_of(a, i, t.body, t.law, h.mean)?;
            out.push(TorqueEl { speed, w_body, law: TorqueEl::law_of(&h, group, false), th, body: t.body, h, cos_phase, sin_phase, group, series: None });
        }
        Ok(out)
    }
}

/// The speed law of torque `i` on `body` (its time law's mean `mean`) and the body's nominal speed.
fn speed_of(a: &Assembly, i: usize, body: usize, law: TorqueLaw, mean: f64) -> Result<(Speed, f64)> {
    let w = a.bodies[body].w;
    let speed = match law {
        TorqueLaw::Harmonic => Speed::Fixed,
        TorqueLaw::Linear { slope } => Speed::Linear { slope },
        TorqueLaw::Speed { ripple } => Speed::Prescribed { ripple },
        TorqueLaw::Quadratic => {
            if w == 0.0 || mean == 0.0 {
                return Err(GearError::InvalidParameter {
                    field: format!("torque[{i}].law"),
                    value: "'quadratic'".into(),
                    allowed: format!(
                        "allowed on a body that turns, with a nonzero mean torque (here the nominal speed is {w} rad/s and the mean {mean} N m: the quadratic law is mean (w / w_b)^2)"
                    ),
                });
            }
            Speed::Quadratic { mean, inv_w: 1.0 / w }
        }
    };
    Ok((speed, w))
}

impl Element for TorqueEl {
    fn indices_within(&self, n: usize, _slots: usize, groups: usize) -> bool {
        self.th < n && self.group.map_or(true, |g| g < groups) && !matches!(self.law, Law::Group { g } if g >= groups)
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        f.add(self.th, self.value(cx));
    }

    /// Its value enters the eccentric blocks; a speed law adds `dT/dth' w_th` to the tangent.
    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        f.add(self.th, self.value(cx));
        if self.has_slope() {
            df.add(self.th, self.slope(cx) * tg.w.at(self.th));
        }
    }

    fn add_force_jacobian(&self, cx: &Eval, _dq: &mut [f64], dv: &mut [f64]) {
        if self.has_slope() {
            let n = cx.q.slice().len();
            dv[self.th * n + self.th] += self.slope(cx);
        }
    }

    /// A speed law's `-dT/dth'` at the nominal speed, as damping on the body's rotation.
    fn add_linear(&self, lin: &mut LinearParts) {
        if self.has_slope() {
            let n = lin.n;
            lin.damping[self.th * n + self.th] += self.nominal_damping();
        }
    }

    fn add_mean_load(&self, f0: &mut [f64]) {
        f0[self.th] += self.h.mean;
    }

    const TIME_BREAKS: bool = true;

    #[inline(always)]
    fn next_time_break(&self, t_run: f64) -> f64 {
        match (&self.law, &self.series) {
            (Law::Series, Some(s)) => s.next_break(t_run),
            _ => f64::INFINITY,
        }
    }
}
