"""Report section: non-uniform tethers and free orbiting bodies.

From the cases run that have ``[[tether.sections]]`` / ``[[tether.point_masses]]`` or two
free orbiting bodies: their lowest frequencies per plane with the worst verification
error against their independent reference (exact sections, piecewise collocation), how
the perturbation theory fares on them (checked, or outside its range), and, for the
orbiting cases run (free bodies, and the held-end Table 1 grid), the same system
the other way (solved here: the one computation of this section) -- how much the
paper's held-end idealisation moves the string modes. The mode shapes, with the
section ends and masses marked, are in each case's appendix figures.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from fem_tether import loads
from fem_tether.report import format as fmt
from fem_tether.report.blocks import Paragraph, Section, Table

TITLE = "Non-uniform tethers and free orbiting bodies"
#: Frequencies listed per plane.
_SHOWN = 4


def _free_bodies(case) -> bool:
    return loads.free_bodies(case.tension)


def _selected(results: Sequence) -> list:
    return [
        r
        for r in results
        if r.results
        and "modal" in r.results
        and (not r.case.tether.uniform or _free_bodies(r.case))
    ]


def _spectrum_table(results: Sequence) -> Table | None:
    rows = []
    for res in results:
        checks = res.results.get("checks", [])
        for plane in ("in_plane", "out_of_plane"):
            omega = res.results["modal"].get(plane, {}).get("fem", {}).get("omega", [])
            worst = [
                c["rel_error"]
                for c in checks
                if c["kind"] == "verification"
                and c["name"].startswith(f"modal.{plane}.fem.omega_")
                and c["rel_error"] is not None
            ]
            theory = [c for c in checks if c["name"].startswith(f"perturbation.{plane}.")]
            skipped = sum(
                1
                for nv in res.results.get("not_verified", [])
                if nv["name"].startswith(f"perturbation.{plane}.")
            )
            pert = (
                f"{sum(c['passed'] for c in theory)}/{len(theory)} within the next order"
                if theory
                else f"outside its range ({skipped} not verified)"
                if skipped
                else "-"
            )
            rows.append(
                (
                    res.case.name,
                    plane.replace("_", "-"),
                    ", ".join(fmt.number(w, 5) for w in omega[:_SHOWN]),
                    fmt.error(max(worst)) if worst else "-",
                    pert,
                )
            )
    if not rows:
        return None
    return Table(
        (
            "case",
            "plane",
            f"FEM ω₁…ω{_SHOWN} [rad/s]",
            "worst FEM error vs reference",
            "perturbation (2nd order)",
        ),
        tuple(rows),
        "Lowest frequencies of the non-uniform and free-body cases run; the "
        "reference is the exact sectioned string (uniform tension) or the piecewise "
        "collocation with interface and end-body conditions.",
    )


def _orbiting(results: Sequence) -> list:
    """Gravity-gradient cases run (free bodies, and the held-end ones such as the
    Table 1 grid) with a modal result."""
    return [
        r for r in results if r.results and "modal" in r.results and loads.orbiting(r.case.tension)
    ]


def _held_table(results: Sequence) -> Table | None:
    from fem_tether.fem.solve import solve_modal

    rows = []
    for res in results:
        model = res.case.tension
        if model.boundary == "free":
            other = replace(res.case, tension=replace(model, boundary="fixed"))
        else:  # the held-end case's free-body twin at its own equilibrium rate
            other = replace(res.case, tension=replace(model, boundary="free", orbit_rate=None))
        twin = solve_modal(other, n_modes=_SHOWN, coriolis=False)
        for plane in ("in_plane", "out_of_plane"):
            mine = res.results["modal"][plane]["fem"]["omega"]
            if model.boundary == "free":
                free, fixed = mine, getattr(twin, plane).omega
            else:
                free, fixed = getattr(twin, plane).omega, mine
            # the free system's two lowest modes are its rigid/libration modes
            for n in range(min(_SHOWN - 2, len(free) - 2)):
                rows.append(
                    (
                        res.case.name,
                        plane.replace("_", "-"),
                        str(n + 1),
                        fmt.number(free[n + 2], 6),
                        fmt.number(fixed[n], 6),
                        f"{100.0 * (free[n + 2] / fixed[n] - 1.0):+.2f} %",
                    )
                )
    if not rows:
        return None
    return Table(
        (
            "case",
            "plane",
            "string mode",
            "free bodies ω [rad/s]",
            "held ends ω [rad/s]",
            "free vs held",
        ),
        tuple(rows),
        "String modes of each orbiting system run with both end bodies free against "
        "the same system with both ends held transversely (the paper's "
        "idealisation), each at its whole-system equilibrium rate (a held-end case "
        "with a given orbit_rate is compared at the equilibrium rate).",
    )


def build(results: Sequence, figure_dir: Path) -> Section:
    """The non-uniform tethers section (see the module docstring)."""
    del figure_dir
    chosen = _selected(results)
    blocks = [
        Paragraph(
            "Sections (ρ and EA constant or linear in each), point masses along the line and "
            "two free orbiting end bodies. The FEM puts element boundaries at every jump and "
            "keeps its order 2p; it is verified against exact transfer-matrix roots (uniform "
            "tension) or an independent piecewise Chebyshev collocation. The perturbation "
            "theory is run with the tether's actual δ(s), ε(s) about its uniform mean and is "
            "compared mode by mode where its gradients are below 0.5. With free bodies the "
            "lowest modes of each plane are the along-track translation (0) and the pitch "
            "libration (≈ √3 Ω) in plane, the out-of-plane translation (Ω) and the roll "
            "libration (≈ 2 Ω) out of plane, each compared with the rigid dumbbell."
        )
    ]
    spectrum = _spectrum_table(chosen)
    if spectrum is None:
        blocks.append(
            Paragraph("No case with sections, point masses or free orbiting bodies was run.")
        )
        return Section(TITLE, tuple(blocks))
    blocks.append(spectrum)
    held = _held_table(_orbiting(results))
    if held is not None:
        blocks.append(held)
    return Section(TITLE, tuple(blocks))
