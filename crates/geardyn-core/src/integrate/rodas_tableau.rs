//! Coefficients of RODAS, the stiffly accurate, L-stable Rosenbrock method of
//! order 4 (embedded order 3) with a dense output of order 3 (Hairer & Wanner,
//! Solving ODEs II, 2nd ed. 1996, Sec. VI.4, the method RODAS of the code
//! `rodas.f`), in the transformed variables `u_i` of that section: with
//! `E = I / (h GAMMA) - J`,
//!
//! `E u_i = f(t + C[i] h, y + sum_j A[i][j] u_j) + sum_j (CC[i][j] / h) u_j + D[i] h df/dt`,
//!
//! `y_new = y + sum_j A[5][j] u_j + u_5` (stiffly accurate: the last stage's
//! argument plus `u_5`), error estimate `u_5`, dense output
//! `y(t + theta h) = (1 - theta) y + theta (y_new + (1 - theta) (q1 + theta q2))`
//! with `q1 = sum_j H[0][j] u_j` and `q2 = sum_j H[1][j] u_j`.
//! The tests of [`super::rodas`] check the orders (4 for the step, 3 for the
//! dense output) and the L-stability against these numbers.

/// Stages.
pub const STAGES: usize = 6;

/// The diagonal coefficient gamma.
pub const GAMMA: f64 = 0.25;

/// Nodes `c_i` (fractions of the step).
pub const C: [f64; STAGES] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];

/// Coefficients `gamma_i` of `h df/dt` (row sums of the method's Gamma).
pub const D: [f64; STAGES] = [0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0];

/// `a_ij` of the stage arguments (strictly lower triangular).
pub const A: [[f64; STAGES]; STAGES] = [
    [0.0; STAGES],
    [1.544, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0, 0.0],
    [3.314825187068521, 2.896124015972201, 0.9986419139977817, 0.0, 0.0, 0.0],
    [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.687886036105895, 0.0, 0.0],
    [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.687886036105895, 1.0, 0.0],
];

/// `c_ij` of the stage right-hand sides (strictly lower triangular).
pub const CC: [[f64; STAGES]; STAGES] = [
    [0.0; STAGES],
    [-5.6688, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0, 0.0],
    [-0.1073529058151375, -9.594562251023355, -20.47028614809616, 0.0, 0.0, 0.0],
    [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.7089089320616, 0.0, 0.0],
    [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136, -6.058818238834054, 0.0],
];

/// The dense output's two combinations of the stages.
pub const H: [[f64; STAGES]; 2] = [
    [10.12623508344586, -7.487995877610167, -34.80091861555747, -7.992771707568823, 1.025137723295662, 0.0],
    [-0.6762803392801253, 6.087714651680015, 16.43084320892478, 24.76722511418386, -6.594389125716872, 0.0],
];
