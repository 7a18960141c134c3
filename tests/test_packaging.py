"""Packaging: every sub-package and the package data reach an installed copy."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_subpackage_is_listed_in_pyproject():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    listed = set(config["tool"]["setuptools"]["packages"])
    found = {
        ".".join(init.parent.relative_to(ROOT).parts)
        for init in (ROOT / "fem_tether").rglob("__init__.py")
    }
    missing = sorted(found - listed)
    assert not missing, f"sub-packages missing from [tool.setuptools] packages: {missing}"


def test_package_data_folders_exist():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    for package, folder in config["tool"]["setuptools"]["package-dir"].items():
        assert (ROOT / folder).is_dir(), f"{package} maps to missing folder {folder}"
    assert list((ROOT / "cases").glob("*.toml"))
    assert (ROOT / "validation" / "paper" / "table1.toml").is_file()
