"""geardyn: nonlinear dynamics of geared rotor-bearing systems.

A Rust core (models, event-accurate integrators) under a Python API::

    import geardyn
    p = geardyn.presets.zhou2015().replace(er=4.8e-5)
    traj = geardyn.simulate(p, revolutions=50, transient_revolutions=200)
    traj["y1"], traj.delta, traj.mesh_force
"""

from __future__ import annotations

from . import presets
from ._core import __version__
from .errors import (BlowUpError, ChatteringError, ConvergenceError, DriftWarning, GeardynError, GeardynWarning,
                     IntegrationError, Interrupted, OutputTooLarge, ParameterError, StepSizeError, TooManyStepsError)
from .params import GearParams, RattleParams, SdofParams, load_params
from .model import model_info
from .system import System, load_system
from .analysis.simulate import simulate, static_equilibrium
from .analysis.trajectory import Trajectory
from .analysis.analyze import analyze, lyapunov, poincare, steady_state
from .sweep.store import open_sweep
from .sweep.verify import verify
from .store_verify import StoreDamaged, VerifyReport
from .store_lock import StoreLocked
from .atomic import OutputExists
from .reproduce import reproduce
from .analysis.spectrum import Peak, Spectrum, amplitude_spectrum, spectrum
from .analysis.chaos01 import ZeroOneResult, zero_one_test
from .analysis.drift import operating_point
from .analysis.periodic import PeriodicOrbit, continuation, open_continuation, periodic_orbit
from .analysis.modes import Campbell, Modes, campbell, modes
from .analysis.runup import runup
from .analysis.unbalance import UnbalanceResponse, unbalance_response
from .analysis.periodic.harmonic_balance import HarmonicBalanceOrbit, harmonic_balance

# Bound last: the name `geardyn.sweep` is the function, while the package of the
# same name (geardyn/sweep/) is reached by its submodules' full names
# (`geardyn.sweep.run`, `geardyn.sweep.store`, ...), which the import system finds
# in sys.modules. Everything above has loaded that package already, so no later
# import rebinds this name.
from .sweep.run import sweep  # noqa: E402

__all__ = [
    "__version__",
    "presets",
    "GearParams",
    "SdofParams",
    "RattleParams",
    "load_params",
    "System",
    "load_system",
    "simulate",
    "static_equilibrium",
    "model_info",
    "Trajectory",
    "analyze",
    "lyapunov",
    "poincare",
    "steady_state",
    "sweep",
    "open_sweep",
    "verify",
    "VerifyReport",
    "StoreDamaged",
    "StoreLocked",
    "OutputExists",
    "reproduce",
    "Spectrum",
    "Peak",
    "amplitude_spectrum",
    "spectrum",
    "zero_one_test",
    "ZeroOneResult",
    "GeardynError",
    "ParameterError",
    "IntegrationError",
    "BlowUpError",
    "StepSizeError",
    "TooManyStepsError",
    "ChatteringError",
    "ConvergenceError",
    "periodic_orbit",
    "harmonic_balance",
    "HarmonicBalanceOrbit",
    "continuation",
    "open_continuation",
    "PeriodicOrbit",
    "Interrupted",
    "OutputTooLarge",
    "GeardynWarning",
    "DriftWarning",
    "operating_point",
    "modes",
    "Modes",
    "campbell",
    "Campbell",
    "unbalance_response",
    "UnbalanceResponse",
    "runup",
]
