"""Conditioning of the gravity-gradient closed forms (issue 9, item 2).

c = Omega^2 r_1^3/GM; the closed forms eqs. (18), (20), (22) carry 1/(1 - c), and a heavy
lower body (an orbiter of 1e5 kg) puts 1 - c at 1e-5..1e-8. References here: exact
rational arithmetic (``fractions``) for 1 - c and the tension, and the known-wrong printed
formulas (a check that passes them would be blind).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether import perturbation as pt
from fem_tether.analyses import perturbation as analysis
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import Check, NotVerified
from fem_tether.fem import solve_modal
from fem_tether.model import Case, GravityGradientTension, Solver, Tether
from fem_tether.tension import lower_force, orbit_rate_inextensible, rate_parameter

R_1, GM = 6.778e6, 3.986004418e14


def _case(length, rho, lower, upper, rate=None, modes=6, name="gg"):
    return Case(
        name=name,
        tether=Tether(length, rho, 1.0e7),
        tension=GravityGradientTension(lower, upper, R_1, orbit_rate=rate),
        analyses=("modal", "perturbation"),
        solver=Solver(modes=modes),
    )


#: heavy lower bodies (1 - c ~ 1e-5 .. 1e-8) and a YES2-like tether (30 km, 0.17 g/m,
#: a 6 kg capsule below a 6.5 t spacecraft)
HEAVY = {
    "orbiter-20km": _case(20000.0, 0.01, 1.0e5, 100.0),
    "orbiter-256m": _case(256.0, 0.01, 1.0e5, 10.0),
    "yes2": _case(30000.0, 0.17e-3, 6500.0, 6.0),
}


def _exact_one_minus_c(case):
    model = case.tension
    rate = Fraction(orbit_rate_inextensible(case.tether, model))
    return 1 - rate**2 * Fraction(model.lower_radius) ** 3 / Fraction(model.gm)


@pytest.mark.parametrize("name", sorted(HEAVY))
def test_one_minus_c_has_full_precision(name):
    case = HEAVY[name]
    rate = orbit_rate_inextensible(case.tether, case.tension)
    par = rate_parameter(case.tension, rate)
    exact = _exact_one_minus_c(case)
    assert abs(Fraction(par.one_minus_c) / exact - 1) <= 2**-52
    naive = 1.0 - rate**2 * R_1**3 / GM
    # the naive difference loses digits where 1 - c is small (the heavy orbiter)
    if float(exact) < 1e-6:
        assert abs(naive / float(exact) - 1.0) > 1e-12
    # eq. (18) from it: F_1 = M_1 GM/r_1^2 (1 - c), correctly rounded to a few eps
    f_1 = Fraction(case.tension.lower_mass) * Fraction(GM) / Fraction(R_1) ** 2 * exact
    assert abs(Fraction(lower_force(case.tension, rate)) / f_1 - 1) < 8 * 2**-52


@pytest.mark.parametrize("name", sorted(HEAVY))
def test_tension_from_the_top_keeps_its_digits(name):
    """Gravity against centrifugal force cancels to ~3 l/r_1 of each: evaluated in exact
    arithmetic the inextensible tension agrees to a few eps (the direct formula: 3e-9)."""
    case = HEAVY[name]
    tether, model = case.tether, case.tension
    rate = orbit_rate_inextensible(tether, model)
    x = np.linspace(0.0, tether.length, 9)
    w, gm, rho = Fraction(rate) ** 2, Fraction(model.gm), Fraction(tether.mass_per_length)
    r_2 = Fraction(model.lower_radius) + Fraction(tether.length)
    exact = []
    for xi in x:
        r = Fraction(model.lower_radius) + Fraction(float(xi))
        exact.append(
            float(
                Fraction(model.upper_mass) * (w * r_2 - gm / r_2**2)
                + rho * (w * (r_2**2 - r**2) / 2 - gm * (1 / r - 1 / r_2))
            )
        )
    assert_allclose(
        pt.gravity_gradient_tension(tether, model, x, rate),
        exact,
        rtol=16 * np.finfo(float).eps,
        atol=0,
    )


def _run(case):
    modal = AnalysisOutput("modal", {}, data=solve_modal(case))
    return analysis.run(case, {"modal": modal})


@pytest.mark.parametrize("name", sorted(HEAVY))
def test_heavy_lower_body_closed_form_checks_pass_with_stated_scale(name):
    out = _run(HEAVY[name])
    closed = [c for c in out.checks if "_vs_quadrature" in c.name]
    assert len(closed) == 7  # beta_1..6 and a_m
    for check in closed:
        assert check.kind == "verification"
        assert check.passed, (check.name, check.rel_error, check.tolerance)
        assert "eps" in check.error_model and check.scale is not None
        # the tolerance is round-off: 64 eps of the terms that cancel, nothing looser
        assert check.tolerance == pytest.approx(64 * np.finfo(float).eps)
    assert not out.not_verified


def test_printed_eq22_fails_the_check_on_a_heavy_orbiter(monkeypatch):
    """The check is not blind where its scale is large: eq. (22) as printed fails it."""
    monkeypatch.setattr(
        pt, "gravity_gradient_amplitude_integral", pt.gravity_gradient_amplitude_integral_printed
    )
    out = _run(HEAVY["orbiter-20km"])
    check = next(c for c in out.checks if c.name == "perturbation.a_m.eq22_vs_quadrature")
    assert not check.passed and check.rel_error > 1e6 * check.tolerance


def test_printed_eq20_fails_the_beta_checks_on_a_heavy_orbiter(monkeypatch):
    def printed(n, mu, big_l, c, one_minus_c=None):
        return pt.gravity_gradient_beta_printed(n, mu, big_l, c)

    monkeypatch.setattr(pt, "gravity_gradient_beta", printed)
    out = _run(HEAVY["yes2"])
    betas = [c for c in out.checks if c.name.endswith("eq20_vs_quadrature")]
    assert betas and not any(c.passed for c in betas)


def test_orbit_rate_at_keplers_rate_of_m1_is_not_verified_with_the_reason():
    """c = 1: F_1 = 0, the expansion of eqs. (17)-(22) has no reference tension; the
    analysis still runs (no division by zero) and says why the closed forms are absent."""
    rate = math.sqrt(GM / R_1**3)
    case = _case(20000.0, 0.02, 1000.0, 1000.0, rate=rate)
    assert abs(rate_parameter(case.tension, rate).one_minus_c) <= 4 * np.finfo(float).eps
    out = _run(case)
    refused = {n.name: n.reason for n in out.not_verified}
    assert "perturbation.a_m.eq22_vs_quadrature" in refused
    assert "perturbation.beta_1.eq20_vs_quadrature" in refused
    assert all("F_1" in r and "= 1" in r for r in refused.values())
    assert not [c for c in out.checks if "_vs_quadrature" in c.name]
    # the theory of the case itself (tension from the top, T(r_1) > 0) is still there
    for plane in pt.PLANES:
        omega = out.results["modal"][plane]["perturbation"]["omega"]
        assert np.all(np.isfinite(omega)) and np.all(np.diff(omega) > 0)
    with pytest.raises(ValueError, match="c = Omega"):
        pt.gravity_gradient_cubic_problem(0.8, 0.003, 1.0, one_minus_c=0.0)


@pytest.mark.parametrize("offset", [1e-9, -1e-9, 1e-6])
def test_near_keplers_rate_the_checks_stay_relative_to_their_terms(offset):
    """Just off c = 1 (either side) the closed forms are ~1/(1 - c) large; the checks
    keep passing with the round-off tolerance and stay checks (scale grows instead)."""
    rate = math.sqrt(GM / R_1**3) * (1.0 - 0.5 * offset)
    case = _case(20000.0, 0.02, 1000.0, 1000.0, rate=rate)
    out = _run(case)
    closed = [c for c in out.checks if "_vs_quadrature" in c.name]
    assert len(closed) == 7 and all(c.passed for c in closed)
    beta = next(c for c in closed if c.name == "perturbation.beta_1.eq20_vs_quadrature")
    mu, big_l = case.tether.mass / case.tension.lower_mass, case.tether.length / R_1
    assert beta.scale > 0.1 * mu * big_l / abs(offset)


def test_conditioning_of_the_rate_parameter():
    model = GravityGradientTension(1000.0, 1000.0, R_1)
    rate = 0.5 * math.sqrt(GM / R_1**3)
    par = rate_parameter(model, rate)
    assert_allclose(par.c, 0.25, rtol=4e-16)
    assert_allclose(par.conditioning, 1.0 / 0.75, rtol=4e-16)
    assert rate_parameter(model, math.sqrt(GM / R_1**3)).conditioning > 1e15


def test_tip_tension_check_is_relative_to_the_largest_tension():
    """M_T/M_E = 1e5: the tip tension is 5e4 x smaller than the root's; the FEM's error
    there (a fraction of max T, ~1e-9) is judged on that scale, stated in the check."""
    from fem_tether.analyses import modal
    from fem_tether.model import RotatingTension

    case = Case(
        name="light-tip",
        tether=Tether(100.0, 0.5, 1.0e6),
        tension=RotatingTension(0.2, 0.0005),
        analyses=("modal",),
    )
    out = modal.run(case, {})
    tip = next(c for c in out.checks if c.name == "modal.equilibrium.tip_tension.vs_integrated")
    root = next(c for c in out.checks if c.name == "modal.equilibrium.root_tension.vs_integrated")
    t_max = float(np.max(out.data.equilibrium.tension))
    assert tip.scale == pytest.approx(t_max, rel=1e-6) and root.scale == tip.scale
    assert tip.passed and root.passed
    assert t_max > 1e4 * tip.reference
    # relative to the tip tension itself the same (correct) FEM tension was a false alarm
    assert abs(tip.value - tip.reference) / tip.reference > 1e-7
    # and a tension error of 1e-6 of max T is still caught
    assert isinstance(tip, Check) and not isinstance(tip, NotVerified)
    assert tip.tolerance < 1e-6
