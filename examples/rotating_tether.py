"""A rotating tether with an end mass: its in-plane and out-of-plane spectra.

The paper's Section II example (bundled case ``rotating-mass-ratio-1p0``: L = 100 m,
rho = 0.5 kg/m, M_E = 50 kg, Omega = 0.2 rad/s, tip held transversely). The tension
falls from the root to the tip; in the rotating frame the transverse modes obey
(p w')' + rho (omega^2 - q) w = 0 with q = -Omega^2 in the plane of rotation and q = 0
out of it, so each in-plane omega^2 is the out-of-plane one less Omega^2. ``fem_coriolis``
adds the Coriolis coupling with the axial motion (in plane only); ``perturbation`` is the
paper's first-order theory.

Computed at import (``tests/test_examples.py`` checks it against an independent shooting
solution); ``python examples/rotating_tether.py`` prints the spectra and plots them.
"""

from __future__ import annotations

import fem_tether as ft

case = ft.load_case("rotating-mass-ratio-1p0")  # a bundled case, by name
result = ft.solve_case(case)
assert result.passed, result.message

spin_rate = case.tension.spin_rate  # rad/s
in_plane = result.modal.in_plane.omega  # rad/s, rotating frame
out_of_plane = result.modal.out_of_plane.omega
coriolis = result.modal.in_plane_coriolis  # rad/s, with the Coriolis coupling
# the same numbers as results.json holds them (what ft.write_case writes)
perturbation = {
    plane: result.results["modal"][plane]["perturbation"]["omega"]
    for plane in ("in_plane", "out_of_plane")
}

if __name__ == "__main__":
    import matplotlib.pyplot as plt

    print(
        f"{'n':>3} {'in plane':>12} {'+ Coriolis':>12} {'out of plane':>13} "
        f"{'perturb. in':>12} {'perturb. out':>13}  [rad/s]"
    )
    for k in range(in_plane.size):
        print(
            f"{k + 1:3d} {in_plane[k]:12.8f} {coriolis[k]:12.8f} {out_of_plane[k]:13.8f} "
            f"{perturbation['in_plane'][k]:12.8f} {perturbation['out_of_plane'][k]:13.8f}"
        )
    n = range(1, in_plane.size + 1)
    fig, ax = plt.subplots()
    ax.plot(n, in_plane, "o", label="in plane (FEM)")
    ax.plot(n, coriolis, "x", label="in plane, Coriolis (FEM)")
    ax.plot(n, out_of_plane, "s", mfc="none", label="out of plane (FEM)")
    ax.set_xlabel("mode n")
    ax.set_ylabel("omega [rad/s] (rotating frame)")
    ax.set_title(f"rotating tether, Omega = {spin_rate} rad/s")
    ax.legend()
    plt.show()
