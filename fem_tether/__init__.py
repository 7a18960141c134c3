"""fem-tether: cable FEM, perturbation theory, Galerkin flow model and Exudyn checks for tethers.

The Python API (the README's "Python" section; ``examples/`` has runnable scripts)::

    import fem_tether as ft

    case = ft.load_case("rotating-mass-ratio-1p0")  # a path, a bundled name, or a mapping
    result = ft.solve_case(case)                     # in memory, writes nothing
    result.solved, result.passed, result.message     # bool, bool, str ("" when solved)
    result.modal.in_plane.omega                      # typed objects per analysis (None: not run)
    result.checks                                    # tuple of Check
    result.results                                   # exactly the results.json content
    ft.write_case(result, "out")                     # out/<name>/results.json (+ figures)

A case built in Python, ``ft.Case(name="taut", tether=ft.Tether(100.0, 0.5, 1e6),
tension=ft.UniformTension(100.0))``, is validated by ``solve_case`` with the messages of
a case file; an invalid one raises :class:`CaseError` listing every problem.

The names are loaded on first use, so ``import fem_tether`` stays cheap (no numpy, no
matplotlib) and changes nothing; ``dir(fem_tether)`` lists them all.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from fem_tether._version import __version__

if TYPE_CHECKING:  # the same names, for readers, IDEs and type checkers
    from fem_tether.cases import load_case
    from fem_tether.checks import Check, NotVerified, Overrides
    from fem_tether.errors import CaseError, SolveError
    from fem_tether.model import (
        Case,
        ExudynSettings,
        Fluid,
        GravityGradientTension,
        RotatingTension,
        Solver,
        Tether,
        Transient,
        UniformTension,
    )
    from fem_tether.pipeline import CaseResult, run_case, solve_case, write_case
    from fem_tether.sweep.expand import load_sweep
    from fem_tether.sweep.run import run_sweep

#: Public name -> the module that defines it.
_HOMES = {
    "load_case": "fem_tether.cases",
    "solve_case": "fem_tether.pipeline",
    "write_case": "fem_tether.pipeline",
    "run_case": "fem_tether.pipeline",
    "CaseResult": "fem_tether.pipeline",
    "CaseError": "fem_tether.errors",
    "SolveError": "fem_tether.errors",
    "Case": "fem_tether.model",
    "Tether": "fem_tether.model",
    "UniformTension": "fem_tether.model",
    "RotatingTension": "fem_tether.model",
    "GravityGradientTension": "fem_tether.model",
    "Fluid": "fem_tether.model",
    "Transient": "fem_tether.model",
    "Solver": "fem_tether.model",
    "ExudynSettings": "fem_tether.model",
    "Check": "fem_tether.checks",
    "NotVerified": "fem_tether.checks",
    "Overrides": "fem_tether.checks",
    "load_sweep": "fem_tether.sweep.expand",
    "run_sweep": "fem_tether.sweep.run",
}
#: Older top-level names, still working: name -> (module, what to use instead).
_DEPRECATED = {"parse_case": ("fem_tether.cases", "fem_tether.load_case(mapping)")}

__all__ = [  # the public names (``_HOMES`` plus the version; tests/test_api.py checks)
    "Case",
    "CaseError",
    "CaseResult",
    "Check",
    "ExudynSettings",
    "Fluid",
    "GravityGradientTension",
    "NotVerified",
    "Overrides",
    "RotatingTension",
    "SolveError",
    "Solver",
    "Tether",
    "Transient",
    "UniformTension",
    "__version__",
    "load_case",
    "load_sweep",
    "run_case",
    "run_sweep",
    "solve_case",
    "write_case",
]


def __getattr__(name: str):
    if name in _HOMES:
        value = getattr(importlib.import_module(_HOMES[name]), name)
        globals()[name] = value  # looked up once
        return value
    if name in _DEPRECATED:
        import warnings

        home, instead = _DEPRECATED[name]
        warnings.warn(
            f"fem_tether.{name} is deprecated; use {instead}", DeprecationWarning, stacklevel=2
        )
        return getattr(importlib.import_module(home), name)
    raise AttributeError(f"module 'fem_tether' has no attribute {name!r}")


def __dir__() -> list[str]:
    return list(__all__)
