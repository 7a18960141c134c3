"""Solve bundled cases in the (mutated) copy this module was imported from; print JSON.

Run by :mod:`mutation.run` as ``python mutation/driver.py CASE.toml ...`` with the copy's
root first on PYTHONPATH. One JSON line per case on stdout::

    {"case": path, "exit_code": int, "message": str,
     "checks": [{"name", "kind", "passed"}], "not_verified": [name, ...]}

or ``{"case": path, "exception": "Type: message"}`` when solving raised. The first line
is ``{"module": fem_tether.__file__}`` so the runner can refuse a run that imported the
installed (un-mutated) package instead of the copy.
"""

from __future__ import annotations

import json
import sys


def main(argv: list[str]) -> int:
    from fem_tether.blas import default_to_one_blas_thread

    default_to_one_blas_thread()
    import fem_tether

    print(json.dumps({"module": fem_tether.__file__}), flush=True)
    for path in argv:
        try:
            result = fem_tether.solve_case(fem_tether.load_case(path))
            line = {
                "case": path,
                "exit_code": int(result.exit_code),
                "message": result.message,
                "checks": [
                    {"name": c.name, "kind": c.kind, "passed": bool(c.passed)}
                    for c in result.checks
                ],
                "not_verified": [n.name for n in result.not_verified],
            }
        except Exception as error:  # noqa: BLE001 - a mutant may raise anything: a kill
            line = {"case": path, "exception": f"{type(error).__name__}: {error}"[:400]}
        print(json.dumps(line), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
