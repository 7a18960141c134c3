"""Case-file loading and validation: every message names file, key, value, unit."""

from __future__ import annotations

import pytest
from conftest import ORBIT_RADIAL

from fem_tether.cases import load_case
from fem_tether.errors import CaseError
from fem_tether.model import GravityGradientTension, RotatingTension, UniformTension
from fem_tether.resources import bundled_case_paths

ROTATING = """
[case]
name = "rotating-end-mass"
description = "Rotating tether with end mass, M_T/M_E = 1"

[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 1.0e6

[tension]
model = "rotating"
spin_rate = 0.2
end_mass = 50.0
"""

HOSE = """
[case]
name = "hose-pulsating"
analyses = ["modal", "transient", "stability"]

[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 2.0e5
damping_ratio = 0.01

[tension]
model = "uniform"
value = 80.0

[fluid]
mass_per_length = 0.3
velocity = 2.0
pulsation_amplitude = 0.3
pulsation_frequency = 0.9

[transient]
duration = 600.0
initial_midspan = 0.1
modes = 4
"""


def write(tmp_path, text, name="case.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def errors_of(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(CaseError) as info:
        load_case(path)
    for message in info.value.messages:
        assert message.startswith(str(path) + ": ")
    return info.value.messages


def test_contract_examples_load(tmp_path):
    rot = load_case(write(tmp_path, ROTATING, "a.toml"))
    assert isinstance(rot.tension, RotatingTension)
    assert rot.tension.end_mass == 50.0 and rot.tension.boundary == "fixed"
    assert rot.analyses == ("modal", "perturbation")
    assert len(rot.sha256) == 64
    orb = load_case(write(tmp_path, ORBIT_RADIAL, "b.toml"))
    assert isinstance(orb.tension, GravityGradientTension)
    assert orb.tension.gm == 3.986004418e14 and orb.tension.orbit_rate is None
    hose = load_case(write(tmp_path, HOSE, "c.toml"))
    assert isinstance(hose.tension, UniformTension)
    assert hose.analyses == ("modal", "transient", "stability")
    assert hose.fluid.pulsation_frequency == 0.9 and hose.transient.modes == 4
    assert hose.solver.modes == 6


def test_misspelt_key_names_valid_ones(tmp_path):
    (msg,) = errors_of(tmp_path, ROTATING.replace("spin_rate", "spin_rat"))[:1]
    assert "tension.spin_rat = 0.2: unknown key" in msg and "did you mean 'spin_rate'" in msg
    assert "valid keys: boundary, end_mass, model, spin_rate" in msg


def test_all_errors_reported_at_once(tmp_path):
    text = ROTATING.replace("length = 100.0", "length = -1.0").replace(
        "spin_rate = 0.2", "spin_rate = nan").replace("axial_stiffness = 1.0e6",
                                                      'axial_stiffness = "stiff"')
    messages = errors_of(tmp_path, text)
    joined = "\n".join(messages)
    assert len(messages) == 3
    assert "tether.length = -1.0: expected > 0 [m]" in joined
    assert "tension.spin_rate = nan: expected a finite number [rad/s]" in joined
    assert "tether.axial_stiffness = 'stiff': expected a number [N]" in joined


def test_key_of_another_model(tmp_path):
    messages = errors_of(tmp_path, ROTATING.replace("end_mass = 50.0",
                                                    "end_mass = 50.0\nlower_radius = 7e6"))
    assert any("tension.lower_radius" in m and "tension.model = 'rotating'" in m for m in messages)


def test_mesh_too_large_for_the_dense_solver(tmp_path):
    messages = errors_of(tmp_path, ROTATING + "\n[solver]\nelements = 2000\norder = 4\n")
    assert any("solver.elements = 2000" in m and "8001 nodes" in m for m in messages)


def test_absurd_element_count(tmp_path):
    messages = errors_of(tmp_path, ROTATING + "\n[solver]\nelements = 1000000000000\n")
    assert any("solver.elements = 1000000000000: expected in 1..10000" in m for m in messages)


@pytest.mark.parametrize(
    ("edit", "fragment"),
    [
        (lambda s: s.replace('name = "rotating-end-mass"', 'name = "Bad Name"'),
         "case.name = 'Bad Name'"),
        (lambda s: s.replace("end_mass = 50.0", "end_mass = 0.0"), "tension.end_mass = 0.0"),
        (lambda s: s.replace("end_mass = 50.0", "end_mass = 50"), None),
        (lambda s: s + "\n[solver]\nmodes = 6.5\n", "solver.modes = 6.5: expected an integer"),
        (lambda s: s + "\n[solver]\nmodes = true\n", "solver.modes = true: expected an integer"),
        (lambda s: s + "\n[fluid]\nmass_per_length = 0.3\nvelocity = 1.0\n",
         "[fluid]: a [fluid] table is allowed only with tension.model = 'uniform'"),
        (lambda s: s.replace('[case]', '[case]\nanalyses = ["transient"]'),
         "'transient' does not apply to tension.model = 'rotating'"),
        (lambda s: s + "\n[solvr]\nmodes = 3\n", "unknown table (did you mean [solver]?)"),
        (lambda s: s + '\n[tolerances]\n"modal.in_plane.fem.omega_1.vs_exact" = -1.0\n',
         "expected a finite relative tolerance > 0"),
    ],
)
def test_bad_values(tmp_path, edit, fragment):
    text = edit(ROTATING)
    if fragment is None:  # integer where a float is expected is fine
        assert load_case(write(tmp_path, text)).tension.end_mass == 50.0
        return
    assert any(fragment in m for m in errors_of(tmp_path, text)), fragment


def test_perturbation_refused_for_free_tip(tmp_path):
    text = ROTATING.replace('model = "rotating"', 'model = "rotating"\nboundary = "free"')
    assert load_case(write(tmp_path, text)).analyses == ("modal",)
    text = text.replace("[case]", '[case]\nanalyses = ["modal", "perturbation"]')
    assert any("'perturbation' does not apply to tension.model = 'rotating', boundary = 'free'"
               in m for m in errors_of(tmp_path, text))


def test_pulsation_needs_frequency(tmp_path):
    text = HOSE.replace("pulsation_frequency = 0.9\n", "")
    assert any("fluid.pulsation_frequency = 0.0: expected > 0 [rad/s]" in m
               for m in errors_of(tmp_path, text))


def test_gravity_gradient_free_is_refused(tmp_path):
    text = ORBIT_RADIAL.replace('model = "gravity_gradient"',
                                'model = "gravity_gradient"\nboundary = "free"')
    assert any("not defined yet" in m for m in errors_of(tmp_path, text))


def test_toml_syntax_error_names_file(tmp_path):
    (msg,) = errors_of(tmp_path, "[case\nname = 1")
    assert "TOML syntax error" in msg


def test_missing_required(tmp_path):
    messages = errors_of(tmp_path, ROTATING.replace("mass_per_length = 0.5\n", ""))
    assert any("tether.mass_per_length: missing required key (float [kg/m])" in m
               for m in messages)


def test_bundled_cases_are_valid():
    paths = bundled_case_paths()
    assert len(paths) >= 5
    names = [load_case(p).name for p in paths]
    assert names == [p.stem for p in paths]


def test_inapplicable_analysis_gets_one_message(tmp_path):
    text = ROTATING.replace("[case]", '[case]\nanalyses = ["modal", "transient"]')
    messages = errors_of(tmp_path, text)
    assert len(messages) == 1 and "'transient' does not apply" in messages[0]
