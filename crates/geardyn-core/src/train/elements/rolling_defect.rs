//! A localised defect of a rolling-element bearing (record key
//! `[bearing.defect]`, docs/model.md, "Bearing defects"): a spall of length
//! `w` (the `width`, in the rolling direction) and depth `H` on the outer race,
//! the inner race or one rolling element. A rolling element over the defect
//! drops into it, which takes the relief `h_j(tau)` off its deflection:
//!
//! ```text
//! delta_j = x cos(theta_j) + y sin(theta_j) - c / 2 - h_j(tau),
//! h_j = h0 cos(pi u / (2 u0))   for |u| < u0,   0 otherwise,
//! ```
//!
//! `u` the angle of the element's contact from the defect's centre, `u0 = w /
//! (2 r)` the defect's half extent seen from the centre of the race (or of the
//! element) of radius `r` (the outer race's `(D + d cos alpha) / 2`, the inner
//! race's `(D - d cos alpha) / 2`, the element's `d / 2`), and the lobe's height
//! `h0 = min(H, d/2 - sqrt((d/2)^2 - (w/2)^2))` (`H` where `w >= d`): an
//! element of diameter `d` cannot reach the bottom of a short defect. The lobe
//! (a half-cosine in the angle) keeps the deflection continuous, so the contact
//! force has no jump in time; its kinks at the defect's edges are excitation
//! breaks (the steps end on them).
//!
//! The angle `u` grows linearly with the excitation time `tau`:
//! - outer race (fixed, centre at `phi_d`): `u_j = 2 pi j / Z + w_c tau - phi_d`
//!   (the elements pass at `BPFO = Z f_c`);
//! - inner race (turning with the body, at `phi_d` at time 0):
//!   `u_j = 2 pi j / Z + (w_c - w_i) tau - phi_d` (at `BPFI = Z (f_i - f_c)`);
//! - rolling element `k` (its defect at `phi_d` from the direction facing the
//!   outer race at time 0, spinning at `w_s = 2 pi BSF`): `psi = phi_d + w_s tau`
//!   strikes the outer race at `psi = 0` and the inner race at `psi = pi`
//!   (mod `2 pi`): twice a spin, `2 BSF`.
//!
//! `w_i` is the body's nominal speed, as for the cage (`rolling.rs`).

use crate::train::record::{DefectRace, Rolling, RollingDefect};
use std::f64::consts::PI;

/// A bearing's defect in the terms its element reads at each evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct DefectEl {
    pub race: DefectRace,
    /// The relief's largest value `h0` (m) and the defect's half extent `u0` (rad).
    pub h0: f64,
    pub half: f64,
    /// The angle `u` of element 0 at `tau = 0`, its rate (rad/s of excitation
    /// time) and the step from one element to the next (`2 pi / Z`; a ball defect: 0).
    pub phase0: f64,
    pub rate: f64,
    pub step: f64,
    /// The defective element (a ball defect; `usize::MAX` on a race).
    pub element: usize,
}

/// `x` wrapped into `[-pi, pi]`.
#[inline(always)]
fn wrap(x: f64) -> f64 {
    x - 2.0 * PI * (x / (2.0 * PI)).round()
}

impl DefectEl {
    /// The defect `d` of bearing `r` whose body turns at the nominal `w` (rad/s), the cage at `w_cage`.
    pub fn new(d: &RollingDefect, r: &Rolling, w: f64, w_cage: f64) -> Self {
        let (w_i, w_o) = r.ring_speeds(w);
        let (dia, pitch) = (r.element_diameter, r.pitch_diameter);
        let ca = r.contact_angle_deg.to_radians().cos();
        let g = dia / pitch * ca;
        let radius = match d.race {
            DefectRace::Outer => 0.5 * (pitch + dia * ca),
            DefectRace::Inner => 0.5 * (pitch - dia * ca),
            DefectRace::Ball => 0.5 * dia,
        };
        let re = 0.5 * dia;
        let hw = 0.5 * d.width;
        let drop = if hw < re { re - (re * re - hw * hw).sqrt() } else { f64::INFINITY };
        let phi = d.angle_deg.to_radians();
        let z = r.elements as f64;
        let (phase0, rate, step, element) = match d.race {
            DefectRace::Outer => (-phi, w_cage - w_o, 2.0 * PI / z, usize::MAX),
            DefectRace::Inner => (-phi, w_cage - w_i, 2.0 * PI / z, usize::MAX),
            DefectRace::Ball => (phi, pitch / (2.0 * dia) * (w_i - w_o) * (1.0 - g * g), 0.0, d.element as usize),
        };
        DefectEl { race: d.race, h0: d.depth.min(drop), half: hw / radius, phase0, rate, step, element }
    }

    /// The relief of element `j` at the excitation time `t` and its rate (m, m/s).
    #[inline(always)]
    pub fn relief(&self, j: usize, t: f64) -> (f64, f64) {
        match self.race {
            DefectRace::Ball => {
                if j != self.element {
                    return (0.0, 0.0);
                }
                let psi = self.phase0 + self.rate * t;
                let (a, da) = self.lobe(wrap(psi));
                let (b, db) = self.lobe(wrap(psi - PI));
                (a + b, da + db)
            }
            _ => self.lobe(wrap(self.phase0 + self.step * j as f64 + self.rate * t)),
        }
    }

    /// The half-cosine lobe at the angle `u` from the defect's centre, and its rate.
    #[inline(always)]
    fn lobe(&self, u: f64) -> (f64, f64) {
        if u.abs() >= self.half {
            return (0.0, 0.0);
        }
        let k = 0.5 * PI / self.half;
        let (s, c) = (k * u).sin_cos();
        (self.h0 * c, -self.h0 * k * s * self.rate)
    }

    /// The first excitation time after `t` where an element enters or leaves the defect.
    pub fn next_break(&self, t: f64) -> f64 {
        if self.rate == 0.0 {
            return f64::INFINITY;
        }
        // the angle of every element repeats with `step` (a race: the elements are `step` apart) or
        // 2 pi (a ball); the edges are at -u0, u0 (and pi -+ u0 for a ball's strike on the inner race)
        let u0 = self.half;
        let (period, edges, n) = match self.race {
            DefectRace::Ball => (2.0 * PI, [-u0, u0, PI - u0, PI + u0], 4),
            _ => (self.step, [-u0, u0, 0.0, 0.0], 2),
        };
        let span = period / self.rate.abs();
        let tol = 1e-12 * span + 4.0 * f64::EPSILON * t.abs();
        let mut best = f64::INFINITY;
        for &edge in &edges[..n] {
            // rate tau + phase0 - edge = k period: the k of the first tau after t
            let c = self.phase0 - edge;
            let x = (self.rate * t + c) / period;
            let k = if self.rate > 0.0 { x.floor() + 1.0 } else { x.ceil() - 1.0 };
            let mut tau = (k * period - c) / self.rate;
            while tau <= t + tol {
                tau += span;
            }
            best = best.min(tau);
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::record::RollingKind;

    fn bearing(race: DefectRace, width: f64) -> (Rolling, RollingDefect) {
        let d = RollingDefect { race, angle_deg: 30.0, width, depth: 3e-5, element: 2 };
        let r = Rolling {
            kind: RollingKind::Ball,
            elements: 9,
            pitch_diameter: 0.05,
            element_diameter: 0.01,
            contact_angle_deg: 0.0,
            clearance: 1e-5,
            contact_stiffness: 8e9,
            linearized_at: None,
            defect: Some(d),
            rotating: crate::train::record::RotatingRing::Inner,
        };
        (r, d)
    }

    /// Every element's relief on a fine grid of times, by the angles written out.
    #[test]
    fn the_relief_follows_each_elements_angle_from_the_defect() {
        let (w_i, w_c) = (300.0, 120.0);
        for race in [DefectRace::Outer, DefectRace::Inner, DefectRace::Ball] {
            let (r, d) = bearing(race, 1e-3);
            let el = DefectEl::new(&d, &r, w_i, w_c);
            let phi = 30f64.to_radians();
            let radius = match race {
                DefectRace::Outer => 0.03,
                DefectRace::Inner => 0.02,
                DefectRace::Ball => 0.005,
            };
            let u0 = 0.5e-3 / radius;
            // a 1 mm spall: a 10 mm ball drops 0.5 - sqrt(25 - 0.25) um = 25.06 um, less than the 30 um depth
            let h0 = 5e-3 - (25e-6f64 - 0.25e-6).sqrt();
            assert!((el.h0 - h0).abs() < 1e-18 && h0 < 3e-5, "{} vs {h0}", el.h0);
            let spin = 0.05 / 0.02 * w_i * (1.0 - 0.04);
            let mut inside = 0;
            for i in 0..20_000 {
                let t = i as f64 * 1e-6;
                for j in 0..9 {
                    let th = 2.0 * PI * j as f64 / 9.0 + w_c * t;
                    let us: Vec<f64> = match race {
                        DefectRace::Outer => vec![th - phi],
                        DefectRace::Inner => vec![th - phi - w_i * t],
                        DefectRace::Ball if j == 2 => vec![phi + spin * t, phi + spin * t - PI],
                        DefectRace::Ball => vec![],
                    };
                    let want: f64 = us
                        .iter()
                        .map(|&u| {
                            let u = (u + PI).rem_euclid(2.0 * PI) - PI;
                            if u.abs() < u0 {
                                h0 * (PI * u / (2.0 * u0)).cos()
                            } else {
                                0.0
                            }
                        })
                        .sum();
                    let (h, hd) = el.relief(j, t);
                    inside += usize::from(h > 0.0);
                    assert!((h - want).abs() < 1e-9 * h0, "{race:?} t {t} j {j}: {h} vs {want}");
                    // the rate against a central difference
                    let dt = 1e-9;
                    let fd = (el.relief(j, t + dt).0 - el.relief(j, t - dt).0) / (2.0 * dt);
                    if (h - el.relief(j, t + dt).0).abs() < 0.01 * h0 && h > 0.0 {
                        assert!((hd - fd).abs() < 1e-5 * hd.abs().max(h0 * u0.recip() * w_c), "{race:?}: {hd} vs {fd}");
                    }
                }
            }
            assert!(inside > 100, "{race:?}: {inside} samples in the defect");
        }
    }

    /// The breaks are the times where an element's relief starts or ends: the
    /// relief is zero just outside each break and positive just inside, and no
    /// element enters or leaves the defect between two breaks.
    #[test]
    fn the_breaks_are_the_edges_of_the_defect_in_time() {
        let (w_i, w_c) = (300.0, 120.0);
        for race in [DefectRace::Outer, DefectRace::Inner, DefectRace::Ball] {
            let (r, d) = bearing(race, 2e-3);
            let el = DefectEl::new(&d, &r, w_i, w_c);
            let inside = |t: f64| -> u32 { (0..9).map(|j| u32::from(el.relief(j, t).0 > 0.0) << j).sum() };
            let mut t = 0.0;
            let mut breaks = 0;
            while t < 0.2 {
                let next = el.next_break(t);
                assert!(next > t, "{race:?}: {next} after {t}");
                // the pattern is constant between the breaks (sampled)
                let a = inside(t + 1e-3 * (next - t));
                for k in 1..10 {
                    assert_eq!(inside(t + (next - t) * k as f64 / 10.0), a, "{race:?} between {t} and {next}");
                }
                // and changes at the break
                let eps = 1e-9 * (next - t).max(1e-6);
                assert_ne!(inside(next - eps), inside(next + eps), "{race:?}: nothing changes at {next}");
                t = next;
                breaks += 1;
            }
            // two edges per pass: outer 2 Z w_c / 2 pi, inner 2 Z |w_c - w_i| / 2 pi, ball 4 w_s / 2 pi per second
            let spin = 0.05 / 0.02 * w_i * (1.0 - 0.04);
            let per_s = match race {
                DefectRace::Outer => 2.0 * 9.0 * w_c,
                DefectRace::Inner => 2.0 * 9.0 * (w_i - w_c),
                DefectRace::Ball => 4.0 * spin,
            } / (2.0 * PI);
            assert!((breaks as f64 - 0.2 * per_s).abs() <= 2.0, "{race:?}: {breaks} breaks, {} expected", 0.2 * per_s);
        }
    }
}

/// The defect on a train: the forces, the tangent, the switching functions and
/// the common period with a defective bearing.
#[cfg(test)]
mod train_tests {
    use crate::integrate::NoObserver;
    use crate::model::{Mode, Model};
    use crate::solve::{propagate, Solver};
    use crate::train::elements::rolling::tests::{ball, pair_on_balls, rotor_on};
    use crate::train::work_tests::PlusWork;
    use crate::train::record::{DefectRace, RollingDefect};
    use crate::train::Train;

    fn defect(race: DefectRace, angle_deg: f64) -> Option<RollingDefect> {
        Some(RollingDefect { race, angle_deg, width: 1.5e-3, depth: 2e-5, element: 1 })
    }

    /// A rotor on a defective bearing with the work of the time-dependent
    /// deflections (the cage's turn and the defect's relief) as an extra state.
    struct WithWork<'a>(&'a Train);

    impl WithWork<'_> {
        /// `sum_j F_j d(delta_j)/dt` at fixed positions: `(y cos - x sin) w_c - h_j'`.
        fn power(&self, t: f64, x: &[f64], mode: Mode) -> f64 {
            let e = &self.0.elements.rolling_bearings[0];
            let d = e.defect.as_ref().unwrap();
            let (px, py) = (x[e.ix], x[e.iy]);
            let z = e.angles.len();
            let mut p = 0.0;
            for j in 0..z {
                let a = e.w_cage * t + 2.0 * std::f64::consts::PI * j as f64 / z as f64;
                let (h, hdot) = d.relief(j, t);
                let dj = px * a.cos() + py * a.sin() - e.gap - h;
                if mode.signs >> (e.switch0 + j) & 1 == 1 && dj > 0.0 {
                    p += e.k * dj.powf(e.n) * ((py * a.cos() - px * a.sin()) * e.w_cage - hdot);
                }
            }
            p
        }

        /// Kinetic, gravity and contact energy (J), the deflections with the relief.
        fn energy(&self, t: f64, x: &[f64]) -> f64 {
            let tr = self.0;
            let b = &tr.elements.bodies[0];
            let e = &tr.elements.rolling_bearings[0];
            let d = e.defect.as_ref().unwrap();
            let (ix, iy) = b.xy.unwrap();
            let n = tr.n;
            let z = e.angles.len();
            let mut en = 0.5 * b.mass * (x[n + ix].powi(2) + x[n + iy].powi(2)) + 0.5 / b.inv_j * (b.w + x[n + b.th]).powi(2) + b.weight * x[iy];
            for j in 0..z {
                let a = e.w_cage * t + 2.0 * std::f64::consts::PI * j as f64 / z as f64;
                let dj = x[ix] * a.cos() + x[iy] * a.sin() - e.gap - d.relief(j, t).0;
                if dj > 0.0 {
                    en += e.k * dj.powf(e.n + 1.0) / (e.n + 1.0);
                }
            }
            en
        }
    }

    #[test]
    fn an_undamped_rotor_on_a_defective_bearing_keeps_its_energy_balance() {
        // 3 kg under gravity on 9 balls with 20 um clearance, thrown sideways: contact losses,
        // impacts and the elements passing the defect (each race, and the ball's)
        for (race, angle) in [(DefectRace::Outer, 270.0), (DefectRace::Inner, 0.0), (DefectRace::Ball, 0.0)] {
            let mut r = ball(9, 2e-5, 5e9);
            r.defect = defect(race, angle);
            let tr = Train::new(rotor_on(r, 3.0, 0.0, 3000.0)).unwrap();
            let w = WithWork(&tr);
            let m = PlusWork(&tr, |t: f64, x: &[f64], mode: Mode| [w.power(t, x, mode)], 1e-6);
            let n = tr.n;
            let mut x = vec![0.0; 2 * n + 1];
            let e = &tr.elements.rolling_bearings[0];
            x[e.iy] = -2e-5;
            x[n + e.ix] = 0.005;
            let e0 = w.energy(0.0, &x[..2 * n]);
            let (steps, t1) = (400, 0.04);
            let mut in_defect = 0;
            let rtol: f64 = std::env::var("ROLLING_RTOL").ok().and_then(|v| v.parse().ok()).unwrap_or(1e-12);
            let solver = Solver::dop853(&m, rtol);
            for s in 1..=steps {
                let (ta, tb) = ((s - 1) as f64 * t1 / steps as f64, s as f64 * t1 / steps as f64);
                propagate(&m, ta, &mut x, tb, &solver, &mut NoObserver).unwrap();
                let d = e.defect.as_ref().unwrap();
                in_defect += (0..9).filter(|&j| d.relief(j, tb).0 > 0.0).count();
            }
            let e1 = w.energy(t1, &x[..2 * n]);
            let residual = (e1 - e0) - x[2 * n];
            let scale = x[2 * n].abs().max((e1 - e0).abs()).max(0.5 * 3.0 * 0.005f64.powi(2));
            eprintln!("{race:?}: dE {:e} J, work {:e} J, residual {residual:e} ({:.1e}), samples in the defect {in_defect}", e1 - e0, x[2 * n], residual.abs() / scale);
            assert!(in_defect > 5, "{in_defect}");
            // measured at rtol 1e-12: 2.0e-9 (outer), 7.2e-10 (inner), 2.3e-9 (ball) of the energy scale; the
            // residual falls with the tolerance (outer: 7.3e-7, 4.5e-8, 7.6e-9, 2.0e-9 at rtol 1e-9 ... 1e-12),
            // the integration's error, not the model's
            assert!(residual.abs() < 1e-8 * scale, "{race:?}: {residual:e}");
        }
    }

    #[test]
    fn the_tangent_and_the_switching_rates_include_the_relief() {
        let mut rec = pair_on_balls(1e-5, 3000.0);
        rec.bearings[0].rolling.as_mut().unwrap().defect = defect(DefectRace::Inner, 0.0);
        rec.bearings[1].rolling.as_mut().unwrap().defect = defect(DefectRace::Outer, 270.0);
        let tr = Train::new(rec).unwrap();
        let n = tr.dim();
        let ns = tr.n_switch();
        let x0 = tr.static_equilibrium().unwrap();
        let (mut worst, mut checked) = (0.0f64, 0);
        for k in 0..400 {
            let t = 2.3e-5 * k as f64;
            let e = &tr.elements.rolling_bearings;
            let inside = (0..8).any(|j| e[0].defect.as_ref().unwrap().relief(j, t).0 > 0.0 || e[1].defect.as_ref().unwrap().relief(j, t).0 > 0.0);
            if !inside {
                continue;
            }
            checked += 1;
            let x: Vec<f64> = (0..n).map(|i| x0[i] + if i >= n / 2 { 0.01 * ((i + k) as f64).sin() } else { 0.0 }).collect();
            // the switching functions' rates against differences along the motion
            let (mut g, mut gdot) = (vec![0.0; ns], vec![0.0; ns]);
            tr.switching_rates(t, &x, &mut g, &mut gdot);
            let h = 1e-9;
            let mut f = vec![0.0; n];
            tr.rhs(t, &x, tr.mode_at(t, &x), &mut f);
            let step = |s: f64| -> Vec<f64> {
                let xs: Vec<f64> = (0..n).map(|i| x[i] + s * h * f[i]).collect();
                let mut gs = vec![0.0; ns];
                tr.switching(t + s * h, &xs, &mut gs);
                gs
            };
            let (gp, gm) = (step(1.0), step(-1.0));
            for i in 0..ns {
                let fd = (gp[i] - gm[i]) / (2.0 * h);
                worst = worst.max((gdot[i] - fd).abs() / gdot[i].abs().max(1e-3));
                // and the gradient's explicit time derivative
                let mut grad = vec![0.0; n];
                let dt = tr.switching_gradient(t, &x, i, &mut grad);
                let mut ga = vec![0.0; ns];
                let mut gb = vec![0.0; ns];
                tr.switching(t + h, &x, &mut ga);
                tr.switching(t - h, &x, &mut gb);
                let fdt = (ga[i] - gb[i]) / (2.0 * h);
                worst = worst.max((dt - fdt).abs() / dt.abs().max(1e-3));
            }
        }
        eprintln!("switching rates vs differences with the defects: worst {worst:.2e} over {checked} instants");
        assert!(checked > 20, "{checked}");
        // measured: 7.9e-9 (the differences' own error, h = 1e-9 s)
        assert!(worst < 1e-7, "{worst:e}");
    }

    #[test]
    fn the_contact_counter_counts_each_elements_sign_changes() {
        // the pair on balls with an inner-race defect: the counter's losses and regained contacts per
        // bearing against the sign changes of every element's switching function on a fine grid
        let mut rec = pair_on_balls(1e-5, 3000.0);
        rec.bearings[0].rolling.as_mut().unwrap().defect = defect(DefectRace::Inner, 0.0);
        let tr = Train::new(rec).unwrap();
        let mut x = tr.static_equilibrium().unwrap();
        let ns = tr.n_switch();
        let spans: Vec<(usize, usize)> = tr.rolling_switches();
        let mut counter = crate::models::mesh::ContactCounter::with_bearings(1, &spans);
        let solver = Solver::dop853(&tr, 1e-10);
        let (steps, t1) = (20_000, 0.02);
        let mut g0 = vec![0.0; ns];
        tr.switching(0.0, &x, &mut g0);
        let mut want = vec![(0u64, 0u64); spans.len()];
        for s in 1..=steps {
            let (ta, tb) = ((s - 1) as f64 * t1 / steps as f64, s as f64 * t1 / steps as f64);
            propagate(&tr, ta, &mut x, tb, &solver, &mut counter).unwrap();
            let mut g = vec![0.0; ns];
            tr.switching(tb, &x, &mut g);
            for (b, &(first, count)) in spans.iter().enumerate() {
                for i in first..first + count {
                    if g0[i] > 0.0 && g[i] <= 0.0 {
                        want[b].0 += 1;
                    } else if g0[i] <= 0.0 && g[i] > 0.0 {
                        want[b].1 += 1;
                    }
                }
            }
            g0 = g;
        }
        let got: Vec<(u64, u64)> = counter.bearings.iter().map(|b| (b.contact_losses, b.impacts)).collect();
        eprintln!("bearing contacts (lost, regained): counter {got:?}, sign changes on the grid {want:?}");
        assert!(want[0].0 > 10 && want[1].0 > 0, "{want:?}");
        // measured: equal; a grid of 1 us could miss a contact lost and regained within one interval
        for (g, w) in got.iter().zip(&want) {
            assert!(g.0 >= w.0 && g.0 - w.0 <= 2 + w.0 / 100, "{got:?} vs {want:?}");
            assert!(g.1 >= w.1 && g.1 - w.1 <= 2 + w.1 / 100, "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn a_defect_enters_the_common_period() {
        // the example's kinematics (d/D = 0.25, Z = 8): the cage at 3/8 of the pinion's speed, the
        // ball passes at 3 per pinion revolution (outer), 5 (inner), the ball spins at 15/8
        let mut rec = pair_on_balls(1e-5, 3000.0);
        rec.poincare_period = None;
        for b in rec.bearings.iter_mut() {
            let rb = b.rolling.as_mut().unwrap();
            (rb.elements, rb.pitch_diameter, rb.element_diameter) = (8, 0.04, 0.01);
        }
        let period = |race: Option<DefectRace>| {
            let mut r = rec.clone();
            r.bearings[0].rolling.as_mut().unwrap().defect = race.and_then(|race| defect(race, 0.0));
            let tr = Train::new(r).unwrap();
            tr.excitation_period() / tr.revolution_period()
        };
        // healthy: 2 pinion revolutions (the wheel's ball passes at 3/2, its mesh at 20)
        let healthy = period(None);
        assert!((healthy - 2.0).abs() < 1e-12, "{healthy}");
        // an outer defect's passes are the ball passes; an inner one adds the pinion's turn (still 2);
        // a ball's spin at 15/8 and its cage turn at 3/8 of the pinion make it 8 revolutions
        assert!((period(Some(DefectRace::Outer)) - 2.0).abs() < 1e-12);
        assert!((period(Some(DefectRace::Inner)) - 2.0).abs() < 1e-12);
        let b = period(Some(DefectRace::Ball));
        assert!((b - 8.0).abs() < 1e-12, "{b}");
    }

    #[test]
    fn bad_defect_keys_are_refused_naming_the_field_the_value_and_what_is_allowed() {
        let base = || {
            let mut r = ball(9, 1e-5, 5e9);
            r.defect = defect(DefectRace::Ball, 0.0);
            r
        };
        let cases: Vec<(&str, Box<dyn Fn(&mut RollingDefect)>)> = vec![
            ("bearing[0].defect.width", Box::new(|d| d.width = 0.0)),
            ("bearing[0].defect.width", Box::new(|d| d.width = 0.01)),
            ("bearing[0].defect.depth", Box::new(|d| d.depth = -1e-6)),
            ("bearing[0].defect.depth", Box::new(|d| d.depth = 0.006)),
            ("bearing[0].defect.element", Box::new(|d| d.element = 9)),
            ("bearing[0].defect.angle_deg", Box::new(|d| d.angle_deg = f64::NAN)),
        ];
        for (field, change) in cases {
            let mut r = base();
            change(r.defect.as_mut().unwrap());
            let err = Train::new(rotor_on(r, 3.0, 10.0, 3000.0)).unwrap_err().to_string();
            eprintln!("{err}");
            assert!(err.contains(field) && err.contains("allowed"), "{field}: {err}");
        }
    }
}
