"""Modal frequencies of two sets of results.json side by side (before/after a change).

Run:  python benchmarks/compare_frequencies.py OLD_DIR NEW_DIR

``OLD_DIR``, ``NEW_DIR``: ``fem-tether run --out`` folders of the same cases from two
checkouts. Prints, per case, the largest relative difference of any
``modal.<plane>.<method>.omega`` (absolute for a zero frequency), where it is, and the
failed verification checks and check counts of both; then the worst case. A method or a
case present in only one of them is listed.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def _frequencies(results: dict) -> dict[str, np.ndarray]:
    out = {}
    for plane, methods in results.get("modal", {}).items():
        for method, data in methods.items():
            if isinstance(data, dict) and "omega" in data:
                out[f"{plane}.{method}"] = np.asarray(data["omega"], dtype=float)
    return out


def _failed(results: dict) -> int:
    return sum(c["kind"] == "verification" and not c["passed"] for c in results["checks"])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    args = parser.parse_args(argv)
    worst = (0.0, "")
    for folder in sorted(p for p in args.old.iterdir() if p.is_dir()):
        other = args.new / folder.name / "results.json"
        if not (folder / "results.json").is_file() or not other.is_file():
            print(f"{folder.name}: results.json missing in one of them")
            continue
        old = json.loads((folder / "results.json").read_text(encoding="utf-8"))
        new = json.loads(other.read_text(encoding="utf-8"))
        a, b = _frequencies(old), _frequencies(new)
        largest, where = 0.0, "-"
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b or a[key].shape != b[key].shape:
                print(f"{folder.name}: {key} differs in presence or length")
                continue
            scale = np.where(a[key] != 0.0, np.abs(a[key]), 1.0)
            difference = float(np.max(np.abs(a[key] - b[key]) / scale, initial=0.0))
            if difference > largest:
                largest, where = difference, key
        print(
            f"{folder.name}: {largest:.2e} ({where}); failed verification "
            f"{_failed(old)} -> {_failed(new)}; checks {len(old['checks'])} -> {len(new['checks'])}"
        )
        if largest > worst[0]:
            worst = (largest, f"{folder.name} {where}")
    print(f"worst: {worst[0]:.2e} {worst[1]}")


if __name__ == "__main__":
    main()
