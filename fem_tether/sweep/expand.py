"""The ``[sweep]`` table of a case file -> the points of a parameter study, all validated.

A sweep file is a case file with one more table::

    [sweep]
    "tension.spin_rate" = {linspace = [0.05, 0.5, 10]}   # rad/s
    "tension.end_mass" = [50.0, 100.0]                    # kg
    grid = "product"                                      # or "zip"

Parameters are named by their dotted key (``table.key``; a TOML sub-table such as
``[sweep.tension]`` with ``spin_rate = [...]`` is the same) and given as

- a list of values (any type the key takes);
- ``{linspace = [a, b, n]}``: n values from a to b, evenly spaced (integers when a, b
  and the step are integers, so counts such as ``solver.elements`` can be swept);
- ``{logspace = [a, b, n]}``: n values from a to b (both > 0), evenly spaced in log,
  like ``numpy.geomspace`` (the end points are values, not exponents);
- ``{normal = [mean, sd]}`` or ``{uniform = [a, b]}``: ``sweep.samples`` random draws,
  reproducible from ``sweep.seed`` (default 0). Each parameter has its own stream
  (seeded by ``sweep.seed`` and the key's name), so adding a parameter leaves the draws
  of the others unchanged; the random parameters are drawn jointly (sample i of each).

``sweep.grid = "product"`` (default) takes every combination of the listed parameters
(the first varies slowest), times the samples; ``"zip"`` takes them side by side (all
lists, and ``sweep.samples``, of one length). ``sweep.outputs`` chooses the columns of
the table (:data:`OUTPUT_GROUPS`, or a dotted path into results.json such as
``"modal.in_plane.perturbation.omega"``); default ``["frequencies", "checks"]``.

Every expanded point is validated by the case validator
(:func:`fem_tether.cases.parse_case`); every problem, of the ``[sweep]`` table and of
all points, is reported in one :class:`~fem_tether.errors.CaseError` before anything
runs. Identical problems of several points are reported once, naming the points.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tomllib
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fem_tether._version import __version__
from fem_tether.case_tables import plain_tables
from fem_tether.cases import parse_case, resolve_case_path
from fem_tether.errors import CaseError
from fem_tether.resources import bundled_sweep_paths
from fem_tether.vocabulary import ANALYSES

#: Keys of ``[sweep]`` itself; every other key is a parameter.
SWEEP_KEYS = ("grid", "samples", "seed", "outputs")
GRIDS = ("product", "zip")
RANGES = ("linspace", "logspace")
DISTRIBUTIONS = ("normal", "uniform")
#: ``sweep.outputs`` groups: ``frequencies`` = the FEM's omega of both planes as solved
#: (``<plane>.omega_<n>``) and as tracked branches (``<plane>.branch_<k>.omega``);
#: ``checks`` = every check's pass/fail (``check.<name>``) and the count of failed
#: verification checks; ``perturbation_terms`` = the perturbation theory's terms per mode
#: (omega*_n^2, b, b2, b3) as the point's perturbation analysis computed them;
#: ``continuum`` = omega_n^2 of the independent continuum solver at the point
#: (:func:`fem_tether.sweep.point.point_values`).
OUTPUT_GROUPS = ("frequencies", "checks", "perturbation_terms", "continuum")
DEFAULT_OUTPUTS = ("frequencies", "checks")
#: Most points a sweep may expand to (a typo in n should not start a week-long run).
MAX_POINTS = 100_000
#: Most random points chained by nearest neighbours for branch tracking.
MAX_CHAIN = 5_000
#: Case keys a sweep cannot vary.
_FIXED_KEYS = ("case.name", "case.analyses")


@dataclass(frozen=True, eq=False)
class SweepPoint:
    """One expanded point of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep (0-based; the table's ``point`` column).
    values : dict
        Swept key (``"tension.spin_rate"``) -> its value at this point.
    tables : dict
        The point's complete case tables (the file's tables with the values set).
    key : str
        SHA-256 of the point's content (tables, outputs, fem-tether version): a rerun
        skips a point whose key is already done.
    source : str
        The name used in the point's messages: file and point.
    case : Case or None
        The point's case as the validator built it when the sweep was expanded
        (``parse_case(tables, source=source)``; not part of the key); None: parse
        ``tables`` when solving.
    """

    index: int
    values: dict
    tables: dict
    key: str
    source: str
    case: Any = field(default=None, repr=False)


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """A validated sweep: what to run and what to collect.

    Attributes
    ----------
    name : str
        ``case.name`` of the file: the output folder ``DIR/<name>/``.
    source : str
        The file.
    parameters : tuple of str
        Swept keys, in the file's order (the table's parameter columns).
    grid : str
        ``"product"`` or ``"zip"``.
    points : tuple of SweepPoint
    outputs : tuple of str
    shape : tuple of int
        Lengths of the product grid's axes (one per listed parameter, then the samples);
        for ``zip`` the single length.
    random : tuple of str
        The parameters drawn at random.
    chain : tuple of int
        Point indices in the order branches are tracked (neighbouring points):
        serpentine through a product grid, file order for zip, nearest neighbours for
        random samples.
    """

    name: str
    source: str
    parameters: tuple[str, ...]
    grid: str
    points: tuple[SweepPoint, ...]
    outputs: tuple[str, ...]
    shape: tuple[int, ...]
    random: tuple[str, ...] = ()
    chain: tuple[int, ...] = field(default=())


def _flatten(raw: Mapping, prefix: str = "") -> dict[str, Any]:
    """``{"tension": {"spin_rate": [...]}}`` -> ``{"tension.spin_rate": [...]}``; an inline
    table with a range or distribution key is a value, not a sub-table."""
    out: dict[str, Any] = {}
    for key, value in raw.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and not (set(value) & {*RANGES, *DISTRIBUTIONS}) and value:
            out.update(_flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


def _number(x: Any) -> bool:
    return not isinstance(x, bool) and isinstance(x, (int, float)) and math.isfinite(x)


def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, str) else str(value)


def _range_values(kind: str, args: list, where: str, errors: list[str]) -> list | None:
    if not (
        isinstance(args, list)
        and len(args) == 3
        and all(_number(a) for a in args[:2])
        and isinstance(args[2], int)
        and not isinstance(args[2], bool)
    ):
        errors.append(
            f"{where}: expected {{{kind} = [a, b, n]}} with finite numbers a, b "
            "(in the key's unit) and an integer count n >= 1"
        )
        return None
    a, b, n = args
    if n < 1 or n > MAX_POINTS:
        errors.append(f"{where}: expected a count n in 1..{MAX_POINTS}, got {n}")
        return None
    if kind == "logspace" and (a <= 0 or b <= 0):
        errors.append(
            f"{where}: expected end points a, b > 0 for a logarithmic range (they "
            "are values, like numpy.geomspace, not exponents)"
        )
        return None
    import numpy as np

    if n == 1:
        return [a]
    if kind == "linspace":
        if all(isinstance(v, int) for v in (a, b)) and (b - a) % (n - 1) == 0:
            step = (b - a) // (n - 1)
            return [a + i * step for i in range(n)]
        return [float(v) for v in np.linspace(float(a), float(b), n)]
    return [float(v) for v in np.geomspace(float(a), float(b), n)]


def _draws(
    kind: str, args: list, key: str, samples: int, seed: int, where: str, errors: list[str]
) -> list | None:
    if not (isinstance(args, list) and len(args) == 2 and all(_number(a) for a in args)):
        names = "mean, sd" if kind == "normal" else "a, b"
        errors.append(
            f"{where}: expected {{{kind} = [{names}]}} with two finite numbers (in the key's unit)"
        )
        return None
    p, q = float(args[0]), float(args[1])
    if kind == "normal" and q < 0:
        errors.append(f"{where}: expected a standard deviation sd >= 0, got {q}")
        return None
    if kind == "uniform" and q < p:
        errors.append(f"{where}: expected a <= b, got [{p}, {q}]")
        return None
    import numpy as np

    # one stream per parameter, from the seed and the key's name: reproducible, and
    # independent of the other parameters and of their order in the file
    rng = np.random.default_rng([seed, zlib.crc32(key.encode("utf-8"))])
    values = rng.normal(p, q, samples) if kind == "normal" else rng.uniform(p, q, samples)
    return [float(v) for v in values]


def _set(tables: dict, key: str, value: Any) -> None:
    table, _, name = key.partition(".")
    target = tables.setdefault(table, {})
    if isinstance(target, dict):
        target[name] = value


def point_key(tables: Mapping, outputs: Sequence[str]) -> str:
    """SHA-256 of a point's content: its case tables, the outputs, fem-tether's version."""
    text = json.dumps(
        {"tables": tables, "outputs": list(outputs), "version": __version__},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _serpentine(shape: tuple[int, ...]) -> list[tuple[int, ...]]:
    """Grid indices in an order where consecutive points are grid neighbours."""
    if not shape:
        return [()]
    if len(shape) == 1:
        return [(i,) for i in range(shape[0])]
    out = []
    inner = _serpentine(shape[1:])
    for i in range(shape[0]):
        line = inner if i % 2 == 0 else inner[::-1]
        out += [(i, *rest) for rest in line]
    return out


def _nearest_chain(points: list[dict], keys: Sequence[str]) -> list[int]:
    """A chain through random samples, each step to the nearest unvisited point (the
    numeric parameters scaled to their ranges); beyond :data:`MAX_CHAIN` points (the
    search is quadratic), the points sorted by their numeric parameters."""
    import numpy as np

    numeric = [k for k in keys if all(_number(p[k]) for p in points)]
    if not numeric or len(points) < 3:
        return list(range(len(points)))
    x = np.array([[float(p[k]) for k in numeric] for p in points])
    span = x.max(axis=0) - x.min(axis=0)
    x = (x - x.min(axis=0)) / np.where(span > 0, span, 1.0)
    if len(points) > MAX_CHAIN:
        return [int(i) for i in np.lexsort(x.T[::-1])]
    chain = [0]
    left = np.ones(len(points), dtype=bool)
    left[0] = False
    for _ in range(len(points) - 1):
        distance = np.sum((x - x[chain[-1]]) ** 2, axis=1)
        distance[~left] = np.inf
        nxt = int(np.argmin(distance))  # the first of equals: deterministic
        chain.append(nxt)
        left[nxt] = False
    return chain


def _check_outputs(raw: Any, source: str, errors: list[str]) -> tuple[str, ...]:
    if raw is None:
        return DEFAULT_OUTPUTS
    where = f"{source}: sweep.outputs = {_fmt(raw)}"
    if not isinstance(raw, list) or not raw or not all(isinstance(v, str) for v in raw):
        errors.append(
            f"{where}: expected a non-empty list of strings: "
            f"{', '.join(OUTPUT_GROUPS)} or dotted paths into results.json"
        )
        return DEFAULT_OUTPUTS
    for item in raw:
        if item not in OUTPUT_GROUPS and item.split(".", 1)[0] not in ANALYSES:
            errors.append(
                f"{where}: unknown output {item!r}; expected one of "
                f"{', '.join(OUTPUT_GROUPS)} or a results.json path starting with "
                f"an analysis ({', '.join(ANALYSES)}), e.g. "
                "'modal.in_plane.perturbation.omega'"
            )
    if len(set(raw)) != len(raw):
        errors.append(f"{where}: lists an output twice")
    return tuple(raw)


def _integer(raw: Any, key: str, low: int, source: str, errors: list[str]) -> int | None:
    if raw is None:
        return None
    if isinstance(raw, bool) or not isinstance(raw, int) or raw < low:
        errors.append(f"{source}: sweep.{key} = {_fmt(raw)}: expected an integer >= {low}")
        return None
    return raw


def _group(messages: list[tuple[int, str, str]], n_points: int, source: str) -> list[str]:
    """Point problems -> one message per distinct problem, naming its points."""
    by_text: dict[str, list[tuple[int, str]]] = {}
    for index, label, text in messages:
        by_text.setdefault(text, []).append((index, label))
    out = []
    for text, where in by_text.items():
        if len(where) == n_points and n_points > 1:
            out.append(f"{source}: every sweep point: {text}")
        elif len(where) == 1:
            out.append(f"{source}: sweep point {where[0][0]} ({where[0][1]}): {text}")
        else:
            shown = ", ".join(f"{i} ({label})" for i, label in where[:5])
            more = f" and {len(where) - 5} more" if len(where) > 5 else ""
            out.append(f"{source}: sweep points {shown}{more}: {text}")
    return out


def _label(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k} = {_fmt(v)}" for k, v in values.items())


def parse_sweep(data: Mapping, source: str = "<sweep>") -> SweepPlan:
    """Expand and validate the ``[sweep]`` table of a parsed case file.

    Parameters
    ----------
    data : mapping
        The file's TOML tables, ``[sweep]`` included.
    source : str
        The file's name, for the messages.

    Returns
    -------
    SweepPlan

    Raises
    ------
    CaseError
        Every problem of the ``[sweep]`` table and of every expanded point, at once.
    """
    data = plain_tables(data)
    raw = data.get("sweep")
    if not isinstance(raw, dict):
        raise CaseError(
            f"{source}: [sweep]: missing; expected a table of swept keys, e.g. "
            '"tension.spin_rate" = {linspace = [0.1, 1.0, 10]} (a single case '
            "is solved by `fem-tether run`)"
        )
    base = {k: v for k, v in data.items() if k != "sweep"}
    errors: list[str] = []
    grid = raw.get("grid", "product")
    if grid not in GRIDS:
        errors.append(
            f"{source}: sweep.grid = {_fmt(grid)}: expected one of {', '.join(map(repr, GRIDS))}"
        )
        grid = "product"
    samples = _integer(raw.get("samples"), "samples", 1, source, errors)
    seed = _integer(raw.get("seed"), "seed", 0, source, errors)
    outputs = _check_outputs(raw.get("outputs"), source, errors)
    params = _flatten({k: v for k, v in raw.items() if k not in SWEEP_KEYS})
    if not params:
        errors.append(
            f"{source}: [sweep]: no parameter; expected at least one dotted case "
            'key, e.g. "tension.spin_rate" = {linspace = [0.1, 1.0, 10]}'
        )
    listed: dict[str, list] = {}
    random_specs: dict[str, tuple[str, list]] = {}
    for key, value in params.items():
        where = f"{source}: sweep.{key} = {_fmt(value)}"
        table, dot, name = key.partition(".")
        if not dot or not name or table == "sweep":
            errors.append(
                f"{where}: expected a dotted case key 'table.key' such as "
                "'tension.spin_rate' (sweep keys: grid, samples, seed, outputs)"
            )
            continue
        if key in _FIXED_KEYS:
            errors.append(
                f"{where}: {key} cannot be swept (one sweep is one case name and "
                "one list of analyses)"
            )
            continue
        if isinstance(value, list):
            if not value:
                errors.append(f"{where}: expected a non-empty list of values")
                continue
            listed[key] = value
        elif isinstance(value, dict) and len(value) == 1 and next(iter(value)) in RANGES:
            kind, args = next(iter(value.items()))
            values = _range_values(kind, args, where, errors)
            if values is not None:
                listed[key] = values
        elif isinstance(value, dict) and len(value) == 1 and next(iter(value)) in DISTRIBUTIONS:
            random_specs[key] = next(iter(value.items()))
        else:
            errors.append(
                f"{where}: expected a list of values, {{linspace = [a, b, n]}}, "
                "{logspace = [a, b, n]}, {normal = [mean, sd]} or "
                "{uniform = [a, b]}"
            )
    if random_specs and samples is None and "samples" not in raw:
        errors.append(
            f"{source}: sweep.samples: missing; the random parameters "
            f"{', '.join(random_specs)} need the number of draws (an integer >= 1)"
        )
    if not random_specs:
        for key in ("samples", "seed"):
            if key in raw:
                errors.append(
                    f"{source}: sweep.{key} = {_fmt(raw[key])}: applies only to "
                    "random parameters ({normal = [mean, sd]}, {uniform = [a, b]}),"
                    " and there is none"
                )
    drawn: dict[str, list] = {}
    if random_specs and samples is not None:
        for key, (kind, args) in random_specs.items():
            values = _draws(
                kind,
                args,
                key,
                samples,
                seed or 0,
                f"{source}: sweep.{key} = {_fmt({kind: args})}",
                errors,
            )
            if values is not None:
                drawn[key] = values
    order = [k for k in params if k in listed or k in drawn]
    combos: list[dict] = []
    shape: tuple[int, ...] = ()
    chain: list[int] = []
    if not errors:
        if grid == "zip":
            lengths = {k: len(v) for k, v in {**listed, **drawn}.items()}
            if len(set(lengths.values())) > 1:
                errors.append(
                    f"{source}: sweep.grid = 'zip': expected parameters of one "
                    "length, got " + ", ".join(f"{k}: {n}" for k, n in lengths.items())
                )
            else:
                n = next(iter(lengths.values()))
                combos = [{k: {**listed, **drawn}[k][i] for k in order} for i in range(n)]
                shape = (n,)
                chain = _nearest_chain(combos, order) if drawn else list(range(n))
        else:
            axes = [k for k in order if k in listed]
            shape = tuple(len(listed[k]) for k in axes) + ((samples,) if drawn else ())
            total = math.prod(shape)
            if total > MAX_POINTS:
                errors.append(
                    f"{source}: [sweep]: the product grid has {total} points "
                    f"({' x '.join(map(str, shape))}); expected at most "
                    f"{MAX_POINTS}"
                )
            else:
                import itertools

                for idx in itertools.product(*(range(n) for n in shape)):
                    values = {k: listed[k][i] for k, i in zip(axes, idx, strict=False)}
                    if drawn:
                        values.update({k: drawn[k][idx[-1]] for k in drawn})
                    combos.append({k: values[k] for k in order})
                if drawn:
                    chain = _nearest_chain(combos, order)
                else:
                    strides = [math.prod(shape[i + 1 :]) for i in range(len(shape))]
                    chain = [
                        sum(i * s for i, s in zip(idx, strides, strict=True))
                        for idx in _serpentine(shape)
                    ]
    if errors:
        raise CaseError(errors)
    points, problems = [], []
    for index, values in enumerate(combos):
        tables = json.loads(json.dumps(base))  # a deep copy of plain TOML data
        for key, value in values.items():
            _set(tables, key, value)
        label = _label(values)
        where = f"{source} [sweep point {index}]"
        case = None
        try:
            case = parse_case(tables, source=where)
        except CaseError as exc:
            problems += [(index, label, m.removeprefix(f"{where}: ")) for m in exc.problems]
        key = point_key(tables, outputs)
        points.append(SweepPoint(index, dict(values), tables, key, where, case))
    if problems:
        raise CaseError(_group(problems, len(combos), source))
    name = base.get("case", {}).get("name", "sweep")
    return SweepPlan(
        name=name,
        source=source,
        parameters=tuple(order),
        grid=grid,
        points=tuple(points),
        outputs=outputs,
        shape=shape,
        random=tuple(drawn),
        chain=tuple(chain),
    )


def read_toml(spec: str | os.PathLike) -> tuple[Path, dict]:
    """A case file (or bundled name, sweeps included) and its TOML tables.

    Raises
    ------
    CaseError
        Unreadable file or a TOML syntax error.
    """
    path = resolve_sweep_path(spec)
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise CaseError(f"{path}: cannot read the case file: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise CaseError(f"{path}: not a UTF-8 text file") from None
    try:
        return path, tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: TOML syntax error: {exc}") from None


def resolve_sweep_path(spec: str | os.PathLike) -> Path:
    """A path, a bundled case's name or a bundled sweep's name -> the file."""
    path = resolve_case_path(spec)
    if path.exists() or path.suffix == ".toml":
        return path
    for bundled in bundled_sweep_paths():
        if bundled.stem == str(spec):
            return bundled
    return path


def is_sweep_file(spec: str | os.PathLike) -> bool:
    """Whether a case file has a ``[sweep]`` table (False when it cannot be read: loading
    it as a case then names the problem)."""
    try:
        return "sweep" in read_toml(spec)[1]
    except CaseError:
        return False


def load_sweep(
    spec: str | os.PathLike | Mapping[str, Any], *, origin: str | None = None
) -> SweepPlan:
    """Read, expand and validate a sweep file (or a mapping of its tables).

    Parameters
    ----------
    spec : str, path-like or mapping
        A case file with a ``[sweep]`` table, a bundled sweep's name (``fem-tether list``),
        or the tables as a mapping.
    origin : str, optional
        For a mapping: the source named in its messages.

    Returns
    -------
    SweepPlan

    Raises
    ------
    CaseError
        Every problem at once (see :func:`parse_sweep`).
    """
    if isinstance(spec, Mapping):
        return parse_sweep(spec, origin or "<mapping>")
    path, data = read_toml(spec)
    return parse_sweep(data, str(path))
