"""The code is held to its lint rules and its formatter (issue 10, hygiene).

A newcomer's first pull request should not be a diff of someone else's formatting. ruff
(pinned in the ``test`` extra) runs on the same folders as in the README's contributing
notes; the tests fail with ruff's own report, so the fix is one command away.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ["fem_tether", "tests", "mutation", "benchmarks", "examples", "validation"]


def _ruff() -> list[str]:
    exe = shutil.which("ruff", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.skip("ruff is not installed (it is in the test extra: pip install '.[test]')")
    return [exe]


@pytest.mark.parametrize(
    "args",
    [["check"], ["format", "--check", "--diff"]],
    ids=["lint", "format"],
)
def test_ruff_finds_nothing_to_change(args):
    folders = [f for f in FOLDERS if (ROOT / f).is_dir()]
    done = subprocess.run(
        [*_ruff(), *args, *folders], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, (
        f"ruff {' '.join(args)} reports (fix: ruff format / ruff check --fix):\n"
        f"{done.stdout[-4000:]}{done.stderr[-2000:]}"
    )
