"""Runs of a model and their analysis: the layer above the parameters and below the sweeps.

A run:
- `simulate`: time integration (`geardyn.simulate`, `geardyn.static_equilibrium`);
- `trajectory`: a run's record (`geardyn.Trajectory`);
- `drift`: rigid-body drift and the operating point (`geardyn.operating_point`, `geardyn.DriftWarning`);
- `timescales`: defaults from a system's own time scales, the cost of a run.

One operating point's steady state:
- `analyze`: its Poincare section, spectrum, Lyapunov exponents and class
  (`geardyn.analyze`, `steady_state`, `poincare`, `lyapunov`);
- `classify`: the motion class from numbers a reviewer can check;
- `chaos01`: the 0-1 test for chaos (`geardyn.zero_one_test`);
- `spectrum`: amplitude spectra of signals and trajectories (`geardyn.spectrum`);
- `portrait`: dense stretches of a steady state for figures, a channel's phase-plane partner;
- `response`: the response measures (dynamic factor, bearing loads).

A gear train's linearization and speed:
- `modes`: modal analysis and the Campbell diagram's data (`geardyn.modes`, `geardyn.campbell`);
- `damped`: the damped eigenvalues;
- `unbalance`: the steady unbalance response against speed (`geardyn.unbalance_response`);
- `runup`: run-up and run-down with order maps (`geardyn.runup`).

Periodic orbits:
- `periodic/`: shooting and harmonic balance, and the continuation of branches with its store
  (`geardyn.periodic_orbit`, `geardyn.harmonic_balance`, `geardyn.continuation`).

The public names are those of `geardyn`; this package re-exports nothing, so
`geardyn.analysis.simulate`, `geardyn.analysis.spectrum`, `geardyn.analysis.modes` and
`geardyn.analysis.runup` are the modules (`geardyn.simulate`, ... are the functions).
"""
