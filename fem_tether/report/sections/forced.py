"""Report section: the forced response (frequency response by modal procedures).

From the cases run that have a ``[forced]`` table: every ``forced`` check (direct solve
vs the exact taut string, modal superposition vs direct, the effective-mass sum, the
time integration vs the direct solve), and per case the participation of the superposed
modes. Nothing is computed here; the Bode plots are in each case's appendix.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from fem_tether.report import format as fmt
from fem_tether.report.blocks import Paragraph, Section, Table

TITLE = "Forced response by modal procedures"


def _check_table(results: Sequence) -> Table | None:
    rows = []
    for res in results:
        for check in (res.results or {}).get("checks", []):
            if check["name"].startswith("forced."):
                rows.append(
                    (
                        res.case.name,
                        check["name"],
                        check["kind"],
                        fmt.check_error(check),
                        fmt.error(check["tolerance"]),
                        fmt.status(check),
                    )
                )
    if not rows:
        return None
    return Table(
        ("case", "check", "kind", "error", "tolerance", "status"),
        tuple(rows),
        "Forced-response checks of the cases run (errors relative to the largest "
        "response on the grid; each check's error model is in results.json).",
    )


def _participation_table(res) -> Table | None:
    fragment = (res.results or {}).get("forced")
    if not isinstance(fragment, dict):
        return None
    unit = fragment.get("unit")
    rows = []
    for plane in ("in_plane", "out_of_plane"):
        part = fragment.get(plane, {}).get("modal", {}).get("participation")
        if not part:
            continue
        for n, (w, g, m) in enumerate(
            zip(part["omega"], part["factor"], part["effective_mass"], strict=True), start=1
        ):
            rows.append(
                (
                    plane.replace("_", "-"),
                    str(n),
                    fmt.number(w),
                    fmt.number(g),
                    "-" if m is None else fmt.number(m),
                )
            )
    if not rows:
        return None
    what = "effective mass Γ² [kg]" if unit == "m/m" else "modal mass at the force point 1/Γ² [kg]"
    return Table(
        ("plane", "mode", "ω [rad/s]", "Γ", what),
        tuple(rows),
        f"Participation of the superposed modes, case `{res.case.name}` "
        f"({fragment.get('excitation')}).",
    )


def build(results: Sequence, figure_dir: Path) -> Section:
    """The forced-response section (see the module docstring)."""
    del figure_dir
    forced = [r for r in results if r.results and "forced" in r.results]
    blocks = [
        Paragraph(
            "The paper computes free vibration as 'a necessary prerequisite for forced "
            "vibration analysis by modal procedures'; the `forced` analysis takes that step. "
            "Per plane, the response to a harmonic point force (m/N) or to the transverse "
            "motion of the support at s = 0 (m/m) by two methods: `modal`, the superposition "
            "of the modal analysis's `solver.modes` mass-normalised modes with the static "
            "(residual-flexibility) correction of the modes left out, and `direct`, the "
            "harmonic solve (K − ω²M + iωC)u = f of the full FEM at every frequency (banded "
            "LU when undamped; with the modal damping matrix C = MΦ2ζΩΦᵀM, which is full, a "
            "dense LU), with the Coriolis coupling to the axial motion in the plane of "
            "rotation of spinning and orbiting tethers. The direct solve is verified against "
            "the closed-form receptance and support transmissibility of the stretched taut "
            "string; the superposition against the direct solve within the bound of what the "
            "static correction leaves out; the harmonic formulation against a time "
            "integration of the same FEM. The Galerkin and Exudyn models are not driven "
            "harmonically yet."
        )
    ]
    table = _check_table(forced)
    if table is None:
        blocks.append(Paragraph("No case with a `[forced]` table was run."))
    else:
        blocks.append(table)
    for res in forced:
        part = _participation_table(res)
        if part is not None:
            blocks.append(part)
    return Section(TITLE, tuple(blocks))
