"""The public Python API, the analysis registry and the vocabulary (one home per name)."""

from __future__ import annotations

import dataclasses
import inspect
import json
import pickle
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import pytest

import fem_tether as ft
from fem_tether import vocabulary
from fem_tether.resources import bundled_case_paths

ROOT = Path(__file__).resolve().parent.parent
PUBLIC = {
    "Case",
    "CaseError",
    "CaseResult",
    "Check",
    "ExudynSettings",
    "Fluid",
    "GravityGradientTension",
    "NotVerified",
    "Overrides",
    "RotatingTension",
    "SolveError",
    "Solver",
    "Tether",
    "Transient",
    "UniformTension",
    "__version__",
    "load_case",
    "load_sweep",
    "run_case",
    "run_sweep",
    "solve_case",
    "write_case",
}


def _python(code: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter (imports and matplotlib state of its own)."""
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
        check=False,
    )


# --------------------------------------------------------------------------- the names
def test_all_and_dir_list_exactly_the_public_names_and_each_resolves():
    assert set(ft.__all__) == PUBLIC and len(ft.__all__) == len(PUBLIC)
    assert set(dir(ft)) == PUBLIC
    for name in ft.__all__:
        assert getattr(ft, name) is not None, name
    assert ft.Case is __import__("fem_tether.model").model.Case
    assert ft.solve_case is __import__("fem_tether.pipeline").pipeline.solve_case
    with pytest.raises(AttributeError, match="no attribute 'solve'"):
        ft.solve  # noqa: B018


def test_every_public_name_has_a_numpydoc_docstring():
    for name in sorted(PUBLIC - {"__version__"}):
        obj = getattr(ft, name)
        doc = inspect.getdoc(obj) or ""
        assert len(doc.splitlines()[0]) > 10, name  # a summary line
        assert "Parameters\n----------" in doc, f"{name}: no Parameters section"
        if inspect.isfunction(obj):
            assert "Returns\n-------" in doc, f"{name}: no Returns section"


def test_import_and_load_case_are_cheap():
    done = _python(
        "import sys\n"
        "import fem_tether as ft\n"
        "names = dir(ft)\n"
        "case = ft.load_case('taut-string')\n"
        "print(sorted(m for m in ('numpy', 'scipy', 'matplotlib') if m in sys.modules))\n"
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["[]"]


def test_import_and_solve_leave_the_matplotlib_backend_alone():
    done = _python(
        "import sys, matplotlib\n"
        "matplotlib.use('svg')\n"
        "import fem_tether as ft\n"
        "before = matplotlib.get_backend()\n"
        "result = ft.solve_case(ft.load_case('taut-string'))\n"
        "plots = sorted(m for m in sys.modules if m.startswith('fem_tether.plots')\n"
        "               or m == 'matplotlib.pyplot')\n"
        "print(before, plots, result.passed, matplotlib.get_backend())\n"
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["svg", "[]", "True", "svg"], done.stdout
    assert done.stderr == ""


def test_solving_a_flow_case_leaves_the_backend_alone_too():
    done = _python(
        "import matplotlib\n"
        "matplotlib.use('pdf')\n"
        "import dataclasses, fem_tether as ft\n"
        "case = ft.load_case('flow-fig5-bounded')\n"
        "t = dataclasses.replace(case.transient, duration=20.0)\n"
        "result = ft.solve_case(dataclasses.replace(case, transient=t, analyses=('modal', "
        "'transient')))\n"
        "print(result.solved, result.transient is not None, matplotlib.get_backend())\n"
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True", "True", "pdf"], done.stdout


def test_writing_figures_leaves_the_backend_alone(tmp_path):
    done = _python(
        "import matplotlib\n"
        "matplotlib.use('svg')\n"
        "import fem_tether as ft\n"
        f"ft.write_case(ft.solve_case(ft.load_case('taut-string')), {str(tmp_path)!r})\n"
        "print(matplotlib.get_backend())\n"
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["svg"]
    assert list(tmp_path.rglob("*.png"))  # figures were written, on their own canvas


def test_a_deprecated_name_still_works_with_a_warning():
    with pytest.warns(DeprecationWarning, match=r"load_case\(mapping\)"):
        parse_case = ft.parse_case
    assert parse_case is __import__("fem_tether.cases").cases.parse_case


# --------------------------------------------------------------------------- load_case
def test_load_case_takes_a_path_a_bundled_name_or_a_mapping():
    path = ROOT / "cases" / "taut-string.toml"
    from_file = ft.load_case(path)
    assert ft.load_case("taut-string") == from_file
    assert ft.load_case(str(path)) == from_file
    tables = tomllib.loads(path.read_text(encoding="utf-8"))
    from_mapping = ft.load_case(tables)
    assert from_mapping.source == "<mapping>" and from_mapping.sha256 is None
    assert (
        dataclasses.replace(from_mapping, source=from_file.source, sha256=from_file.sha256)
        == from_file
    )
    assert ft.load_case(tables, origin="notebook cell 3").source == "notebook cell 3"
    with pytest.raises(ft.CaseError, match=r"^no-such-case: cannot read the case file"):
        ft.load_case("no-such-case")


def test_a_mapping_gets_the_files_messages_under_its_own_origin():
    tables = tomllib.loads((ROOT / "cases" / "taut-string.toml").read_text(encoding="utf-8"))
    tables["tether"]["length"] = -1.0
    tables["tension"]["vale"] = 3
    with pytest.raises(ft.CaseError) as info:
        ft.load_case(tables, origin="cell 7")
    assert info.value.problems == (
        "cell 7: tether.length = -1.0: expected > 0 [m]",
        "cell 7: tension.vale = 3: unknown key for tension.model = 'uniform' (did you mean "
        "'value'?); valid keys: boundary, end_mass, model, value",
    )
    assert info.value.messages == list(info.value.problems)  # the older name
    again = pickle.loads(pickle.dumps(info.value))
    assert again.problems == info.value.problems and str(again) == str(info.value)


@pytest.mark.parametrize("path", bundled_case_paths(), ids=lambda p: p.stem)
def test_a_case_written_back_into_its_tables_reads_as_itself(path):
    from fem_tether.case_tables import case_tables
    from fem_tether.cases import parse_case, validate_case

    case = ft.load_case(path)
    assert validate_case(case) is case  # from the validator: not validated twice
    again = parse_case(case_tables(case), source=case.source, sha256=case.sha256)
    assert dataclasses.replace(again, notes=case.notes) == case


# --------------------------------------------------------------------------- Python cases
# Each: a Case built in Python and the same case written by hand as a TOML file.
INVALID = {
    "several": (
        lambda: ft.Case(
            name="Bad Name",
            tether=ft.Tether(-100.0, 0.5, 1e6),
            tension=ft.UniformTension(100.0, "free"),
            solver=ft.Solver(modes=0),
        ),
        """
        [case]
        name = "Bad Name"
        [tether]
        length = -100.0
        mass_per_length = 0.5
        axial_stiffness = 1e6
        [tension]
        model = "uniform"
        value = 100.0
        boundary = "free"
        [solver]
        modes = 0
        """,
    ),
    "types": (
        lambda: ft.Case(
            name="t",
            tether=ft.Tether("100", 0.5, float("inf")),
            tension=ft.RotatingTension(0.2, 0.0),
            analyses=("modal", "transient"),
        ),
        """
        [case]
        name = "t"
        analyses = ["modal", "transient"]
        [tether]
        length = "100"
        mass_per_length = 0.5
        axial_stiffness = inf
        [tension]
        model = "rotating"
        spin_rate = 0.2
        end_mass = 0.0
        """,
    ),
    "tables": (
        lambda: ft.Case(
            name="g",
            tether=ft.Tether(2e4, 0.02, 2e6),
            tension=ft.GravityGradientTension(1e3, 1e3, 6.778e6, boundary="free"),
            fluid=ft.Fluid(0.3, 2.0, 0.3),
            exudyn=ft.ExudynSettings(elements=4),
            tolerances=ft.Overrides({"omega_1": 1e-3}),
        ),
        """
        [case]
        name = "g"
        [tether]
        length = 2e4
        mass_per_length = 0.02
        axial_stiffness = 2e6
        [tension]
        model = "gravity_gradient"
        lower_mass = 1e3
        upper_mass = 1e3
        lower_radius = 6.778e6
        boundary = "free"
        [fluid]
        mass_per_length = 0.3
        velocity = 2.0
        pulsation_amplitude = 0.3
        [exudyn]
        elements = 4
        [tolerances]
        omega_1 = 1e-3
        """,
    ),
    "mesh": (
        lambda: ft.Case(
            name="m",
            tether=ft.Tether(100.0, 0.5, 1e6),
            tension=ft.UniformTension(100.0),
            solver=ft.Solver(modes=4, elements=2, order=2),
            transient=ft.Transient(10.0, 0.0, 4),
        ),
        """
        [case]
        name = "m"
        [tether]
        length = 100.0
        mass_per_length = 0.5
        axial_stiffness = 1e6
        [tension]
        model = "uniform"
        value = 100.0
        [solver]
        modes = 4
        elements = 2
        order = 2
        [transient]
        duration = 10.0
        initial_midspan = 0.0
        modes = 4
        """,
    ),
}


@pytest.mark.parametrize("name", sorted(INVALID))
def test_a_python_case_and_its_toml_file_give_the_same_messages(tmp_path, name):
    build, text = INVALID[name]
    path = tmp_path / f"{name}.toml"
    path.write_text("\n".join(line.strip() for line in text.splitlines()), encoding="utf-8")
    with pytest.raises(ft.CaseError) as from_file:
        ft.load_case(path)
    with pytest.raises(ft.CaseError) as from_python:
        ft.solve_case(build())
    assert len(from_file.value.problems) >= 2  # several problems, all reported at once
    assert all(p.startswith("<python>: ") for p in from_python.value.problems)
    assert [p.removeprefix("<python>: ") for p in from_python.value.problems] == [
        p.removeprefix(f"{path}: ") for p in from_file.value.problems
    ]


def test_an_invalid_tether_is_refused_before_the_mesh_code():
    case = ft.Case(name="neg", tether=ft.Tether(-100.0, 0.5, 1e6), tension=ft.UniformTension(100.0))
    with pytest.raises(ft.CaseError) as info:
        ft.solve_case(case)
    assert info.value.problems == ("<python>: tether.length = -100.0: expected > 0 [m]",)
    with pytest.raises(TypeError, match="expected a fem_tether.Case"):
        ft.solve_case("taut-string")
    with pytest.raises(ft.CaseError, match=r"\[tether\] = 3: expected a Tether"):
        ft.solve_case(dataclasses.replace(case, tether=3))


def test_a_python_case_solves_as_its_file_does():
    path = ROOT / "cases" / "rotating-mass-ratio-1p0.toml"
    tables = tomllib.loads(path.read_text(encoding="utf-8"))
    tether, tension = tables["tether"], tables["tension"]
    built = ft.Case(
        name=tables["case"]["name"],
        description=tables["case"]["description"],
        tether=ft.Tether(tether["length"], tether["mass_per_length"], tether["axial_stiffness"]),
        tension=ft.RotatingTension(tension["spin_rate"], tension["end_mass"]),
    )
    assert built.analyses is None  # the default list, as for a file without the key
    mine, theirs = ft.solve_case(built), ft.solve_case(ft.load_case(path))
    assert mine.case.analyses == theirs.case.analyses == ("modal", "perturbation")
    assert mine.case.source == "<python>"
    for result in (mine, theirs):  # wall times are not results
        for methods in result.results["modal"].values():
            for data in methods.values():
                data.pop("timing", None)
    for key in ("checks", "modal", "not_verified"):
        assert mine.results.get(key) == theirs.results.get(key), key
    assert mine.results["provenance"]["case_sha256"] == ""


# --------------------------------------------------------------------------- CaseResult
def test_a_result_carries_checks_typed_results_and_exactly_the_json(tmp_path):
    result = ft.solve_case(ft.load_case("rotating-mass-ratio-1p0"))
    assert (result.solved, result.passed, result.message, result.exit_code) == (True, True, "", 0)
    assert result.checks and all(isinstance(c, ft.Check) for c in result.checks)
    assert [c.to_dict() for c in result.checks] == result.results["checks"]
    assert all(isinstance(n, ft.NotVerified) for n in result.not_verified)
    assert [n.to_dict() for n in result.not_verified] == result.results.get("not_verified", [])
    assert list(result.notes) == result.results.get("notes", [])
    assert result.failed_checks == ()
    modal = result.modal
    assert modal.in_plane.omega.tolist() == result.results["modal"]["in_plane"]["fem"]["omega"]
    first = result.perturbation.planes["out_of_plane"].consistent
    assert first.modes.size == result.case.solver.modes
    assert result.transient is None and result.stability is None and result.exudyn is None
    written = ft.write_case(result, tmp_path, figures=False)
    on_disk = json.loads((tmp_path / result.case.name / "results.json").read_text())
    assert on_disk == json.loads(json.dumps(result.results, allow_nan=False))
    assert written.figures == () and written.results is result.results


def test_a_result_without_solution_says_why_and_writes_nothing(tmp_path, orbit_at_rate):
    case = ft.load_case(tomllib.loads(orbit_at_rate("slack", 0.0005)))
    result = ft.solve_case(case)
    assert (result.solved, result.passed, result.exit_code) == (False, False, 3)
    assert result.message.startswith("slack: modal: no solution: slack tether")
    assert result.error == result.message and result.results == {}
    assert result.checks == () and result.modal is None
    with pytest.raises(ValueError, match="nothing to write, the case has no solution"):
        ft.write_case(result, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_solving_prints_nothing(capfd):
    ft.solve_case(ft.load_case("rotating-mass-ratio-1p0"))
    ft.solve_case(ft.load_case("gravity-gradient-l05-m0p4"))
    captured = capfd.readouterr()
    assert (captured.out, captured.err) == ("", "")


# --------------------------------------------------------------------------- registry, vocabulary
def test_the_registry_and_the_vocabulary_agree():
    from fem_tether import analyses, cases, pipeline
    from fem_tether.analyses import exudyn, forced, modal, perturbation, stability, transient

    registry = analyses.REGISTRY
    assert tuple(registry) == vocabulary.ANALYSES  # the same names, in pipeline order
    assert all(entry.name == name for name, entry in registry.items())
    modules = {
        "modal": modal,
        "perturbation": perturbation,
        "transient": transient,
        "stability": stability,
        "exudyn": exudyn,
        "forced": forced,
    }
    assert all(registry[name].run is modules[name].run for name in vocabulary.ANALYSES)
    assert all(callable(entry.write_figures) for entry in registry.values())
    assert pipeline.REGISTRY is registry
    # cases.py: the schema's choices and the check-name rule come from the vocabulary
    assert cases._CASE_KEYS["analyses"].choices == vocabulary.ANALYSES
    assert tuple(cases._TENSION_KEYS) == vocabulary.TENSION_MODELS
    assert cases._BOUNDARY.choices == vocabulary.BOUNDARIES
    assert cases._TRANSIENT_KEYS["method"].choices == vocabulary.TIME_INTEGRATORS
    assert cases.applicable_analyses("rotating", False) == (
        "modal",
        "perturbation",
        "exudyn",
        "forced",
    )
    for name in vocabulary.ANALYSES:
        assert cases._CHECK_NAME_RE.match(f"{name}.in_plane.x")
    assert not cases._CHECK_NAME_RE.match("sweep.in_plane.x")
    assert set(vocabulary.OPT_IN_ANALYSES) <= set(vocabulary.ANALYSES)


def test_names_spelled_outside_the_vocabulary_agree_with_it():
    """Lists other modules still spell themselves: they must not drift from the vocabulary."""
    from fem_tether import galerkin, model, perturbation
    from fem_tether.analyses import modal
    from fem_tether.fem import solve

    models = (model.UniformTension, model.RotatingTension, model.GravityGradientTension)
    assert tuple(m.model for m in models) == vocabulary.TENSION_MODELS
    assert set(galerkin.METHODS) == set(vocabulary.TIME_INTEGRATORS)
    assert perturbation.PLANES == modal.PLANES == tuple(solve.PLANES) == vocabulary.PLANES
    assert model.ANALYSES is vocabulary.ANALYSES  # re-exported, not copied


def _assert_keys_in_vocabulary(results: dict) -> None:
    top = {"schema", "case", "checks", "not_verified", "notes", "timing", "provenance"}
    assert set(results) <= top | set(vocabulary.ANALYSES), set(results)
    for plane, methods in results.get("modal", {}).items():
        assert set(methods) <= set(vocabulary.MODAL_METHODS[plane]), (plane, set(methods))
    assert set(results.get("transient", {})) <= set(vocabulary.TRANSIENT_METHODS)
    assert set(results["timing"]) <= set(vocabulary.ANALYSES)
    assert all(c["name"].split(".")[0] in vocabulary.ANALYSES for c in results["checks"])


@pytest.mark.parametrize(
    "name", ["rotating-mass-ratio-1p0", "gravity-gradient-l05-m0p4", "rotating-free-tip"]
)
def test_results_use_only_the_vocabularys_names(name):
    _assert_keys_in_vocabulary(ft.solve_case(ft.load_case(name)).results)


@pytest.mark.exudyn
@pytest.mark.parametrize("name", ["exudyn-gravity-gradient", "exudyn-steady-flow"])
def test_exudyn_results_use_only_the_vocabularys_names(name):
    _assert_keys_in_vocabulary(ft.solve_case(ft.load_case(name)).results)


def test_exit_codes_have_one_home():
    from fem_tether import cli, errors, pipeline

    for name in (
        "EXIT_OK",
        "EXIT_CHECK_FAILED",
        "EXIT_BAD_INPUT",
        "EXIT_NO_SOLUTION",
        "EXIT_INTERNAL",
    ):
        assert getattr(pipeline, name) == getattr(vocabulary, name)
    assert cli.EXIT_INTERRUPTED == vocabulary.EXIT_INTERRUPTED == 130
    assert (
        vocabulary.EXIT_OK,
        vocabulary.EXIT_CHECK_FAILED,
        vocabulary.EXIT_BAD_INPUT,
        vocabulary.EXIT_NO_SOLUTION,
        vocabulary.EXIT_INTERNAL,
    ) == (0, 1, 2, 3, 4)
    assert errors.worst_exit_code([0, 1, 3, 4, 2, 1]) == 2
    assert errors.worst_exit_code([0, 1, 3, 4]) == 4
    assert errors.worst_exit_code([1, 3, 0]) == 3 and errors.worst_exit_code([]) == 0
    assert pipeline.worst_exit_code is errors.worst_exit_code


def test_the_version_has_one_home():
    from fem_tether import _version
    from fem_tether.results import provenance

    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert "version" not in config["project"] and "version" in config["project"]["dynamic"]
    assert (
        config["tool"]["setuptools"]["dynamic"]["version"]["attr"]
        == "fem_tether._version.__version__"
    )
    assert ft.__version__ is _version.__version__
    assert provenance(None)["version"] == ft.__version__
    assert metadata.version("fem-tether") == ft.__version__  # the installed copy agrees


def test_the_mesh_limits_have_one_home_and_validation_does_not_load_the_fem(tmp_path):
    from fem_tether import cases, limits
    from fem_tether.fem import solve

    assert solve.MAX_DENSE_NODES is limits.MAX_DENSE_NODES
    assert solve.MAX_NODES is limits.MAX_NODES
    assert solve.DEFAULT_ORDER is limits.DEFAULT_ORDER
    assert cases._SOLVER_KEYS["elements"].expect == f"in 1..{limits.MAX_ELEMENTS}"
    big = (ROOT / "cases" / "taut-string.toml").read_text(
        encoding="utf-8"
    ) + f"\n[solver]\nelements = {limits.MAX_NODES // 2 + 1}\norder = 2\nmodes = 3\n"
    path = tmp_path / "big.toml"
    path.write_text(big, encoding="utf-8")
    done = _python(
        "import sys\n"
        "from fem_tether.cases import load_case\n"
        "from fem_tether.errors import CaseError\n"
        f"try:\n    load_case({str(path)!r})\n"
        "except CaseError as exc:\n    print(exc.problems[0])\n"
        "print(sorted(m for m in sys.modules if m.startswith('fem_tether.fem') or m == 'numpy'))\n"
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert (
        f"the mesh has {2 * (limits.MAX_NODES // 2 + 1) + 1} nodes; the FEM takes at "
        f"most {limits.MAX_NODES}" in lines[0]
    )
    assert lines[1] == "[]"


def test_the_rigid_body_threshold_has_one_home():
    """The contract's rigid-mode fraction: the FEM and the Exudyn models read limits.py."""
    from fem_tether import limits
    from fem_tether.exudyn_models import engine
    from fem_tether.fem import eigen

    assert eigen.RIGID_FRACTION is limits.RIGID_FRACTION
    assert engine.RIGID_BODY_THRESHOLD is limits.RIGID_FRACTION
