//! Reference systems for tests of integrators and analyses: smooth systems
//! with known solutions (for Lyapunov exponents too), and a backlash
//! oscillator with a two-mesh model made of two of them, uncoupled, whose
//! events and counters are checked against each oscillator integrated alone.

use super::mesh::{self, MeshDamping};
use crate::model::{Mode, Model};

/// Damped linear oscillator x'' + 2 zeta wn x' + wn^2 x = 0.
#[derive(Clone, Copy, Debug)]
pub struct LinearOscillator {
    pub wn: f64,
    pub zeta: f64,
}

impl LinearOscillator {
    /// Exact solution from x(0) = x0, x'(0) = v0 (underdamped).
    pub fn exact(&self, t: f64, x0: f64, v0: f64) -> [f64; 2] {
        let (wn, z) = (self.wn, self.zeta);
        let wd = wn * (1.0 - z * z).sqrt();
        let a = x0;
        let b = (v0 + z * wn * x0) / wd;
        let e = (-z * wn * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let x = e * (a * c + b * s);
        let v = -z * wn * x + e * (-a * wd * s + b * wd * c);
        [x, v]
    }
}

impl Model for LinearOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -2.0 * self.zeta * self.wn * x[1] - self.wn * self.wn * x[0];
    }
}

/// The Lorenz system.
#[derive(Clone, Copy, Debug)]
pub struct Lorenz {
    pub sigma: f64,
    pub rho: f64,
    pub beta: f64,
}

impl Default for Lorenz {
    fn default() -> Self {
        Self { sigma: 10.0, rho: 28.0, beta: 8.0 / 3.0 }
    }
}

impl Model for Lorenz {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
        dx[0] = self.sigma * (x[1] - x[0]);
        dx[1] = x[0] * (self.rho - x[2]) - x[1];
        dx[2] = x[0] * x[1] - self.beta * x[2];
    }
}

/// x'' = -1 above the switching surface x = 0, +1 below: events at
/// t_k = (2k + 1) sqrt(2) from x(0) = 1 at rest; piecewise quadratic, so an
/// integrator exact on quadratics and its dense output give exact event times.
#[derive(Clone, Copy, Debug)]
pub struct SignOscillator;

impl Model for SignOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn n_switch(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = if mode.above(0) { -1.0 } else { 1.0 };
    }
    fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
        g[0] = x[0];
    }
}

/// Harmonically forced damped oscillator x'' + 2 zeta wn x' + wn^2 x = f cos(w t).
#[derive(Clone, Copy, Debug)]
pub struct ForcedOscillator {
    pub wn: f64,
    pub zeta: f64,
    pub f: f64,
    pub w: f64,
}

impl ForcedOscillator {
    /// The periodic steady state (x, x') at time t.
    pub fn steady(&self, t: f64) -> [f64; 2] {
        let (wn, z, w) = (self.wn, self.zeta, self.w);
        let re = wn * wn - w * w;
        let im = 2.0 * z * wn * w;
        let den = re * re + im * im;
        // x = Re{ f / (re + i im) e^{i w t} }
        let (a, b) = (self.f * re / den, -self.f * im / den);
        let (s, c) = (w * t).sin_cos();
        [a * c - b * s, -w * (a * s + b * c)]
    }
}

impl Model for ForcedOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -2.0 * self.zeta * self.wn * x[1] - self.wn * self.wn * x[0] + self.f * (self.w * t).cos();
    }
}

/// A forced backlash oscillator (one mesh, unit mass):
/// `x'' = fm + fa cos(w t) - F(x, x')` with the backlash force law
/// [`mesh::mesh_force`] of stiffness `k`, contact-only damping `c` (the force
/// jumps by `c x'` at contact changes) and half backlash `b`.
/// Switching functions `x - b`, `x + b` (the backlash convention of [`mesh`]).
#[derive(Clone, Copy, Debug)]
pub struct BacklashOscillator {
    pub k: f64,
    pub c: f64,
    pub b: f64,
    pub fm: f64,
    pub fa: f64,
    pub w: f64,
}

impl BacklashOscillator {
    /// Acceleration at `(t, x, v)` in contact state `contact`.
    #[inline]
    pub fn accel(&self, t: f64, x: f64, v: f64, contact: i8) -> f64 {
        self.fm + self.fa * (self.w * t).cos() - mesh::mesh_force(contact, x, v, self.k, self.c, self.b, MeshDamping::ContactOnly)
    }
}

impl Model for BacklashOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn n_switch(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = self.accel(t, x[0], x[1], mesh::contact(mode.signs, 0));
    }
    fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] - self.b;
        g[1] = x[0] + self.b;
    }
    fn contact_surface(&self, i: usize) -> usize {
        mesh::mesh_of_switch(i)
    }
}

/// Two uncoupled [`BacklashOscillator`]s in one model, state
/// `[x_0, v_0, x_1, v_1]`: two meshes, switching functions
/// `x_0 - b_0, x_0 + b_0, x_1 - b_1, x_1 + b_1` (mesh `j` reads bits `2j`, `2j + 1`).
#[derive(Clone, Copy, Debug)]
pub struct TwoMeshes(pub [BacklashOscillator; 2]);

impl Model for TwoMeshes {
    fn dim(&self) -> usize {
        4
    }
    fn n_switch(&self) -> usize {
        4
    }
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        for (j, o) in self.0.iter().enumerate() {
            dx[2 * j] = x[2 * j + 1];
            dx[2 * j + 1] = o.accel(t, x[2 * j], x[2 * j + 1], mesh::contact(mode.signs, j));
        }
    }
    fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
        for (j, o) in self.0.iter().enumerate() {
            g[mesh::switch_of_mesh(j)] = x[2 * j] - o.b;
            g[mesh::switch_of_mesh(j) + 1] = x[2 * j] + o.b;
        }
    }
    fn contact_surface(&self, i: usize) -> usize {
        mesh::mesh_of_switch(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::variational::Variational;
    use crate::integrate::dop853::{integrate, Dop853Options};
    use crate::integrate::{NoObserver, Observer, Tee};
    use crate::models::mesh::ContactCounter;

    /// The event log of a run: (t, switching function, rising).
    #[derive(Default)]
    struct Events(Vec<(f64, usize, bool)>);
    impl Observer for Events {
        fn observe(&mut self, _t: f64, _x: &[f64]) {}
        fn on_event(&mut self, t: f64, _x: &[f64], i: usize, rising: bool) {
            self.0.push((t, i, rising));
        }
    }

    /// Mesh 0 with drive-side impacts only, mesh 1 with impacts on both sides
    /// (from the start states used below).
    fn pair() -> TwoMeshes {
        TwoMeshes([
            BacklashOscillator { k: 1.0, c: 0.2, b: 1.0, fm: 0.6, fa: 0.5, w: 0.5 },
            BacklashOscillator { k: 2.0, c: 0.3, b: 0.3, fm: 0.0, fa: 1.0, w: 1.3 },
        ])
    }

    fn run<M: Model>(m: &M, x: &mut [f64], t_end: f64, rtol: f64) -> (Events, ContactCounter, u64) {
        let (mut ev, mut c) = (Events::default(), ContactCounter::new(m.n_switch() / 2));
        let st = integrate(m, 0.0, x, t_end, &Dop853Options::new(m, rtol), &mut Tee(&mut ev, &mut c)).unwrap();
        (ev, c, st.events)
    }

    #[test]
    fn two_meshes_give_the_events_and_counts_of_each_mesh_alone() {
        let m = pair();
        let t_end = 80.0;
        let mut x = [1.6, 0.0, 0.1, 0.0];
        let (ev, counts, n_events) = run(&m, &mut x, t_end, 1e-11);
        assert_eq!(n_events as usize, ev.0.len());
        for j in 0..2 {
            let mut xa = [[1.6, 0.0], [0.1, 0.0]][j];
            let (alone, alone_counts, _) = run(&m.0[j], &mut xa, t_end, 1e-11);
            // the same counts, events and end state as the mesh alone
            assert_eq!(counts.meshes[j], alone_counts.meshes[0], "mesh {j}");
            let mine: Vec<_> = ev.0.iter().filter(|e| e.1 / 2 == j).collect();
            assert_eq!(mine.len(), alone.0.len(), "mesh {j}");
            let mut worst: f64 = 0.0;
            for (a, b) in mine.iter().zip(&alone.0) {
                assert_eq!((a.1 - 2 * j, a.2), (b.1, b.2), "mesh {j} at t = {}", b.0);
                worst = worst.max((a.0 - b.0).abs());
            }
            // measured 4.9e-10 (mesh 0, a slow crossing) and 4.2e-11 (mesh 1)
            assert!(worst < 2e-9, "mesh {j}: event times differ by {worst:e}");
            for i in 0..2 {
                // measured 1.4e-11 (mesh 0) and 1.4e-10 (mesh 1)
                assert!((x[2 * j + i] - xa[i]).abs() < 1e-9, "mesh {j}: {x:?} vs {xa:?}");
            }
        }
        // the mode read from a state: each mesh's bits in its place
        for t in [0.0, 3.0, t_end] {
            let (a, b) = (m.0[0].mode_at(t, &x[..2]), m.0[1].mode_at(t, &x[2..]));
            assert_eq!(m.mode_at(t, &x).signs, a.signs | b.signs << 2);
        }
        // both meshes separate, mesh 1 on both sides, mesh 0 on the drive side only
        let (c0, c1) = (counts.meshes[0], counts.meshes[1]);
        assert!(c0.contact_losses >= 5 && c0.impacts >= 5 && c0.back_impacts == 0, "{c0:?}");
        assert!(c1.contact_losses >= 5 && c1.back_impacts >= 5, "{c1:?}");
        assert_eq!(counts.total().impacts, c0.impacts + c1.impacts);
    }

    #[test]
    fn saltation_of_the_second_mesh_matches_the_flow_map() {
        // a tangent vector across the events of both meshes against central
        // differences of the flow map itself (the contact damping makes the force jump)
        let m = pair();
        let (t0, t1) = (0.0, 12.0);
        let x0 = [1.6, 0.0, 0.1, 0.0];
        let v = [0.3, -0.2, 0.5, 0.4];
        let eps = 1e-6;
        let fd: Vec<f64> = {
            let (mut xp, mut xm) = (x0, x0);
            for i in 0..4 {
                xp[i] += eps * v[i];
                xm[i] -= eps * v[i];
            }
            let v: Vec<f64> = (0..4).map(|i| (xp[i] - xm[i]) / (2.0 * eps)).collect();
            assert!(v.iter().zip([0.3, -0.2, 0.5, 0.4]).all(|(a, b)| (a - b).abs() < 1e-9));
            let o = Dop853Options::new(&m, 1e-13);
            integrate(&m, t0, &mut xp, t1, &o, &mut NoObserver).unwrap();
            integrate(&m, t0, &mut xm, t1, &o, &mut NoObserver).unwrap();
            (0..4).map(|i| (xp[i] - xm[i]) / (2.0 * eps)).collect()
        };
        let tangent = |saltation: bool| {
            let var = Variational::new(&m, 1, saltation);
            let mut z = [x0.as_slice(), &v].concat();
            let mut ev = Events::default();
            integrate(&var, t0, &mut z, t1, &Dop853Options::new(&var, 1e-12), &mut ev).unwrap();
            let err = (0..4).map(|i| (z[4 + i] - fd[i]).powi(2)).sum::<f64>().sqrt();
            let norm = fd.iter().map(|a| a * a).sum::<f64>().sqrt();
            (err / norm, ev.0)
        };
        let (e, events) = tangent(true);
        assert!(events.iter().any(|e| e.1 < 2) && events.iter().any(|e| e.1 >= 2), "events on both meshes: {events:?}");
        // measured 8.7e-9 with saltation (the noise of the differences: 1e-13 / 1e-6), 0.24 without
        assert!(e < 5e-8, "with saltation: relative error {e:e}");
        let (e_off, _) = tangent(false);
        assert!(e_off > 100.0 * e, "without saltation {e_off:e} vs {e:e}");
    }
}
