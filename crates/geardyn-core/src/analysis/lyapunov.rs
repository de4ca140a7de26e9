//! Largest Lyapunov exponent (and optionally the leading spectrum), two ways:
//!
//! * [`tangent`]: variational equations integrated with the state
//!   ([`Variational`]: piecewise Jacobian plus the saltation matrix at every
//!   crossing of a switching surface), re-orthonormalised every `interval`
//!   (Benettin et al. 1980; Shimada & Nagashima 1979).
//! * [`two_trajectory`]: a nearby trajectory at scaled distance `d0`,
//!   renormalised every `interval` (Benettin et al. 1976).
//!
//! Divergence is measured in the scaled norm of [`Model::state_scale`] after
//! [`Model::remove_neutral`] has taken out the neutral directions (the free
//! rotation of the gear train and its rate, which add exponents of exactly 0).
//! The convergence estimate is the standard error of the exponent over
//! `windows` consecutive windows of the averaging time.

use super::variational::{Variational, MAX_DIM};
use crate::error::{GearError, Result};
use crate::integrate::{NoObserver, Observer, Stats};
use crate::model::Model;
use crate::solve::{accumulate, propagate, Solver};

/// Settings of a Lyapunov computation.
#[derive(Clone, Debug, PartialEq)]
pub struct LyapunovOptions {
    /// Renormalisation interval (model time units), e.g. one excitation period.
    pub interval: f64,
    /// Number of intervals averaged.
    pub n_intervals: usize,
    /// Number of exponents (tangent method; 1 = the largest only).
    pub n_exponents: usize,
    /// Apply the saltation matrix at state events (tangent method).
    pub saltation: bool,
    /// Windows for the convergence estimate.
    pub windows: usize,
    /// Initial scaled separation of the two-trajectory method.
    pub d0: f64,
}

impl Default for LyapunovOptions {
    fn default() -> Self {
        Self { interval: 1.0, n_intervals: 200, n_exponents: 1, saltation: true, windows: 10, d0: 1e-7 }
    }
}

/// Result of a Lyapunov computation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LyapunovResult {
    /// Exponents (1 / model time unit), largest first.
    pub exponents: Vec<f64>,
    /// Running estimate of the largest exponent after each interval.
    pub running: Vec<f64>,
    /// Largest exponent over each window.
    pub window_means: Vec<f64>,
    /// Standard error of the largest exponent (std of window means / sqrt(windows)).
    pub stderr: f64,
    /// Integration counters.
    pub stats: Stats,
    /// State at the end.
    pub final_state: Vec<f64>,
    /// Time at the end.
    pub t_end: f64,
}

fn check(opts: &LyapunovOptions, n: usize) -> Result<()> {
    if !(opts.interval > 0.0 && opts.interval.is_finite()) {
        return Err(GearError::InvalidArgument(format!("interval = {} must be finite and > 0", opts.interval)));
    }
    if opts.n_intervals < 2 {
        return Err(GearError::InvalidArgument(format!("n_intervals = {} must be >= 2", opts.n_intervals)));
    }
    if opts.n_exponents < 1 || opts.n_exponents > n {
        return Err(GearError::InvalidArgument(format!("n_exponents = {} must be in 1..={n}", opts.n_exponents)));
    }
    if n > MAX_DIM {
        return Err(GearError::InvalidArgument(format!("Lyapunov exponents support models up to {MAX_DIM} states")));
    }
    Ok(())
}

/// Deterministic pseudo-random numbers in [-1, 1) (splitmix64).
fn unit_noise(seed: u64, i: usize) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(i as u64 + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// The averages of the interval logs: the exponents sorted descending (ties in
/// the order of the tangent vectors), and the running estimate, window means and
/// standard error of the largest one (the first after sorting). Gram-Schmidt
/// puts the largest exponent first only in the limit: over a finite time a
/// complex pair (equal exponents) or a short run can come out in either order.
fn summarize(logs: &[Vec<f64>], interval: f64, windows: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, f64) {
    let m = logs.len();
    let k = logs[0].len();
    let total = m as f64 * interval;
    let raw: Vec<f64> = (0..k).map(|j| logs.iter().map(|l| l[j]).sum::<f64>() / total).collect();
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| raw[b].partial_cmp(&raw[a]).unwrap_or(std::cmp::Ordering::Equal)); // stable
    let exps: Vec<f64> = order.iter().map(|&j| raw[j]).collect();
    let lead = order[0];
    let mut running = Vec::with_capacity(m);
    let mut acc = 0.0;
    for (i, l) in logs.iter().enumerate() {
        acc += l[lead];
        running.push(acc / ((i + 1) as f64 * interval));
    }
    let w = windows.clamp(1, m);
    let per = m / w;
    let means: Vec<f64> = (0..w)
        .map(|i| logs[i * per..(i + 1) * per].iter().map(|l| l[lead]).sum::<f64>() / (per as f64 * interval))
        .collect();
    let mean = means.iter().sum::<f64>() / w as f64;
    let var = if w > 1 { means.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / (w - 1) as f64 } else { 0.0 };
    (exps, running, means, (var / w as f64).sqrt())
}

/// Tangent-space exponents from `(t0, x0)` (take `x0` on the attractor).
pub fn tangent<M: Model + ?Sized>(model: &M, t0: f64, x0: &[f64], opts: &LyapunovOptions, solver: &Solver) -> Result<LyapunovResult> {
    tangent_observed(model, t0, x0, opts, solver, &mut NoObserver)
}

/// As [`tangent`], reporting the run to `obs` as well (e.g. a model's contact
/// counter; it sees the state with the tangent vectors appended, and the
/// events of the model's own switching functions).
pub fn tangent_observed<M: Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x0: &[f64],
    opts: &LyapunovOptions,
    solver: &Solver,
    obs: &mut O,
) -> Result<LyapunovResult> {
    let n = model.dim();
    check(opts, n)?;
    if matches!(solver, Solver::Rodas(_) | Solver::Auto(_)) {
        return Err(GearError::InvalidArgument(format!(
            "method = {}: the tangent Lyapunov exponents need 'dop853' or 'rk4' (RODAS would form the Jacobian of the n (1 + k) variational equations at every step)",
            solver.name()
        )));
    }
    let k = opts.n_exponents;
    let var = Variational::new(model, k, opts.saltation);
    let solver = solver.for_model(&var);
    let mut z = vec![0.0; n * (1 + k)];
    z[..n].copy_from_slice(x0);
    let mut scale = vec![1.0; n];
    model.state_scale(&mut scale);
    for j in 0..k {
        for i in 0..n {
            z[n * (1 + j) + i] = unit_noise(17 + j as u64, i) * scale[i];
        }
    }
    orthonormalize(&var, &mut z[n..], n, k, None);
    let mut logs = Vec::with_capacity(opts.n_intervals);
    let mut stats = Stats::default();
    let mut t = t0;
    let mut r = vec![0.0; k];
    for step in 0..opts.n_intervals {
        let t1 = t0 + (step + 1) as f64 * opts.interval;
        let s = propagate(&var, t, &mut z, t1, &solver, obs)?;
        accumulate(&mut stats, &s);
        t = t1;
        orthonormalize(&var, &mut z[n..], n, k, Some(&mut r));
        if r.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(GearError::NonFinite { t, component: n });
        }
        logs.push(r.iter().map(|v| v.ln()).collect::<Vec<f64>>());
    }
    let (exponents, running, window_means, stderr) = summarize(&logs, opts.interval, opts.windows);
    Ok(LyapunovResult { exponents, running, window_means, stderr, stats, final_state: z[..n].to_vec(), t_end: t })
}

/// Removes neutral components and runs modified Gram-Schmidt in the scaled inner
/// product; the norms before normalisation go to `r`.
fn orthonormalize<M: Model + ?Sized>(var: &Variational<'_, M>, vs: &mut [f64], n: usize, k: usize, mut r: Option<&mut [f64]>) {
    for j in 0..k {
        let (done, rest) = vs.split_at_mut(j * n);
        let v = &mut rest[..n];
        var.base.remove_neutral(v);
        for i in 0..j {
            let u = &done[i * n..(i + 1) * n];
            let c = var.dot(u, v);
            for l in 0..n {
                v[l] -= c * u[l];
            }
        }
        let nv = var.norm(v);
        if let Some(r) = r.as_deref_mut() {
            r[j] = nv;
        }
        if nv > 0.0 && nv.is_finite() {
            v.iter_mut().for_each(|a| *a /= nv);
        }
    }
}

/// Two-trajectory (Benettin) largest exponent from `(t0, x0)`.
pub fn two_trajectory<M: Model + ?Sized>(model: &M, t0: f64, x0: &[f64], opts: &LyapunovOptions, solver: &Solver) -> Result<LyapunovResult> {
    two_trajectory_observed(model, t0, x0, opts, solver, &mut NoObserver)
}

/// As [`two_trajectory`], reporting the reference trajectory's run to `obs`
/// as well (not the perturbed one's).
pub fn two_trajectory_observed<M: Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x0: &[f64],
    opts: &LyapunovOptions,
    solver: &Solver,
    obs: &mut O,
) -> Result<LyapunovResult> {
    let n = model.dim();
    check(opts, n)?;
    if !(opts.d0 > 0.0 && opts.d0 < 1e-2) {
        return Err(GearError::InvalidArgument(format!("d0 = {} must be in (0, 1e-2)", opts.d0)));
    }
    let var = Variational::new(model, 1, false); // only for the scaled norm
    let mut scale = vec![1.0; n];
    model.state_scale(&mut scale);
    let mut x = x0.to_vec();
    let mut d: Vec<f64> = (0..n).map(|i| unit_noise(29, i) * scale[i]).collect();
    model.remove_neutral(&mut d);
    let nd = var.norm(&d);
    let mut xp: Vec<f64> = (0..n).map(|i| x[i] + d[i] * opts.d0 / nd).collect();
    let mut logs = Vec::with_capacity(opts.n_intervals);
    let mut stats = Stats::default();
    let mut t = t0;
    for step in 0..opts.n_intervals {
        let t1 = t0 + (step + 1) as f64 * opts.interval;
        let s = propagate(model, t, &mut x, t1, solver, &mut *obs)?;
        accumulate(&mut stats, &s);
        propagate(model, t, &mut xp, t1, solver, &mut NoObserver)?;
        t = t1;
        for i in 0..n {
            d[i] = xp[i] - x[i];
        }
        model.remove_neutral(&mut d);
        let nd = var.norm(&d);
        if !(nd.is_finite() && nd > 0.0) {
            return Err(GearError::NonFinite { t, component: 0 });
        }
        logs.push(vec![(nd / opts.d0).ln()]);
        for i in 0..n {
            xp[i] = x[i] + d[i] * opts.d0 / nd;
        }
    }
    let (exponents, running, window_means, stderr) = summarize(&logs, opts.interval, opts.windows);
    Ok(LyapunovResult { exponents, running, window_means, stderr, stats, final_state: x, t_end: t })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Mode;
    use crate::models::reference::{LinearOscillator, Lorenz};

    /// Forced Duffing oscillator x'' + delta x' + alpha x + beta x^3 = gamma cos(w t).
    struct Duffing {
        delta: f64,
        alpha: f64,
        beta: f64,
        gamma: f64,
        w: f64,
    }
    impl Model for Duffing {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, t: f64, x: &[f64], _m: Mode, dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = -self.delta * x[1] - self.alpha * x[0] - self.beta * x[0].powi(3) + self.gamma * (self.w * t).cos();
        }
    }

    fn settle<M: Model>(m: &M, x: &mut [f64], t: f64) {
        propagate(m, 0.0, x, t, &Solver::dop853(m, 1e-10), &mut NoObserver).unwrap();
    }

    #[test]
    fn lorenz_largest_exponent_and_sum() {
        let m = Lorenz::default();
        let mut x = [1.0, 1.0, 20.0];
        settle(&m, &mut x, 50.0);
        let opts = LyapunovOptions { interval: 0.2, n_intervals: 3000, n_exponents: 3, ..Default::default() };
        let r = tangent(&m, 50.0, &x, &opts, &Solver::dop853(&m, 1e-10)).unwrap();
        // lambda_1 ~ 0.9056 (Sprott 2003); sum = trace = -(sigma + 1 + beta) exactly
        assert!((r.exponents[0] - 0.906).abs() < 0.04, "{:?} +- {}", r.exponents, r.stderr);
        assert!(r.exponents[1].abs() < 0.02, "{:?}", r.exponents);
        let sum: f64 = r.exponents.iter().sum();
        assert!((sum + 13.0 + 2.0 / 3.0).abs() < 1e-3, "sum {sum}");
        let b = two_trajectory(&m, 50.0, &x, &LyapunovOptions { n_exponents: 1, ..opts }, &Solver::dop853(&m, 1e-12)).unwrap();
        assert!((b.exponents[0] - r.exponents[0]).abs() < 3.0 * (b.stderr + r.stderr) + 0.02, "{} vs {}", b.exponents[0], r.exponents[0]);
    }

    #[test]
    fn damped_oscillator_exponents_are_minus_zeta_wn() {
        let m = LinearOscillator { wn: 3.0, zeta: 0.1 };
        let opts = LyapunovOptions { interval: 0.5, n_intervals: 400, n_exponents: 2, ..Default::default() };
        let r = tangent(&m, 0.0, &[1.0, 0.0], &opts, &Solver::dop853(&m, 1e-10)).unwrap();
        // a complex pair: both exponents -zeta wn = -0.3, measured within 4.1e-5 (finite averaging
        // of a rotating vector), their sum -2 zeta wn to 9.9e-12
        for e in &r.exponents {
            assert!((e + 0.3).abs() < 2e-4, "{:?}", r.exponents);
        }
        assert!((r.exponents[0] + r.exponents[1] + 0.6).abs() < 1e-10, "{:?}", r.exponents);
        let b = two_trajectory(&m, 0.0, &[1.0, 0.0], &LyapunovOptions { n_exponents: 1, d0: 1e-6, ..opts }, &Solver::dop853(&m, 1e-12)).unwrap();
        assert!((b.exponents[0] + 0.3).abs() < 3e-3, "{:?}", b.exponents); // measured 5.8e-4
    }

    #[test]
    fn spectra_come_sorted_descending() {
        // a complex pair: equal exponents -zeta wn = -0.3; the Gram-Schmidt order of the finite-time
        // averages varies with the run (before sorting: ascending for 0.5 x 400, 0.5 x 3, 0.7 x 11)
        let m = LinearOscillator { wn: 3.0, zeta: 0.1 };
        for (interval, n_intervals) in [(0.5, 400), (0.5, 3), (0.7, 11), (0.3, 7), (1.0, 3)] {
            let opts = LyapunovOptions { interval, n_intervals, n_exponents: 2, windows: 2, ..Default::default() };
            let r = tangent(&m, 0.0, &[1.0, 0.0], &opts, &Solver::dop853(&m, 1e-10)).unwrap();
            assert!(r.exponents[0] >= r.exponents[1], "{interval} x {n_intervals}: {:?}", r.exponents);
            // the sum is exact whatever the order: -2 zeta wn (measured within 1.9e-11)
            assert!((r.exponents[0] + r.exponents[1] + 0.6).abs() < 1e-10, "{:?}", r.exponents);
            // the running estimate and window means are those of the first (largest) exponent
            assert!((r.running.last().unwrap() - r.exponents[0]).abs() < 1e-12 * r.exponents[0].abs().max(1.0));
            let mean = r.window_means.iter().sum::<f64>() / r.window_means.len() as f64;
            if n_intervals % 2 == 0 {
                assert!((mean - r.exponents[0]).abs() < 1e-12, "{mean} vs {:?}", r.exponents);
            }
        }
        // distinct exponents: the overdamped oscillator, -zeta wn +- wn sqrt(zeta^2 - 1)
        let m = LinearOscillator { wn: 1.0, zeta: 2.0 };
        let opts = LyapunovOptions { interval: 0.5, n_intervals: 400, n_exponents: 2, ..Default::default() };
        let r = tangent(&m, 0.0, &[1.0, 0.0], &opts, &Solver::dop853(&m, 1e-10)).unwrap();
        let exact = [-2.0 + 3f64.sqrt(), -2.0 - 3f64.sqrt()];
        for (e, x) in r.exponents.iter().zip(exact) {
            assert!((e - x).abs() < 0.03, "{:?} vs {exact:?}", r.exponents); // measured 6.4e-3 (finite averaging)
        }
        // Lorenz: three distinct exponents, sorted
        let l = Lorenz::default();
        let mut x = [1.0, 1.0, 20.0];
        settle(&l, &mut x, 20.0);
        let opts = LyapunovOptions { interval: 0.2, n_intervals: 50, n_exponents: 3, ..Default::default() };
        let r = tangent(&l, 20.0, &x, &opts, &Solver::dop853(&l, 1e-10)).unwrap();
        assert!(r.exponents.windows(2).all(|w| w[0] >= w[1]), "{:?}", r.exponents);
    }

    #[test]
    fn duffing_chaotic_regime() {
        // Guckenheimer & Holmes (1983) Sec. 2.2: delta 0.25, alpha -1, beta 1, gamma 0.4, w 1:
        // a chaotic attractor (positive largest exponent); the exponents sum to -delta exactly.
        let m = Duffing { delta: 0.25, alpha: -1.0, beta: 1.0, gamma: 0.4, w: 1.0 };
        let period = 2.0 * std::f64::consts::PI;
        let mut x = [0.1, 0.0];
        settle(&m, &mut x, 100.0 * period);
        let opts = LyapunovOptions { interval: period, n_intervals: 400, n_exponents: 2, ..Default::default() };
        let r = tangent(&m, 100.0 * period, &x, &opts, &Solver::dop853(&m, 1e-10)).unwrap();
        assert!(r.exponents[0] > 0.05, "{:?}", r.exponents);
        let sum: f64 = r.exponents.iter().sum();
        assert!((sum + 0.25).abs() < 1e-8, "sum {sum}"); // measured 1.6e-9
        let b = two_trajectory(&m, 100.0 * period, &x, &LyapunovOptions { n_exponents: 1, ..opts }, &Solver::dop853(&m, 1e-12)).unwrap();
        assert!((b.exponents[0] - r.exponents[0]).abs() < 3.0 * (b.stderr + r.stderr) + 0.01, "{} vs {}", b.exponents[0], r.exponents[0]);
    }

    /// The largest tangent exponent, its standard error and the steps of the unequal pair
    /// `p` turned by each of `offsets` rad (`variational::tests::turn`) after a transient.
    fn lyapunov_at_offsets(p: crate::models::Gear8Params, offsets: &[f64]) -> Vec<(f64, f64, u64)> {
        use crate::analysis::variational::tests::turn;
        use crate::integrate::NoObserver;
        use crate::solve::propagate;
        let m = crate::models::Gear8::new(p).unwrap();
        let mut x = m.static_equilibrium().unwrap().to_vec();
        let t0 = 10.0 * m.revolution_period();
        propagate(&m, 0.0, &mut x, t0, &Solver::dop853(&m, 1e-9), &mut NoObserver).unwrap();
        let opts = LyapunovOptions { interval: m.excitation_period(), n_intervals: 10, ..Default::default() };
        offsets
            .iter()
            .map(|&a| {
                let mut y = x.clone();
                turn(&m, &mut y, a);
                let r = tangent(&m, t0, &y, &opts, &Solver::dop853(&m, 1e-10)).unwrap();
                (r.exponents[0], r.stderr, r.stats.steps)
            })
            .collect()
    }

    #[test]
    fn tangent_exponent_and_cost_do_not_depend_on_the_angle_offset() {
        // without eccentricity a turn of the whole train is an exact symmetry; the
        // unequal pair at e_r = 1e-5 (periodic, no impacts) turned by 0 .. 10 rad
        let mut p = crate::analysis::variational::tests::unequal();
        (p.er, p.rho1, p.rho2) = (1e-5, 0.0, 0.0);
        let res = lyapunov_at_offsets(p, &[0.0, 0.1, 1.0, 10.0]);
        eprintln!("offsets 0, 0.1, 1, 10 rad: (exponent 1/s, stderr, steps) {res:?}");
        let (l0, e0, n0) = res[0];
        for &(l, e, n) in &res[1..] {
            // measured: exponents within 3.6e-9 1/s of each other (stderr 0.47 1/s),
            // steps 14649 .. 14651 (the difference of rhs took 1.1e6 from the same state)
            assert!((l - l0).abs() < 5e-8 && (l - l0).abs() < 0.01 * (e + e0), "{res:?}");
            assert!((n as f64) < 1.05 * n0 as f64, "steps {n} vs {n0} at no offset: {res:?}");
        }
        // the cost of the state alone: a tangent run costs about as many steps as
        // the plain integration at this rtol (~1.5e3 per period), not 1e5
        assert!(n0 < 30_000, "{res:?}");
    }
}
