//! What the layers above the integrators need to know about a model to label,
//! sample and check its results, given by the model itself: names and units of
//! its states and observables, its time unit, its reference frequencies and
//! periods, and the defaults of its figures.
//!
//! Each model builds its [`ModelFacts`] in its own file (`facts()` at the end of
//! `models/gear8.rs`, `models/torsional2.rs`, `models/sdof.rs`, `models/rattle.rs`;
//! the trait [`crate::models::GearModel`]), so that the
//! analyses, sweeps, figures and the Python side never branch on a model's
//! name. Frequencies are in cycles per time unit (Hz for models in seconds).

/// The unit of a dimensionless quantity (and of a dimensionless time).
pub const DIMENSIONLESS: &str = "1";

/// A named quantity and its SI unit ([`DIMENSIONLESS`] if it has none). The
/// name is owned (a gear train names its quantities after its record's bodies
/// and elements): the facts live as long as whoever holds them, no longer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Quantity {
    pub name: String,
    pub unit: &'static str,
}

/// Per-model facts (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelFacts {
    /// Short human-readable name of the model (figure titles, reports).
    pub display_name: &'static str,
    /// The state components in order, with units.
    pub states: Vec<Quantity>,
    /// The observables of `Model::observe` in order, with units.
    pub observables: Vec<Quantity>,
    /// Unit of the time: "s", or [`DIMENSIONLESS`].
    pub time_unit: &'static str,
    /// Rotational frequency f_r of the driving gear (None: the model has no rotation).
    pub rotation_frequency: Option<f64>,
    /// Rotational frequency f_r2 of the driven gear where it differs from f_r (z1 != z2).
    pub driven_frequency: Option<f64>,
    /// Mesh frequency f_m.
    pub mesh_frequency: f64,
    /// Mesh period T_m (time unit).
    pub mesh_period: f64,
    /// The coordinate the figures show by default (the response the paper plots).
    pub default_coordinate: String,
    /// The driving gear's angle, whose mean rate is checked against the nominal
    /// speed (rigid-body drift); None for a model without one.
    pub drive_angle: Option<String>,
    /// Period of the stroboscopic Poincare section: the common period of all excitations.
    pub poincare_period: f64,
    /// The period of each excitation (mesh stiffness and transmission error,
    /// drive torque, load torque), each listed once.
    pub excitation_periods: Vec<f64>,
    /// The period one "revolution" stands for (of the driving gear; the
    /// excitation period for a model without rotation).
    pub revolution_period: f64,
    /// What a revolution is called in texts, plural ("revolutions", "periods").
    pub revolution_word: &'static str,
    /// Default highest order (of the rotation frequency, else of the mesh
    /// frequency) kept in sweep spectra.
    pub max_spectrum_order: f64,
}

impl ModelFacts {
    /// The reference frequency of spectra orders: f_r, or f_m for a model without rotation.
    pub fn reference_frequency(&self) -> f64 {
        self.rotation_frequency.unwrap_or(self.mesh_frequency)
    }
}

/// Quantities named by `names`, their units given by `unit_of`.
pub fn quantities(names: &[&str], unit_of: impl Fn(&str) -> &'static str) -> Vec<Quantity> {
    names.iter().map(|&name| Quantity { name: name.to_string(), unit: unit_of(name) }).collect()
}

/// The periods of `periods` with repeats (equal to 1e-12 relative) left out, in order.
pub fn distinct_periods(periods: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(periods.len());
    for &p in periods {
        if !out.iter().any(|&q| (p - q).abs() <= 1e-12 * q.abs()) {
            out.push(p);
        }
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::models::{AnyModel, Gear8, Gear8Params, Sdof, SdofParams, Torsional2};
    use crate::Model;

    fn seed() -> Gear8Params {
        Gear8Params::zhou2015()
    }

    #[test]
    fn every_state_and_observable_has_a_unit_and_the_names_match_the_model() {
        let p = seed();
        let models = [
            AnyModel::Gear8(Gear8::new(p.clone()).unwrap()),
            AnyModel::Torsional2(Torsional2::from_gear8(&p).unwrap()),
            AnyModel::Sdof(Sdof::new(SdofParams::kahraman_singh1991()).unwrap()),
        ];
        for m in &models {
            check_facts(m);
        }
    }

    /// The facts of `m` agree with the model: names, units, periods (each
    /// model's own tests call it on itself).
    pub(crate) fn check_facts(m: &AnyModel) {
        {
            let f = m.facts();
            let names: Vec<String> = f.states.iter().map(|q| q.name.to_string()).collect();
            assert_eq!(names, m.state_names());
            let obs: Vec<String> = f.observables.iter().map(|q| q.name.clone()).collect();
            assert_eq!(obs, m.observable_names());
            assert!(f.states.iter().chain(&f.observables).all(|q| !q.unit.is_empty()));
            assert!(names.iter().chain(&obs).any(|n| *n == f.default_coordinate));
            if let Some(a) = &f.drive_angle {
                assert!(names.iter().any(|n| n == a));
            }
            // the Poincare period is a whole number of every excitation period
            for &t in &f.excitation_periods {
                let n = f.poincare_period / t;
                assert!((n - n.round()).abs() < 1e-9 && n.round() >= 1.0, "{n}");
            }
            assert_eq!(f.mesh_period, m.mesh_period());
            assert_eq!(f.poincare_period, m.excitation_period());
            assert_eq!(f.revolution_period, m.revolution_period());
        }
    }

    #[test]
    fn gear_frequencies_follow_from_the_speed_and_the_tooth_counts() {
        // 800 r/min, z1 = z2 = 20 (the seed): f_r = 13.33 Hz, f_m = 266.7 Hz, one f_r
        let f = Gear8::new(seed()).unwrap().facts();
        assert_eq!(f.rotation_frequency, Some(800.0 / 60.0));
        assert!((f.mesh_frequency - 20.0 * 800.0 / 60.0).abs() < 1e-12);
        assert!((f.mesh_frequency * f.mesh_period - 1.0).abs() < 1e-14);
        assert_eq!(f.driven_frequency, None);
        assert_eq!((f.time_unit, f.revolution_word, f.default_coordinate.as_str(), f.drive_angle.as_deref()), ("s", "revolutions", "y1", Some("th1")));
        assert_eq!(f.excitation_periods.len(), 2); // mesh, and one rotation for both gears
        assert_eq!(f.max_spectrum_order, 60.0);
        // unequal pair 20/30: the driven gear turns at 2/3 f_r; its load torque repeats every 1.5 T1
        let mut p = seed();
        p.z2 = 30;
        for m in [AnyModel::Gear8(Gear8::new(p.clone()).unwrap()), AnyModel::Torsional2(Torsional2::from_gear8(&p).unwrap())] {
            let f = m.facts();
            let fr = 800.0 / 60.0;
            assert!((f.driven_frequency.unwrap() - fr * 2.0 / 3.0).abs() < 1e-12);
            assert_eq!(f.excitation_periods.len(), 3);
            assert!((f.excitation_periods[2] - 1.5 / fr).abs() < 1e-15);
            assert!((f.poincare_period - 3.0 / fr).abs() < 1e-14); // lcm of T1 and 1.5 T1
        }
    }

    #[test]
    fn the_sdof_model_is_dimensionless_without_rotation() {
        let s = Sdof::new(SdofParams::kahraman_singh1991()).unwrap();
        let f = s.facts();
        assert_eq!((f.time_unit, f.rotation_frequency, f.driven_frequency, f.drive_angle.as_deref()), (DIMENSIONLESS, None, None, None));
        assert!(f.states.iter().chain(&f.observables).all(|q| q.unit == DIMENSIONLESS));
        // Omega = 0.5: f_m = Omega / 2 pi cycles per unit time, the reference of its spectra
        assert!((f.mesh_frequency - 0.5 / (2.0 * std::f64::consts::PI)).abs() < 1e-16);
        assert_eq!(f.reference_frequency(), f.mesh_frequency);
        assert_eq!(f.revolution_word, "periods");
    }

    #[test]
    fn repeated_periods_are_listed_once() {
        assert_eq!(distinct_periods(&[1.0, 2.0, 1.0 + 1e-15, 2.0]), vec![1.0, 2.0]);
        assert_eq!(distinct_periods(&[]), Vec::<f64>::new());
    }
}
