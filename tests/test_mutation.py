"""Mutation testing (issue 15, item 3): the runner and the curated list of physics mutants.

The fast tests check the runner itself (locating, applying, STALE reporting, the list's
validity against today's code, one deadly mutant killed); the slow test runs the whole
list and asserts that every mutant is killed or documented equivalent.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mutation import run as mutation_run
from mutation.run import (
    ROOT,
    Baseline,
    ListError,
    Mutant,
    Suite,
    apply,
    load_list,
    locate,
    run_mutant,
    tracked_files,
)


def _mutant(
    find: str, replace: str = "X", file: str = "fem_tether/kernel.py", suite: Suite | None = None
) -> Mutant:
    return Mutant(
        "m", file, find, replace, "element matrices", "why", Suite() if suite is None else suite
    )


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return tmp_path


def test_a_mutant_is_found_in_its_file_and_applied_once(tmp_path):
    root = _tree(tmp_path, {"fem_tether/kernel.py": "a = 2.0 * b\nc = 3.0 * d\n"})
    mutant = _mutant("a = 2.0 * b", "a = 4.0 * b")
    location = locate(mutant, root)
    assert (location.path, location.stale, location.moved) == ("fem_tether/kernel.py", None, False)
    apply(mutant, root, location)
    assert (root / "fem_tether/kernel.py").read_text() == "a = 4.0 * b\nc = 3.0 * d\n"


def test_a_moved_snippet_is_found_elsewhere_in_the_package(tmp_path):
    root = _tree(
        tmp_path, {"fem_tether/sub/new_home.py": "x = y - z\n", "fem_tether/other.py": "w = 1\n"}
    )
    location = locate(_mutant("x = y - z", file="fem_tether/old_home.py"), root)
    assert location.path == "fem_tether/sub/new_home.py"
    assert location.moved and location.stale is None


@pytest.mark.parametrize(
    "files, said",
    [
        ({"fem_tether/kernel.py": "nothing here\n"}, "not found anywhere"),
        ({"fem_tether/kernel.py": "q = 1\nq = 1\n"}, "found 2 times"),
        ({"fem_tether/a.py": "q = 1\n", "fem_tether/b.py": "q = 1\n"}, "found 2 times"),
    ],
)
def test_a_snippet_not_found_exactly_once_is_stale_with_the_reason(tmp_path, files, said):
    root = _tree(tmp_path, files)
    location = locate(_mutant("q = 1"), root)
    assert location.path is None
    assert location.stale.startswith("STALE") and said in location.stale


def test_a_stale_mutant_is_reported_by_the_runner_not_skipped(tmp_path):
    baseline = Baseline({}, 0.0, 0.0)
    outcome = run_mutant(
        _mutant("this snippet exists nowhere 1234"), ["pyproject.toml"], baseline, tmp_path
    )
    assert outcome.status == "stale"
    assert "not found anywhere" in outcome.killer


def test_the_list_is_valid_and_every_snippet_occurs_once_in_todays_code():
    mutants, suites = load_list()
    assert len(mutants) >= 45
    stale = {m.id: locate(m, ROOT).stale for m in mutants if locate(m, ROOT).stale}
    assert stale == {}
    for mutant in mutants:
        assert mutant.suite.cases or mutant.suite.tests, mutant.id
        for item in mutant.suite.cases + mutant.suite.tests:
            assert (ROOT / item.split("::")[0]).is_file(), (mutant.id, item)
    required = {"coriolis-doubled", "galerkin-gyroscopic-deleted", "gravity-gradient-times-minus-3"}
    assert required <= {m.id for m in mutants}
    equivalents = [m for m in mutants if m.equivalent]
    assert all(len(m.equivalent.split()) >= 10 for m in equivalents)  # a reason, not a tag


def test_an_invalid_list_is_refused(tmp_path):
    path = tmp_path / "list.toml"
    path.write_text(
        '[[mutant]]\nid = "a"\nfile = "f"\nfind = "x"\nreplace = "y"\n'
        'category = "nowhere"\nwhy = "w"\n',
        encoding="utf-8",
    )
    with pytest.raises(ListError, match="no suite"):
        load_list(path)


def test_the_doubled_coriolis_matrix_is_killed_on_a_rotating_case(tmp_path):
    """The mutant issue 15 found passing every bundled case: now a Coriolis check fails.

    (On the stiff tether, rotating-stiff-mass-ratio-0p05, the Coriolis shift is ~1/EA
    small and doubling it stays inside the tolerances: the list's Coriolis suite has the
    soft rotating case for that reason.)
    """
    mutants, _ = load_list()
    doubled = next(m for m in mutants if m.id == "coriolis-doubled")
    mutant = Mutant(
        doubled.id,
        doubled.file,
        doubled.find,
        doubled.replace,
        doubled.category,
        doubled.why,
        Suite(cases=("cases/rotating-mass-ratio-1p0.toml",)),
    )
    outcome = run_mutant(mutant, tracked_files(), Baseline({}, 0.0, 0.0), tmp_path)
    assert outcome.status == "killed"
    assert "verification modal.in_plane.fem_coriolis" in outcome.killer, outcome.killer


@pytest.mark.slow
def test_every_mutant_of_the_list_is_killed_or_documented_equivalent(tmp_path):
    out = tmp_path / "mutation.json"
    code = mutation_run.main(["--jobs", "2", "--json", str(out)])
    data = json.loads(out.read_text())
    bad = {
        m["id"]: (m["status"], m["killer"])
        for m in data["mutants"]
        if m["status"] not in ("killed", "equivalent")
    }
    assert bad == {}
    assert code == 0
