"""A taut string through the Python API, compared with its exact frequencies.

A tether of unstretched length L held at both ends with tension T: the cable FEM's
stretched string has the exact frequencies omega_n = (n pi / L) sqrt(T / (rho (1 + T/EA)))
(the supports are L (1 + T/EA) apart, rho is per unstretched length).

Computed at import (``tests/test_examples.py`` imports it and checks the numbers);
``python examples/taut_string.py`` also prints a table and plots the first mode shapes.
"""

from __future__ import annotations

import numpy as np

import fem_tether as ft

LENGTH = 100.0  # m, unstretched
RHO = 0.5  # kg/m
EA = 1.0e6  # N
TENSION = 100.0  # N
MODES = 8

case = ft.Case(
    name="taut",
    tether=ft.Tether(LENGTH, RHO, EA),
    tension=ft.UniformTension(TENSION),
    solver=ft.Solver(modes=MODES),
)
result = ft.solve_case(case)  # validated like a case file, solved in memory
assert result.passed, result.message

n = np.arange(1, MODES + 1)
omega = result.modal.in_plane.omega  # rad/s
omega_out = result.modal.out_of_plane.omega
exact = n * np.pi / LENGTH * np.sqrt(TENSION / (RHO * (1.0 + TENSION / EA)))

if __name__ == "__main__":
    import matplotlib.pyplot as plt

    print(f"{'n':>3} {'FEM [rad/s]':>16} {'exact [rad/s]':>16} {'rel. error':>11}")
    for k, w, e in zip(n, omega, exact, strict=True):
        print(f"{k:3d} {w:16.12f} {e:16.12f} {abs(w - e) / e:11.2e}")
    print(f"{sum(c.passed for c in result.checks)}/{len(result.checks)} checks passed")
    modes = result.modal.in_plane
    fig, ax = plt.subplots()
    for k in range(3):
        ax.plot(modes.s, modes.shapes[k], label=f"mode {k + 1}, {omega[k]:.4f} rad/s")
    ax.set_xlabel("s [m]")
    ax.set_ylabel("w / max|w| [-]")
    ax.legend()
    plt.show()
