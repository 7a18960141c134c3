"""Package data: the bundled case files and the validation data (paper tables, errata).

In the repository they are the top-level ``cases/`` and ``validation/`` folders;
an installed package carries them as ``fem_tether._cases`` and
``fem_tether._validation`` (mapped in pyproject.toml), so ``fem-tether list`` and
``fem-tether report`` work after a plain ``pip install .``.
"""

from __future__ import annotations

from pathlib import Path

_REPO_ROOT = Path(__file__).resolve().parent.parent


def _data_dir(package: str, repo_folder: str) -> Path:
    installed = Path(__file__).resolve().parent / package.rsplit(".", 1)[1]
    if installed.is_dir():
        return installed  # a regular install: package data beside the modules
    repo = _REPO_ROOT / repo_folder
    if repo.is_dir():
        return repo  # a source checkout or an editable install
    raise FileNotFoundError(
        f"package data {package!r} not found (looked in {installed} and {repo})"
    )


def cases_dir() -> Path:
    """Folder holding the bundled ``*.toml`` case files."""
    return _data_dir("fem_tether._cases", "cases")


def validation_dir() -> Path:
    """Folder holding the validation data (``paper/``, ``errata/``, ``report/``)."""
    return _data_dir("fem_tether._validation", "validation")


def bundled_case_paths() -> list[Path]:
    """The bundled case files, sorted by name."""
    return sorted(cases_dir().glob("*.toml"))


def bundled_sweep_paths() -> list[Path]:
    """The bundled sweep files (``cases/sweeps/*.toml``: parameter studies, run with
    ``fem-tether sweep``), sorted by name."""
    return sorted((cases_dir() / "sweeps").glob("*.toml"))


def validation_file(relative: str) -> Path:
    """Path of one validation data file, e.g. ``"paper/table1.toml"``."""
    return validation_dir() / relative
