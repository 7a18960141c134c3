"""The command line, called in-process: exit codes, messages, files written."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from fem_tether.cli import main
from fem_tether.resources import bundled_case_paths

TAUT = """
[case]
name = "taut"

[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 1.0e6

[tension]
model = "uniform"
value = 100.0
"""


def test_list_shows_bundled_cases(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for path in bundled_case_paths():
        assert path.stem in out


def test_check_ok(tmp_path, capsys):
    case = tmp_path / "taut.toml"
    case.write_text(TAUT)
    assert main(["check", str(case)]) == 0
    assert "ok: case 'taut'" in capsys.readouterr().out


def test_bad_input_exit_2_and_nothing_written(tmp_path, capsys):
    case = tmp_path / "bad.toml"
    case.write_text(TAUT.replace("value = 100.0", "value = -5.0"))
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out), "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert f"{case}: tension.value = -5.0: expected > 0 [N]" in err
    assert not (out / "taut").exists()


def test_missing_file_exit_2(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.toml")]) == 2
    assert "cannot read the case file" in capsys.readouterr().err


def test_unknown_subcommand_exit_2():
    with pytest.raises(SystemExit) as info:
        main(["frobnicate"])
    assert info.value.code == 2


def test_run_writes_contract_results(tmp_path):
    case = tmp_path / "taut.toml"
    case.write_text(TAUT)
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out)]) == 0
    res = json.loads((out / "taut" / "results.json").read_text())
    assert res["schema"] == 1 and res["case"] == "taut"
    fem = res["modal"]["in_plane"]["fem"]
    assert len(fem["omega"]) == 6 and fem["dofs"] > 0
    assert len(fem["shapes"]["modes"]) == 6
    assert len(fem["shapes"]["modes"][0]) == len(fem["shapes"]["s"])
    assert set(res["provenance"]) >= {"version", "git", "case_sha256", "python", "numpy", "exudyn"}
    assert res["timing"]["modal"] > 0
    assert res["checks"] and all(c["passed"] for c in res["checks"])
    assert list(out.glob("taut/*.png")), "figures expected without --no-figures"
    assert not list(out.glob(".*")), "no temporary folders left behind"


def _without_times(results_json: Path) -> str:
    """A results.json without the wall times (top-level and per method) and the provenance."""

    def drop(node):
        if isinstance(node, dict):
            return {k: drop(v) for k, v in node.items() if k != "timing"}
        if isinstance(node, list):
            return [drop(v) for v in node]
        return node

    data = json.loads(results_json.read_text(encoding="utf-8"))
    data.pop("provenance")
    return json.dumps(drop(data), sort_keys=True)


def _lines_without_times(text: str) -> list[str]:
    return [line.split(" (")[0] for line in text.splitlines()]


def test_many_cases_in_one_run_match_separate_runs(tmp_path, capsys):
    # one process (or a pool of workers) for many cases: every number of every
    # results.json and every line printed as when each case is run on its own; the
    # second case fails a verification check, so the worst exit code (1) must win
    cases = [tmp_path / "one.toml", tmp_path / "two.toml"]
    cases[0].write_text(TAUT.replace('name = "taut"', 'name = "one"'))
    capsys.readouterr()
    separate = []
    for i, path in enumerate(cases):
        if i == 1:
            first = json.loads((tmp_path / "separate" / "one" / "results.json").read_text())
            check = next(c["name"] for c in first["checks"] if c["kind"] == "verification")
            path.write_text(
                TAUT.replace('name = "taut"', 'name = "two"')
                + f'\n[tolerances]\n"{check}" = 1e-300\n'
            )
        code = main(["run", str(path), "--out", str(tmp_path / "separate"), "--no-figures"])
        separate.append((code, _lines_without_times(capsys.readouterr().out)))
    assert [code for code, _ in separate] == [0, 1]
    for workers in ("1", "2"):
        out = tmp_path / f"together-{workers}"
        args = ["run", *map(str, cases), "--out", str(out), "--no-figures"]
        assert main([*args, "--workers", workers]) == 1
        printed = _lines_without_times(capsys.readouterr().out)
        expected = [line for _, lines in separate for line in lines]
        assert printed == [line.replace("separate", out.name) for line in expected]
        for name in ("one", "two"):
            assert _without_times(out / name / "results.json") == _without_times(
                tmp_path / "separate" / name / "results.json"
            ), (workers, name)


@pytest.mark.parametrize("command", ["run", "report"])
def test_workers_must_be_positive(tmp_path, command):
    case = tmp_path / "taut.toml"
    case.write_text(TAUT)
    with pytest.raises(SystemExit) as info:
        main([command, str(case), "--out", str(tmp_path / "out"), "--workers", "0"])
    assert info.value.code == 2
    assert not (tmp_path / "out").exists()


def test_failed_verification_exit_1(tmp_path, capsys):
    out = tmp_path / "out"
    case = tmp_path / "taut.toml"
    case.write_text(TAUT)
    assert main(["run", str(case), "--out", str(out), "--no-figures"]) == 0
    res = json.loads((out / "taut" / "results.json").read_text())
    name = next(c["name"] for c in res["checks"] if c["kind"] == "verification")
    case.write_text(TAUT + f'\n[tolerances]\n"{name}" = 1e-300\n')
    assert main(["run", str(case), "--out", str(out), "--no-figures"]) == 1
    assert f"FAIL {name}" in capsys.readouterr().out


def test_slack_exit_3_and_nothing_written(tmp_path, capsys, orbit_at_rate):
    # An orbit rate far below the equilibrium one (about 1.13e-3 rad/s here): gravity
    # beats the centrifugal force on the upper mass, which would fall; the tether
    # would have to push it up, i.e. the tension at the top is negative (slack).
    case = tmp_path / "slack.toml"
    case.write_text(orbit_at_rate("slack", 0.0005))
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert "slack" in err.lower()
    assert not (out / "slack").exists()


def test_worst_exit_code_wins(tmp_path):
    good = tmp_path / "taut.toml"
    good.write_text(TAUT)
    bad = tmp_path / "bad.toml"
    bad.write_text("not toml [")
    assert main(["run", str(good), str(bad), "--out", str(tmp_path / "o"), "--no-figures"]) == 2
    assert (tmp_path / "o" / "taut" / "results.json").exists()


def test_bundled_case_by_name(tmp_path, capsys):
    assert main(["check", "taut-string"]) == 0
    assert "ok: case 'taut-string'" in capsys.readouterr().out
    assert main(["check", "no-such-case"]) == 2
    assert "cannot read the case file" in capsys.readouterr().err


# --------------------------------------------------------------------------- exit codes through
# the installed console script, in a subprocess: one test per path of the contract
SCRIPT = Path(sys.executable).with_name("fem-tether")
#: Every verification check of the taut string's FEM frequencies (a few of them are 0
#: only by luck: asking 1e-300 of all makes at least one fail for certain).
TAUT_FREQUENCIES = [
    f"modal.{plane}.fem.omega_{n}.vs_exact"
    for plane in ("in_plane", "out_of_plane")
    for n in range(1, 7)
]


def _script(*args: str, env: dict | None = None, **kwargs) -> subprocess.CompletedProcess:
    assert SCRIPT.is_file(), f"the console script is not installed beside {sys.executable}"
    return subprocess.run(
        [str(SCRIPT), *args],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        check=False,
        **kwargs,
    )


def _hidden(folder: Path) -> list[Path]:
    """Temporary (dot) files and folders left anywhere below ``folder``."""
    return [p for p in folder.rglob(".*")]


def _case(tmp_path: Path, text: str, name: str = "taut") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _failing_taut(tmp_path: Path) -> Path:
    lines = "\n".join(f'"{name}" = 1e-300' for name in TAUT_FREQUENCIES)
    text = TAUT.replace(
        'name = "taut"',
        'name = "taut"\ntolerances_reason = "deliberately impossible (exit-code test)"',
    )
    return _case(tmp_path, text + f"\n[tolerances]\n{lines}\n")


def _site(tmp_path: Path, body: str) -> dict:
    """Environment whose sitecustomize registers a test analysis in place of 'modal'.

    It replaces our own analysis registry entry (fem_tether.analyses.REGISTRY), never
    numpy, scipy or Exudyn.
    """
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(
        "import dataclasses, types\n"
        "from fem_tether.analyses import REGISTRY\n"
        "module = types.ModuleType('fem_tether_exit_code_test')\n"
        "exec(compile(" + repr(body) + ", 'exit_code_test_analysis', 'exec'), module.__dict__)\n"
        "REGISTRY['modal'] = dataclasses.replace(REGISTRY['modal'], run=module.run)\n",
        encoding="utf-8",
    )
    return dict(os.environ, PYTHONPATH=str(site))


def test_script_exit_0_when_every_verification_check_passes(tmp_path):
    out = tmp_path / "out"
    done = _script("run", str(_case(tmp_path, TAUT)), "--out", str(out), "--no-figures")
    assert done.returncode == 0, done.stderr
    assert "taut: ok: " in done.stdout and "verification checks passed" in done.stdout
    assert json.loads((out / "taut" / "results.json").read_text())["checks"]


def test_script_exit_1_for_a_failed_verification_only(tmp_path):
    out = tmp_path / "out"
    done = _script("run", str(_failing_taut(tmp_path)), "--out", str(out), "--no-figures")
    assert done.returncode == 1, done.stderr
    res = json.loads((out / "taut" / "results.json").read_text())
    failed = [c for c in res["checks"] if not c["passed"]]
    assert failed and {c["name"] for c in failed} <= set(TAUT_FREQUENCIES)
    for c in failed:
        assert c["kind"] == "verification" and c["tolerance"] == 1e-300
        # the error model's default: 1e-7 plus the eigen solver's round-off (~1e-12)
        assert abs(c["default_tolerance"] - 1e-7) < 1e-9
        assert c["override_reason"] == "deliberately impossible (exit-code test)"
        assert f"  FAIL {c['name']}: value " in done.stdout
    assert "taut: FAILED: " in done.stdout


def test_script_exit_2_for_out_naming_an_existing_file(tmp_path):
    taken = tmp_path / "results.txt"
    taken.write_text("a user's file\n")
    for command in (["run", str(_case(tmp_path, TAUT))], ["report", str(_case(tmp_path, TAUT))]):
        done = _script(*command, "--out", str(taken))
        assert done.returncode == 2, (command, done.stderr)
        assert f"error: --out {taken}: is an existing file; expected a folder" in done.stderr
        assert "Traceback" not in done.stderr
    assert taken.read_text() == "a user's file\n"
    inside = taken / "sub"
    done = _script("run", str(_case(tmp_path, TAUT)), "--out", str(inside))
    assert done.returncode == 2 and f"{taken} is a file" in done.stderr


def test_script_exit_2_for_an_empty_analyses_list_at_check_time(tmp_path):
    path = _case(tmp_path, TAUT.replace('name = "taut"', 'name = "taut"\nanalyses = []'))
    done = _script("check", str(path))
    assert done.returncode == 2
    assert f"{path}: case.analyses = []: expected at least one analysis" in done.stderr
    out = tmp_path / "out"
    done = _script("run", str(path), "--out", str(out))
    assert done.returncode == 2 and "0/0" not in done.stdout
    assert not (out / "taut").exists()


def test_script_exit_3_for_no_solution(tmp_path, orbit_at_rate):
    out = tmp_path / "out"
    done = _script(
        "run", str(_case(tmp_path, orbit_at_rate("slack", 0.0005), "slack")), "--out", str(out)
    )
    assert done.returncode == 3
    assert "error: slack: modal: no solution: slack tether" in done.stderr
    assert not (out / "slack").exists() and not _hidden(out)


def test_script_exit_4_for_an_internal_error_saying_where(tmp_path):
    env = _site(
        tmp_path,
        "def run(case, previous):\n"
        "    raise ZeroDivisionError('deliberate bug for the exit-code test')\n",
    )
    out = tmp_path / "out"
    done = _script("run", str(_case(tmp_path, TAUT)), "--out", str(out), env=env)
    assert done.returncode == 4, done.stderr
    assert (
        "error: taut: modal: internal error (a bug in fem-tether, please report it) at "
        "pipeline.py:" in done.stderr
    )
    assert "ZeroDivisionError: deliberate bug for the exit-code test" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (out / "taut").exists()


_NAN_ANALYSIS = """
import math
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import make_check

def run(case, previous):
    nan_in_results = case.description == "nan elsewhere"
    checks = (make_check("modal.test.nan_value", "verification", math.nan, 1.0, 1e-7,
                         error_model="test"),
              make_check("modal.test.fine", "verification", 1.0, 1.0, 1e-7,
                         error_model="test"))
    results = {"modal": {"test": {"value": math.nan if nan_in_results else 1.0}}}
    return AnalysisOutput("modal", results, checks)
"""


def test_script_a_nan_check_value_fails_the_check_and_is_written_as_null(tmp_path):
    env = _site(tmp_path, _NAN_ANALYSIS)
    out = tmp_path / "out"
    done = _script("run", str(_case(tmp_path, TAUT)), "--out", str(out), "--no-figures", env=env)
    assert done.returncode == 1, done.stderr
    text = (out / "taut" / "results.json").read_text()
    assert "NaN" not in text  # strict JSON
    checks = {c["name"]: c for c in json.loads(text)["checks"]}
    bad = checks["modal.test.nan_value"]
    assert bad["value"] is None and bad["rel_error"] is None and bad["passed"] is False
    assert checks["modal.test.fine"]["passed"] is True
    assert "FAIL modal.test.nan_value: value NaN (not a finite number)" in done.stdout


def test_script_nan_anywhere_else_in_results_is_a_bug_exit_4(tmp_path):
    env = _site(tmp_path, _NAN_ANALYSIS)
    text = TAUT.replace('name = "taut"', 'name = "taut"\ndescription = "nan elsewhere"')
    out = tmp_path / "out"
    done = _script("run", str(_case(tmp_path, text)), "--out", str(out), "--no-figures", env=env)
    assert done.returncode == 4, done.stderr
    assert "internal error" in done.stderr and "non-finite number nan in results" in done.stderr
    assert not (out / "taut").exists() and not _hidden(out)


def test_script_broken_pipe_keeps_the_contract_exit_code(tmp_path):
    case = _failing_taut(tmp_path)
    # the reader is gone before the first line is written: every write meets EPIPE
    proc = subprocess.Popen(
        [str(SCRIPT), "run", str(case), "--out", str(tmp_path / "a"), "--no-figures"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 1, err.decode()
    assert b"Traceback" not in err and b"BrokenPipe" not in err
    assert (tmp_path / "a" / "taut" / "results.json").is_file()
    # the literal shell pipe: the reader leaves after one byte
    done = subprocess.run(
        [
            "bash",
            "-c",
            f'"{SCRIPT}" run "{case}" --out "{tmp_path / "b"}" '
            '--no-figures | head -c1; exit "${PIPESTATUS[0]}"',
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 1, done.stderr
    assert done.stdout == "t" and "Traceback" not in done.stderr


HOSE_NO_TRANSIENT = """
[case]
name = "hose"

[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 2.0e5

[tension]
model = "uniform"
value = 80.0

[fluid]
mass_per_length = 0.3
velocity = 2.0
"""


def test_a_fluid_line_without_transient_runs_modal_with_a_note(tmp_path, capsys):
    path = _case(tmp_path, HOSE_NO_TRANSIENT, "hose")
    assert main(["check", str(path)]) == 0
    captured = capsys.readouterr()
    assert "analyses: modal" in captured.out
    assert "need a [transient] table" in captured.err
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-figures"]) == 0
    res = json.loads((out / "hose" / "results.json").read_text())
    assert "transient" not in res and "stability" not in res
    assert any(
        n.startswith("case: analyses 'transient' and 'stability' left out") for n in res["notes"]
    )


# --------------------------------------------------------------------------- Ctrl-C
#: A fluid line whose Galerkin transient takes minutes (about 2000 simulated seconds per
#: wall second): interrupted while it runs.
SLOW_HOSE = (
    HOSE_NO_TRANSIENT.replace(
        'name = "hose"', 'name = "slow-hose"\nanalyses = ["modal", "transient"]'
    )
    + """
[transient]
duration = 1.0e6
initial_midspan = 0.1
modes = 4
"""
)


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def _sigint_default() -> None:
    """In the child before exec: SIGINT as a terminal's shell leaves it (default), whatever
    this test run inherited (a suite started in the background of a non-interactive shell
    has SIGINT ignored, and Python then installs no KeyboardInterrupt handler)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _interrupt_when(command: list[str], marker: str) -> tuple[int, str]:
    """Start ``command``; on the first stderr line holding ``marker`` send Ctrl-C (SIGINT
    to its process group, as a terminal does); return (exit code, stderr). A run that
    never prints ``marker`` is killed after 300 s (the test then fails, never hangs)."""
    import threading

    lines = []
    with subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=_sigint_default,
    ) as proc:
        watchdog = threading.Timer(300.0, os.killpg, (proc.pid, signal.SIGKILL))
        watchdog.start()
        try:
            for line in proc.stderr:
                lines.append(line)
                if marker in line:
                    os.killpg(proc.pid, signal.SIGINT)
                    break
            lines.append(proc.stderr.read())
            code = proc.wait(timeout=120)
        finally:
            watchdog.cancel()
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    return code, "".join(lines)


def test_ctrl_c_during_run_keeps_earlier_results_and_leaves_no_partial_file(tmp_path):
    taut = _case(tmp_path, TAUT)
    slow = _case(tmp_path, SLOW_HOSE, "slow-hose")
    out = tmp_path / "out"
    earlier = out / "slow-hose" / "results.json"
    earlier.parent.mkdir(parents=True)
    earlier.write_text('{"earlier": "results of an earlier run"}\n')
    code, err = _interrupt_when(
        [str(SCRIPT), "run", str(taut), str(slow), "--out", str(out), "-v"],
        "slow-hose: transient ...",
    )
    assert code == 130, err
    assert "interrupted (Ctrl-C)" in err and "Traceback" not in err
    assert earlier.read_text() == '{"earlier": "results of an earlier run"}\n'
    assert json.loads((out / "taut" / "results.json").read_text())["case"] == "taut"
    assert not _hidden(out), _hidden(out)


def test_ctrl_c_during_report_keeps_the_earlier_report_and_leaves_no_partial_file(
    tmp_path, small_taut
):
    from fem_tether.report import build_report
    from fem_tether.report.build import MARKER

    taut = _case(tmp_path, small_taut, "small-taut")
    slow = _case(tmp_path, SLOW_HOSE, "slow-hose")
    out = tmp_path / "report"
    build_report([taut], out, progress=False, sections=(), jobs=1)
    before = _snapshot(out)
    assert "summary.json" in before and "report.md" in before
    code, err = _interrupt_when(
        [str(SCRIPT), "report", str(taut), str(slow), "--out", str(out)], "] small-taut: exit 0"
    )
    assert code == 130, err
    assert _snapshot(out) == before
    assert [p.name for p in _hidden(out)] == [MARKER]


# --------------------------------------------------------------------------- "When it fails"
# (README): the messages a user can meet, each triggered for real, with its exit code
ROT = """
[case]
name = "rot"

[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 1.0e6

[tension]
model = "rotating"
spin_rate = 0.2
end_mass = 50.0
"""
PULSATING = (
    HOSE_NO_TRANSIENT
    + """
[transient]
duration = 10.0
initial_midspan = 0.1
modes = 4
"""
)

WHEN_IT_FAILS = [  # (id, case text, command, exit code, message fragment)
    ("utf8", None, "check", 2, "not a UTF-8 text file"),
    (
        "no-tether",
        TAUT[: TAUT.index("[tether]")] + TAUT[TAUT.index("[tension]") :],
        "check",
        2,
        "[tether]: missing required table",
    ),
    (
        "string",
        TAUT.replace('name = "taut"', 'name = "taut"\ndescription = 3'),
        "check",
        2,
        "case.description = 3: expected a string",
    ),
    (
        "choice",
        TAUT.replace('model = "uniform"', 'model = "uniform"\nboundary = "loose"'),
        "check",
        2,
        "tension.boundary = 'loose': expected one of fixed, free",
    ),
    (
        "strlist",
        TAUT.replace('name = "taut"', 'name = "taut"\nanalyses = "modal"'),
        "check",
        2,
        "case.analyses = 'modal': expected a list of strings",
    ),
    (
        "twice",
        TAUT.replace('name = "taut"', 'name = "taut"\nanalyses = ["modal", "modal"]'),
        "check",
        2,
        "lists an analysis twice",
    ),
    (
        "name",
        TAUT.replace('name = "taut"', 'name = "Taut"'),
        "check",
        2,
        "case.name = 'Taut': expected lowercase letters",
    ),
    (
        "needs-transient",
        HOSE_NO_TRANSIENT.replace('name = "hose"', 'name = "hose"\nanalyses = ["stability"]'),
        "check",
        2,
        "case.analyses includes 'stability': it needs a [transient] table",
    ),
    (
        "transient-unused",
        TAUT + PULSATING[PULSATING.index("[transient]") :],
        "check",
        2,
        "[transient]: the [transient] table is used only by a fluid line",
    ),
    (
        "exudyn-unused",
        TAUT + "\n[exudyn]\nelements = 16\n",
        "check",
        2,
        "[exudyn]: the [exudyn] table needs 'exudyn' in case.analyses",
    ),
    (
        "pulsation",
        HOSE_NO_TRANSIENT.replace("velocity = 2.0", "velocity = 2.0\npulsation_amplitude = 0.3"),
        "check",
        2,
        "fluid.pulsation_frequency = 0.0: expected > 0 [rad/s] when fluid.pulsation_amplitude",
    ),
    (
        "free-needs-mass",
        TAUT.replace('model = "uniform"', 'model = "uniform"\nboundary = "free"'),
        "check",
        2,
        "tension.end_mass: missing; required with tension.boundary = 'free'",
    ),
    (
        "fixed-no-mass",
        TAUT.replace("value = 100.0", "value = 100.0\nend_mass = 5.0"),
        "check",
        2,
        "tension.end_mass = 5.0: applies only with tension.boundary = 'free'",
    ),
    (
        "check-name",
        TAUT + '\n[tolerances]\n"omega_1" = 1e-3\n',
        "check",
        2,
        "tolerances.'omega_1' = 0.001: expected a check name such as",
    ),
    (
        "tolerance-table",
        "tolerances = 3\n" + TAUT,
        "check",
        2,
        "[tolerances]: expected a table of check name = relative tolerance",
    ),
    (
        "mesh-modes",
        TAUT + "\n[solver]\nelements = 2\norder = 2\nmodes = 4\n",
        "check",
        2,
        "solver.modes = 4: the mesh of solver.elements = 2 of order 2 has only 3 transverse DOFs",
    ),
    (
        "slack",
        lambda orbit_at_rate: orbit_at_rate("taut", 0.0005),
        "run",
        3,
        "taut: modal: no solution: slack tether (gravity_gradient tension): tension",
    ),
    (
        "divergence-fem",
        HOSE_NO_TRANSIENT.replace("velocity = 2.0", "velocity = 20.0"),
        "run",
        3,
        "hose: modal: no solution: fluid speed c0 = 20 m/s is at or beyond the divergence "
        "speed sqrt(p/rho_F)",
    ),
    (
        "divergence-galerkin",
        PULSATING.replace('name = "hose"', 'name = "hose"\nanalyses = ["transient"]').replace(
            "velocity = 2.0",
            "velocity = 12.0\npulsation_amplitude = 0.5\npulsation_frequency = 0.9",
        ),
        "run",
        3,
        "hose: transient: no solution: divergence: the largest fluid speed c_0 (1 + mu) = 18 "
        "m/s reaches the divergence speed",
    ),
    (
        "unused-tolerance",
        ROT + '\n[tolerances]\n"modal.in_plane.fem.omega_99.vs_exact" = 1e-3\n',
        "run",
        0,
        "note: rot: tolerances modal.in_plane.fem.omega_99.vs_exact match no check",
    ),
    (
        "capped",
        ROT + '\n[tolerances]\n"modal.in_plane.fem.omega_1.vs_continuum" = 0.5\n',
        "run",
        0,
        "is more than 10x the default 1e-07; capped at 1e-06 (give case.tolerances_reason",
    ),
]


@pytest.mark.parametrize(
    ("text", "command", "code", "fragment"),
    [w[1:] for w in WHEN_IT_FAILS],
    ids=[w[0] for w in WHEN_IT_FAILS],
)
def test_when_it_fails_messages(tmp_path, capsys, orbit_at_rate, text, command, code, fragment):
    path = tmp_path / "case.toml"
    if callable(text):  # a text made by a fixture
        text = text(orbit_at_rate)
    if text is None:
        path.write_bytes(b'[case]\nname = "\xff"\n')
    else:
        path.write_text(text, encoding="utf-8")
    args = [command, str(path)] + (
        ["--out", str(tmp_path / "out"), "--no-figures"] if command == "run" else []
    )
    assert main(args) == code
    captured = capsys.readouterr()
    assert fragment in captured.err, captured.err


def test_two_cases_with_one_name_and_a_file_in_the_way_are_bad_input(tmp_path, capsys):
    one, two = _case(tmp_path, TAUT, "one"), _case(tmp_path, TAUT, "two")
    out = tmp_path / "out"
    assert main(["run", str(one), str(two), "--out", str(out)]) == 2
    assert (
        "two case files have case.name = 'taut'; their outputs would overwrite"
        in capsys.readouterr().err
    )
    out.mkdir()
    (out / "taut").write_text("a user's file\n")
    assert main(["run", str(one), "--out", str(out), "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert f"error: taut: cannot write {out / 'taut'}: it exists and is not a folder" in err
    assert (out / "taut").read_text() == "a user's file\n" and not _hidden(out)


def _register(monkeypatch, name: str, **functions) -> None:
    """Put test functions (``run``, ``write_figures``) in our own registry, in-process."""
    import dataclasses

    from fem_tether.analyses import REGISTRY

    monkeypatch.setitem(REGISTRY, name, dataclasses.replace(REGISTRY[name], **functions))


def test_a_figure_that_raises_is_exit_4_while_writing_and_nothing_is_left(
    tmp_path, capsys, monkeypatch
):
    def write_figures(case, output, directory):
        (Path(directory) / "half.png").write_bytes(b"\x89PNG")
        raise RuntimeError("deliberate bug in a test figure")

    _register(monkeypatch, "modal", write_figures=write_figures)
    out = tmp_path / "out"
    assert main(["run", str(_case(tmp_path, TAUT)), "--out", str(out)]) == 4
    err = capsys.readouterr().err
    assert "error: taut: writing the results: internal error (a bug in fem-tether" in err
    assert "RuntimeError: deliberate bug in a test figure" in err
    assert not (out / "taut").exists() and not _hidden(out)


def test_duplicate_check_names_are_a_bug_and_no_verification_is_said(tmp_path, capsys, monkeypatch):
    from fem_tether.analysis import AnalysisOutput
    from fem_tether.checks import make_check

    def run(case, previous):
        twice = case.description == "twice"
        checks = [make_check("modal.x", "comparison", 1.0, 1.0, 0.1, error_model="test")]
        return AnalysisOutput("modal", {}, tuple(checks * (2 if twice else 1)))

    _register(monkeypatch, "modal", run=run)
    out = tmp_path / "out"
    assert main(["run", str(_case(tmp_path, TAUT)), "--out", str(out), "--no-figures"]) == 0
    captured = capsys.readouterr()
    assert (
        "note: taut: no verification check ran for this case: none of its numbers is "
        "verified here" in captured.err
    )
    assert "taut: ok: 0/0 verification checks passed, 1/1 comparison checks within" in captured.out
    twice = TAUT.replace('name = "taut"', 'name = "taut"\ndescription = "twice"')
    assert main(["run", str(_case(tmp_path, twice)), "--out", str(out), "--no-figures"]) == 4
    assert "duplicate check names ['modal.x']" in capsys.readouterr().err


def test_ctrl_c_inside_a_folder_swap_waits_for_the_swap(tmp_path):
    from fem_tether.results import interrupts_deferred, replace_dir

    final, new = tmp_path / "case", tmp_path / ".case.new"
    final.mkdir()
    (final / "results.json").write_text("old")
    new.mkdir()
    (new / "results.json").write_text("new")
    done = []
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal
    try:
        with pytest.raises(KeyboardInterrupt):
            with interrupts_deferred():
                os.kill(os.getpid(), signal.SIGINT)  # held back until the block is done
                replace_dir(new, final)
                done.append(True)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    finally:
        signal.signal(signal.SIGINT, inherited)
    assert done == [True]
    assert (final / "results.json").read_text() == "new" and not _hidden(tmp_path)
