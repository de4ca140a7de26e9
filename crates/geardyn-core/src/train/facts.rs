//! The facts of an assembled train (names with units, frequencies, periods):
//! the Poincare period is the common period of all excitations when they are
//! commensurate (exact ratios of the reference speed), else the record's own.

use super::assembly::Train;
use super::checks::invalid;
use super::ratio::{as_small_ratio, common_period_factor, Ratio};
use crate::error::Result;
use crate::facts::{distinct_periods, ModelFacts, Quantity};

/// The longest common period of the excitations taken as the Poincare period,
/// in revolutions of the reference body: a longer one (tooth counts without
/// common factors, an eccentric or torque-excited slow body) must be given as
/// `poincare_period` (a steady state samples 100 such periods by default).
pub const MAX_COMMON_REVOLUTIONS: f64 = 1000.0;

/// `x` with 6 significant digits, without trailing zeros (messages).
fn short(x: f64) -> String {
    let s = format!("{:.*}", (5 - x.abs().log10().floor() as i32).clamp(0, 17) as usize, x);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The unit of a state named `BODY.q` (`BODY.dq` its rate): the translations
/// `x`, `y`, a spatial body's axial `z` and a planet's `radial`, `tangential` in m, the
/// rotation `th` and the tilts `rx`, `ry` (a beam node's, a spatial body's; a spatial stage's
/// planet's `tilt_r`, `tilt_t`) in rad; a reduced beam shaft's modal coordinates
/// `SHAFT.modeK` in m (`elements/beam/reduction.rs`).
fn state_unit(name: &str) -> &'static str {
    match name.rsplit_once('.').map(|(_, q)| q) {
        Some(q) if q.strip_prefix("mode").is_some_and(|k| k.parse::<usize>().is_ok()) => "m",
        Some(q) if q.strip_prefix("dmode").is_some_and(|k| k.parse::<usize>().is_ok()) => "m/s",
        Some("x" | "y" | "z" | "radial" | "tangential") => "m",
        Some("th" | "rx" | "ry" | "tilt_r" | "tilt_t") => "rad",
        Some("dx" | "dy" | "dz" | "dradial" | "dtangential") => "m/s",
        Some("dth" | "drx" | "dry" | "dtilt_r" | "dtilt_t") => "rad/s",
        _ => panic!("a train state is named BODY.q with q one of x, y, z, radial, tangential, th, rx, ry, tilt_r, tilt_t, modeK (or its rate): {name}"),
    }
}

impl Train {
    /// The excitation frequencies as exact ratios of the reference speed:
    /// every mesh, every eccentric body and unbalance, every fluctuating torque (None for a
    /// torque whose order is not a ratio of small integers).
    fn excitation_ratios(&self) -> Vec<Option<Ratio>> {
        let e = &self.elements;
        let mut out: Vec<Option<Ratio>> = self.mesh_laws().map(|m| Some(m.freq_ratio)).collect();
        // a table spanning several mesh periods (a revolution) repeats at w_m / periods
        out.extend(self.mesh_laws().filter(|m| m.stiffness.pattern_periods() > 1).map(|m| m.freq_ratio.scaled(1, m.stiffness.pattern_periods() as u128)));
        out.extend(e.bodies.iter().filter(|b| b.rho != 0.0).map(|b| Some(b.ratio)));
        out.extend(e.unbalances.iter().map(|u| Some(u.ratio)));
        out.extend(e.rolling_bearings.iter().map(|b| b.pass_ratio));
        out.extend(e.rolling_bearings.iter().flat_map(|b| b.defect_ratios.iter().copied()));
        for (t, spec) in e.torques.iter().zip(&self.record.torques) {
            if t.fluctuates() {
                let of = e.bodies[spec.of].ratio;
                out.push(as_small_ratio(spec.order).and_then(|o| of.scaled(o.num, o.den)));
            }
        }
        out.retain(|r| r.map_or(true, |r| r.num > 0));
        out
    }

    /// Common period of all excitations (s), or the record's `poincare_period`;
    /// an error naming `poincare_period` if there is none, or if it is longer than
    /// [`MAX_COMMON_REVOLUTIONS`] revolutions of the reference body.
    pub(super) fn common_excitation_period(&self) -> Result<f64> {
        if let Some(p) = self.record.poincare_period {
            return Ok(p);
        }
        let ratios = self.excitation_ratios();
        if ratios.is_empty() {
            return Ok(self.revolution_period());
        }
        let reference = &self.record.rotor_name(self.record.reference_body);
        let give = format!(
            "allowed a period (s) given with the top-level key poincare_period (e.g. one revolution of '{reference}', {} s)",
            short(self.revolution_period())
        );
        let exact: Option<Vec<Ratio>> = ratios.into_iter().collect();
        match exact.as_deref().and_then(common_period_factor) {
            Some(l) if (l.num as f64) <= MAX_COMMON_REVOLUTIONS * l.den as f64 => {
                Ok(self.revolution_period() * l.num as f64 / l.den as f64)
            }
            Some(l) => Err(invalid(
                "",
                "poincare_period",
                "missing",
                &format!(
                    "{give}: the common period of the excitations of this train is {} revolutions of '{reference}' ({} s), over the {MAX_COMMON_REVOLUTIONS} revolutions a Poincare section can sample in reasonable time",
                    short(l.num as f64 / l.den as f64),
                    short(self.revolution_period() * l.num as f64 / l.den as f64)
                ),
            )),
            None => Err(invalid(
                "",
                "poincare_period",
                "missing",
                &format!("{give}: the excitations of this train have no common period (a torque order that is not a ratio of integers up to 1000)"),
            )),
        }
    }

    /// The facts of this train.
    pub fn facts(&self) -> ModelFacts {
        use crate::model::Model;
        let names = self.state_names();
        let states = names.iter().map(|n| Quantity { name: n.clone(), unit: state_unit(n) }).collect();
        let k = self.mesh_count();
        let observables = self.observables.iter().map(|(name, unit)| Quantity { name: name.clone(), unit }).collect();
        let f_r = self.w_ref / (2.0 * std::f64::consts::PI);
        let tm = self.mesh_period();
        let e = &self.elements;
        let mut periods: Vec<f64> = self.mesh_laws().map(|m| m.stiffness.tm).collect();
        periods.extend(self.mesh_laws().filter(|m| m.stiffness.pattern_periods() > 1).map(|m| m.stiffness.pattern_period()));
        periods.extend(e.bodies.iter().filter(|b| b.rho != 0.0).map(|b| 2.0 * std::f64::consts::PI / b.w));
        periods.extend(e.unbalances.iter().map(|u| 2.0 * std::f64::consts::PI / u.w));
        periods.extend(e.torques.iter().filter(|t| t.fluctuates()).map(|t| 2.0 * std::f64::consts::PI / t.h.w));
        periods.extend(e.rolling_bearings.iter().flat_map(|b| b.periods.iter().copied()));
        let max_fm = self.mesh_laws().map(|m| m.stiffness.wm).fold(0.0, f64::max) / self.w_ref;

        let first_lateral = self.dof_names.iter().find(|n| n.ends_with(".y"));
        ModelFacts {
            display_name: "gear train",
            states,
            observables,
            time_unit: "s",
            rotation_frequency: Some(f_r),
            driven_frequency: None,
            mesh_frequency: 1.0 / tm,
            mesh_period: tm,
            default_coordinate: match (first_lateral, k) {
                (Some(n), _) => n.clone(),
                // the reference's rotation, or where a prescribed speed holds it the first free DOF
                (None, 0) => match &self.kinematic {
                    Some(k) => self.dof_names.iter().enumerate().find(|&(i, _)| i != k.th).map_or(&self.dof_names[self.ref_th], |(_, n)| n).clone(),
                    None => self.dof_names[self.ref_th].clone(),
                },
                (None, _) => "delta[0]".to_string(),
            },
            drive_angle: Some(self.dof_names[self.ref_th].clone()),
            poincare_period: self.excitation_period(),
            excitation_periods: distinct_periods(&periods),
            revolution_period: self.revolution_period(),
            revolution_word: "revolutions",
            max_spectrum_order: (3.0 * max_fm).max(3.0),
        }
    }
}

impl crate::models::GearModel for Train {
    fn facts(&self) -> ModelFacts {
        Train::facts(self)
    }
    fn initial_state(&self) -> Result<Vec<f64>> {
        self.static_equilibrium()
    }
    fn mesh_period(&self) -> f64 {
        Train::mesh_period(self)
    }
    fn excitation_period(&self) -> f64 {
        Train::excitation_period(self)
    }
    fn revolution_period(&self) -> f64 {
        Train::revolution_period(self)
    }
    fn operating_point(&self) -> Option<Result<crate::models::OperatingPoint>> {
        Some(Train::operating_point(self))
    }
    fn meshes(&self) -> usize {
        self.mesh_count()
    }
    fn contact_counter(&self) -> crate::models::mesh::ContactCounter {
        crate::models::mesh::ContactCounter::with_bearings(self.mesh_count(), &self.rolling_switches())
    }
}

#[cfg(test)]
mod tests {
    use super::state_unit;
    use super::Train;
    use crate::model::Model;
    use crate::models::Gear8Params;
    use crate::train::tests::seed_record;

    #[test]
    fn the_names_of_two_trains_are_their_own() {
        // two trains built in turn, the second's bodies renamed: each train's facts and
        // observables name its own bodies, and every name is owned by the facts that hold
        // it (two builds of the same train share no storage: nothing is interned, nothing
        // outlives the facts)
        let p = Gear8Params::zhou2015();
        let a = Train::new(seed_record(&p)).unwrap();
        let fa = a.facts();
        let mut r = seed_record(&p);
        for b in &mut r.bodies {
            b.name = format!("other_{}", b.name);
        }
        let b = Train::new(r).unwrap();
        let fb = b.facts();
        let again = Train::new(seed_record(&p)).unwrap().facts();
        drop(b);
        assert_eq!(fa.states.len(), fb.states.len());
        for ((qa, qb), q2) in fa.states.iter().zip(&fb.states).zip(&again.states) {
            assert_eq!(format!("other_{}", qa.name), qb.name);
            assert_eq!(qa.name, q2.name);
            assert_ne!(qa.name.as_ptr(), q2.name.as_ptr(), "{}: one storage for two trains' names", qa.name);
        }
        assert_eq!((fa.default_coordinate.as_str(), fb.default_coordinate.as_str()), ("gear1.y", "other_gear1.y"));
        assert_eq!((fa.drive_angle.as_deref(), fb.drive_angle.as_deref()), (Some("gear1.th"), Some("other_gear1.th"))); // the reference body gear1
        assert_eq!(a.observable_names(), fa.observables.iter().map(|q| q.name.clone()).collect::<Vec<_>>());
        assert!(!a.observable_names().is_empty());
    }

    #[test]
    fn every_state_has_the_unit_of_its_coordinate() {
        for (name, unit) in [
            ("gear1.x", "m"),
            ("gear1.dy", "m/s"),
            ("stage_planet2.radial", "m"),
            ("stage_planet2.tangential", "m"),
            ("stage_planet0.dradial", "m/s"),
            ("stage_planet0.dtangential", "m/s"),
            ("stage_sun.th", "rad"),
            ("stage_carrier.dth", "rad/s"),
            ("s1.node2.rx", "rad"),
            ("s1.node2.dry", "rad/s"),
        ] {
            assert_eq!(state_unit(name), unit, "{name}");
        }
    }
}
