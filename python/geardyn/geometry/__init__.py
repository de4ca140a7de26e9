"""Spur and helical gear geometry and the mesh stiffness and transmission error it implies.

- `GearPair` (involute.py): radii, working pressure angle, path of contact, contact ratios
  (eps_alpha; helical: eps_beta, eps_gamma), single/double zones, backlash, undercut (allowed
  when slight, with an `UndercutWarning`) and tip-interference checks;
- `iso6336` (iso6336.py): ISO 6336-1 method B, c', c_gamma_alpha and c_gamma_beta (spur and helical);
- `sliced_stiffness`, `helical_transmission_error` (helical.py): a helical pair's mesh stiffness
  and loaded TE by slicing the face width;
- `mesh_stiffness` (potential_energy.py): the time-varying mesh stiffness by the potential
  energy method, healthy or with a `Crack` / `Spall` (faults.py) on one tooth;
- `loaded_transmission_error` (transmission_error.py): the quasi-static TE under a torque,
  with `TipRelief`.
Formulas and sources: docs/geometry.md.
"""

from .faults import Crack, Spall, TipRelief
from .helical import SlicedStiffness, helical_transmission_error, sliced_stiffness
from .involute import GearPair, UndercutWarning, inv, inv_inverse
from .iso6336 import Iso6336Stiffness, iso6336
from .potential_energy import StiffnessCurve, mesh_stiffness, pair_stiffness, tooth_compliance

__all__ = ["Crack", "GearPair", "Iso6336Stiffness", "SlicedStiffness", "Spall", "StiffnessCurve", "TipRelief",
           "UndercutWarning", "helical_transmission_error", "inv", "inv_inverse", "iso6336", "mesh_stiffness",
           "pair_stiffness", "sliced_stiffness", "tooth_compliance"]
