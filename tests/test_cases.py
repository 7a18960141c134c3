"""Case-file loading and validation: every message names file, key, value, unit."""

from __future__ import annotations

import pytest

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


def test_contract_examples_load(tmp_path, orbit_radial):
    rot = load_case(write(tmp_path, ROTATING, "a.toml"))
    assert isinstance(rot.tension, RotatingTension)
    assert rot.tension.end_mass == 50.0 and rot.tension.boundary == "fixed"
    assert rot.analyses == ("modal", "perturbation")
    assert len(rot.sha256) == 64
    orb = load_case(write(tmp_path, orbit_radial, "b.toml"))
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
    text = (
        ROTATING.replace("length = 100.0", "length = -1.0")
        .replace("spin_rate = 0.2", "spin_rate = nan")
        .replace("axial_stiffness = 1.0e6", 'axial_stiffness = "stiff"')
    )
    messages = errors_of(tmp_path, text)
    joined = "\n".join(messages)
    assert len(messages) == 3
    assert "tether.length = -1.0: expected > 0 [m]" in joined
    assert "tension.spin_rate = nan: expected a finite number [rad/s]" in joined
    assert "tether.axial_stiffness = 'stiff': expected a number [N]" in joined


def test_key_of_another_model(tmp_path):
    messages = errors_of(
        tmp_path, ROTATING.replace("end_mass = 50.0", "end_mass = 50.0\nlower_radius = 7e6")
    )
    assert any("tension.lower_radius" in m and "tension.model = 'rotating'" in m for m in messages)


def test_mesh_too_large_for_the_sparse_solver(tmp_path):
    messages = errors_of(tmp_path, ROTATING + "\n[solver]\nelements = 20000\norder = 8\n")
    assert any(
        "solver.elements = 20000" in m and "160001 nodes" in m and "at most 100001" in m
        for m in messages
    )


def test_absurd_element_count(tmp_path):
    messages = errors_of(tmp_path, ROTATING + "\n[solver]\nelements = 1000000000000\n")
    assert any("solver.elements = 1000000000000: expected in 1..100000" in m for m in messages)


@pytest.mark.parametrize(
    ("edit", "fragment"),
    [
        (
            lambda s: s.replace('name = "rotating-end-mass"', 'name = "Bad Name"'),
            "case.name = 'Bad Name'",
        ),
        (lambda s: s.replace("end_mass = 50.0", "end_mass = 0.0"), "tension.end_mass = 0.0"),
        (lambda s: s.replace("end_mass = 50.0", "end_mass = 50"), None),
        (lambda s: s + "\n[solver]\nmodes = 6.5\n", "solver.modes = 6.5: expected an integer"),
        (lambda s: s + "\n[solver]\nmodes = true\n", "solver.modes = true: expected an integer"),
        (
            lambda s: s + "\n[fluid]\nmass_per_length = 0.3\nvelocity = 1.0\n",
            "[fluid]: a [fluid] table is allowed only with tension.model = 'uniform'",
        ),
        (
            lambda s: s.replace("[case]", '[case]\nanalyses = ["transient"]'),
            "'transient' does not apply to tension.model = 'rotating'",
        ),
        (lambda s: s + "\n[solvr]\nmodes = 3\n", "unknown table (did you mean [solver]?)"),
        (
            lambda s: s + '\n[tolerances]\n"modal.in_plane.fem.omega_1.vs_exact" = -1.0\n',
            "expected a finite relative tolerance > 0",
        ),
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
    assert any(
        "'perturbation' does not apply to tension.model = 'rotating', boundary = 'free'" in m
        for m in errors_of(tmp_path, text)
    )


def test_pulsation_needs_frequency(tmp_path):
    text = HOSE.replace("pulsation_frequency = 0.9\n", "")
    assert any(
        "fluid.pulsation_frequency = 0.0: expected > 0 [rad/s]" in m
        for m in errors_of(tmp_path, text)
    )


def test_gravity_gradient_free_takes_no_orbit_rate(tmp_path, orbit_radial):
    text = orbit_radial.replace(
        'model = "gravity_gradient"', 'model = "gravity_gradient"\nboundary = "free"'
    )
    case = load_case(write(tmp_path, text, "free.toml"))
    assert case.tension.boundary == "free" and case.analyses == ("modal",)
    text = text.replace('boundary = "free"', 'boundary = "free"\norbit_rate = 0.00116')
    assert any(
        "tension.orbit_rate = 0.00116" in m and "leave orbit_rate out" in m
        for m in errors_of(tmp_path, text)
    )


def test_toml_syntax_error_names_file(tmp_path):
    (msg,) = errors_of(tmp_path, "[case\nname = 1")
    assert "TOML syntax error" in msg


def test_missing_required(tmp_path):
    messages = errors_of(tmp_path, ROTATING.replace("mass_per_length = 0.5\n", ""))
    assert any("tether.mass_per_length: missing required key (float [kg/m])" in m for m in messages)


def test_bundled_cases_are_valid():
    paths = bundled_case_paths()
    assert len(paths) >= 5
    names = [load_case(p).name for p in paths]
    assert names == [p.stem for p in paths]


def test_inapplicable_analysis_gets_one_message(tmp_path):
    text = ROTATING.replace("[case]", '[case]\nanalyses = ["modal", "transient"]')
    messages = errors_of(tmp_path, text)
    assert len(messages) == 1 and "'transient' does not apply" in messages[0]


# --------------------------------------------------------------------------- valid accepted,
# invalid refused at `check` time (not found later by a solver)
STEADY_HOSE = HOSE.replace('analyses = ["modal", "transient", "stability"]\n', "").replace(
    "pulsation_amplitude = 0.3\npulsation_frequency = 0.9\n", ""
)
NO_TRANSIENT = STEADY_HOSE[: STEADY_HOSE.index("[transient]")]


def test_fluid_line_without_transient_table_runs_modal_and_says_why(tmp_path):
    case = load_case(write(tmp_path, NO_TRANSIENT))
    assert case.analyses == ("modal",)
    (note,) = case.notes
    assert "'transient' and 'stability' left out" in note and "[transient] table" in note
    asked = NO_TRANSIENT.replace("[case]", '[case]\nanalyses = ["modal", "exudyn"]')
    case = load_case(write(tmp_path, asked))
    assert case.analyses == ("modal", "exudyn") and case.notes == ()
    # asking for the transient without its table is refused, naming the key the file sets
    asked = NO_TRANSIENT.replace("[case]", '[case]\nanalyses = ["modal", "transient"]')
    (msg,) = errors_of(tmp_path, asked)
    assert "case.analyses includes 'transient': it needs a [transient] table" in msg


def test_fluid_line_with_free_ends_is_refused_with_the_reason(tmp_path):
    free = STEADY_HOSE.replace("value = 80.0", 'value = 80.0\nboundary = "free"\nend_mass = 5.0')
    (msg,) = errors_of(tmp_path, free)
    assert (
        "case.analyses: no default analysis applies to tension.model = 'uniform', "
        "boundary = 'free' with a [fluid]" in msg
    )
    assert "the Galerkin flow model (Section III) is the paper's pinned-end line" in msg
    assert "applicable: exudyn" in msg
    for asked in ('["modal"]', '["transient"]', '["stability"]'):
        text = free.replace("[case]", f"[case]\nanalyses = {asked}")
        (msg,) = errors_of(tmp_path, text)
        assert (
            f"{asked[2:-2]!r} does not apply to tension.model = 'uniform', boundary = "
            "'free' with a [fluid]" in msg
        ), msg
        assert "use tension.boundary = 'fixed'" in msg
    only = free.replace("[case]", '[case]\nanalyses = ["exudyn"]')
    assert load_case(write(tmp_path, only)).analyses == ("exudyn",)


def test_an_empty_analyses_list_is_refused(tmp_path):
    (msg,) = errors_of(tmp_path, ROTATING.replace("[case]", "[case]\nanalyses = []"))
    assert "case.analyses = []: expected at least one analysis" in msg
    assert "modal, perturbation, exudyn" in msg


def test_a_release_from_rest_at_equilibrium_is_refused(tmp_path):
    text = HOSE.replace("initial_midspan = 0.1", "initial_midspan = 0.0")
    (msg,) = errors_of(tmp_path, text)
    assert "transient.initial_midspan = 0.0: with transient.initial_midspan_out = 0" in msg
    assert "expected a nonzero release deflection [m]" in msg
    moving = text.replace(
        "initial_midspan = 0.0", "initial_midspan = 0.0\ninitial_midspan_out = 0.05"
    )
    assert load_case(write(tmp_path, moving)).transient.initial_midspan_out == 0.05
    # the stability analysis alone does not release anything: accepted
    stability = text.replace('"modal", "transient", "stability"', '"modal", "stability"')
    assert load_case(write(tmp_path, stability)).analyses == ("modal", "stability")


_MESH_CASES = {
    "uniform-fixed": 'model = "uniform"\nvalue = 100.0',
    "uniform-free": 'model = "uniform"\nboundary = "free"\nvalue = 100.0\nend_mass = 5.0',
    "rotating-fixed": 'model = "rotating"\nspin_rate = 0.2\nend_mass = 50.0',
    "rotating-free": 'model = "rotating"\nboundary = "free"\nspin_rate = 0.2\nend_mass = 50.0',
    "orbit": (
        'model = "gravity_gradient"\nlower_mass = 1000.0\nupper_mass = 1000.0\n'
        "lower_radius = 6.778e6"
    ),
}


@pytest.mark.parametrize("bending", [0.0, 50.0])
@pytest.mark.parametrize("kind", sorted(_MESH_CASES))
def test_a_mesh_too_small_for_solver_modes_is_refused_at_check_not_at_run(tmp_path, kind, bending):
    """The largest solver.modes accepted for a given mesh is exactly what the FEM solves.

    From 2 modes: with free ends the lowest mode is rigid (omega = 0), and one mode alone
    is not recognised as rigid by the FEM today (exit 3, left to the FEM's owners).
    """
    from fem_tether.fem import solve_modal

    tension = _MESH_CASES[kind]
    elements, order = 1, 3
    base = (
        f'[case]\nname = "m"\nanalyses = ["modal"]\n[tether]\nlength = 100.0\n'
        f"mass_per_length = 0.5\naxial_stiffness = 1.0e6\nbending_stiffness = {bending}\n"
        f"[tension]\n{tension}\n[solver]\nelements = {elements}\norder = {order}\n"
    )
    for modes in range(2, 12):
        path = write(tmp_path, base + f"modes = {modes}\n")
        try:
            case = load_case(path)
        except CaseError as exc:
            (msg,) = exc.messages
            assert (
                f"solver.modes = {modes}: the mesh of solver.elements = 1 of order 3 has "
                f"only {modes - 1} transverse DOFs" in msg
            )
            break
        solution = solve_modal(case)  # accepted: the FEM has the DOFs for it
        assert solution.in_plane.omega.size == modes
    else:
        pytest.fail("no mode count was refused")
    assert modes > 2, "even two modes were refused"
