"""Readable names of the paper's claims and the paper's own numbers, for the report.

Keyed by the claim ids of `claims.CLAIMS`; a claim missing here is shown by its id
and its text."""

from __future__ import annotations

#: claim id -> (readable name, what the paper says, with its numbers)
NAMES: dict[str, tuple[str, str]] = {
    "4a": ("8-DOF vibrates more than 2-DOF", "8-DOF amplitudes larger than the 2-DOF model's (Fig. 4, 4000 r/min)"),
    "5a": ("f_r then f_m dominate at small e_r", "f_r largest, f_m second for e_r in 0-7 um (800 r/min)"),
    "5b": ("Quasi-periodic at small e_r", "quasi-periodic for e_r in 0-7 um (800 r/min)"),
    "5c": ("nT-periodic at moderate e_r", "nT-periodic for e_r in 7-32 um (800 r/min)"),
    "5d": ("Chaos at large e_r (800 r/min)", "chaotic for e_r in 32-50 um: onset at 32 um"),
    "5e": ("f_m amplitude grows with e_r", "amplitudes of f_m and f_r increase markedly with e_r"),
    "6a": ("Chaos at e_r = 48 um", "chaotic at e_r = 48 um, 800 r/min (Fig. 6)"),
    "7a": ("Chaos at large e_r (600 r/min)", "chaotic for e_r in 32-50 um at 600 r/min"),
    "8a": ("Chaos at large e_r (1000 r/min)", "chaotic for e_r in 35-50 um at 1000 r/min"),
    "578a": ("Amplitude grows with speed (e_r sweeps)", "amplitude increases from 600 to 800 to 1000 r/min"),
    "578b": ("Chaotic region narrows with speed (e_r sweeps)", "chaotic region narrows from 600 to 800 to 1000 r/min"),
    "9a": ("f_m dominates at small T_r", "f_m largest for T_r in 0-120 N m (500 r/min)"),
    "9b": ("Quasi-periodic at small T_r", "quasi-periodic for T_r in 0-120 N m (500 r/min)"),
    "9c": ("Chaos at moderate T_r", "chaotic for T_r in 120-560 N m (500 r/min)"),
    "9d": ("f_r overtakes f_m at T_r = 325 N m", "f_r amplitude exceeds f_m from T_r = 325 N m"),
    "9e": ("nT-periodic windows at large T_r", "nT-periodic for T_r in 560-610 and 670-780 N m"),
    "9f": ("f_r amplitude grows with T_r (500 r/min)", "f_r amplitude increases with T_r"),
    "10a": ("nT-periodic at T_r = 600 N m", "nT-periodic at T_r = 600 N m, 500 r/min (Fig. 10)"),
    "10b": ("f_r then f_m at T_r = 600 N m", "f_r largest, f_m second at T_r = 600 N m"),
    "11a": ("f_r amplitude grows with T_r (200 r/min)", "f_r amplitude increases with T_r at 200 r/min"),
    "12a": ("f_r amplitude grows with T_r (1500 r/min)", "f_r amplitude increases with T_r at 1500 r/min"),
    "91112a": ("Chaos easier at low speed (T_r sweeps)", "chaotic region shrinks from 200 to 500 to 1500 r/min"),
    "91112b": ("Amplitude grows with speed (T_r sweeps)", "amplitude increases from 200 to 500 to 1500 r/min"),
}


def name(claim_id: str) -> str:
    return NAMES.get(claim_id, (f"Claim {claim_id}", ""))[0]


def paper_says(claim_id: str, text: str) -> str:
    return NAMES.get(claim_id, ("", text))[1] or text


__all__ = ["NAMES", "name", "paper_says"]
