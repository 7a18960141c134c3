"""Independent evidence for the errata of the paper's eq. (27) (validation/errata/galerkin.toml):
Exudyn's ALE cable (not our equations) against the Galerkin model with the corrected
and with the printed coefficients. Exudyn derives the flow terms from its own moving-mass
kinetics, so agreement with one version and not the other decides between them.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from fem_tether import exudyn_models, galerkin, signals
from fem_tether.model import Case, Fluid, Tether, Transient, UniformTension

L, RHO, EA, T = 100.0, 0.5, 1.0e6, 100.0


def _galerkin_history(model, case: Case) -> np.ndarray:
    t = np.linspace(0.0, case.transient.duration, case.transient.samples)
    y0 = galerkin.initial_state(model, case.transient.initial_midspan)
    sol = solve_ivp(model.rhs, (0.0, t[-1]), y0, method="DOP853", t_eval=t, rtol=1e-10, atol=1e-13)
    assert sol.status == 0
    return model.midspan(sol.y[: model.modes])


def _model(case: Case, modes: int):
    return galerkin.GalerkinModel.from_params(galerkin.FlowParameters.from_case(case), modes)


@pytest.mark.exudyn
def test_gyroscopic_term_acts_on_the_other_modes_velocities():
    """Printed eq. (27): ... sum_n [2rn/(r^2 - n^2)] v_r' (a diagonal term);
    corrected: v_n' (skew coupling). Steady flow, undamped."""
    case = Case(
        name="f",
        tether=Tether(L, RHO, EA),
        tension=UniformTension(T),
        fluid=Fluid(0.25, 5.0),
        transient=Transient(duration=100.0, initial_midspan=0.01, modes=8, samples=1001),
    )
    exu = exudyn_models.simulate_uniform(case).midspan
    model = _model(case, 8)
    printed = dataclasses.replace(model, gyroscopic=np.diag(model.gyroscopic.sum(axis=1)))
    corrected_rms = signals.normalised_rms_difference(exu, _galerkin_history(model, case))
    printed_rms = signals.normalised_rms_difference(exu, _galerkin_history(printed, case))
    assert corrected_rms < 2e-2
    assert printed_rms > 0.5


@pytest.mark.exudyn
def test_cdot_term_has_the_squared_denominator():
    """Printed eq. (27): 8 n^3 r / (n^2 - r^2); corrected: / (n^2 - r^2)^2. Pulsating
    flow in the lambda = 0.7 rad/s instability: the growth rate decides."""
    case = Case(
        name="p",
        tether=Tether(L, RHO, EA),
        tension=UniformTension(T),
        fluid=Fluid(0.5, 8.0, 0.4, 0.7),
        transient=Transient(duration=240.0, initial_midspan=0.001, modes=8, samples=2001),
    )
    window = 4.0 * math.pi / 0.7
    exu = exudyn_models.simulate_uniform(case, elements=32)
    rate_exu = signals.windowed_growth_rate(exu.t, exu.midspan, window)
    model = _model(case, 8)
    n = np.arange(1, 9)
    r, m = n[:, None], n[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        a_printed = np.where((r + m) % 2 == 1, 8.0 * m**3 * r / (m**2 - r**2), 0.0)
    scale = model.acceleration[0, 1] / (8.0 * 2**3 * 1 / (2**2 - 1) ** 2)
    printed = dataclasses.replace(model, acceleration=scale * a_printed)
    t = exu.t
    rate_corrected = signals.windowed_growth_rate(t, _galerkin_history(model, case), window)
    rate_printed = signals.windowed_growth_rate(t, _galerkin_history(printed, case), window)
    # 8 corrected modes: truncation only (measured +23 %; 32 modes: 0.2 %)
    assert_allclose(rate_corrected, rate_exu, rtol=0.3)
    assert abs(rate_printed / rate_exu - 1) > 0.5
