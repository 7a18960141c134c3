"""The command line, called in-process: exit codes, messages, files written."""

from __future__ import annotations

import json

import pytest
from conftest import orbit_at_rate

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
    assert set(res["provenance"]) >= {"version", "git", "case_sha256", "python", "numpy",
                                      "exudyn"}
    assert res["timing"]["modal"] > 0
    assert res["checks"] and all(c["passed"] for c in res["checks"])
    assert list(out.glob("taut/*.png")), "figures expected without --no-figures"
    assert not list(out.glob(".*")), "no temporary folders left behind"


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


def test_slack_exit_3_and_nothing_written(tmp_path, capsys):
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
    assert main(["run", str(good), str(bad), "--out", str(tmp_path / "o"),
                 "--no-figures"]) == 2
    assert (tmp_path / "o" / "taut" / "results.json").exists()


def test_bundled_case_by_name(tmp_path, capsys):
    assert main(["check", "taut-string"]) == 0
    assert "ok: case 'taut-string'" in capsys.readouterr().out
    assert main(["check", "no-such-case"]) == 2
    assert "cannot read the case file" in capsys.readouterr().err
