"""Case files (TOML) -> validated, frozen :class:`~fem_tether.model.Case` objects.

All validation and its messages live here, in one validator (:func:`parse_case`) that
reads the TOML tables. A case file, a mapping of the same tables
(:func:`load_case`) and a :class:`~fem_tether.model.Case` built in Python
(:func:`validate_case`, which writes the case back into its tables first,
:func:`fem_tether.case_tables.case_tables`) all go
through it, so they meet the same rules and the same messages. Every problem is
collected and reported at once in a :class:`~fem_tether.errors.CaseError`; each message
names the source (the file, ``"<python>"`` or the mapping's origin), the key, the value,
what was expected and its unit.
"""

from __future__ import annotations

import bisect
import dataclasses
import difflib
import hashlib
import itertools
import math
import os
import re
import tomllib
import weakref
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fem_tether.case_tables import PYTHON_SOURCE, case_tables, plain_tables
from fem_tether.checks import Overrides
from fem_tether.errors import CaseError
from fem_tether.limits import (
    DEFAULT_ORDER,
    MAX_DENSE_NODES,
    MAX_ELEMENTS,
    MAX_NODES,
    MAX_ORDER,
    MAX_TOLERANCE,
)
from fem_tether.model import (
    GM_EARTH,
    Case,
    ExudynSettings,
    Fluid,
    Forced,
    GravityGradientTension,
    PointMass,
    RotatingTension,
    Section,
    Solver,
    StabilitySettings,
    Tether,
    Transient,
    UniformTension,
)
from fem_tether.resources import bundled_case_paths
from fem_tether.vocabulary import (
    ANALYSES,
    BOUNDARIES,
    EXCITATIONS,
    OPT_IN_ANALYSES,
    SPACINGS,
    TENSION_MODELS,
    TIME_INTEGRATORS,
)

MAX_GALERKIN_MODES = 64
MAX_EXUDYN_ELEMENTS = 1_000
MAX_STEPS_PER_CYCLE = 1_000_000
#: Points per axis of a case's stability chart (``stability.chart_points``).
MAX_CHART_POINTS = 200
#: Frequencies of a forced-response grid (``forced.points``).
MIN_FORCED_POINTS, MAX_FORCED_POINTS = 10, 20_000
#: Response stations of a forced response (``forced.response_positions``).
MAX_RESPONSE_POSITIONS = 50
#: Source shown in the messages about a mapping without an origin.
MAPPING_SOURCE = "<mapping>"
_NAME_RE = re.compile(r"^[a-z0-9_-]+$")
#: Cases :func:`parse_case` returned, valid by construction (frozen): :func:`validate_case`
#: returns them (and any case equal to one) as they are, without a second validation.
_VALIDATED: weakref.WeakSet[Case] = weakref.WeakSet()
#: A check name starts with the name of the analysis that made it.
_CHECK_NAME_RE = re.compile(rf"^({'|'.join(map(re.escape, ANALYSES))})(\.[A-Za-z0-9_]+)+$")


@dataclass(frozen=True)
class _Key:
    """Schema of one case-file key."""

    kind: str  # "float", "int", "str", "strlist", "floatlist"
    unit: str
    check: Callable[[Any], bool] | None = None
    expect: str = ""  # human text for the range, e.g. "> 0"
    required: bool = False
    choices: tuple[str, ...] = ()


def _pos(x):
    return x > 0


def _nonneg(x):
    return x >= 0


def _between(lo, hi):
    return lambda x: lo <= x <= hi


_CASE_KEYS = {
    "name": _Key("str", "-", required=True),
    "description": _Key("str", "-"),
    "analyses": _Key("strlist", "-", choices=ANALYSES),
    "tolerances_reason": _Key("str", "-"),
}
_TETHER_KEYS = {
    "length": _Key("float", "m", _pos, "> 0", required=True),
    "mass_per_length": _Key("float", "kg/m", _pos, "> 0", required=True),
    "axial_stiffness": _Key("float", "N", _pos, "> 0", required=True),
    "bending_stiffness": _Key("float", "N m^2", _nonneg, ">= 0"),
    "damping_ratio": _Key("float", "-", _nonneg, ">= 0"),
}
_SECTION_KEYS = {
    "length": _Key("float", "m", _pos, "> 0", required=True),
    "mass_per_length": _Key("float", "kg/m", _pos, "> 0", required=True),
    "mass_per_length_end": _Key("float", "kg/m", _pos, "> 0"),
    "axial_stiffness": _Key("float", "N", _pos, "> 0"),
    "axial_stiffness_end": _Key("float", "N", _pos, "> 0"),
    "bending_stiffness": _Key("float", "N m^2", _nonneg, ">= 0"),
}
_POINT_MASS_KEYS = {
    "position": _Key("float", "m", required=True),
    "mass": _Key("float", "kg", _pos, "> 0", required=True),
}
#: What the analyses of a non-uniform tether (sections, point masses) support so far:
#: (condition, key to name, reason). Anything else is refused (exit 2), never ignored.
#: Analyses that take [[tether.sections]] / [[tether.point_masses]].
_PROFILE_ANALYSES = ("modal", "perturbation", "exudyn")
#: ... and with bending stiffness (EI per section: the FEM's Hermite beam, Exudyn's cables).
_BENDING_PROFILE_ANALYSES = ("modal", "exudyn")
_PROFILE_SUPPORT = (
    "the 'modal' analysis takes sections and point masses on a tether held at both ends "
    "(boundary = 'fixed': a uniform tension, a rotating or an orbiting tether), with "
    "bending too (EI per section, 'modal' and 'exudyn' only); free "
    "ends, a [fluid] (the Galerkin flow model is for a uniform "
    "hose) and the other analyses (transient, stability) are not "
    "extended yet; 'perturbation' takes them on rotating and orbiting tethers; 'exudyn' "
    "on a uniform tension, a rotating or an orbiting tether with both ends held"
)
_BOUNDARY = _Key("str", "-", choices=BOUNDARIES)
_MODEL = _Key("str", "-", required=True, choices=TENSION_MODELS)
_TENSION_KEYS = {
    "uniform": {
        "model": _MODEL,
        "boundary": _BOUNDARY,
        "value": _Key("float", "N", _pos, "> 0", required=True),
        "end_mass": _Key("float", "kg", _pos, "> 0"),
    },
    "rotating": {
        "model": _MODEL,
        "boundary": _BOUNDARY,
        "spin_rate": _Key("float", "rad/s", _pos, "> 0", required=True),
        "end_mass": _Key("float", "kg", _nonneg, ">= 0", required=True),
    },
    "gravity_gradient": {
        "model": _MODEL,
        "boundary": _BOUNDARY,
        "lower_mass": _Key("float", "kg", _pos, "> 0", required=True),
        "upper_mass": _Key("float", "kg", _pos, "> 0", required=True),
        "lower_radius": _Key("float", "m", _pos, "> 0", required=True),
        "gm": _Key("float", "m^3/s^2", _pos, "> 0"),
        "orbit_rate": _Key("float", "rad/s", _pos, "> 0"),
    },
}
_FLUID_KEYS = {
    "mass_per_length": _Key("float", "kg/m", _pos, "> 0", required=True),
    "velocity": _Key("float", "m/s", _nonneg, ">= 0", required=True),
    "pulsation_amplitude": _Key("float", "-", lambda x: 0 <= x < 1, "in [0, 1)"),
    "pulsation_frequency": _Key("float", "rad/s", _nonneg, ">= 0"),
}
_TRANSIENT_KEYS = {
    "duration": _Key("float", "s", _pos, "> 0", required=True),
    "initial_midspan": _Key("float", "m", required=True),
    "initial_midspan_out": _Key("float", "m"),
    "modes": _Key(
        "int", "-", _between(1, MAX_GALERKIN_MODES), f"in 1..{MAX_GALERKIN_MODES}", required=True
    ),
    "method": _Key("str", "-", choices=TIME_INTEGRATORS),
    "rtol": _Key("float", "-", lambda x: 1e-14 <= x < 1, "in [1e-14, 1)"),
    "atol": _Key("float", "m", _pos, "> 0"),
    "steps_per_cycle": _Key(
        "int", "-", _between(10, MAX_STEPS_PER_CYCLE), f"in 10..{MAX_STEPS_PER_CYCLE}"
    ),
    "samples": _Key("int", "-", _between(500, 5000), "in 500..5000"),
}
_SOLVER_KEYS = {
    "modes": _Key("int", "-", _between(1, 100), "in 1..100"),
    "elements": _Key("int", "-", _between(1, MAX_ELEMENTS), f"in 1..{MAX_ELEMENTS}"),
    "order": _Key("int", "-", _between(1, MAX_ORDER), f"in 1..{MAX_ORDER}"),
    "tolerance": _Key(
        "float",
        "-",
        lambda x: 0.0 < x < MAX_TOLERANCE,
        f"a relative accuracy in (0, {MAX_TOLERANCE:g})",
    ),
}
_EXUDYN_KEYS = {
    # even: the Exudyn transients sample the node at midspan
    "elements": _Key(
        "int",
        "-",
        lambda x: 2 <= x <= MAX_EXUDYN_ELEMENTS and x % 2 == 0,
        f"an even number in 2..{MAX_EXUDYN_ELEMENTS} (a node at midspan)",
    ),
    "step_size": _Key("float", "s", _pos, "> 0"),
}
_STABILITY_KEYS = {
    "chart_points": _Key(
        "int",
        "-",
        lambda x: x == 0 or 2 <= x <= MAX_CHART_POINTS,
        f"0 (no chart) or 2..{MAX_CHART_POINTS} points per axis",
    ),
}
_FORCED_KEYS = {
    "excitation": _Key("str", "-", choices=EXCITATIONS),
    "force_position": _Key("float", "m", _nonneg, ">= 0"),
    "response_positions": _Key(
        "floatlist",
        "m",
        lambda v: 1 <= len(v) <= MAX_RESPONSE_POSITIONS and all(x >= 0 for x in v),
        f"a list of 1..{MAX_RESPONSE_POSITIONS} positions >= 0",
        required=True,
    ),
    "frequency_min": _Key("float", "rad/s", _pos, "> 0", required=True),
    "frequency_max": _Key("float", "rad/s", _pos, "> 0", required=True),
    "points": _Key(
        "int",
        "-",
        _between(MIN_FORCED_POINTS, MAX_FORCED_POINTS),
        f"in {MIN_FORCED_POINTS}..{MAX_FORCED_POINTS}",
    ),
    "spacing": _Key("str", "-", choices=SPACINGS),
}
_TABLES = (
    "case",
    "tether",
    "tension",
    "fluid",
    "transient",
    "solver",
    "tolerances",
    "exudyn",
    "stability",
    "forced",
)


def applicable_analyses(
    tension_model: str, has_fluid: bool, boundary: str = "fixed"
) -> tuple[str, ...]:
    """Analyses the contract defines for a kind of case, in pipeline order.

    The paper's perturbation theory expands about a string held at both ends, so it
    applies to rotating and orbiting tethers with ``boundary = "fixed"`` only (a free
    tip has no reference string: with M_E = 0 its T_0 = M_E L Omega^2 vanishes). A
    fluid line is modelled with its ends held (the FEM's gyroscopic model and the
    Galerkin flow model, the paper's pinned-end line): with ``boundary = "free"`` only
    the Exudyn model is left.
    """
    return tuple(
        a for a in ANALYSES if not_applicable_reason(a, tension_model, has_fluid, boundary) is None
    )


def not_applicable_reason(
    analysis: str, tension_model: str, has_fluid: bool, boundary: str = "fixed"
) -> str | None:
    """Why ``analysis`` does not apply to a kind of case (None: it applies)."""
    rotating = tension_model in ("rotating", "gravity_gradient")
    if analysis == "modal":
        if has_fluid and boundary == "free":
            return (
                "the FEM's model of a conveyed fluid (gyroscopic terms) holds both ends "
                "of the line; use tension.boundary = 'fixed'"
            )
        return None
    if analysis == "perturbation":
        if not rotating:
            return (
                "the paper's perturbation theory (Section II) is about the tension "
                "gradient of a rotating or orbiting tether"
            )
        if boundary != "fixed":
            return "it expands about a string held at both ends; a free tip has no reference string"
        return None
    if analysis in ("transient", "stability"):
        if tension_model != "uniform" or not has_fluid:
            return (
                "the Galerkin flow model (Section III) needs tension.model = 'uniform' "
                "and a [fluid] table"
            )
        if boundary != "fixed":
            return (
                "the Galerkin flow model (Section III) is the paper's pinned-end line; "
                "use tension.boundary = 'fixed'"
            )
        return None
    if analysis == "forced":
        if has_fluid:
            return (
                "the forced response superposes the real modes of a line at rest; a "
                "conveyed fluid (gyroscopic, complex modes) is not supported yet"
            )
        return None
    if analysis == "exudyn" and tension_model == "gravity_gradient" and boundary == "free":
        return (
            "the Exudyn orbit-frame model holds the tether's root at the lower body; two "
            "free end bodies are not modelled there yet (use tension.boundary = 'fixed')"
        )
    return None  # exudyn: where representable (its own analysis says what it checks)


class _Collector:
    """Collects error messages of one file."""

    def __init__(self, source: str):
        self.source = source
        self.messages: list[str] = []

    def error(self, where: str, text: str) -> None:
        self.messages.append(f"{self.source}: {where}: {text}")


def _fmt(value: Any) -> str:
    """A value as it is written in TOML (strings quoted, booleans lowercase)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, str) else str(value)


def _read_table(
    col: _Collector,
    data: dict,
    table: str,
    schema: dict[str, _Key],
    context: str = "",
) -> dict[str, Any]:
    """Type- and range-check one table; return the accepted values."""
    out: dict[str, Any] = {}
    raw = data.get(table, {})
    if not isinstance(raw, dict):
        col.error(f"[{table}]", f"expected a table, got {_fmt(raw)}")
        return out
    for key, value in raw.items():
        where = f"{table}.{key} = {_fmt(value)}"
        spec = schema.get(key)
        if spec is None:
            valid = ", ".join(sorted(schema))
            hint = difflib.get_close_matches(key, list(schema), n=1)
            did = f" (did you mean '{hint[0]}'?)" if hint else ""
            col.error(where, f"unknown key{context}{did}; valid keys: {valid}")
            continue
        unit = f" [{spec.unit}]" if spec.unit != "-" else ""
        if spec.kind == "float":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                col.error(where, f"expected a number{unit}")
                continue
            value = float(value)
            if not math.isfinite(value):
                col.error(where, f"expected a finite number{unit}")
                continue
        elif spec.kind == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                col.error(where, f"expected an integer {spec.expect}".rstrip())
                continue
        elif spec.kind == "str":
            if not isinstance(value, str):
                col.error(where, "expected a string")
                continue
            if spec.choices and value not in spec.choices:
                col.error(where, f"expected one of {', '.join(spec.choices)}")
                continue
        elif spec.kind == "strlist":
            if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                col.error(where, "expected a list of strings")
                continue
            bad = [v for v in value if v not in spec.choices]
            if bad:
                col.error(
                    where,
                    f"unknown {', '.join(map(repr, bad))}; expected a subset of "
                    f"{', '.join(spec.choices)}",
                )
                continue
            if len(set(value)) != len(value):
                col.error(where, "lists an analysis twice")
                continue
        elif spec.kind == "floatlist":
            if not isinstance(value, list) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
            ):
                col.error(where, f"expected a list of numbers{unit}")
                continue
            value = [float(v) for v in value]
            if not all(math.isfinite(v) for v in value):
                col.error(where, f"expected finite numbers{unit}")
                continue
        if spec.check is not None and not spec.check(value):
            col.error(where, f"expected {spec.expect}{unit}")
            continue
        out[key] = value
    for key, spec in schema.items():
        if spec.required and key not in raw:
            unit = f" [{spec.unit}]" if spec.unit != "-" else ""
            col.error(f"{table}.{key}", f"missing required key{context} ({spec.kind}{unit})")
    return out


def parse_case(data: dict, source: str = "<case>", sha256: str | None = None) -> Case:
    """Validate a parsed TOML document and build a :class:`Case`.

    Raises
    ------
    CaseError
        With every problem found, each naming file, key, value, expectation and unit.
    """
    if "sweep" in data:  # its points are cases (fem_tether.sweep.expand), the file is not
        raise CaseError(
            f"{source}: [sweep]: this file is a parameter study: run it with "
            f"`fem-tether sweep {source} --out DIR` (`fem-tether run` solves a "
            "single case; `fem-tether check` validates every point of the sweep)"
        )
    col = _Collector(source)
    for table in data:
        if table not in _TABLES:
            hint = difflib.get_close_matches(table, _TABLES, n=1)
            did = f" (did you mean [{hint[0]}]?)" if hint else ""
            col.error(f"[{table}]", f"unknown table{did}; valid tables: {', '.join(_TABLES)}")

    case_t = _read_table(col, data, "case", _CASE_KEYS)
    if "name" in case_t and not _NAME_RE.match(case_t["name"]):
        col.error(
            f"case.name = {_fmt(case_t['name'])}",
            "expected lowercase letters, digits, '-' or '_' (it becomes a folder name)",
        )
    data, sections, point_masses, profile_given = _read_profile(col, data)
    tether_schema = _TETHER_KEYS
    if sections is not None:
        tether_schema = {
            k: (dataclasses.replace(v, required=False) if k in ("length", "mass_per_length") else v)
            for k, v in _TETHER_KEYS.items()
        }
    tether_t = _read_table(col, data, "tether", tether_schema)
    if "tether" not in data:
        col.error("[tether]", "missing required table")
    if sections is not None:
        given = [k for k in ("length", "mass_per_length") if k in data.get("tether", {})]
        if given:
            col.error(
                ", ".join(f"tether.{k} = {_fmt(data['tether'][k])}" for k in given),
                "not allowed with [[tether.sections]]: tether.length and "
                "tether.mass_per_length come from the sections (their lengths [m] "
                "and mass_per_length [kg/m]); remove both",
            )
        tether_t.pop("length", None)
        tether_t.pop("mass_per_length", None)
        if sections:
            total = sum(sec.length for sec in sections)
            tether_t["length"] = total
            tether_t["mass_per_length"] = sum(sec.mass for sec in sections) / total
            tether_t["sections"] = tuple(sections)
    if point_masses:
        length = tether_t.get("length")
        positions = [pm.position for pm in point_masses]
        for i, pm in enumerate(point_masses):
            if length is not None and not 0.0 < pm.position < length:
                col.error(
                    f"tether.point_masses[{i}].position = {_fmt(pm.position)}",
                    f"expected strictly inside the tether, 0 < position < L = "
                    f"{length:.9g} [m] (an end mass belongs to [tension])",
                )
        if len(set(positions)) != len(positions):
            col.error(
                f"tether.point_masses positions = {positions}",
                "two masses at the same position; give one with their sum [kg]",
            )
        tether_t["point_masses"] = tuple(sorted(point_masses, key=lambda pm: pm.position))

    tension_raw = data.get("tension")
    tension = None
    model_name = None
    if not isinstance(tension_raw, dict):
        col.error(
            "[tension]",
            "missing required table (with tension.model = " + " | ".join(TENSION_MODELS) + ")",
        )
    else:
        model_name = tension_raw.get("model")
        if model_name not in TENSION_MODELS:
            col.error(
                f"tension.model = {_fmt(model_name)}",
                f"expected one of {', '.join(TENSION_MODELS)}",
            )
            model_name = None
        else:
            ctx = f" for tension.model = '{model_name}'"
            tt = _read_table(col, data, "tension", _TENSION_KEYS[model_name], ctx)
            tension = _build_tension(col, model_name, tt)

    fluid = None
    if "fluid" in data:
        ft = _read_table(col, data, "fluid", _FLUID_KEYS)
        if model_name is not None and model_name != "uniform":
            col.error(
                "[fluid]",
                f"a [fluid] table is allowed only with tension.model = "
                f"'uniform', not '{model_name}'",
            )
        mu = ft.get("pulsation_amplitude", 0.0)
        lam = ft.get("pulsation_frequency", 0.0)
        if mu > 0 and lam <= 0:
            col.error(
                f"fluid.pulsation_frequency = {lam}",
                f"expected > 0 [rad/s] when fluid.pulsation_amplitude = {mu} > 0",
            )
        if all(k in ft for k in ("mass_per_length", "velocity")):
            fluid = Fluid(**ft)

    analyses_given = case_t.get("analyses")
    boundary = getattr(tension, "boundary", None) or (
        tension_raw.get("boundary", "fixed") if isinstance(tension_raw, dict) else "fixed"
    )
    applicable = (
        applicable_analyses(model_name, fluid is not None, boundary) if model_name else ANALYSES
    )
    notes: list[str] = []
    what = f"tension.model = '{model_name}', boundary = '{boundary}'" + (
        " with a [fluid]" if fluid else ""
    )
    if analyses_given is not None:
        if not analyses_given:
            col.error(
                "case.analyses = []",
                "expected at least one analysis; applicable to "
                f"{what}: {', '.join(applicable) or 'none'} (leave the key out for "
                "the default: all that apply except 'exudyn')",
            )
        for a in analyses_given:
            if model_name and a not in applicable:
                reason = not_applicable_reason(a, model_name, fluid is not None, boundary)
                col.error(
                    f"case.analyses = {analyses_given}",
                    f"'{a}' does not apply to {what} ({reason}); applicable: "
                    f"{', '.join(applicable) or 'none'}",
                )
        analyses = tuple(a for a in ANALYSES if a in analyses_given)
    else:
        analyses = tuple(
            a
            for a in applicable
            if a not in OPT_IN_ANALYSES and (a != "forced" or "forced" in data)
        )

    transient = None
    if "transient" in data:
        tr = _read_table(col, data, "transient", _TRANSIENT_KEYS)
        if fluid is None and "exudyn" not in analyses:
            col.error(
                "[transient]",
                "the [transient] table is used only by a fluid line "
                "(analyses 'transient', 'stability') or by the 'exudyn' analysis",
            )
        if all(k in tr for k in ("duration", "initial_midspan", "modes")):
            transient = Transient(**tr)
    elif fluid is not None and analyses_given is None:
        # the default list of a fluid line without [transient]: modal only, said in a note
        dropped = [a for a in analyses if a in ("transient", "stability")]
        analyses = tuple(a for a in analyses if a not in dropped)
        if dropped:
            notes.append(
                f"analyses {' and '.join(repr(a) for a in dropped)} left out: they "
                "need a [transient] table (duration [s], initial_midspan [m], "
                "modes); add one to run them"
            )
    for needs in ("transient", "stability"):
        if needs in analyses and needs in applicable and "transient" not in data:
            col.error(
                f"case.analyses includes '{needs}'",
                "it needs a [transient] table (duration [s], initial_midspan [m], modes)",
            )
    if (
        transient is not None
        and "transient" in analyses
        and transient.initial_midspan == 0.0
        and transient.initial_midspan_out == 0.0
    ):
        col.error(
            "transient.initial_midspan = 0.0",
            "with transient.initial_midspan_out = 0 as well the line starts at rest in "
            "its equilibrium and never moves (the Galerkin model is homogeneous: the "
            "history is 0); expected a nonzero release deflection [m]",
        )
    if analyses_given is None and model_name and not analyses and tension is not None:
        by_reason: dict[str, list[str]] = {}
        for a in ("modal", "transient", "stability"):
            why = not_applicable_reason(a, model_name, fluid is not None, boundary)
            if why:
                by_reason.setdefault(why, []).append(f"'{a}'")
        reasons = "; ".join(f"{', '.join(names)}: {why}" for why, names in by_reason.items())
        col.error(
            "case.analyses",
            f"no default analysis applies to {what} ({reasons}); "
            f"applicable: {', '.join(applicable) or 'none'} (opt-in, name it in "
            "case.analyses)",
        )
    if (
        analyses_given is not None
        and "perturbation" in analyses
        and tension is not None
        and "perturbation" in applicable
    ):
        _check_string_theory(col, analyses_given, tether_t, tension)

    if profile_given and analyses_given is None:
        takes = _BENDING_PROFILE_ANALYSES if _profile_bending(tether_t) else _PROFILE_ANALYSES
        dropped = [a for a in analyses if a not in takes]
        if dropped:
            analyses = tuple(a for a in analyses if a in takes)
            notes.append(
                f"analyses {', '.join(repr(a) for a in dropped)} left out: they do "
                "not take [[tether.sections]] / [[tether.point_masses]]"
                + (" with bending_stiffness > 0" if takes is _BENDING_PROFILE_ANALYSES else "")
                + " yet"
            )
    if profile_given:
        _check_profile_support(col, profile_given, tension, fluid, tether_t, analyses)

    solver = Solver(**_read_table(col, data, "solver", _SOLVER_KEYS))
    _check_mesh_size(col, solver, bending=_profile_bending(tether_t), fluid=fluid is not None)
    _check_mode_count(col, solver, model_name, boundary, tether_t)
    exudyn = ExudynSettings(**_read_table(col, data, "exudyn", _EXUDYN_KEYS))
    if "exudyn" in data and "exudyn" not in analyses:
        col.error("[exudyn]", "the [exudyn] table needs 'exudyn' in case.analyses")
    stability = StabilitySettings(**_read_table(col, data, "stability", _STABILITY_KEYS))
    if "stability" in data and "stability" not in analyses:
        col.error("[stability]", "the [stability] table needs 'stability' in case.analyses")
    forced = _read_forced(col, data, analyses, tether_t, tension)
    if forced is not None and solver.elements is not None:
        order = solver.order if solver.order is not None else DEFAULT_ORDER
        nodes = solver.elements * order + 1
        if nodes > MAX_DENSE_NODES:
            col.error(
                f"solver.elements = {solver.elements}",
                f"with solver.order = {order} the mesh has {nodes} nodes; the forced "
                f"analysis (dense modal basis of every mode) takes at most "
                f"{MAX_DENSE_NODES}; leave solver.elements out (the default mesh is "
                "sized for frequency_max)",
            )

    tolerances = {}
    tol_raw = data.get("tolerances", {})
    if isinstance(tol_raw, dict):
        for key, value in tol_raw.items():
            where = f"tolerances.{_fmt(key)} = {_fmt(value)}"
            if not _CHECK_NAME_RE.match(key):
                col.error(
                    where,
                    "expected a check name such as "
                    "'modal.in_plane.fem.omega_1.vs_exact' (quote dotted names)",
                )
            elif (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or value <= 0
            ):
                col.error(where, "expected a finite relative tolerance > 0 [-]")
            else:
                tolerances[key] = float(value)
    else:
        col.error("[tolerances]", "expected a table of check name = relative tolerance")

    if col.messages:
        raise CaseError(col.messages)
    case = Case(
        name=case_t["name"],
        description=case_t.get("description", ""),
        tether=Tether(**tether_t),
        tension=tension,
        analyses=analyses,
        fluid=fluid,
        transient=transient,
        solver=solver,
        exudyn=exudyn,
        stability=stability,
        forced=forced,
        tolerances=Overrides(tolerances, case_t.get("tolerances_reason", "")),
        source=source,
        sha256=sha256,
        notes=tuple(notes),
    )
    _VALIDATED.add(case)
    return case


def _read_profile(col: _Collector, data: dict):
    """``[[tether.sections]]`` and ``[[tether.point_masses]]``: (data without them,
    sections or None, point masses, the keys given)."""
    raw = data.get("tether")
    if not isinstance(raw, dict) or not ({"sections", "point_masses"} & set(raw)):
        return data, None, (), ()
    raw = dict(raw)
    given = tuple(k for k in ("sections", "point_masses") if k in raw)
    out = {}
    for key, schema, kind in (
        ("sections", _SECTION_KEYS, Section),
        ("point_masses", _POINT_MASS_KEYS, PointMass),
    ):
        if key not in raw:
            continue
        items = raw.pop(key)
        if (
            not isinstance(items, list)
            or not items
            or not all(isinstance(item, dict) for item in items)
        ):
            col.error(
                f"tether.{key} = {_fmt(items)}",
                f"expected a non-empty array of tables ([[tether.{key}]])",
            )
            out[key] = []
            continue
        built = []
        for i, item in enumerate(items):
            name = f"tether.{key}[{i}]"
            got = _read_table(col, {name: item}, name, schema)
            if key == "sections" and "axial_stiffness_end" in got and "axial_stiffness" not in got:
                col.error(
                    f"{name}.axial_stiffness_end = {_fmt(got['axial_stiffness_end'])}",
                    f"needs {name}.axial_stiffness (EA at the section's start [N])",
                )
                continue
            if all(k in got for k, spec in schema.items() if spec.required):
                built.append(kind(**got))
        out[key] = built if len(built) == len(items) else []
    return ({**data, "tether": raw}, out.get("sections"), tuple(out.get("point_masses", ())), given)


def _profile_bending(tether_t: dict) -> bool:
    """EI > 0 on a tether with sections or point masses ([tether] or a section's own)."""
    return tether_t.get("bending_stiffness", 0.0) > 0.0 or any(
        sec.bending_stiffness for sec in tether_t.get("sections", ()) or ()
    )


def _check_profile_support(
    col: _Collector, given, tension, fluid, tether_t: dict, analyses
) -> None:
    """A non-uniform tether where an analysis cannot take it yet: refused, with the key."""
    keys = " and ".join(f"[[tether.{k}]]" for k in given)
    problems = []
    if tension is not None and tension.boundary != "fixed" and tension.model != "gravity_gradient":
        problems.append(f"tension.model = '{tension.model}', boundary = '{tension.boundary}'")
    if fluid is not None:
        problems.append(
            "a [fluid] table (the Galerkin flow model and the FEM's fluid "
            "terms are for a uniform hose)"
        )
    if _profile_bending(tether_t):
        # a point mass on a piece without bending (EI = 0 on both sides) kinks the line;
        # the FEM's beam elements are C1 wherever the tether is a beam somewhere
        sections = tether_t.get("sections") or ()
        ends = list(itertools.accumulate(sec.length for sec in sections))
        for i, pm in enumerate(tether_t.get("point_masses", ())):
            ei = []
            for d in (-1e-9, 1e-9):  # the section on each side of the mass
                k = min(bisect.bisect_right(ends, pm.position + d), len(sections) - 1)
                own = sections[k].bending_stiffness if sections else None
                ei.append(tether_t.get("bending_stiffness", 0.0) if own is None else own)
            if max(ei) == 0.0:
                col.error(
                    f"tether.point_masses[{i}].position = {_fmt(pm.position)}",
                    "on a piece with bending_stiffness = 0 of a tether with bending elsewhere: "
                    "the string kinks at the mass, which the FEM's C1 beam elements cannot "
                    "represent (give that section a bending_stiffness > 0, or none anywhere)",
                )
    bent = [a for a in analyses if a not in _BENDING_PROFILE_ANALYSES]
    if _profile_bending(tether_t) and bent:
        problems.append(
            f"bending_stiffness > 0 and case.analyses {bent} (with bending, sections and "
            "point masses are taken by 'modal' and 'exudyn' only: the string perturbation "
            "theory has no EI)"
        )
    others = [a for a in analyses if a not in _PROFILE_ANALYSES]
    if others:
        problems.append(f"case.analyses {others}")
    for problem in problems:
        col.error(keys, f"not supported with {problem}: {_PROFILE_SUPPORT}")


def _read_forced(
    col: _Collector, data: dict, analyses: tuple, tether_t: dict, tension
) -> Forced | None:
    """The ``[forced]`` table: keys, ranges, and what they mean for this tether."""
    if "forced" not in data:
        if "forced" in analyses:
            col.error(
                "case.analyses includes 'forced'",
                "it needs a [forced] table "
                "(frequency_min [rad/s], frequency_max [rad/s], response_positions [m])",
            )
        return None
    ft = _read_table(col, data, "forced", _FORCED_KEYS)
    if "forced" not in analyses:
        col.error(
            "[forced]",
            "the [forced] table needs 'forced' in case.analyses (or leave case.analyses out)",
        )
    excitation = ft.get("excitation", "point_force")
    low, high = ft.get("frequency_min"), ft.get("frequency_max")
    if low is not None and high is not None and not high > low:
        col.error(
            f"forced.frequency_max = {high}", f"expected > forced.frequency_min = {low} [rad/s]"
        )
    length = tether_t.get("length")
    boundary = getattr(tension, "boundary", "fixed")
    model = getattr(tension, "model", None)
    # which ends are held transversely (fem_tether.fem.setup.build_setup)
    held = {
        "uniform": (boundary == "fixed",) * 2,
        "rotating": (True, boundary == "fixed"),
        "gravity_gradient": (boundary == "fixed",) * 2,
    }.get(model, (False, False))
    position = ft.get("force_position")
    if excitation == "point_force":
        if position is None:
            col.error(
                "forced.force_position",
                "missing; required with forced.excitation = "
                "'point_force' (unstretched s of the force, in [0, L] [m])",
            )
        elif length is not None:
            if position > length:
                col.error(
                    f"forced.force_position = {position}",
                    f"expected in [0, tether.length = {length}] [m]",
                )
            elif (position == 0.0 and held[0]) or (position == length and held[1]):
                col.error(
                    f"forced.force_position = {position}",
                    "the end there is held transversely (the support takes the force, "
                    "the tether does not move); expected a position inside the tether "
                    "or at a free end [m]",
                )
    else:
        if position is not None:
            col.error(
                f"forced.force_position = {position}",
                "applies only with forced.excitation = 'point_force' (support motion "
                "moves the end at s = 0)",
            )
        if model is not None and not all(held):
            col.error(
                f"forced.excitation = {_fmt(excitation)}",
                f"needs both ends held transversely (tension.boundary = 'fixed'); with "
                f"tension.model = '{model}', boundary = '{boundary}' an end is free, so "
                "the quasi-static motion of the support is a rigid motion",
            )
    positions = ft.get("response_positions")
    if positions is not None and length is not None:
        beyond = [p for p in positions if p > length]
        if beyond:
            col.error(
                f"forced.response_positions = {positions}",
                f"{', '.join(map(str, beyond))} beyond tether.length = {length}; "
                "expected positions in [0, L] [m]",
            )
    if not all(k in ft for k in ("frequency_min", "frequency_max", "response_positions")):
        return None
    return Forced(
        frequency_min=ft["frequency_min"],
        frequency_max=ft["frequency_max"],
        response_positions=tuple(ft["response_positions"]),
        excitation=excitation,
        force_position=position,
        points=ft.get("points", 1000),
        spacing=ft.get("spacing", "linear"),
    )


def _check_string_theory(col: _Collector, analyses_given, tether_t: dict, tension) -> None:
    """'perturbation' asked for explicitly on a bending-dominated tether: refused."""
    from fem_tether.errors import SolveError
    from fem_tether.perturbation import bending_outside_range

    if tether_t.get("bending_stiffness", 0.0) == 0.0 or not all(
        k in tether_t for k in ("length", "mass_per_length", "axial_stiffness")
    ):
        return
    try:
        reason = bending_outside_range(Tether(**tether_t), tension, 1)
    except (SolveError, ValueError, ZeroDivisionError):
        return  # no tension to compare (slack): the solve says so
    if reason is not None:
        col.error(
            f"case.analyses = {analyses_given}",
            f"'perturbation' does not apply: {reason} (leave 'perturbation' out)",
        )


def _check_mesh_size(
    col: _Collector, solver: Solver, *, bending: bool = False, fluid: bool = False
) -> None:
    """At most ``MAX_NODES`` nodes (the sparse path, ``fem_tether.fem.large``); beams
    (EI > 0) and fluid lines, which only the dense path solves, at most
    ``MAX_DENSE_NODES``."""
    if solver.elements is None:
        return
    order = solver.order if solver.order is not None else DEFAULT_ORDER
    nodes = solver.elements * order + 1
    if nodes > MAX_NODES:
        col.error(
            f"solver.elements = {solver.elements}",
            f"with solver.order = {order} the mesh has {nodes} nodes; the FEM takes at "
            f"most {MAX_NODES} (elements x order <= {MAX_NODES - 1}); the "
            "default mesh already reaches 1e-8, fewer elements of higher order do better",
        )
    elif nodes > MAX_DENSE_NODES and (bending or fluid):
        what = "a beam (tether.bending_stiffness > 0)" if bending else "a fluid line"
        col.error(
            f"solver.elements = {solver.elements}",
            f"with solver.order = {order} the mesh has {nodes} nodes; for {what} the "
            f"FEM takes at most {MAX_DENSE_NODES} (elements x order <= "
            f"{MAX_DENSE_NODES - 1}: only strings without fluid have the sparse "
            "large-mesh path); the default mesh already reaches 1e-8",
        )


def _transverse_dofs(elements: int, order: int, model: str, boundary: str, bending: bool) -> int:
    """Transverse DOFs per plane of the FEM eigenproblem (``fem_tether.fem.solve``).

    Lagrange elements of order p (EI = 0): elements p + 1 nodes; C1 Hermite elements of
    degree max(p + 1, 3) (EI > 0): 2 (elements + 1) + elements (degree - 3) DOFs. An end
    held transversely removes one: both ends for ``fixed`` (and for ``gravity_gradient``),
    the root only for a ``rotating`` free tip, none for ``uniform`` free ends.
    """
    if bending:
        dofs = 2 * (elements + 1) + elements * (max(order + 1, 3) - 3)
    else:
        dofs = elements * order + 1
    held = {
        "uniform": 2 if boundary == "fixed" else 0,
        "rotating": 2 if boundary == "fixed" else 1,
        "gravity_gradient": 2 if boundary == "fixed" else 0,
    }.get(model, 2)
    return dofs - held


def _check_mode_count(
    col: _Collector, solver: Solver, model: str | None, boundary: str, tether_t: dict
) -> None:
    """A mesh given in [solver] must hold solver.modes transverse modes per plane."""
    if solver.elements is None or model is None:
        return  # the default mesh grows with solver.modes
    order = solver.order if solver.order is not None else DEFAULT_ORDER
    bending = _profile_bending(tether_t)
    dofs = _transverse_dofs(solver.elements, order, model, boundary, bending)
    if solver.modes > dofs:
        col.error(
            f"solver.modes = {solver.modes}",
            f"the mesh of solver.elements = {solver.elements} of order {order} has only "
            f"{max(dofs, 0)} transverse DOFs per plane here; expected solver.modes <= "
            f"{max(dofs, 0)}, or more elements (leave solver.elements out for a mesh "
            "that meets the accuracy target)",
        )


def _build_tension(col: _Collector, model: str, tt: dict):
    boundary = tt.get("boundary", "fixed")
    values = {k: v for k, v in tt.items() if k != "model"}
    if model == "uniform":
        if boundary == "free" and "end_mass" not in tt:
            col.error(
                "tension.end_mass",
                "missing; required with tension.boundary = 'free' (the mass at each end, > 0 [kg])",
            )
            return None
        if boundary == "fixed" and "end_mass" in tt:
            col.error(
                f"tension.end_mass = {tt['end_mass']}",
                "applies only with tension.boundary = 'free' (ends held transversely "
                "carry no end mass)",
            )
            return None
        return UniformTension(**values) if "value" in tt else None
    if model == "rotating":
        if tt.get("end_mass") == 0.0 and boundary != "free":
            col.error(
                "tension.end_mass = 0.0",
                "expected > 0 [kg] with tension.boundary = 'fixed' (a zero end mass is "
                "allowed only with boundary = 'free': the tension then vanishes at the tip)",
            )
            return None
        if "spin_rate" in tt and "end_mass" in tt:
            return RotatingTension(**values)
        return None
    # gravity gradient
    if boundary == "free" and "orbit_rate" in tt:
        col.error(
            f"tension.orbit_rate = {tt['orbit_rate']}",
            "not allowed with tension.boundary = 'free': two free bodies set their "
            "own orbit rate (the whole stretched system's relative equilibrium, centre "
            "of mass on a circular orbit); leave orbit_rate out [rad/s]",
        )
        return None
    if all(k in tt for k in ("lower_mass", "upper_mass", "lower_radius")):
        values.setdefault("gm", GM_EARTH)
        return GravityGradientTension(**values)
    return None


def resolve_case_path(spec: str | os.PathLike) -> Path:
    """A case argument as a path: a file, or the name of a bundled case.

    Parameters
    ----------
    spec : str or path-like
        A path to a TOML file, or a bundled case's name (``"taut-string"``; see
        ``fem-tether list``).

    Returns
    -------
    Path
        The file (it may not exist: reading it then names the problem).
    """
    path = Path(spec)
    if path.exists() or path.suffix == ".toml":
        return path
    for bundled in bundled_case_paths():
        if bundled.stem == str(spec):
            return bundled
    return path


def load_case(source: str | os.PathLike | Mapping[str, Any], *, origin: str | None = None) -> Case:
    """Read and validate one case: a file, a bundled case, or a mapping of TOML tables.

    Parameters
    ----------
    source : str, path-like or mapping
        A TOML case file (see the README's "Case files" for its keys); the name of a
        bundled case (``"rotating-mass-ratio-1p0"``; ``fem-tether list`` shows them);
        or a mapping with the TOML tables, e.g. ``{"case": {"name": "taut"}, "tether":
        {...}, "tension": {"model": "uniform", "value": 100.0}}``.
    origin : str, optional
        For a mapping: the source named in its messages (default ``"<mapping>"``).

    Returns
    -------
    Case
        Validated; ``case.source`` is the file (or the origin), ``case.sha256`` the
        file's SHA-256 (None for a mapping).

    Raises
    ------
    CaseError
        Unreadable file, TOML syntax error, or any invalid key (all reported at once).
    """
    if isinstance(source, Mapping):
        return parse_case(plain_tables(source), source=origin or MAPPING_SOURCE)
    if origin is not None:
        raise TypeError("load_case: 'origin' names a mapping; a file is named by its path")
    path = resolve_case_path(source)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise CaseError(f"{path}: cannot read the case file: {exc.strerror}") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise CaseError(f"{path}: not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: TOML syntax error: {exc}") from None
    return parse_case(data, source=str(path), sha256=hashlib.sha256(raw).hexdigest())


def validate_case(case: Case) -> Case:
    """Validate a :class:`Case` built in Python, as if it were read from a case file.

    The case is written back into its TOML tables
    (:func:`~fem_tether.case_tables.case_tables`) and read by the one validator, so a
    Python-built case meets the rules and messages of a file; its
    ``analyses``, when given, count as listed in the file. A case :func:`load_case` (or
    :func:`parse_case`) returned, or one equal to it, is returned as it is.

    Parameters
    ----------
    case : Case

    Returns
    -------
    Case
        The validated case: ``analyses`` filled in and in pipeline order, ``source``
        ``"<python>"`` unless the case names one; its own notes kept.

    Raises
    ------
    CaseError
        With every problem, each message starting with ``case.source`` or
        ``"<python>"``.
    TypeError
        ``case`` is not a :class:`Case`.
    """
    if not isinstance(case, Case):
        raise TypeError(
            f"expected a fem_tether.Case, got {type(case).__name__} (read a "
            "file, a bundled name or a mapping with fem_tether.load_case)"
        )
    try:
        if case in _VALIDATED:
            return case
    except TypeError:  # an unhashable field (a list, a dict): not from parse_case
        pass
    source = case.source or PYTHON_SOURCE
    valid = parse_case(case_tables(case), source=source, sha256=case.sha256)
    return dataclasses.replace(valid, notes=tuple(dict.fromkeys((*case.notes, *valid.notes))))
