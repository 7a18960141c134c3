"""Result objects -> results.json (the contract), provenance, atomic writes."""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import platform
import shutil
import signal
import subprocess
import tempfile
import threading
from collections.abc import Iterator, Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from fem_tether._version import __version__

SCHEMA_VERSION = 1


@functools.cache
def _version(dist: str) -> str:  # once per process: a metadata scan costs ~25 ms each
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return ""


@functools.lru_cache(maxsize=1)
def git_revision() -> str:
    """Git SHA of the source tree the package runs from ('' when not a checkout).

    Looked up once per process, so every case of one run records the same revision.
    """
    here = Path(__file__).resolve().parent.parent
    if not (here / ".git").exists():
        return ""
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
        sha = out.stdout.strip()
        if not sha:
            return ""
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        ).stdout.strip()
        return sha + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return ""


def provenance(case_sha256: str | None) -> dict[str, str]:
    """The contract's provenance block (plus scipy, matplotlib and the machine)."""
    return {
        "version": __version__,
        "git": git_revision(),
        "case_sha256": case_sha256 or "",
        "python": platform.python_version(),
        "numpy": _version("numpy"),
        "scipy": _version("scipy"),
        "matplotlib": _version("matplotlib"),
        "exudyn": _version("exudyn"),
        "machine": f"{platform.system()} {platform.machine()}",
    }


def deep_merge(target: dict, fragment: Mapping[str, Any]) -> dict:
    """Merge nested ``fragment`` into ``target`` in place; a leaf written twice is an error."""
    for key, value in fragment.items():
        if isinstance(value, Mapping) and isinstance(target.get(key), dict):
            deep_merge(target[key], value)
        elif key in target:
            raise ValueError(f"results key {key!r} written by two analyses")
        else:
            target[key] = _plain(value)
    return target


def _plain(value: Any) -> Any:
    """Convert numpy scalars/arrays and tuples to JSON-ready Python objects."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"non-finite number {value} in results")
    return value


def to_json(results: Mapping[str, Any]) -> str:
    """Serialise results; NaN or inf anywhere is a bug, refused (ValueError).

    ``None`` is written as null: a check whose value is not finite carries it
    (``Check.to_dict``); anywhere else a non-finite float is refused.
    """
    return json.dumps(_plain(results), indent=1, allow_nan=False) + "\n"


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        with interrupts_deferred():
            Path(tmp).unlink(missing_ok=True)
        raise


_deferring: list[bool] = []  # non-empty while a deferring block runs (main thread only)


@contextlib.contextmanager
def interrupts_deferred() -> Iterator[None]:
    """Hold back Ctrl-C (SIGINT) while the block runs; raise it when the block is done.

    For the few renames that replace earlier output by new output: interrupted between
    them, the earlier output would be gone and the new one not in place. Outside the
    main thread (where no signal handler can be set) the block runs unprotected.
    """
    if (
        _deferring
        or threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is None
    ):  # nested, or not set from Python
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    _deferring.append(True)
    try:
        yield
    finally:
        _deferring.pop()
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def replace_dir(new: Path, final: Path) -> None:
    """Put folder ``new`` at ``final``, replacing what was there, never losing both.

    The old folder is renamed aside first and removed only once ``new`` is in place;
    Ctrl-C is held back meanwhile (:func:`interrupts_deferred`).
    """
    new, final = Path(new), Path(final)
    with interrupts_deferred():
        old = None
        if final.exists():
            old = final.with_name(f".{final.name}.old.{os.getpid()}")
            if old.exists():
                shutil.rmtree(old)
            final.rename(old)
        try:
            new.rename(final)
        except BaseException:
            if old is not None:
                old.rename(final)
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


def remove_tree(path: Path) -> None:
    """Remove a temporary folder; Ctrl-C is held back so that none is left half removed."""
    with interrupts_deferred():
        shutil.rmtree(path, ignore_errors=True)
