"""Runs of a model and their analysis: the layer above the parameters and below the sweeps.

- `simulate`: time integration (`geardyn.simulate`, `geardyn.static_equilibrium`);
- `analyze`: the steady state of one operating point, its Poincare section, spectrum,
  Lyapunov exponents and class (`geardyn.analyze`, `steady_state`, `poincare`, `lyapunov`);
- `spectrum`: amplitude spectra of signals and trajectories (`geardyn.spectrum`);
- `modes`: modal analysis of a gear train and the Campbell diagram's data
  (`geardyn.modes`, `geardyn.campbell`);
- `classify`: the motion class of a steady state;
- `chaos01`: the 0-1 test for chaos (`geardyn.zero_one_test`);
- `portrait`: dense stretches of a steady state for figures, a channel's phase-plane partner;
- `timescales`: defaults from a system's own time scales, the cost of a run;
- `response`: the response measures of a steady state (dynamic factor, bearing loads);
- `trajectory`: a run's record (`geardyn.Trajectory`);
- `drift`: rigid-body drift and the operating point (`geardyn.operating_point`, `geardyn.DriftWarning`);
- `runup`: run-up and run-down with order maps (`geardyn.runup`);
- `damped`: the damped eigenvalues of a gear train's linearization;
- `unbalance`: the steady unbalance response against speed (`geardyn.unbalance_response`);
- `periodic/`: periodic orbits by shooting and harmonic balance, and their continuation
  (`geardyn.periodic_orbit`, `geardyn.harmonic_balance`, `geardyn.continuation`).

The public names are those of `geardyn`; this package re-exports nothing, so
`geardyn.analysis.simulate`, `geardyn.analysis.spectrum`, `geardyn.analysis.modes` and
`geardyn.analysis.runup` are the modules (`geardyn.simulate`, ... are the functions).
"""
