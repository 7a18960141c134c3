"""Benchmark of the forced response: time per frequency point, modal vs direct.

For each bundled forced case, an FRF of 2000 frequencies (the case's range and spacing)
in the out-of-plane and in-plane planes: the wall time per frequency of

- ``modal``: superposition of ``solver.modes`` modes with the static correction (the
  one-off residual-flexibility solves included),
- ``direct``: the full FEM per frequency: banded LU (LAPACK gbsv after reverse
  Cuthill-McKee) when undamped, dense LU with the full modal damping matrix when
  zeta > 0; the in-plane solve of a rotating/orbiting tether with the Coriolis matrix
  (axial + in-plane DOFs);
- ``direct, zeta = 0``: the banded path on the same matrices (what damping costs);

plus, for the taut string, the error of the direct solve against the closed form.
Best of 3; the modal basis and matrices (the shared one-off set-up) are not timed.

Run:  python benchmarks/bench_forced.py    (writes benchmarks/results/forced.txt)
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

import _setup  # noqa: F401  (repository on sys.path, one BLAS thread)
import numpy as np
import scipy

from fem_tether import exact_forced
from fem_tether.analyses import forced
from fem_tether.cases import load_case
from fem_tether.fem import harmonic
from fem_tether.resources import bundled_case_paths

POINTS = 2000
REPEATS = 3


def best(function) -> tuple[float, object]:
    times, value = [], None
    for _ in range(REPEATS):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return min(times), value


def exact_error(case, omega: np.ndarray, response: np.ndarray) -> str:
    """The taut string's direct solve against the closed form, away from resonances."""
    t, length = case.tension.value, case.tether.length
    rho, ea = case.tether.mass_per_length, case.tether.axial_stiffness
    exact = exact_forced.string_receptance(
        omega, case.forced.force_position, case.forced.response_positions, length, t, rho, ea
    )
    first = np.pi / length * np.sqrt(t / (1 + t / ea) / rho)
    resonances = np.arange(1, int(omega[-1] / first) + 3) * first
    keep = (
        np.min(np.abs(omega[:, None] / resonances[None, :] - 1), axis=1) > forced.RESONANCE_WINDOW
    )
    error = np.max(np.abs(response - exact)[:, keep]) / np.max(np.abs(exact[:, keep]))
    return (
        f"  exact error {error:.2e} ({np.count_nonzero(keep)} points > "
        f"{forced.RESONANCE_WINDOW:.0%} from resonance)"
    )


def bench_plane(path: Path, case, model, plane: str, omega: np.ndarray) -> str:
    zeta = case.tether.damping_ratio
    system = model.planes[plane]
    free = system.free
    k, m = system.stiffness[free][:, free], system.mass[free][:, free]
    modes = case.solver.modes
    basis = harmonic.modal_basis(k, m, modes)
    excitation = forced._excitation(case, model, plane)
    damping = harmonic.modal_damping(m, basis, zeta) if zeta > 0 else None
    t_modal, _ = best(
        lambda: harmonic.modal_response(
            k,
            m,
            basis,
            modes,
            zeta,
            excitation.load,
            excitation.rows,
            excitation.offset,
            omega,
            support=excitation.influence,
        )
    )
    if system.coriolis is not None:
        direct = forced._direct_coriolis(system, excitation, damping, zeta, modes)
        undamped = forced._direct_coriolis(system, excitation, None, 0.0, modes)
        label = "direct+Coriolis"
    else:
        direct = forced._direct_plain(system, excitation, damping)
        undamped = forced._direct_plain(system, excitation, None)
        label = "direct"
    t_direct, _ = best(lambda: harmonic.direct_response(direct, omega))
    t_banded, undamped_response = best(lambda: harmonic.direct_response(undamped, omega))
    error = exact_error(case, omega, undamped_response) if path.stem == "forced-taut-string" else ""
    n = direct.stiffness.shape[0]
    return (
        f"{path.stem:34s} {plane:13s} dofs {n:4d} zeta {zeta:5.3f}  modal "
        f"{1e6 * t_modal / POINTS:8.1f} us  {label} {1e6 * t_direct / POINTS:8.1f} us"
        f"  banded zeta=0 {1e6 * t_banded / POINTS:8.1f} us{error}"
    )


def bench_case(path: Path) -> list[str]:
    import dataclasses

    case = load_case(path)
    case = dataclasses.replace(case, forced=dataclasses.replace(case.forced, points=POINTS))
    omega = forced.frequency_grid(case.forced)
    model = forced._model(case, float(omega[-1]))
    return [bench_plane(path, case, model, plane, omega) for plane in ("out_of_plane", "in_plane")]


def main() -> None:
    header = [
        "fem-tether forced-response benchmark (benchmarks/bench_forced.py)",
        f"machine: {platform.machine()}  cores={os.cpu_count()} load average at start "
        f"{os.getloadavg()[0]:.2f}; python {platform.python_version()}, numpy "
        f"{np.__version__}, scipy {scipy.__version__}, OPENBLAS_NUM_THREADS="
        f"{os.environ.get('OPENBLAS_NUM_THREADS')}",
        f"time per frequency point [us], FRF of {POINTS} frequencies, best of {REPEATS}; "
        "modal: solver.modes modes + static correction; direct: full FEM per frequency "
        "(dense LU when zeta > 0: the modal damping matrix is full)",
        "",
    ]
    lines = []
    for path in bundled_case_paths():
        if path.stem.startswith("forced-"):
            lines += bench_case(path)
            print(lines[-2], lines[-1], sep="\n", flush=True)
    out = Path(__file__).parent / "results" / "forced.txt"
    out.write_text("\n".join(header + lines) + "\n")
    print(f"written {out}")


if __name__ == "__main__":
    main()
