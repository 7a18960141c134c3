"""The mission envelope: tethers of published missions and real hardware (tests/envelope/).

Every case file in ``tests/envelope/`` is a tether a mission engineer would write,
with the source of each number in its comments; ``tests/envelope/expected.toml``
declares its outcome. Each case must end as the contract says:

- ``exit = 0``: solved, and every verification check passes; results.json has no NaN
  or infinity and every ``modal.<plane>.<method>.omega`` list ascends and is >= 0;
- ``exit = 2``: refused at validation (what ``fem-tether check`` runs), the message
  naming why (``reason``): an analysis that does not apply to the case;
- ``exit = 3``: no solution because the physics has none (slack, divergence, no
  stretched equilibrium), the message saying so (``reason``), nothing written.

No warning may be raised while solving. The cases run in-process through
``fem_tether.pipeline.run_case`` (as ``fem-tether run --no-figures``); one case per
exit-code class also runs through the installed console script.

Markers: ``exudyn`` for every case with ``exudyn`` in ``case.analyses``; ``slow`` for
the cases measured above ~4 s on the 2-core CI machine (list below; the whole envelope
took ~134 s there with the machine otherwise quiet, the slow part ~108 s of it). What the
suite found on the code it was written against is in ``tests/envelope/FINDINGS.md``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from envelope_harness import (
    ENVELOPE,
    EXIT_BAD_INPUT,
    EXIT_NO_SOLUTION,
    EXIT_OK,
    Outcome,
    analyses_of,
    case_files,
    expected_outcomes,
    judge,
    results_problems,
    run_file,
)

EXPECTED = expected_outcomes()
CASES = case_files()

#: Cases measured above ~4 s (wall, in-process, 2-core CI machine, before the fixes of
#: issues 9 and 15): Exudyn's inertial-frame rotating transient (400 s of simulated
#: time) and Exudyn fluid-line transients. hydrazine-pulsed-valve stopped early (exit 3)
#: when measured; its full run includes a 32-mode Galerkin reference.
SLOW_CASES = {
    "esail-20km-remote-unit",  # 14.0 s
    "spin-habitat-100m-1g",  # 13.2 s
    "spin-habitat-895m-1g-1rpm",  # 11.4 s
    "gemini11-tether-gemini-side",  # 10.7 s
    "esail-20km-free-remote-unit",  # 8.5 s
    "water-line-0p95-cdiv",  # 8.1 s
    "mxer-100km-loaded",  # 8.0 s
    "armoured-hose-ea-t-1e8-released",  # 7.6 s
    "armoured-hose-ea-t-1e8-small-release",  # 6.5 s
    "water-line-0p9-cdiv",  # 5.8 s
    "water-line-0p8-cdiv",  # 4.9 s
    "hydrazine-pulsed-valve",  # 2.9 s until it stopped (see above)
}


def _marks(path: Path) -> list:
    marks = []
    if "exudyn" in analyses_of(path):
        marks.append(pytest.mark.exudyn)
    if path.stem in SLOW_CASES:
        marks.append(pytest.mark.slow)
    return marks


def _params():
    return [pytest.param(p, id=p.stem, marks=_marks(p)) for p in CASES]


def _console_script() -> str:
    script = Path(sys.executable).with_name("fem-tether")
    assert script.exists(), f"the console script is not installed next to {sys.executable}"
    return str(script)


# --------------------------------------------------------------------------- the suite itself
def test_every_case_has_an_expected_outcome():
    names = {p.stem for p in CASES}
    assert names == set(EXPECTED), (
        f"case files without an entry in expected.toml: {sorted(names - set(EXPECTED))}; "
        f"entries without a case file: {sorted(set(EXPECTED) - names)}"
    )
    for name, entry in EXPECTED.items():
        assert set(entry) <= {"exit", "reason"}, f"{name}: unknown keys {sorted(entry)}"
        assert entry["exit"] in (EXIT_OK, EXIT_BAD_INPUT, EXIT_NO_SOLUTION), name
        if entry["exit"] != EXIT_OK:
            assert entry.get("reason"), f"{name}: exit {entry['exit']} needs a reason"


def test_case_names_are_the_file_names():
    for path in CASES:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        assert data["case"]["name"] == path.stem, path.name


def test_the_envelope_spans_the_mission_range():
    """Lengths 1 m..100 km and every tension model are present (a guard on the suite)."""
    lengths, models = [], set()
    for path in CASES:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        lengths.append(data["tether"]["length"])
        models.add(data["tension"]["model"] + ("+fluid" if "fluid" in data else ""))
    assert min(lengths) <= 1.0 and max(lengths) >= 1.0e5, (min(lengths), max(lengths))
    assert models == {"uniform", "uniform+fluid", "rotating", "gravity_gradient"}, models
    assert len(CASES) >= 60, len(CASES)


# --------------------------------------------------------------------------- every case
@pytest.mark.parametrize("path", _params())
def test_envelope_case(path: Path, tmp_path: Path):
    expect = EXPECTED[path.stem]
    outcome = run_file(path, tmp_path)
    problems = judge(outcome, expect["exit"], expect.get("reason", ""))
    assert not problems, f"{path.name} ({outcome.wall:.1f} s):\n  " + "\n  ".join(problems)


# --------------------------------------------------------------------------- the console script
def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [_console_script(), *args], capture_output=True, text=True, timeout=300, check=False
    )


def test_console_script_exit_0_writes_valid_results(tmp_path: Path):
    name = "mxer-100km-unloaded"
    assert EXPECTED[name]["exit"] == EXIT_OK
    proc = _cli("run", str(ENVELOPE / f"{name}.toml"), "--out", str(tmp_path), "--no-figures")
    assert proc.returncode == EXIT_OK, proc.stdout + proc.stderr
    raw = (tmp_path / name / "results.json").read_text(encoding="utf-8")
    outcome = Outcome(0, "", json.loads(raw, parse_constant=float), raw)
    assert not results_problems(outcome)
    assert not outcome.failed_verifications


def test_console_script_exit_2_at_validation(tmp_path: Path):
    name = "stay-cable-perturbation-asked"
    expect = EXPECTED[name]
    assert expect["exit"] == EXIT_BAD_INPUT
    case = str(ENVELOPE / f"{name}.toml")
    check = _cli("check", case)
    assert check.returncode == EXIT_BAD_INPUT, check.stdout + check.stderr
    assert expect["reason"] in check.stderr and name in check.stderr, check.stderr
    run = _cli("run", case, "--out", str(tmp_path), "--no-figures")
    assert run.returncode == EXIT_BAD_INPUT, run.stdout + run.stderr
    assert not (tmp_path / name).exists()


def test_console_script_exit_3_says_why(tmp_path: Path):
    name = "water-hose-overspeed"
    expect = EXPECTED[name]
    assert expect["exit"] == EXIT_NO_SOLUTION
    proc = _cli("run", str(ENVELOPE / f"{name}.toml"), "--out", str(tmp_path), "--no-figures")
    assert proc.returncode == EXIT_NO_SOLUTION, proc.stdout + proc.stderr
    assert expect["reason"] in proc.stderr, proc.stderr
    assert not (tmp_path / name).exists()
