//! A rolling-element bearing (record key `[[bearing]]` with `kind = "ball"`
//! or `"roller"`, docs/model.md, "Rolling-element bearings"): the contacts of
//! `Z` rolling elements between a fixed ring and the ring that turns with the
//! supported body (`rotating`: the inner ring, a shaft in the bearing, or the
//! outer ring, a wheel on a fixed axle), displaced with the body's centre `(x, y)`.
//!
//! Rolling element `j` sits at the angle `theta_j = 2 pi j / Z + w_c tau`, the
//! cage turning at `w_c = w_i (1 - g) / 2 + w_o (1 + g) / 2` (`g = d/D
//! cos(alpha)`, `d` the element and `D` the pitch diameter, `alpha` the contact
//! angle; `w_i`, `w_o` the rings' nominal speeds, the body's and 0; `tau` the
//! excitation time, the run's time without a run-up, so that `w_c tau` follows
//! the nominal rotation in a run-up too; on a body turning clockwise, `[speed] senses =
//! "physical"`, `w_i` and `w_o` are `-1` times the speeds, so the cage turns clockwise too).
//! Its deflection and contact force:
//!
//! ```text
//! delta_j = s (x cos(theta_j) + y sin(theta_j)) - c / 2,   F_j = K delta_j^n  (delta_j > 0, else 0),
//! ```
//!
//! `s = +1` with the inner ring turning (the body's centre moving towards
//! `theta` closes the gap there) and `-1` with the outer ring (the gap closes
//! opposite), `c` the diametral clearance, `n` 3/2 (balls) or 10/9 (rollers);
//! the force on the body is `-s sum_j F_j (cos(theta_j), sin(theta_j))`, the
//! load on the fixed ring its negative. The bearing's viscous dampers `cx`,
//! `cy` are its linear part ([`super::bearing`], with `kx = ky = 0`), so this
//! element adds the contacts only.
//!
//! Each element's contact is its own switching function `delta_j` (its own
//! contact surface): in a frozen mode the element is in contact or not as the
//! mode says, the force `K max(delta_j, 0)^n` in contact and zero out of it.
//! The force is continuous across `delta_j = 0` (and so is its slope, `n > 1`),
//! so the saltation matrix of the variational equations is the identity, which
//! the general event machinery computes from the jump of the vector field.
//!
//! The linear parts (the statics and the modes) are the tangent stiffness at
//! the static equilibrium: [`static_points`] finds it by Newton's method on
//! trains whose rolling bearings are replaced by their tangents (the record's
//! `linearized_at`), before the train itself is assembled.

use super::{Assembly, Element, Eval, FromRecord, LinearParts, Registry, StiffnessKey, Tangent, ValsMut};
use crate::error::{GearError, Result};
use crate::model::Mode;
use crate::train::checks::invalid;
use crate::train::ratio::{as_small_ratio, Ratio};
use super::rolling_defect::DefectEl;
use crate::train::record::{DefectRace, Rolling, RollingKind, RotatingRing, TrainRecord};
use std::f64::consts::PI;

/// The observables of a rolling-element bearing, in order (name, unit): the
/// magnitude and the x and y components of the rolling elements' contact force
/// on the fixed ring (the load the bearing carries; the force on the body is
/// its negative), the number of loaded elements and the largest contact force
/// of one element.
pub const QUANTITIES: [(&str, &str); 5] =
    [("bearing_force", "N"), ("bearing_force_x", "N"), ("bearing_force_y", "N"), ("loaded_elements", ""), ("element_force_max", "N")];

/// The characteristic frequencies of a bearing with a fixed outer ring (Hz),
/// at the inner ring's nominal speed `f_i`: the cage (fundamental train,
/// `FTF = f_i / 2 (1 - d/D cos(alpha))`), the ball passes over a point of the
/// outer race (`BPFO = Z FTF`) and of the inner race (`BPFI = Z f_i / 2 (1 +
/// d/D cos(alpha))`), and the rolling element's spin (`BSF = D / (2 d) f_i (1 -
/// (d/D cos(alpha))^2)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultFrequencies {
    pub ftf: f64,
    pub bpfo: f64,
    pub bpfi: f64,
    pub bsf: f64,
}

impl FaultFrequencies {
    /// The frequencies of `r` with its body at `w` (rad/s), the ring `r.rotating` turning
    /// with it: the cage `f_c`, the passes over the outer and the inner race relative to
    /// them, `Z |f_o - f_c|` and `Z |f_i - f_c|`, and the spin `D / (2 d) (1 - g^2) |f_i - f_o|`
    /// (with the outer ring fixed, the formulas above).
    pub fn of(r: &Rolling, w: f64) -> Self {
        let (f_i, f_o) = r.ring_speeds(w / (2.0 * PI));
        let g = r.g();
        let z = r.elements as f64;
        let f_c = r.cage_factor() * w / (2.0 * PI);
        FaultFrequencies {
            ftf: f_c.abs(),
            bpfo: z * (f_o - f_c).abs(),
            bpfi: z * (f_i - f_c).abs(),
            bsf: r.pitch_diameter / (2.0 * r.element_diameter) * (1.0 - g * g) * (f_i - f_o).abs(),
        }
    }
}

/// A rolling-element bearing: its body's x, y, its law and the angles of its
/// rolling elements at zero cage angle.
#[derive(Clone, Debug)]
pub struct RollingEl {
    pub ix: usize,
    pub iy: usize,
    /// Its index among the record's bearings (its name `bearing[i]`, label `i`).
    pub index: usize,
    pub label: String,
    pub name: String,
    pub kind: RollingKind,
    /// The sign of the body's displacement in the deflections: +1 where the body is
    /// the inner ring (its centre moving by `(x, y)` closes the gap at `theta = atan2(y, x)`),
    /// -1 where it is the outer ring (the gap closes on the opposite side).
    pub side: f64,
    /// Contact stiffness `K`, exponent `n`, half the diametral clearance (m).
    pub k: f64,
    pub n: f64,
    pub gap: f64,
    /// The cage speed (rad/s of the excitation time) and its speed group.
    pub w_cage: f64,
    pub group: usize,
    /// `(sin, cos)` of `2 pi j / Z`, one per rolling element.
    pub angles: Vec<(f64, f64)>,
    /// Its first switching function (element `j` has `switch0 + j`).
    pub switch0: usize,
    /// Where its linear parts are taken: body centre `(x, y)` and the added floor stiffness.
    pub at: (f64, f64, f64),
    pub frequencies: FaultFrequencies,
    /// The ball-pass frequency `Z w_c` (the varying compliance's) as an exact ratio of the
    /// reference speed, where `Z (1 - d/D cos(alpha)) / 2` is a ratio of small integers
    /// (`as_small_ratio`); the facts take it into the common excitation period.
    pub pass_ratio: Option<Ratio>,
    /// Its localised defect ([`rolling_defect`](super::rolling_defect)), and the
    /// defect's excitation frequencies as ratios of the reference speed (as `pass_ratio`).
    pub defect: Option<DefectEl>,
    pub defect_ratios: Vec<Option<Ratio>>,
    /// The periods (s) of its excitations (the facts' excitation periods): the ball
    /// passes over the fixed ring's load zone `2 pi / (Z w_c)` and, with a defect, its
    /// strikes and the turn that carries them round (a turning race's pass and the body's
    /// turn; a ball's spin and the cage's turn).
    pub periods: Vec<f64>,
}

impl RollingEl {
    /// `(sin, cos)` of `theta_j` from the cage's `(sin, cos)`.
    #[inline(always)]
    fn angle(cage: (f64, f64), a: (f64, f64)) -> (f64, f64) {
        (cage.0 * a.1 + cage.1 * a.0, cage.1 * a.1 - cage.0 * a.0)
    }

    /// Whether element `j` at deflection `d` is in contact: as the frozen mode says, else `d > 0`.
    #[inline(always)]
    fn contact(&self, mode: Option<Mode>, j: usize, d: f64) -> bool {
        match mode {
            Some(m) => m.signs >> (self.switch0 + j) & 1 == 1,
            None => d > 0.0,
        }
    }

    /// The contact force `K d^n` and its slope `n K d^(n-1)` at `d` (0 for `d <= 0`).
    #[inline(always)]
    fn law(&self, d: f64) -> (f64, f64) {
        if d <= 0.0 {
            return (0.0, 0.0);
        }
        match self.kind {
            RollingKind::Ball => {
                let r = d.sqrt();
                (self.k * d * r, 1.5 * self.k * r)
            }
            RollingKind::Roller => {
                let f = self.k * d.powf(self.n);
                (f, self.n * f / d)
            }
        }
    }

    /// The defect's relief of element `j` at the excitation time `t` and its
    /// rate (m, m/s; zero for a healthy bearing, or `t` None: the statics).
    #[inline(always)]
    fn relief(&self, j: usize, t: Option<f64>) -> (f64, f64) {
        match (&self.defect, t) {
            (Some(d), Some(t)) => d.relief(j, t),
            _ => (0.0, 0.0),
        }
    }

    /// The contact forces summed over the elements at the centre `(x, y)` and
    /// cage `(sin, cos)` at the excitation time `t` (None: without the defect):
    /// the elements' force on the fixed ring `side (sum F_j cos, sum F_j sin)` (the
    /// force on the body is its negative), its tangent stiffness `(kxx, kxy, kyy)`, the
    /// number of loaded elements and the largest element force (`mode`: as in
    /// [`RollingEl::contact`]).
    #[inline(always)]
    fn sums(&self, mode: Option<Mode>, cage: (f64, f64), x: f64, y: f64, t: Option<f64>) -> ((f64, f64), (f64, f64, f64), usize, f64) {
        let (mut fx, mut fy, mut kxx, mut kxy, mut kyy, mut loaded, mut most) = (0.0, 0.0, 0.0, 0.0, 0.0, 0, 0.0f64);
        for (j, &a) in self.angles.iter().enumerate() {
            let (s, c) = Self::angle(cage, a);
            let d = self.side * (x * c + y * s) - self.gap - self.relief(j, t).0;
            if self.contact(mode, j, d) {
                let (f, k) = self.law(d);
                fx += self.side * f * c;
                fy += self.side * f * s;
                kxx += k * c * c;
                kxy += k * c * s;
                kyy += k * s * s;
                loaded += usize::from(d > 0.0);
                most = most.max(f);
            }
        }
        ((fx, fy), (kxx, kxy, kyy), loaded, most)
    }

    /// The contact forces `(sum F_j cos, sum F_j sin)` at `(x, y)`, cage angle 0,
    /// every element by its deflection, the defect left out (the statics and modes
    /// take the healthy bearing).
    pub fn static_force(&self, x: f64, y: f64) -> ((f64, f64), (f64, f64, f64), usize) {
        let (f, k, n, _) = self.sums(None, (0.0, 1.0), x, y, None);
        (f, k, n)
    }

    /// The elements' contact with their tangent `(c, s)` and slope (for the tangent and the Jacobian).
    #[inline(always)]
    fn cage(&self, cx: &Eval) -> (f64, f64) {
        cx.sg(self.group)
    }
}

impl RollingEl {
    /// Each rolling element's angle `theta_j` (rad, in the sense of the body's rotation from x)
    /// and contact force `F_j` (N) at `cx`, as the frozen mode of `cx` has them, into `out`
    /// (cleared first).
    fn element_forces(&self, cx: &Eval, out: &mut Vec<(f64, f64)>) {
        out.clear();
        let cage = self.cage(cx);
        let (x, y) = (cx.q.at(self.ix), cx.q.at(self.iy));
        for (j, &a) in self.angles.iter().enumerate() {
            let (s, c) = Self::angle(cage, a);
            let d = self.side * (x * c + y * s) - self.gap - self.relief(j, Some(cx.t)).0;
            let f = if self.contact(cx.mode, j, d) { self.law(d).0 } else { 0.0 };
            out.push((s.atan2(c), f));
        }
    }
}

impl crate::train::Train {
    /// The angle (rad) and the contact force (N) of each rolling element of the rolling
    /// bearing `bearing` (its index among the record's bearings) at the run's time `t_run`
    /// and state `x` (the load zone over time); None where that bearing is no rolling bearing.
    pub fn rolling_element_forces(&self, bearing: usize, t_run: f64, x: &[f64]) -> Option<Vec<(f64, f64)>> {
        use crate::model::Model;
        struct Op<'a>(&'a RollingEl);
        impl crate::train::rhs::Operation for Op<'_> {
            type Out = Vec<(f64, f64)>;
            fn run(self, _tr: &crate::train::Train, cx: &Eval) -> Self::Out {
                let mut out = Vec::with_capacity(self.0.angles.len());
                self.0.element_forces(cx, &mut out);
                out
            }
        }
        let el = self.elements.rolling_bearings.iter().find(|e| e.index == bearing)?;
        Some(self.evaluate(t_run, x, Some(self.mode_at(t_run, x)), Op(el)))
    }
}

/// The record's rolling-element bearings, with the static point of each
/// (where its linear parts are taken) from [`static_points`] unless the record gives it.
impl FromRecord for RollingEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        let record = a.record;
        let mut out = Vec::new();
        for (index, s) in record.bearings.iter().enumerate() {
            let Some(r) = &s.rolling else { continue };
            let (ix, iy) = a.bodies[s.body].xy.expect("validated: bearings support lateral bodies");
            let w = a.bodies[s.body].w;
            let g = r.g();
            let kc = r.cage_factor();
            // the cage and a defect turn with the body's sense (`[speed] senses`; the frequencies are magnitudes)
            let w_turn = a.bodies[s.body].sense * w;
            let w_cage = kc * w_turn;
            let z = r.elements as usize;
            let defect = r.defect.as_ref().map(|d| DefectEl::new(d, r, w_turn, w_cage));
            // the defect's frequencies over the body's speed: a turning race's pass Z |1 - kc| and the
            // body's own turn (the defect carries its strikes through the load zone); a fixed race's is
            // the ball pass Z kc; a ball's spin D / (2 d) (1 - g^2) and the cage's turn kc (the ball
            // carries its defect round)
            let body_ratio = a.ratios[s.body];
            let of_body = |x: f64| as_small_ratio(x).and_then(|p| body_ratio.scaled(p.num, p.den));
            let turning = matches!(
                (r.defect.map(|d| d.race), r.rotating),
                (Some(DefectRace::Inner), RotatingRing::Inner) | (Some(DefectRace::Outer), RotatingRing::Outer)
            );
            let defect_ratios = match r.defect.map(|d| d.race) {
                Some(DefectRace::Ball) => vec![of_body(r.pitch_diameter / (2.0 * r.element_diameter) * (1.0 - g * g)), of_body(kc)],
                Some(_) if turning => vec![of_body(z as f64 * (1.0 - kc).abs()), Some(body_ratio)],
                _ => Vec::new(),
            };
            let tau = 2.0 * PI;
            let mut periods = vec![tau / (z as f64 * w_cage.abs())];
            match (&defect, r.defect.map(|d| d.race)) {
                (Some(d), Some(DefectRace::Ball)) => periods.extend([tau / d.rate.abs(), tau / w_cage.abs()]),
                (Some(d), Some(_)) if turning => periods.extend([d.step / d.rate.abs(), tau / w.abs()]),
                _ => {}
            }
            out.push(RollingEl {
                ix,
                iy,
                index,
                label: index.to_string(),
                name: format!("bearing[{index}]"),
                kind: r.kind,
                side: if r.rotating == RotatingRing::Outer { -1.0 } else { 1.0 },
                k: r.contact_stiffness,
                n: r.kind.exponent(),
                gap: 0.5 * r.clearance,
                w_cage,
                group: a.group_of(w_cage),
                angles: (0..z).map(|j| (2.0 * PI * j as f64 / z as f64).sin_cos()).collect(),
                switch0: 0,
                at: r.linearized_at.unwrap_or((0.0, 0.0, 0.0)),
                frequencies: FaultFrequencies::of(r, w),
                pass_ratio: of_body(z as f64 * kc),
                defect,
                defect_ratios,
                periods,
            });
        }
        if out.is_empty() || record.bearings.iter().filter_map(|s| s.rolling.as_ref()).all(|r| r.linearized_at.is_some()) {
            return Ok(out);
        }
        if record.poincare_period.is_none() && out.iter().any(|e| e.pass_ratio.is_none() || e.defect_ratios.iter().any(Option::is_none)) {
            return Err(missing_period(record, &out, a));
        }
        if let Some(points) = static_points(record, &out)? {
            for (el, p) in out.iter_mut().zip(points) {
                el.at = (p.0, p.1, 0.0);
            }
        }
        Ok(out)
    }
}

/// The error of a train with rolling bearings and no `poincare_period` where a
/// ball pass is no ratio of small integers of the reference speed (`Z (1 -
/// d/D cos(alpha)) / 2` not one): the train has no common period of its own.
fn missing_period(record: &TrainRecord, els: &[RollingEl], a: &Assembly) -> GearError {
    let passes: Vec<String> = els
        .iter()
        .map(|e| {
            let f = e.angles.len() as f64 * e.w_cage.abs() / (2.0 * PI);
            format!("bearing[{}] {f:.6} Hz (period {:.6e} s)", e.index, 1.0 / f)
        })
        .collect();
    let meshes: Vec<String> = record
        .meshes
        .iter()
        .enumerate()
        .map(|(j, m)| {
            let f = record.bodies[m.gear_a].teeth as f64 * a.bodies[m.gear_a].w / (2.0 * PI);
            format!("mesh[{j}] {f:.6} Hz")
        })
        .collect();
    invalid(
        "",
        "poincare_period",
        "missing",
        &format!(
            "allowed a period (s) given with the top-level key poincare_period: the ball passes of the rolling-element bearings (Z times the cage frequency: {}) or their defects' strikes are not commensurate with the other excitations ({}): Z times the cage speed over the body's (Z (1 - d/D cos(alpha)) / 2 with the inner ring turning) is no ratio of integers up to 1000; give the period of the section to sample",
            passes.join(", "),
            if meshes.is_empty() { "none".to_string() } else { meshes.join(", ") }
        ),
    )
}

/// The most Newton steps of the static iteration.
const MAX_STATIC_STEPS: usize = 200;

/// The static point of each rolling bearing (its body centre at the static
/// equilibrium, cage angle 0), by Newton's method with a Levenberg-Marquardt
/// safeguard: each step solves the static equilibrium of the train with every
/// rolling bearing replaced by its tangent at the last point (the record's
/// `linearized_at`: the tangent stiffness plus a stiffness `mu` on both
/// directions, and the force there as a preload). The rest of the train is
/// exactly what its own statics solve, so the residual of the nonlinear
/// balance at the new point is the error of the bearings' tangents there,
/// `F(q) - F(q_k) - (K_t + mu)(q - q_k)`: a step that does not shrink it is
/// refused and retried with a stiffer `mu` (ten times), an accepted one makes
/// `mu` softer (a tenth, then 0: Newton's steps). While a tangent is singular
/// (fewer than two loaded elements; none in the clearance) `mu` is at least a
/// soft floor, `1e-4` of the tangent of `Z/2` elements at 1 um. `mu` changes
/// the path only, not the fixed point. None where the train has no static
/// equilibrium (its own static solve says why); an error where the steps do
/// not settle.
pub fn static_points(record: &TrainRecord, els: &[RollingEl]) -> Result<Option<Vec<(f64, f64)>>> {
    let m = els.len();
    let kref: Vec<f64> = els.iter().map(|e| 0.5 * e.angles.len() as f64 * e.law(1e-6).1).collect();
    let mut at: Vec<(f64, f64)> = vec![(0.0, 0.0); m];
    let (mut merit, mut lm) = (f64::INFINITY, 0.0f64);
    for step in 0..MAX_STATIC_STEPS {
        let lin: Vec<(f64, f64, f64)> = els
            .iter()
            .zip(&at)
            .zip(&kref)
            .map(|((e, p), kr)| {
                let (_, (kxx, kxy, kyy), _) = e.static_force(p.0, p.1);
                let tr = kxx + kyy;
                let singular = tr == 0.0 || !(kxx * kyy - kxy * kxy > 1e-6 * tr * tr);
                (p.0, p.1, (if singular { 1e-4 * kr } else { 0.0 }).max(lm * kr))
            })
            .collect();
        let mut rec = record.clone();
        rec.poincare_period = Some(rec.poincare_period.unwrap_or(1.0));
        let mut k = 0;
        for b in rec.bearings.iter_mut() {
            if let Some(r) = &mut b.rolling {
                r.linearized_at = Some(lin[k]);
                k += 1;
            }
        }
        let x = match crate::train::Train::new(rec).and_then(|t| t.static_equilibrium()) {
            Ok(x) => x,
            Err(_) => return Ok(None),
        };
        let (mut change, mut trial_merit) = (0.0f64, 0.0f64);
        let trial: Vec<(f64, f64)> = els.iter().map(|e| (x[e.ix], x[e.iy])).collect();
        for ((e, p), (t, l)) in els.iter().zip(&at).zip(trial.iter().zip(&lin)) {
            let scale = t.0.hypot(t.1).max(e.gap).max(1e-9);
            change = change.max((t.0 - p.0).hypot(t.1 - p.1) / scale);
            let ((f0x, f0y), (kxx, kxy, kyy), _) = e.static_force(p.0, p.1);
            let ((fx, fy), _, _) = e.static_force(t.0, t.1);
            let (dx, dy) = (t.0 - p.0, t.1 - p.1);
            let rx = fx - f0x - (kxx + l.2) * dx - kxy * dy;
            let ry = fy - f0y - kxy * dx - (kyy + l.2) * dy;
            trial_merit += rx * rx + ry * ry;
        }
        if std::env::var("ROLLING_DEBUG").is_ok() {
            eprintln!("static step {step}: at {trial:?}, change {change:e}, residual {trial_merit:e} (was {merit:e}), lm {lm:e}");
        }
        if !(change.is_finite() && trial_merit.is_finite()) {
            break;
        }
        if change <= 1e-12 && step > 0 {
            return Ok(Some(trial));
        }
        if trial_merit < merit {
            (at, merit) = (trial, trial_merit);
            lm = if lm < 1e-6 { 0.0 } else { 0.1 * lm };
        } else {
            lm = (10.0 * lm).max(1e-4);
            if lm > 1e12 {
                break;
            }
        }
    }
    Err(invalid(
        "",
        "bearing",
        "the static equilibrium",
        &format!("allowed a train whose rolling bearings' static deflections settle: Newton's method did not converge in {MAX_STATIC_STEPS} steps"),
    ))
}

impl Element for RollingEl {
    fn indices_within(&self, n: usize, _slots: usize, groups: usize) -> bool {
        self.ix < n && self.iy < n && self.group < groups
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        let ((fx, fy), _, _, _) = self.sums(cx.mode, self.cage(cx), cx.q.at(self.ix), cx.q.at(self.iy), Some(cx.t));
        f.sub(self.ix, fx);
        f.sub(self.iy, fy);
    }

    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        let ((fx, fy), (kxx, kxy, kyy), _, _) = self.sums(cx.mode, self.cage(cx), cx.q.at(self.ix), cx.q.at(self.iy), Some(cx.t));
        let (ux, uy) = (tg.u.at(self.ix), tg.u.at(self.iy));
        f.sub(self.ix, fx);
        f.sub(self.iy, fy);
        df.sub(self.ix, kxx * ux + kxy * uy);
        df.sub(self.iy, kxy * ux + kyy * uy);
    }

    fn add_force_jacobian(&self, cx: &Eval, dq: &mut [f64], _dv: &mut [f64]) {
        let n = cx.q.slice().len();
        let (_, (kxx, kxy, kyy), _, _) = self.sums(cx.mode, self.cage(cx), cx.q.at(self.ix), cx.q.at(self.iy), Some(cx.t));
        dq[self.ix * n + self.ix] -= kxx;
        dq[self.ix * n + self.iy] -= kxy;
        dq[self.iy * n + self.ix] -= kxy;
        dq[self.iy * n + self.iy] -= kyy;
    }

    fn register(&mut self, reg: &mut Registry) {
        // one switching function per rolling element, each its own contact surface
        self.switch0 = reg.switches(1);
        for _ in 1..self.angles.len() {
            reg.switches(1);
        }
    }

    fn stiffness_names(&self, out: &mut Vec<(StiffnessKey, String)>) {
        out.push(((0, self.index, 0), self.name.clone()));
    }

    /// The tangent stiffness at the static point `at` (plus its floor while the
    /// static iteration runs); zero for an unloaded bearing.
    fn add_linear(&self, lin: &mut LinearParts) {
        let n = lin.n;
        let (_, (kxx, kxy, kyy), _) = self.static_force(self.at.0, self.at.1);
        let k = lin.stiffness_of(&self.name);
        k[self.ix * n + self.ix] += kxx + self.at.2;
        k[self.ix * n + self.iy] += kxy;
        k[self.iy * n + self.ix] += kxy;
        k[self.iy * n + self.iy] += kyy + self.at.2;
    }

    /// The preload of its tangent at `at`: `K_t at - F(at)` (the force on the
    /// body is `-F(at) - K_t (q - at)`), so that the linear statics are exact there.
    fn add_mean_load(&self, f0: &mut [f64]) {
        let (x, y, floor) = self.at;
        let ((fx, fy), (kxx, kxy, kyy), _) = self.static_force(x, y);
        f0[self.ix] += (kxx + floor) * x + kxy * y - fx;
        f0[self.iy] += kxy * x + (kyy + floor) * y - fy;
    }

    fn switches(&self) -> (usize, usize) {
        (self.switch0, self.angles.len())
    }

    #[inline(always)]
    fn switching(&self, cx: &Eval, g: &mut ValsMut) {
        let cage = self.cage(cx);
        let (x, y) = (cx.q.at(self.ix), cx.q.at(self.iy));
        for (j, &a) in self.angles.iter().enumerate() {
            let (s, c) = Self::angle(cage, a);
            g.set(self.switch0 + j, self.side * (x * c + y * s) - self.gap - self.relief(j, Some(cx.t)).0);
        }
    }

    #[inline(always)]
    fn switching_rates(&self, cx: &Eval, g: &mut ValsMut, gdot: &mut ValsMut) {
        let cage = self.cage(cx);
        let (x, y) = (cx.q.at(self.ix), cx.q.at(self.iy));
        let (vx, vy) = (cx.v.at(self.ix), cx.v.at(self.iy));
        let wr = self.w_cage * cx.rate;
        for (j, &a) in self.angles.iter().enumerate() {
            let (s, c) = Self::angle(cage, a);
            let (h, hdot) = self.relief(j, Some(cx.t));
            g.set(self.switch0 + j, self.side * (x * c + y * s) - self.gap - h);
            gdot.set(self.switch0 + j, self.side * (vx * c + vy * s + (y * c - x * s) * wr) - hdot * cx.rate);
        }
    }

    /// `delta_i` over `x`, `y`; its explicit time derivative the cage's turn and the defect's relief.
    fn switching_gradient(&self, cx: &Eval, i: usize, grad: &mut [f64]) -> f64 {
        let (s, c) = Self::angle(self.cage(cx), self.angles[i]);
        grad[self.ix] += self.side * c;
        grad[self.iy] += self.side * s;
        (self.side * (cx.q.at(self.iy) * c - cx.q.at(self.ix) * s) * self.w_cage - self.relief(i, Some(cx.t)).1) * cx.rate
    }

    const EXCITATION_BREAKS: bool = true;

    /// An element entering or leaving the defect (none for a healthy bearing).
    #[inline(always)]
    fn next_excitation_break(&self, t: f64) -> f64 {
        self.defect.as_ref().map_or(f64::INFINITY, |d| d.next_break(t))
    }

    fn quantities(&self) -> &'static [(&'static str, &'static str)] {
        &QUANTITIES
    }

    fn label(&self) -> &str {
        &self.label
    }

    fn observe(&self, cx: &Eval, out: &mut [f64]) {
        let ((fx, fy), _, loaded, most) = self.sums(cx.mode, self.cage(cx), cx.q.at(self.ix), cx.q.at(self.iy), Some(cx.t));
        out[..5].copy_from_slice(&[fx.hypot(fy), fx, fy, loaded as f64, most]);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use crate::train::work_tests::PlusWork;
    use super::*;
    use crate::integrate::NoObserver;
    use crate::model::Model;
    use crate::models::drive::{ProfileShape, SpeedProfile};
    use crate::models::{MeshDamping, StiffnessShape};
    use crate::solve::{propagate, Solver};
    use crate::train::record::*;
    use crate::train::Train;

    pub(crate) fn ball(z: u32, clearance: f64, k: f64) -> Rolling {
        Rolling {
            kind: RollingKind::Ball,
            elements: z,
            pitch_diameter: 0.05,
            element_diameter: 0.01,
            contact_angle_deg: 0.0,
            clearance,
            contact_stiffness: k,
            linearized_at: None,
            defect: None,
            rotating: RotatingRing::Inner,
        }
    }

    fn bearing(body: usize, c: f64, r: Option<Rolling>) -> Bearing {
        Bearing { body, kx: 0.0, ky: 0.0, cx: c, cy: c, rolling: r, coefficients: None }
    }

    /// One lateral rotor of mass `m` on one rolling bearing, under gravity.
    pub(crate) fn rotor_on(r: Rolling, m: f64, damping: f64, rpm: f64) -> TrainRecord {
        TrainRecord {
            bodies: vec![Body { name: "rotor".into(), kind: BodyKind::Rotor, j: 0.02, lateral: true, mass: m, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: None }],
            bearings: vec![bearing(0, damping, Some(r))],
            shafts: Vec::new(),
            meshes: Vec::new(),
            torques: Vec::new(),
            reference_body: 0,
            speed_rpm: rpm,
            g: 9.81,
            poincare_period: Some(0.01),
            planetaries: Vec::new(),
            unbalances: Vec::new(),
            couplings: Vec::new(),
            senses: crate::train::record::Senses::Common,
        }
    }

    /// A gear pair, each gear on a ball bearing with clearance, torques balancing.
    pub(crate) fn pair_on_balls(clearance: f64, rpm: f64) -> TrainRecord {
        let gear = |name: &str, j: f64, m: f64, rb: f64, z: u32| Body { name: name.into(), kind: BodyKind::Gear, j, lateral: true, mass: m, base_radius: rb, teeth: z, rho: 0.0, rho_phase: 0.0, spatial: None };
        TrainRecord {
            bodies: vec![gear("pinion", 2e-3, 1.5, 0.03, 20), gear("wheel", 1.6e-2, 4.0, 0.06, 40)],
            bearings: vec![bearing(0, 300.0, Some(ball(8, clearance, 8e9))), bearing(1, 300.0, Some(ball(9, clearance, 1.2e10)))],
            shafts: Vec::new(),
            meshes: vec![MeshSpec {
                gear_a: 0,
                gear_b: 1,
                km: 2e8,
                cm: 500.0,
                b: 0.0,
                pressure_angle_deg: 20.0,
                orientation_deg: 0.0,
                stiffness: StiffnessShape::Harmonic { amplitude: 0.2 },
                phi_k: 0.0,
                em: 0.0,
                er: 0.0,
                phi_m: 0.0,
                te_cos: Vec::new(),
                te_sin: Vec::new(),
                damping: MeshDamping::ContactOnly,
                helix: None,
            }],
            torques: vec![
                TorqueSpec { body: 0, mean: 60.0, amplitude: 0.0, order: 1.0, of: 0, phase: 0.0, series: None, law: Default::default() },
                TorqueSpec { body: 1, mean: -120.0, amplitude: 0.0, order: 1.0, of: 1, phase: 0.0, series: None, law: Default::default() },
            ],
            reference_body: 0,
            speed_rpm: rpm,
            g: 9.81,
            poincare_period: Some(1e-3),
            planetaries: Vec::new(),
            unbalances: Vec::new(),
            couplings: Vec::new(),
            senses: crate::train::record::Senses::Common,
        }
    }

    /// The root of an increasing `f` on `[lo, hi]` by bisection.
    fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn the_static_deflection_under_gravity_is_the_load_balance_of_the_elements() {
        // Z = 8 (an element straight below the centre, the angles symmetric about y): the
        // centre sinks by e with m g = sum over the loaded elements of K (e sin - c/2)^1.5 sin,
        // solved independently by bisection
        for (clearance, m) in [(0.0, 20.0), (2e-5, 20.0), (2e-5, 400.0), (5e-5, 100.0)] {
            let k = 5e9;
            let tr = Train::new(rotor_on(ball(8, clearance, k), m, 100.0, 600.0)).unwrap();
            let x = tr.static_equilibrium().unwrap();
            let e = tr.elements.rolling_bearings[0].clone();
            let load = |d: f64| -> (f64, usize) {
                let (mut f, mut n) = (0.0, 0);
                for j in 0..8 {
                    let s = -(2.0 * PI * j as f64 / 8.0).sin();
                    let dj = d * s - clearance / 2.0;
                    if dj > 0.0 {
                        f += k * dj.powf(1.5) * s;
                        n += 1;
                    }
                }
                (f, n)
            };
            let want = bisect(|d| load(d).0 - m * 9.81, clearance / 2.0, 1e-2);
            let got = -x[e.iy];
            let ((fx, fy), _, loaded) = e.static_force(x[e.ix], x[e.iy]);
            eprintln!(
                "c = {clearance:e}, m = {m}: sinks {got:e} m (bisection {want:e}, rel {:.1e}), x {:.1e}, loaded {loaded} ({}), force ({fx:.3e}, {fy:.6e}) N",
                (got - want).abs() / want,
                x[e.ix],
                load(want).1
            );
            // measured: <= 2.2e-16 relative
            assert!((got - want).abs() < 1e-12 * want, "{got:e} vs {want:e}");
            assert!(x[e.ix].abs() < 1e-12 * want);
            // (without clearance the elements at 0 and 180 degrees touch at zero deflection:
            // counted by the sign of a deflection of round-off size)
            if clearance > 0.0 {
                assert_eq!(loaded, load(want).1);
            }
            assert!((fy + m * 9.81).abs() < 1e-9 * m * 9.81, "{fy}");
        }
    }

    #[test]
    fn a_light_load_with_a_large_clearance_rests_on_one_element_and_its_modes_see_the_tangent() {
        // 5 kg in 100 um clearance: only the bottom element carries it; the tangent stiffness
        // is 1.5 K sqrt(delta) along y and zero along x (the linearization says so)
        let (k, m, c) = (5e9, 5.0, 1e-4);
        let tr = Train::new(rotor_on(ball(8, c, k), m, 100.0, 600.0)).unwrap();
        let x = tr.static_equilibrium();
        // x is free at the tangent: no static solve of the linear statics of the train (the error says which DOF)
        assert!(x.is_err(), "{x:?}");
        let lin = tr.linearization();
        let e = &tr.elements.rolling_bearings[0];
        let d = (m * 9.81 / k).powf(2.0 / 3.0);
        let n = lin.n;
        let (kxx, kyy) = (lin.stiffness[e.ix * n + e.ix], lin.stiffness[e.iy * n + e.iy]);
        eprintln!("one element: kxx {kxx:e}, kyy {kyy:e} (1.5 K sqrt(delta) = {:e})", 1.5 * k * d.sqrt());
        assert!(kxx.abs() < 1e-9 * kyy);
        assert!((kyy - 1.5 * k * d.sqrt()).abs() < 1e-9 * kyy);
    }

    /// Relative difference in the norm of `b` with each entry over its scale.
    fn rel(a: &[f64], b: &[f64], scale: &[f64]) -> f64 {
        let num: f64 = a.iter().zip(b).zip(scale).map(|((a, b), s)| ((a - b) / s).powi(2)).sum();
        let den: f64 = b.iter().zip(scale).map(|(b, s)| (b / s).powi(2)).sum();
        (num / den).sqrt()
    }

    #[test]
    fn the_product_and_the_full_jacobian_match_differences_in_every_contact_pattern() {
        let tr = Train::new(pair_on_balls(1e-5, 3000.0)).unwrap();
        let n = tr.dim();
        let x0 = tr.static_equilibrium().unwrap();
        let mut scale = vec![0.0; n];
        tr.state_scale(&mut scale);
        let (mut worst_fd, mut worst_col): (f64, f64) = (0.0, 0.0);
        for k in 0..6 {
            // around the static point, displaced by up to a few um (different elements loaded)
            let x: Vec<f64> = (0..n).map(|i| x0[i] + 1e-6 * (k as f64) * ((i * 7 + k * 3) as f64 * 0.61).sin() * if i < n / 2 { 1.0 } else { 300.0 }).collect();
            let t = 1.3e-4 * k as f64;
            let mode = tr.mode_at(t, &x);
            let v: Vec<f64> = (0..n).map(|i| scale[i] * ((i * 5 + k) as f64 * 0.37).cos()).collect();
            let mut jv = vec![0.0; n];
            assert!(tr.jvp(t, &x, mode, &v, &mut jv));
            // a step small enough that no loaded element crosses its contact
            let h = 1e-5;
            let (mut xp, mut xm, mut fp, mut fm) = (x.clone(), x.clone(), vec![0.0; n], vec![0.0; n]);
            for i in 0..n {
                xp[i] += h * v[i];
                xm[i] -= h * v[i];
            }
            tr.rhs(t, &xp, mode, &mut fp);
            tr.rhs(t, &xm, mode, &mut fm);
            let fd: Vec<f64> = (0..n).map(|i| (fp[i] - fm[i]) / (2.0 * h)).collect();
            let e = rel(&jv, &fd, &scale);
            worst_fd = worst_fd.max(e);
            let jac = tr.jacobian(t, &x, mode);
            for c in 0..n {
                let mut u = vec![0.0; n];
                u[c] = 1.0;
                let mut col = vec![0.0; n];
                assert!(tr.jvp(t, &x, mode, &u, &mut col));
                let size = col.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
                for r in 0..n {
                    worst_col = worst_col.max((jac[r * n + c] - col[r]).abs() / size);
                }
            }
            let loaded: u32 = (tr.mode_at(t, &x).signs >> 2).count_ones();
            eprintln!("k {k}: {loaded} loaded elements, product vs differences {e:.2e}");
        }
        eprintln!("rolling pair: product vs differences worst {worst_fd:.2e}, full Jacobian vs product worst {worst_col:.2e}");
        // measured: 1.4e-10 (round-off and O(h^2) of the difference) and 0
        assert!(worst_fd < 1e-7, "{worst_fd:e}");
        assert!(worst_col < 1e-13, "{worst_col:e}");
    }

    #[test]
    fn the_switching_gradient_is_the_difference_of_the_switching_functions() {
        let tr = Train::new(pair_on_balls(1e-5, 3000.0)).unwrap();
        let (n, ns) = (tr.dim(), tr.n_switch());
        assert_eq!(ns, 2 + 8 + 9);
        let mut x = tr.static_equilibrium().unwrap();
        x.iter_mut().enumerate().for_each(|(i, v)| *v += 1e-6 * (i as f64 * 0.7).sin());
        let t = 3.1e-4;
        let (mut gp, mut gm) = (vec![0.0; ns], vec![0.0; ns]);
        let mut worst: f64 = 0.0;
        for i in 2..ns {
            let mut grad = vec![0.0; n];
            let dt = tr.switching_gradient(t, &x, i, &mut grad);
            for c in 0..n {
                let h = 1e-7;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[c] += h;
                xm[c] -= h;
                tr.switching(t, &xp, &mut gp);
                tr.switching(t, &xm, &mut gm);
                worst = worst.max(((gp[i] - gm[i]) / (2.0 * h) - grad[c]).abs());
            }
            let h = 1e-7;
            tr.switching(t + h, &x, &mut gp);
            tr.switching(t - h, &x, &mut gm);
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            worst = worst.max((fd - dt).abs() / dt.abs().max(1e-3));
            // and the rate along the flow: gradient . x' + dt
            let (mut g, mut gdot, mut dx) = (vec![0.0; ns], vec![0.0; ns], vec![0.0; n]);
            tr.switching_rates(t, &x, &mut g, &mut gdot);
            tr.rhs_plain(t, &x, &mut dx);
            let along: f64 = grad.iter().zip(&dx).map(|(a, b)| a * b).sum::<f64>() + dt;
            worst = worst.max((along - gdot[i]).abs() / gdot[i].abs().max(1e-6));
        }
        eprintln!("switching gradient vs differences: worst {worst:.2e}");
        // measured: 2.6e-11
        assert!(worst < 1e-7, "{worst:e}");
    }

    #[test]
    fn a_run_up_turns_the_cage_with_the_nominal_rotation() {
        let plain = Train::new(pair_on_balls(1e-5, 3000.0)).unwrap();
        let p = SpeedProfile::new(ProfileShape::Linear, 100.0, 500.0, 0.2).unwrap();
        let run = Train::new(pair_on_balls(1e-5, 3000.0)).unwrap().with_runup(p).unwrap();
        let ns = plain.n_switch();
        let x = plain.static_equilibrium().unwrap();
        for t in [0.013, 0.1, 0.19] {
            let tau = p.angle_speed(t).0 / plain.w_ref;
            let (mut a, mut b) = (vec![0.0; ns], vec![0.0; ns]);
            run.switching(t, &x, &mut a);
            plain.switching(tau, &x, &mut b);
            assert_eq!(a, b, "t = {t}");
            // and the cage has turned by w_c tau, not w_c t
            let e = &plain.elements.rolling_bearings[0];
            let th = e.w_cage * tau;
            let want = x[e.ix] * th.cos() + x[e.iy] * th.sin() - e.gap;
            assert!((a[e.switch0] - want).abs() < 1e-15, "{} vs {want}", a[e.switch0]);
        }
    }

    /// A rotor on a rolling bearing with the work of the cage's turn integrated as an extra state.
    struct WithWork<'a>(&'a Train);

    impl WithWork<'_> {
        /// The explicit time derivative of the contact potential: sum F_j d(delta_j)/dt.
        fn power(&self, t: f64, x: &[f64], mode: Mode) -> f64 {
            let e = &self.0.elements.rolling_bearings[0];
            let (px, py) = (x[e.ix], x[e.iy]);
            let th = e.w_cage * t;
            let mut p = 0.0;
            for j in 0..e.angles.len() {
                let a = th + 2.0 * PI * j as f64 / e.angles.len() as f64;
                let d = e.side * (px * a.cos() + py * a.sin()) - e.gap;
                if mode.signs >> (e.switch0 + j) & 1 == 1 && d > 0.0 {
                    p += e.k * d.powf(e.n) * e.side * (py * a.cos() - px * a.sin()) * e.w_cage;
                }
            }
            p
        }

        /// Kinetic, gravity and contact energy (J).
        fn energy(&self, t: f64, x: &[f64]) -> f64 {
            let tr = self.0;
            let b = &tr.elements.bodies[0];
            let e = &tr.elements.rolling_bearings[0];
            let (ix, iy) = b.xy.unwrap();
            let n = tr.n;
            let mut en = 0.5 * b.mass * (x[n + ix].powi(2) + x[n + iy].powi(2)) + 0.5 / b.inv_j * (b.w + x[n + b.th]).powi(2) + b.weight * x[iy];
            let th = e.w_cage * t;
            for j in 0..e.angles.len() {
                let a = th + 2.0 * PI * j as f64 / e.angles.len() as f64;
                let d = e.side * (x[ix] * a.cos() + x[iy] * a.sin()) - e.gap;
                if d > 0.0 {
                    en += e.k * d.powf(e.n + 1.0) / (e.n + 1.0);
                }
            }
            en
        }
    }

    #[test]
    fn an_undamped_rotor_bouncing_in_its_clearance_keeps_its_energy_balance() {
        for (kind, ring) in [(RollingKind::Ball, RotatingRing::Inner), (RollingKind::Roller, RotatingRing::Inner), (RollingKind::Ball, RotatingRing::Outer)] {
            let mut r = ball(9, 4e-5, 5e9);
            r.rotating = ring;
            if kind == RollingKind::Roller {
                (r.kind, r.contact_stiffness) = (kind, 2e8);
            }
            let tr = Train::new(rotor_on(r, 3.0, 0.0, 3000.0)).unwrap();
            let w = WithWork(&tr);
            let m = PlusWork(&tr, |t: f64, x: &[f64], mode: Mode| [w.power(t, x, mode)], 1e-6);
            let n = tr.n;
            // from the centre, thrown sideways: free flight in the clearance, impacts, contact losses
            let mut x = vec![0.0; 2 * n + 1];
            let e = &tr.elements.rolling_bearings[0];
            x[n + e.ix] = 0.02;
            x[n + e.iy] = 0.01;
            let e0 = w.energy(0.0, &x[..2 * n]);
            let (steps, t1) = (400, 0.04);
            let (mut free, mut loaded) = (0, 0);
            let rtol: f64 = std::env::var("ROLLING_RTOL").ok().and_then(|v| v.parse().ok()).unwrap_or(1e-11);
            let solver = Solver::dop853(&m, rtol);
            for s in 1..=steps {
                let (ta, tb) = ((s - 1) as f64 * t1 / steps as f64, s as f64 * t1 / steps as f64);
                propagate(&m, ta, &mut x, tb, &solver, &mut NoObserver).unwrap();
                let mut obs = vec![0.0; tr.observables.len()];
                tr.observe(tb, &x[..2 * n], &mut obs);
                if obs[3] == 0.0 {
                    free += 1;
                } else {
                    loaded += 1;
                }
            }
            let e1 = w.energy(t1, &x[..2 * n]);
            let residual = (e1 - e0) - x[2 * n];
            let kinetic = 0.5 * 3.0 * (0.02f64.powi(2) + 0.01f64.powi(2));
            eprintln!("{kind:?} ({ring:?} ring turning): dE {:e} J, cage work {:e} J, residual {residual:e} ({:.1e} of the lateral kinetic energy), samples free {free}, loaded {loaded}", e1 - e0, x[2 * n], residual.abs() / kinetic);
            assert!(free > 10 && loaded > 10, "free {free}, loaded {loaded}");
            // measured at rtol 1e-11: 1.3e-9 (ball) and 1.6e-9 (roller) of the lateral kinetic energy; the
            // residual falls with the tolerance (ball: 1.2e-7, 6.5e-9, 1.3e-9, 1.2e-10 at rtol
            // 1e-9 ... 1e-12), the integration's error, not the model's
            assert!(residual.abs() < 5e-9 * kinetic, "{residual:e}");
        }
    }

    #[test]
    fn the_ball_passes_enter_the_common_period_or_the_period_must_be_given() {
        // d/D = 0.25: the pinion's 8 balls pass 3 times a pinion revolution, the wheel's 1.5
        // times; with 20 and 40 teeth every excitation repeats after 2 pinion revolutions
        let mut r = pair_on_balls(1e-5, 3000.0);
        r.poincare_period = None;
        for b in r.bearings.iter_mut() {
            let rb = b.rolling.as_mut().unwrap();
            (rb.elements, rb.pitch_diameter, rb.element_diameter) = (8, 0.04, 0.01);
        }
        let tr = Train::new(r.clone()).unwrap();
        let rev = tr.revolution_period();
        eprintln!("excitation period {} s = {} pinion revolutions", tr.excitation_period(), tr.excitation_period() / rev);
        assert!((tr.excitation_period() - 2.0 * rev).abs() < 1e-15 * rev);
        let e = &tr.elements.rolling_bearings;
        assert_eq!((e[0].pass_ratio, e[1].pass_ratio), (Ratio::new(3, 1), Ratio::new(3, 2)));
        // d/D = 0.2113: no small ratio, the period must be given, the error says so
        r.bearings[0].rolling.as_mut().unwrap().element_diameter = 0.04 * 0.2113;
        let err = Train::new(r.clone()).unwrap_err().to_string();
        eprintln!("{err}");
        assert!(err.contains("poincare_period") && err.contains("bearing[0]") && err.contains("Hz"), "{err}");
        r.poincare_period = Some(0.02);
        assert_eq!(Train::new(r).unwrap().excitation_period(), 0.02);
    }

    #[test]
    fn bad_rolling_keys_are_refused_naming_the_field_the_value_and_what_is_allowed() {
        let cases: Vec<(&str, Box<dyn Fn(&mut Bearing)>)> = vec![
            ("bearing[0].kx", Box::new(|b| b.kx = 1e8)),
            ("bearing[0].elements", Box::new(|b| b.rolling.as_mut().unwrap().elements = 2)),
            ("bearing[0].elements", Box::new(|b| b.rolling.as_mut().unwrap().elements = 61)),
            ("bearing[0].pitch_diameter", Box::new(|b| b.rolling.as_mut().unwrap().pitch_diameter = 0.0)),
            ("bearing[0].element_diameter", Box::new(|b| b.rolling.as_mut().unwrap().element_diameter = -1.0)),
            ("bearing[0].element_diameter", Box::new(|b| b.rolling.as_mut().unwrap().element_diameter = 0.06)),
            ("bearing[0].contact_angle_deg", Box::new(|b| b.rolling.as_mut().unwrap().contact_angle_deg = 90.0)),
            ("bearing[0].clearance", Box::new(|b| b.rolling.as_mut().unwrap().clearance = f64::NAN)),
            ("bearing[0].contact_stiffness", Box::new(|b| b.rolling.as_mut().unwrap().contact_stiffness = 0.0)),
        ];
        for (field, change) in cases {
            let mut r = pair_on_balls(1e-5, 3000.0);
            change(&mut r.bearings[0]);
            match Train::new(r) {
                Err(GearError::InvalidParameter { field: f, value, allowed }) => {
                    eprintln!("{f} = {value}: {allowed}");
                    assert_eq!(f, field);
                    assert!(allowed.starts_with("allowed"), "{allowed}");
                }
                other => panic!("{field}: {other:?}"),
            }
        }
        // 31 meshes' worth of switching functions: no room for two bearings of 8
        let mut r = pair_on_balls(1e-5, 3000.0);
        for b in r.bearings.iter_mut() {
            b.rolling.as_mut().unwrap().elements = 32;
        }
        let err = Train::new(r).unwrap_err().to_string();
        assert!(err.contains("bearing") && err.contains("64 rolling elements") && err.contains("at most 62"), "{err}");
    }

    #[test]
    fn the_fundamental_matrix_across_contact_changes_is_the_flow_maps_derivative() {
        // a damped rotor thrown in its clearance (impacts and contact losses of single
        // elements, the cage turning): the variational equations' fundamental matrix (with
        // the saltation at each located event) against central differences of the flow map
        let tr = Train::new(rotor_on(ball(9, 4e-5, 5e9), 3.0, 20.0, 3000.0)).unwrap();
        let n = tr.dim();
        let e = &tr.elements.rolling_bearings[0];
        let mut x0 = vec![0.0; n];
        (x0[e.ix], x0[e.iy], x0[tr.n + e.ix], x0[tr.n + e.iy]) = (1e-5, -1e-5, 0.02, 0.01);
        let duration = 4e-3;
        let map = crate::analysis::periodic::flow_map(&tr, 0.0, &x0, duration, &[], &Solver::dop853(&tr, 1e-12)).unwrap();
        let mut scale = vec![1.0; n];
        tr.state_scale(&mut scale);
        let fine = Solver::dop853(&tr, 1e-13);
        let (mut worst, mut largest) = (0.0f64, 0.0f64);
        for j in 0..n {
            let (mut xp, mut xm) = (x0.clone(), x0.clone());
            xp[j] += 1e-6 * scale[j];
            xm[j] -= 1e-6 * scale[j];
            let h = xp[j] - xm[j];
            propagate(&tr, 0.0, &mut xp, duration, &fine, &mut NoObserver).unwrap();
            propagate(&tr, 0.0, &mut xm, duration, &fine, &mut NoObserver).unwrap();
            let (mut e2, mut c2) = (0.0, 0.0);
            for i in 0..n {
                let fd = (xp[i] - xm[i]) / h * scale[j] / scale[i];
                let mine = map.phi[i * n + j] * scale[j] / scale[i];
                e2 += (fd - mine) * (fd - mine);
                c2 += fd * fd;
            }
            worst = worst.max(e2.sqrt());
            largest = largest.max(c2.sqrt());
        }
        let err = worst / largest;
        eprintln!("rotor in its clearance: Phi vs flow-map differences {err:e}, {} events", map.events.len());
        assert!(map.events.len() >= 4, "{:?}", map.events);
        // measured: 2.5e-8 over 7 events (the differences' noise: 1e-13 / 1e-6)
        assert!(err < 2e-7, "{err:e}");
    }

    #[test]
    fn with_the_outer_ring_turning_the_cage_and_the_passes_follow_the_epicyclic_kinematics() {
        // d/D = 0.2, alpha = 0, the outer ring at 50 Hz, the inner fixed: f_c = 0.6 f_o, the balls pass
        // the outer race at Z (f_o - f_c) = 0.4 Z f_o and the inner at Z f_c = 0.6 Z f_o; the spin is as
        // with the inner ring turning (the rings' relative speed)
        let mut r = ball(9, 0.0, 1e9);
        r.rotating = RotatingRing::Outer;
        let f = FaultFrequencies::of(&r, 2.0 * PI * 50.0);
        let want = [30.0, 180.0, 270.0, 120.0];
        for (g, w) in [f.ftf, f.bpfo, f.bpfi, f.bsf].iter().zip(want) {
            assert!((g - w).abs() < 1e-12 * w, "{f:?}");
        }
        // the elements turn with the cage: the switching function of element 0 at t
        let tr = Train::new(rotor_on(r, 3.0, 10.0, 3000.0)).unwrap();
        let e = &tr.elements.rolling_bearings[0];
        assert!((e.w_cage - 0.6 * 2.0 * PI * 50.0).abs() < 1e-12 * e.w_cage, "{}", e.w_cage);
        let (t, n) = (1.7e-3, tr.dim());
        let mut x = vec![0.0; n];
        (x[e.ix], x[e.iy]) = (3e-6, -4e-6);
        let mut g = vec![0.0; tr.n_switch()];
        tr.switching(t, &x, &mut g);
        let th = 0.6 * 2.0 * PI * 50.0 * t;
        // the body is the outer ring: its centre moving by (x, y) opens the gap at theta and closes it opposite
        assert!((g[e.switch0] + (3e-6 * th.cos() - 4e-6 * th.sin())).abs() < 1e-18, "{}", g[e.switch0]);
        // a hub on a fixed axle sinks under its weight onto the balls at the top (theta = 90 deg)
        let hub = Train::new(rotor_on({
            let mut r = ball(8, 1e-5, 5e9);
            r.rotating = RotatingRing::Outer;
            r
        }, 30.0, 10.0, 600.0))
        .unwrap();
        let xs = hub.static_equilibrium().unwrap();
        let eh = &hub.elements.rolling_bearings[0];
        let mut gs = vec![0.0; hub.n_switch()];
        hub.switching(0.0, &xs, &mut gs);
        let loaded: Vec<usize> = (0..8).filter(|&j| gs[eh.switch0 + j] > 0.0).collect();
        assert!(xs[eh.iy] < 0.0 && loaded.contains(&2), "y {}, loaded elements {loaded:?} (element 2 at 90 deg)", xs[eh.iy]);
        let ((_, fy), _, _) = eh.static_force(xs[eh.ix], xs[eh.iy]);
        // the load on the fixed ring (the axle) is the weight, downwards
        assert!((fy + 30.0 * 9.81).abs() < 1e-9 * 30.0 * 9.81, "{fy}");
        // Z f_c = 5.4 per revolution of the body: 27/5, a small ratio, the period 5 revolutions
        assert_eq!(e.pass_ratio, Ratio::new(27, 5));
    }

    #[test]
    fn fault_frequencies_follow_the_kinematics() {
        // d/D = 0.2, alpha = 0: FTF = 0.4 f_i, BPFO = 0.4 Z f_i, BPFI = 0.6 Z f_i, BSF = 2.5 (1 - 0.04) f_i
        let f = FaultFrequencies::of(&ball(9, 0.0, 1e9), 2.0 * PI * 50.0);
        let want = [20.0, 180.0, 270.0, 120.0];
        for (g, w) in [f.ftf, f.bpfo, f.bpfi, f.bsf].iter().zip(want) {
            assert!((g - w).abs() < 1e-12 * w, "{f:?}");
        }
    }
}
