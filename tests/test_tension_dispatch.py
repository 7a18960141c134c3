"""The tension model is resolved in a few declared places, not by ladders everywhere.

Adding a tension model touches the model (``model.py``), the schema (``cases.py``,
``case_tables.py``), its field (``loads.py``, single dispatch) and the FEM's setup (one
``match``); the paper's perturbation theory is written per model by nature (eqs. 13-22)
and refuses any other. Everywhere else the code asks ``fem_tether.loads`` (the field,
the ends, the rate) or ``fem_tether.tension.rate``. This test counts the ``isinstance``
calls and ``match`` class patterns on the tension-model classes module by module, so the
ladders the refactor removed do not come back unnoticed.
"""

from __future__ import annotations

import ast
from pathlib import Path

import fem_tether

TENSION_CLASSES = {"UniformTension", "RotatingTension", "GravityGradientTension", "TensionModel"}

#: module (relative to the package) -> dispatches allowed there, and why
ALLOWED = {
    "cases.py": "the schema: builds the model from its table",
    "case_tables.py": "the schema: a Python case back to its tables",
    "fem/setup.py": "the FEM's setup: one match on the model",
    "perturbation.py": "the paper's perturbation theory, per model (eqs. 13-22)",
    "analyses/perturbation.py": "the paper's perturbation theory, per model",
}

PACKAGE = Path(fem_tether.__file__).parent


def _names(node: ast.AST) -> set[str]:
    """Class names in an isinstance second argument (Name, Tuple, A | B)."""
    if isinstance(node, ast.Name):
        return {node.id}
    if isinstance(node, ast.Attribute):
        return {node.attr}
    if isinstance(node, ast.Tuple):
        return set().union(*(_names(e) for e in node.elts)) if node.elts else set()
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitOr):
        return _names(node.left) | _names(node.right)
    return set()


def _dispatches(tree: ast.AST) -> list[int]:
    """Line numbers of isinstance(..., <tension class>) and case <TensionClass>(...)."""
    lines = []
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id == "isinstance"
            and len(node.args) == 2
            and _names(node.args[1]) & TENSION_CLASSES
        ):
            lines.append(node.lineno)
        if isinstance(node, ast.MatchClass) and _names(node.cls) & TENSION_CLASSES:
            lines.append(node.lineno)
    return lines


def test_counter_sees_the_forms_it_forbids():
    source = (
        "isinstance(m, RotatingTension)\nisinstance(m, (UniformTension, int))\n"
        "isinstance(m, RotatingTension | GravityGradientTension)\n"
        "match m:\n    case UniformTension():\n        pass\n"
        "isinstance(m, int)\n"
    )
    assert _dispatches(ast.parse(source)) == [1, 2, 3, 5]


def test_tension_model_dispatch_only_in_declared_modules():
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = path.relative_to(PACKAGE).as_posix()
        lines = _dispatches(ast.parse(path.read_text(encoding="utf-8")))
        if lines and relative not in ALLOWED:
            found[relative] = lines
    assert not found, (
        f"dispatch on the tension-model class outside {sorted(ALLOWED)}: {found}; ask "
        f"fem_tether.loads (ends, has_body_force, given_rate, the field) or "
        f"fem_tether.tension.rate instead"
    )


def test_fem_setup_has_one_match_on_the_model():
    tree = ast.parse((PACKAGE / "fem" / "setup.py").read_text(encoding="utf-8"))
    isinstances = [
        n
        for n in ast.walk(tree)
        if isinstance(n, ast.Call)
        and isinstance(n.func, ast.Name)
        and n.func.id == "isinstance"
        and _names(n.args[1]) & TENSION_CLASSES
    ]
    matches = [
        n
        for n in ast.walk(tree)
        if isinstance(n, ast.Match)
        and any(
            isinstance(c.pattern, ast.MatchClass) and _names(c.pattern.cls) & TENSION_CLASSES
            for c in n.cases
        )
    ]
    assert isinstances == []
    assert len(matches) == 1


def test_loads_field_is_single_dispatch_with_one_registration_per_model():
    from fem_tether import loads
    from fem_tether.model import GravityGradientTension, RotatingTension, UniformTension

    for name in (
        "axial_body_acceleration",
        "axial_body_acceleration_gradient",
        "transverse_stiffness",
        "body_force_magnitude",
        "ends",
        "given_rate",
        "has_body_force",
    ):
        registry = getattr(loads, name).registry
        for cls in (UniformTension, RotatingTension, GravityGradientTension):
            assert cls in registry, f"loads.{name} has no registration for {cls.__name__}"
