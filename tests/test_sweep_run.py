"""fem-tether sweep end to end: executors agree, failed rows, resume, Ctrl-C, the CLI."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.sweep.expand import load_sweep
from fem_tether.sweep.run import run_sweep

SCRIPT = Path(sys.executable).with_name("fem-tether")

TAUT = {
    "case": {"name": "taut-sweep", "analyses": ["modal"]},
    "tether": {"length": 100.0, "mass_per_length": 0.5, "axial_stiffness": 1.0e6},
    "tension": {"model": "uniform", "value": 100.0},
    "solver": {"modes": 3},
    "sweep": {"tension.value": [50.0, 100.0, 150.0]},
}

SLACK_TEXT = """
[case]
name = "orbit-sweep"
analyses = ["modal"]
[tether]
length = 20000.0
mass_per_length = 0.02
axial_stiffness = 2.0e6
[tension]
model = "gravity_gradient"
lower_mass = 1000.0
upper_mass = 1000.0
lower_radius = 6.778e6
[solver]
modes = 2
[sweep]
# far below the equilibrium rate (about 1.13e-3 rad/s) the tether is slack
"tension.orbit_rate" = [0.0005, 0.0012]
"""

TAUT_TEXT = """
[case]
name = "taut-sweep"
analyses = ["modal"]
[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 1.0e6
[tension]
model = "uniform"
[solver]
modes = 2
[sweep]
"tension.value" = {linspace = [50.0, 150.0, N]}
"""


def _script(*args: str, **kwargs) -> subprocess.CompletedProcess:
    assert SCRIPT.is_file(), f"the console script is not installed beside {sys.executable}"
    return subprocess.run(
        [str(SCRIPT), *args], capture_output=True, text=True, timeout=600, check=False, **kwargs
    )


def _rows(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_taut_string_table_against_the_exact_frequencies(tmp_path):
    result = run_sweep(load_sweep(TAUT), tmp_path, workers=1, figures=False)
    assert result.exit_code == 0 and result.resumed == 0
    rows = _rows(result.table)
    assert [r["tension.value"] for r in rows] == ["50.0", "100.0", "150.0"]
    for r in rows:
        t = float(r["tension.value"])
        for n in (1, 2, 3):
            exact = n * np.pi / 100.0 * np.sqrt(t / (0.5 * (1.0 + t / 1.0e6)))
            assert_allclose(float(r[f"in_plane.branch_{n}.omega"]), exact, rtol=1e-7)
            assert r[f"in_plane.branch_{n}.nodes"] == str(n - 1)
        assert r["check.modal.in_plane.fem.omega_1.vs_exact"] == "true"
        assert r["exit_code"] == "0" and r["status"] == "ok"
    assert result.parquet is not None and result.parquet.is_file()


def test_two_workers_give_the_table_of_one(tmp_path):
    plan = load_sweep(TAUT)
    one = run_sweep(plan, tmp_path / "one", workers=1, figures=False)
    two = run_sweep(plan, tmp_path / "two", workers=2, figures=False)
    assert two.table.read_text() == one.table.read_text()
    assert len(_rows(one.table)) == 3


def test_a_dask_cluster_gives_the_table_of_one_worker(tmp_path):
    distributed = pytest.importorskip(
        "dask.distributed", reason="Dask is an optional extra (fem-tether[dask])"
    )
    plan = load_sweep(TAUT)
    one = run_sweep(plan, tmp_path / "one", workers=1, figures=False)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        on_dask = run_sweep(
            plan, tmp_path / "dask", scheduler=cluster.scheduler_address, figures=False
        )
    assert on_dask.table.read_text() == one.table.read_text()


def test_a_slack_point_is_a_failed_row_not_a_crashed_sweep(tmp_path):
    result = run_sweep(
        load_sweep({**__import__("tomllib").loads(SLACK_TEXT)}), tmp_path, workers=1, figures=False
    )
    rows = _rows(result.table)
    assert [r["exit_code"] for r in rows] == ["3", "0"]
    assert rows[0]["status"] == "no solution" and "slack tether" in rows[0]["reason"]
    assert rows[0]["in_plane.branch_1.omega"] == ""
    assert float(rows[1]["in_plane.branch_1.omega"]) > 0.0
    assert result.exit_code == 3  # the worst point


def test_resume_skips_points_done_and_reruns_the_missing(tmp_path):
    plan = load_sweep(TAUT)
    first = run_sweep(plan, tmp_path, workers=1, figures=False)
    text = first.table.read_text()
    again = run_sweep(plan, tmp_path, workers=1, figures=False)
    assert again.resumed == 3 and again.table.read_text() == text
    # a point whose record is gone runs again; the others are kept
    (tmp_path / plan.name / "points" / f"{plan.points[1].key}.json").unlink()
    third = run_sweep(plan, tmp_path, workers=1, figures=False)
    assert third.resumed == 2 and third.table.read_text() == text
    # an edited point (other content, other key) is not taken from the earlier run
    edited = load_sweep({**TAUT, "sweep": {"tension.value": [50.0, 100.0, 175.0]}})
    fourth = run_sweep(edited, tmp_path, workers=1, figures=False)
    assert fourth.resumed == 2
    assert [r["tension.value"] for r in _rows(fourth.table)] == ["50.0", "100.0", "175.0"]


def test_stiff_rotating_omega_over_spin_rate_flat_to_round_off(tmp_path):
    data = __import__("tomllib").loads(
        Path(load_sweep("sweep-spin-rate").source).read_text(encoding="utf-8")
    )
    data["case"]["analyses"] = ["modal"]
    data["sweep"] = {"tension.spin_rate": [0.05, 0.2, 0.5]}
    result = run_sweep(load_sweep(data), tmp_path, workers=1, figures=True)
    spin = result.column("tension.spin_rate")
    # omega/Omega depends only on M_T/M_E (T scales with Omega^2); the stretch changes
    # it by O(max T/EA) = M_E Omega^2 L (1 + M_T/(2 M_E))/EA = 1.9e-9 at Omega = 0.5:
    # allowance 10 x that
    for plane in ("in_plane", "out_of_plane"):
        for k in (1, 2, 3, 4):
            ratio = result.column(f"{plane}.branch_{k}.omega") / spin
            assert_allclose(ratio, ratio[0], rtol=2e-8, atol=0.0)
    assert (tmp_path / "sweep-spin-rate" / "campbell.png").is_file()
    assert (tmp_path / "sweep-spin-rate" / "branches.png").is_file()


def _percent_change_reference(mass_ratio, n, length=100.0, rho=0.5, spin=0.2):
    """omega_n* of eq. (7), in plane: the end-mass string, T0 = M_E Omega^2 l."""
    end_mass = rho * length / mass_ratio
    t0 = end_mass * spin**2 * length
    return np.sqrt((n * np.pi / length) ** 2 * t0 / rho - spin**2)


def _fig1_rows(tmp_path, end_masses):
    data = __import__("tomllib").loads(
        Path(load_sweep("sweep-mass-ratio").source).read_text(encoding="utf-8")
    )
    if end_masses is not None:
        data["sweep"]["tension.end_mass"] = end_masses
    result = run_sweep(load_sweep(data), tmp_path, workers=1, figures=False)
    return result, _rows(result.table)


def _check_fig1(result, rows):
    assert result.exit_code == 0
    mu = np.array([50.0 / float(r["tension.end_mass"]) for r in rows])
    for n in (1, 2, 3):
        fem = np.array([float(r[f"in_plane.branch_{n}.omega"]) for r in rows])
        first = np.array([float(r[f"modal.in_plane.perturbation.omega_{n}"]) for r in rows])
        change = 100.0 * (fem / _percent_change_reference(mu, n) - 1.0)
        # Fig. 1's trend: the tether's mass raises omega_n, more as M_T/M_E grows
        assert np.all(change > 0.0) and np.all(np.diff(change[np.argsort(mu)]) > 0.0)
        # first-order theory: error O((M_T/M_E)^2) of omega, below 1 % here
        assert_allclose(first, fem, rtol=1e-2)
    for r in rows:  # every point verified against the continuum, theory compared
        checks = {k: v for k, v in r.items() if k.startswith("check.")}
        assert checks and all(v == "true" for v in checks.values())
        assert "check.modal.in_plane.fem.omega_1.vs_continuum" in checks


def test_bundled_fig1_sweep(tmp_path):
    _check_fig1(*_fig1_rows(tmp_path, None))


# --------------------------------------------------------------------------- the CLI
def test_cli_sweep_run_and_check_through_the_console_script(tmp_path):
    case = tmp_path / "taut.toml"
    case.write_text(TAUT_TEXT.replace("N]", "3]"), encoding="utf-8")
    out = tmp_path / "out"
    done = _script("sweep", str(case), "--out", str(out), "--workers", "1")
    assert done.returncode == 0, done.stderr
    assert "taut-sweep: 3 points: 3 ok" in done.stdout
    assert len(_rows(out / "taut-sweep" / "sweep.csv")) == 3
    assert (out / "taut-sweep" / "branches.png").is_file()
    assert done.stderr == ""  # no progress bar when stderr is not a terminal
    again = _script("sweep", str(case), "--out", str(out), "--workers", "1", "--no-figures")
    assert again.returncode == 0 and "3 resumed" in again.stdout


def test_cli_run_refuses_a_sweep_and_check_validates_it(tmp_path):
    case = tmp_path / "taut.toml"
    case.write_text(TAUT_TEXT.replace("N]", "3]"), encoding="utf-8")
    out = tmp_path / "out"
    refused = _script("run", str(case), "--out", str(out))
    assert refused.returncode == 2 and "fem-tether sweep" in refused.stderr
    assert refused.stderr.count("error:") == 1
    checked = _script("check", str(case))
    assert checked.returncode == 0 and "sweep 'taut-sweep' of 3 points" in checked.stdout


def test_cli_bad_sweep_lists_every_problem_and_runs_nothing(tmp_path):
    case = tmp_path / "bad.toml"
    case.write_text(
        TAUT_TEXT.replace("{linspace = [50.0, 150.0, N]}", "[50.0, -1.0]")
        + 'grid = "diagonal"\n"tether.length" = [0.0]\n',
        encoding="utf-8",
    )
    for command in (["sweep", str(case), "--out", str(tmp_path / "out")], ["check", str(case)]):
        done = _script(*command)
        assert done.returncode == 2
        assert "sweep.grid = 'diagonal'" in done.stderr
    case.write_text(
        TAUT_TEXT.replace("{linspace = [50.0, 150.0, N]}", "[50.0, -1.0]")
        + '"tether.length" = [0.0, 10.0]\n',
        encoding="utf-8",
    )
    done = _script("sweep", str(case), "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert "tension.value = -1.0: expected > 0 [N]" in done.stderr
    assert "tether.length = 0.0: expected > 0 [m]" in done.stderr
    assert not (tmp_path / "out").exists()


def test_cli_scheduler_without_dask_is_bad_input(tmp_path):
    case = tmp_path / "taut.toml"
    case.write_text(TAUT_TEXT.replace("N]", "2]"), encoding="utf-8")
    code = (
        "import sys; sys.modules['dask'] = None; sys.modules['dask.distributed'] = None; "
        "from fem_tether.cli import main; sys.exit(main(sys.argv[1:]))"
    )
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            code,
            "sweep",
            str(case),
            "--out",
            str(tmp_path / "out"),
            "--scheduler",
            "tcp://127.0.0.1:1",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 2
    assert 'pip install "fem-tether[dask]"' in done.stderr
    assert not (tmp_path / "out" / "taut-sweep").exists()


@pytest.mark.slow  # ~15 s: two console-script runs of a 40-point sweep
def test_ctrl_c_leaves_the_table_of_finished_points_and_a_rerun_goes_on(tmp_path):
    case = tmp_path / "taut.toml"
    case.write_text(TAUT_TEXT.replace("N]", "40]"), encoding="utf-8")
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [str(SCRIPT), "sweep", str(case), "--out", str(out), "--workers", "1", "--no-figures"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # SIGINT as a terminal leaves it, whatever this run inherited (ignored when the
        # suite was started in the background of a non-interactive shell)
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    records = out / "taut-sweep" / "points"
    deadline = time.monotonic() + 300
    while not (records.is_dir() and any(records.glob("*.json"))):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no point finished"
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=300)
    if proc.returncode == 0:  # every point finished before the signal came
        pytest.skip("the sweep finished before Ctrl-C reached it")
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr
    rows = _rows(out / "taut-sweep" / "sweep.csv")
    assert 1 <= len(rows) < 40
    assert all(r["exit_code"] == "0" for r in rows)
    assert not [p for p in (out / "taut-sweep").rglob(".*")]  # no temporary file left
    done = _script("sweep", str(case), "--out", str(out), "--workers", "1", "--no-figures")
    assert done.returncode == 0
    assert f"{len(rows)} resumed" in done.stdout or len(rows) == 0
    assert len(_rows(out / "taut-sweep" / "sweep.csv")) == 40
    assert json.loads(next(records.glob("*.json")).read_text())["exit_code"] == 0
    assert os.path.isfile(out / "taut-sweep" / "sweep.csv")


def _readme_sweep_block(marker: str) -> str:
    """The one Python block of the README's Parameter studies section containing ``marker``."""
    import re

    text = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    section = text[text.index("\n## Parameter studies") :]
    section = section[: section.index("\n## ", 1)]
    found = [b for b in re.findall(r"```python\n(.*?)```", section, flags=re.S) if marker in b]
    assert len(found) == 1, f"{len(found)} Parameter studies blocks contain {marker!r}"
    return found[0]


def test_the_readme_sweep_example_runs(tmp_path, monkeypatch):
    block = _readme_sweep_block("run_sweep(")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(block, "README sweep", "exec"), namespace)  # noqa: S102
    assert namespace["result"].exit_code == 0
    assert (tmp_path / "out" / "sweep-mass-ratio" / "sweep.csv").is_file()
    # M_E from 500 to 50 kg at fixed Omega: the tension, and omega_1, fall
    omega = namespace["omega"]
    assert omega.size == 10 and np.all(np.diff(omega) < 0.0)


@pytest.mark.slow
def test_the_readme_study_sweep_example_runs():
    block = "import fem_tether as ft\n" + _readme_sweep_block("collect(")
    namespace: dict = {}
    exec(compile(block, "README study sweeps", "exec"), namespace)  # noqa: S102
    fig1, chart = namespace["fig1"], namespace["chart"]
    assert fig1.first.shape == (40, 3) and chart.max_multiplier.shape == (40, 40)
    # first order: omega*^2 (1 + b) above omega*^2 (the tether's mass raises omega_n)
    assert np.all(fig1.first > fig1.reference)
    # the Fig. 6 line at mu = 0.4 grows somewhere in the chart (the paper's Fig. 6)
    assert np.max(chart.max_multiplier) > 1.0


def test_two_parameter_grid_gets_heat_maps_and_the_crossings_are_found(tmp_path):
    from fem_tether.sweep.figures import crossings

    grid = {**TAUT, "sweep": {"tension.value": [50.0, 100.0], "tether.length": [50.0, 100.0]}}
    result = run_sweep(load_sweep(grid), tmp_path, workers=1)
    names = sorted(p.name for p in result.figures)
    assert names == ["heatmap_in_plane.png", "heatmap_out_of_plane.png"]
    assert all(p.stat().st_size > 0 for p in result.figures)
    # omega = 1.5 Omega + 0.1 meets 2 Omega at Omega = 0.2 (between the samples 0.1, 0.3)
    spin = np.array([0.1, 0.3, 0.5])
    ((x, y),) = crossings(spin, 1.5 * spin + 0.1, 2)
    assert_allclose([x, y], [0.2, 0.4], rtol=1e-14)
    assert crossings(spin, 3.0 * spin, 2) == []


def test_not_a_sweep_file_is_bad_input_naming_the_run_command(tmp_path):
    from fem_tether.errors import CaseError

    with pytest.raises(CaseError, match="fem-tether run"):
        load_sweep({k: v for k, v in TAUT.items() if k != "sweep"})


def test_progress_bar_only_on_a_terminal(tmp_path):
    import pty

    case = tmp_path / "taut.toml"
    case.write_text(TAUT_TEXT.replace("N]", "3]"), encoding="utf-8")
    leader, follower = pty.openpty()
    try:
        done = subprocess.run(
            [
                str(SCRIPT),
                "sweep",
                str(case),
                "--out",
                str(tmp_path / "o"),
                "--workers",
                "1",
                "--no-figures",
            ],
            stdout=subprocess.PIPE,
            stderr=follower,
            text=True,
            timeout=600,
            check=False,
        )
        os.close(follower)
        follower = -1
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:  # the terminal closed: everything read
                break
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        if follower >= 0:
            os.close(follower)
        os.close(leader)
    bar = b"".join(chunks).decode("utf-8", "replace")
    assert done.returncode == 0
    assert "\r" in bar and "3/3 points" in bar and "0/3 points" in bar
