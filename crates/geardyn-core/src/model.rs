//! The model trait: what an integrator needs to know about a system.
//!
//! A model is a vector field that is smooth *within a mode*. A mode is made of
//! the sign pattern of all switching functions (one bit per function, e.g.
//! `delta_j - b_j` and `delta_j + b_j` for every backlash mesh j; the models
//! read the contact state of each mesh from it) and a time phase (which piece
//! of a piecewise-in-time excitation such as a rectangular mesh stiffness is
//! active). At most [`MAX_SWITCH`] switching functions. An accurate
//! integrator freezes the mode over a step, cuts the step where a switching
//! function changes sign (a state event) and lands exactly on the known time
//! breaks, so that every step sees a smooth vector field.

/// Most switching functions of a model: the sign pattern of a [`Mode`] is a
/// `u64`. The integrators refuse a model with more when a run starts.
pub const MAX_SWITCH: usize = 64;

/// The frozen mode of a step: the tracked signs of the switching functions and
/// the time phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Mode {
    /// Sign pattern of the switching functions: bit `i` is set when `g_i > 0`
    /// (`g_i == 0` counts as not above). Models without switching functions use 0.
    pub signs: u64,
    /// Index of the piece of a piecewise-in-time excitation (0 if none).
    pub phase: u32,
}

impl Mode {
    /// Whether switching function `i` is on its positive side (`g_i > 0`).
    #[inline]
    pub fn above(self, i: usize) -> bool {
        self.signs >> i & 1 == 1
    }

    /// The sign pattern of `above` (`above[i]`: `g_i > 0`; at most [`MAX_SWITCH`] entries).
    #[inline]
    pub fn signs_of(above: impl IntoIterator<Item = bool>) -> u64 {
        above.into_iter().enumerate().fold(0, |s, (i, a)| s | (u64::from(a) << i))
    }

    /// The mode of switching-function values `g` (each `g_i > 0` sets its bit) at the time
    /// phase `phase`: what [`Model::mode_at`] reads from a state.
    #[inline]
    pub fn of(g: &[f64], phase: u32) -> Self {
        Self { signs: Self::signs_of(g.iter().map(|&v| v > 0.0)), phase }
    }

    /// The same mode with the sign of switching function `i` flipped.
    #[inline]
    pub fn flipped(self, i: usize) -> Self {
        Self { signs: self.signs ^ (1 << i), phase: self.phase }
    }
}

/// A dynamical system `dx/dt = f(t, x, mode)`.
pub trait Model: Send + Sync {
    /// Number of state variables.
    fn dim(&self) -> usize;

    /// Number of switching functions (0 for a smooth model).
    fn n_switch(&self) -> usize {
        0
    }

    /// Right-hand side in a fixed mode. Must not allocate.
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]);

    /// Values of the switching functions; a sign change marks a change of mode.
    fn switching(&self, _t: f64, _x: &[f64], _g: &mut [f64]) {}

    /// Switching functions and their time derivatives along the flow, if the
    /// model can give them cheaply (returns false otherwise, the default).
    /// Integrators use the rates to screen each step for crossings with a
    /// cubic Hermite model of every `g_i` instead of sampling the state.
    fn switching_rates(&self, _t: f64, _x: &[f64], _g: &mut [f64], _gdot: &mut [f64]) -> bool {
        false
    }

    /// The contact surface that switching function `i` belongs to (e.g. the
    /// mesh whose backlash it bounds). Chattering is detected per surface:
    /// events on different surfaces never add up to a chatter. Default: `i`
    /// (every function its own surface).
    fn contact_surface(&self, i: usize) -> usize {
        i
    }

    /// Piece of the piecewise-in-time excitation active at time `t`
    /// (right-continuous: at a break, the new piece).
    fn time_phase(&self, _t: f64) -> u32 {
        0
    }

    /// The first instant strictly after `t` (by more than a few ulps) at which the
    /// excitation is discontinuous in time; `f64::INFINITY` if none.
    fn next_time_break(&self, _t: f64) -> f64 {
        f64::INFINITY
    }

    /// The span of time `(start, end)` (s) the model is defined on: a model driven
    /// by a time series (a measured torque history) has no excitation outside its
    /// samples, and the integrators refuse a run that leaves it. Default: all time.
    fn time_span(&self) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }

    /// Natural absolute scale of each state component, used to build default
    /// absolute tolerances and divergence norms. Defaults to 1.
    fn state_scale(&self, scale: &mut [f64]) {
        scale.iter_mut().for_each(|s| *s = 1.0);
    }

    /// Jacobian-vector product `out = J(t, x; mode) v` of [`Model::rhs`] in the
    /// frozen `mode`, in closed form. Returns false (the default) if the model
    /// has none; the variational equations then use a directional difference of
    /// `rhs`. Must not allocate.
    fn jvp(&self, _t: f64, _x: &[f64], _mode: Mode, _v: &[f64], _out: &mut [f64]) -> bool {
        false
    }

    /// Whether the variational equations should take [`Model::jvp`] at every
    /// state (true) rather than only where the state is large (false, the
    /// default: the directional difference below
    /// [`crate::analysis::variational::EXACT_ABOVE_SCALES`] state scales). A
    /// model whose forces cancel among stiff elements (a flexible shaft turning
    /// nearly rigidly) loses digits in the difference at any state size.
    fn jvp_everywhere(&self) -> bool {
        false
    }

    /// Names of the state components.
    fn state_names(&self) -> Vec<String> {
        (0..self.dim()).map(|i| format!("x{i}")).collect()
    }

    /// Names of derived observables (e.g. `delta`, `mesh_force`).
    fn observable_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Derived observables at a state (mode taken from the state itself).
    fn observe(&self, _t: f64, _x: &[f64], _out: &mut [f64]) {}

    /// Right-hand side with the mode read from the state itself (the plain
    /// piecewise form of fixed-step codes). Models may override it to share
    /// work between the switching functions and the force law.
    #[inline]
    fn rhs_plain(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let mode = self.mode_at(t, x);
        self.rhs(t, x, mode, dx);
    }

    /// Called by the event-locating integrators right after a state event of
    /// switching function `i`, before the step restarts in mode `after`.
    /// Wrappers such as the variational equations apply the saltation matrix
    /// here. Default: nothing (the state itself is continuous).
    fn apply_event(&self, _t: f64, _x: &mut [f64], _i: usize, _before: Mode, _after: Mode) {}

    /// Removes from a difference or tangent vector its components along the
    /// neutral directions of the model (e.g. the free rotation of a whole gear
    /// train and its rate), so that divergence is measured in the reduced
    /// coordinates. Default: nothing.
    fn remove_neutral(&self, _v: &mut [f64]) {}

    /// Gradient of switching function `i` with respect to the state (into
    /// `grad`) and its explicit time derivative (returned). Default: central
    /// finite differences on the state scale (models up to 64 states).
    fn switching_gradient(&self, t: f64, x: &[f64], i: usize, grad: &mut [f64]) -> f64 {
        let n = self.dim();
        let m = self.n_switch();
        assert!(n <= 64 && m <= MAX_SWITCH && i < m, "switching_gradient: unsupported size");
        let mut scale = [0.0f64; 64];
        self.state_scale(&mut scale[..n]);
        let mut xp = [0.0f64; 64];
        xp[..n].copy_from_slice(x);
        let (mut gp, mut gm) = ([0.0f64; MAX_SWITCH], [0.0f64; MAX_SWITCH]);
        for j in 0..n {
            let h = 1e-6 * scale[j].max(1e-300);
            xp[j] = x[j] + h;
            self.switching(t, &xp[..n], &mut gp[..m]);
            xp[j] = x[j] - h;
            self.switching(t, &xp[..n], &mut gm[..m]);
            xp[j] = x[j];
            grad[j] = (gp[i] - gm[i]) / (2.0 * h);
        }
        // time step of a fallback without knowledge of the model's time scale
        let ht = 1e-8 * (1.0 + t.abs());
        self.switching(t + ht, x, &mut gp[..m]);
        self.switching(t - ht, x, &mut gm[..m]);
        (gp[i] - gm[i]) / (2.0 * ht)
    }

    /// Mode of a state, read from the state itself (signs of the switching
    /// functions, time phase at `t`). Allocation-free (up to [`MAX_SWITCH`]
    /// switching functions).
    fn mode_at(&self, t: f64, x: &[f64]) -> Mode {
        let n = self.n_switch();
        assert!(n <= MAX_SWITCH, "a model has at most {MAX_SWITCH} switching functions, this one {n}");
        if n == 0 {
            Mode { signs: 0, phase: self.time_phase(t) }
        } else if n <= 8 {
            // the common small case without clearing the whole buffer
            let mut g = [0.0f64; 8];
            self.switching(t, x, &mut g[..n]);
            Mode::of(&g[..n], self.time_phase(t))
        } else {
            let mut g = [0.0f64; MAX_SWITCH];
            self.switching(t, x, &mut g[..n]);
            Mode::of(&g[..n], self.time_phase(t))
        }
    }
}
