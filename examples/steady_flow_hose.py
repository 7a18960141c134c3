"""A hose with steady flow: frequencies fall with the flow speed until divergence.

A fluid line (rho_T = 0.5 kg/m, rho_F = 0.3 kg/m, T = 40 N, EA = 1e5 N, L = 100 m, ends
held) at several speeds c: the FEM's gyroscopic eigenproblem against the exact string with
flow, omega_n = n pi (p - rho_F c^2) / (L sqrt((rho_F + rho_T) p - rho_F rho_T c^2)),
p = T / (1 + T/EA). At the divergence speed sqrt(p / rho_F) the line buckles: a case at
12 m/s has no solution (``result.solved`` False, ``result.message`` says why).

Cases built in Python and varied with ``dataclasses.replace``; computed at import
(``tests/test_examples.py`` checks the numbers); ``python examples/steady_flow_hose.py``
prints them and plots omega_1 against c.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import fem_tether as ft

LENGTH, RHO_T, EA, TENSION, RHO_F = 100.0, 0.5, 1.0e5, 40.0, 0.3  # m, kg/m, N, N, kg/m
SPEEDS = (0.0, 2.5, 5.0, 7.5, 10.0)  # m/s, below divergence
TOO_FAST = 12.0  # m/s, beyond it

base = ft.Case(
    name="hose",
    tether=ft.Tether(LENGTH, RHO_T, EA),
    tension=ft.UniformTension(TENSION),
    fluid=ft.Fluid(RHO_F, 0.0),
    analyses=("modal",),
)
results = {c: ft.solve_case(dataclasses.replace(base, fluid=ft.Fluid(RHO_F, c))) for c in SPEEDS}
assert all(r.passed for r in results.values())
omega = np.array([results[c].modal.in_plane.omega for c in SPEEDS])  # [speed, mode] rad/s
divergence_speed = math.sqrt(TENSION / (1.0 + TENSION / EA) / RHO_F)  # m/s

beyond = ft.solve_case(dataclasses.replace(base, fluid=ft.Fluid(RHO_F, TOO_FAST)))
assert not beyond.solved and beyond.exit_code == 3

if __name__ == "__main__":
    import matplotlib.pyplot as plt

    for c, row in zip(SPEEDS, omega, strict=True):
        print(f"c = {c:4.1f} m/s: omega = " + ", ".join(f"{w:.6f}" for w in row[:4]) + " ... rad/s")
    print(f"divergence speed {divergence_speed:.4f} m/s; at {TOO_FAST} m/s: {beyond.message}")
    fig, ax = plt.subplots()
    ax.plot(SPEEDS, omega[:, 0], "o-", label="omega_1 (FEM)")
    ax.axvline(divergence_speed, color="k", ls="--", label="divergence")
    ax.set_xlabel("flow speed c [m/s]")
    ax.set_ylabel("omega_1 [rad/s]")
    ax.legend()
    plt.show()
