"""Open the report's index.html in headless Chromium and check that it renders.

Needs the Debian package ``chromium`` (``.ci/run`` installs it with
``apt-get install -y chromium``); skipped, with the reason shown, where it is missing.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fem_tether.report import build_report

WIDTH, HEIGHT = 1280, 2000


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.skipif(
    _chromium() is None, reason="no Chromium on PATH (Debian: apt-get install -y chromium)"
)
def test_index_html_renders_in_headless_chromium(tmp_path: Path, small_taut):
    case = tmp_path / "case.toml"
    case.write_text(small_taut, encoding="utf-8")
    outcome = build_report([case], tmp_path / "report", progress=False, sections=())
    shot = tmp_path / "screenshot.png"
    profile = tmp_path / "chromium-profile"  # fresh: no state from other runs
    cmd = [
        _chromium(),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-quic",
        f"--user-data-dir={profile}",
        f"--screenshot={shot}",
        f"--window-size={WIDTH},{HEIGHT}",
        outcome.html_path.resolve().as_uri(),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert shot.is_file(), proc.stderr[-2000:]
    import matplotlib.image

    image = matplotlib.image.imread(shot)
    assert image.shape[:2] == (HEIGHT, WIDTH)
    rgb = image[..., :3]
    # not blank: many distinct colours and a real share of non-white (text, tables, figures)
    assert float(np.std(rgb)) > 0.05
    assert np.mean(np.all(rgb > 0.98, axis=-1)) < 0.97
    assert len(np.unique((rgb * 255).astype(np.uint8).reshape(-1, 3), axis=0)) > 50
