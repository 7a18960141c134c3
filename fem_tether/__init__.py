"""fem-tether: cable FEM, perturbation theory, Galerkin flow model and Exudyn checks for tethers.

The public Python API::

    from fem_tether import load_case, run_case
    case = load_case("cases/taut-string.toml")
    result = run_case(case, out_dir="out")       # -> CaseResult
    result.results["modal"]["in_plane"]["fem"]["omega"]
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__", "load_case", "parse_case", "run_case", "solve_case", "CaseResult"]


def __getattr__(name: str):
    # Lazy, so that `import fem_tether` stays cheap and has no side effects.
    if name in ("load_case", "parse_case"):
        from fem_tether import cases

        return getattr(cases, name)
    if name in ("run_case", "solve_case", "CaseResult"):
        from fem_tether import pipeline

        return getattr(pipeline, name)
    raise AttributeError(f"module 'fem_tether' has no attribute {name!r}")
