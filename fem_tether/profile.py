"""Property profile of a non-uniform tether: rho(s), EA(s), EI(s) and the point masses.

Pure functions of a :class:`~fem_tether.model.Tether` (per unstretched coordinate s).
A uniform tether is one section of the ``[tether]`` values; a sectioned one follows its
``sections`` (piecewise linear rho and EA, piecewise constant EI, jumps allowed at the
section ends). :func:`breakpoints` lists where the data may jump (section ends and point
masses): the FEM puts element boundaries there, the exact references split there.
"""

from __future__ import annotations

import numpy as np

from fem_tether.model import Section, Tether

__all__ = [
    "breakpoints",
    "sections_of",
    "mass_per_length_at",
    "axial_stiffness_at",
    "bending_stiffness_at",
    "max_bending_stiffness",
    "total_mass",
    "compliance",
]


def sections_of(tether: Tether) -> tuple[Section, ...]:
    """The tether's sections; a uniform tether is one section of its own values."""
    if tether.sections:
        return tether.sections
    return (Section(tether.length, tether.mass_per_length),)


def _starts(tether: Tether) -> np.ndarray:
    lengths = np.array([sec.length for sec in sections_of(tether)], dtype=float)
    return np.concatenate([[0.0], np.cumsum(lengths)])


def breakpoints(tether: Tether) -> np.ndarray:
    """Interior s [m] where the data may jump: section ends and point masses, ascending."""
    ends = _starts(tether)[1:-1]
    masses = np.array([pm.position for pm in tether.point_masses], dtype=float)
    return np.unique(np.concatenate([ends, masses]))


def _piecewise(tether: Tether, s, start_value, end_value) -> np.ndarray:
    s = np.asarray(s, dtype=float)
    sections = sections_of(tether)
    starts = _starts(tether)
    index = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, len(sections) - 1)
    out = np.empty_like(s)
    for k, sec in enumerate(sections):
        here = index == k
        a, b = start_value(sec), end_value(sec)
        t = (s[here] - starts[k]) / sec.length
        out[here] = a + (b - a) * t if b != a else a
    return out


def mass_per_length_at(tether: Tether, s) -> np.ndarray:
    """rho(s) [kg/m]; at a section end, the value of the section that starts there."""
    return _piecewise(tether, s, lambda sec: sec.mass_per_length, lambda sec: sec.end_density)


def axial_stiffness_at(tether: Tether, s) -> np.ndarray:
    """EA(s) [N] (a section without its own EA takes the ``[tether]`` value)."""

    def start(sec):
        return tether.axial_stiffness if sec.axial_stiffness is None else sec.axial_stiffness

    def end(sec):
        return start(sec) if sec.axial_stiffness_end is None else sec.axial_stiffness_end

    return _piecewise(tether, s, start, end)


def bending_stiffness_at(tether: Tether, s) -> np.ndarray:
    """EI(s) [N m^2] (piecewise constant)."""

    def value(sec):
        return tether.bending_stiffness if sec.bending_stiffness is None else sec.bending_stiffness

    return _piecewise(tether, s, value, value)


def max_bending_stiffness(tether: Tether) -> float:
    """Largest EI along the tether [N m^2] (``[tether]`` or a section's own): > 0 means
    the tether is a beam somewhere."""
    return float(
        max(
            tether.bending_stiffness if sec.bending_stiffness is None else sec.bending_stiffness
            for sec in sections_of(tether)
        )
    )


def total_mass(tether: Tether) -> float:
    """Mass of the tether and its point masses [kg]."""
    return float(
        sum(sec.mass for sec in sections_of(tether)) + sum(pm.mass for pm in tether.point_masses)
    )


def compliance(tether: Tether) -> float:
    """int_0^L ds / EA(s) [m/N], exact for the piecewise linear EA (a uniform tether:
    L / EA): the support offset of a dead tension T is T times this."""
    total = 0.0
    for sec in sections_of(tether):
        a = tether.axial_stiffness if sec.axial_stiffness is None else sec.axial_stiffness
        b = a if sec.axial_stiffness_end is None else sec.axial_stiffness_end
        if b == a:
            total += sec.length / a
        else:  # int ds / (a + (b - a) s / l)
            total += sec.length * np.log(b / a) / (b - a)
    return float(total)
