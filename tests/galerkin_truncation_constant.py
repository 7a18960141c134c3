"""Measure the truncation law of the steady-flow Galerkin eigenvalues on the exact string.

Run from the repository root: ``.venv/bin/python tests/galerkin_truncation_constant.py``.
It prints, per N, the largest ratio of the true relative error of the N-mode eigenvalues
(against ``fem_tether.galerkin.string_eigenvalue``, the exact string with steady flow and
damping) to the asymptotic law

    TRUNCATION_CONSTANT k^2 gamma^2 / N^3,   TRUNCATION_CONSTANT = 16 / (3 pi^2),

over c / c_div in (0, 0.999] and zeta in {0, 0.01, 0.05, 0.2}, for the frequency (Im s,
modes k <= max(1, N // 4)) and the decay rate (Re s of mode 1, damped only), and the ratio
of mode 1 at N = 128 (the constant itself: -> 1). The safety factors ``FREQUENCY_SAFETY``
and ``DECAY_SAFETY`` of ``fem_tether.galerkin`` are these maxima rounded up. Recorded run
(2 shared cores, numpy 2, scipy 1.17, about 7 min):

    N =   2   frequency 2.617   decay 10.753
    N =   3   frequency 0.982   decay 1.965
    N =   4   frequency 1.141   decay 2.674
    N =   6   frequency 1.040   decay 2.402
    N =   8   frequency 1.305   decay 2.296
    N =  12   frequency 1.296   decay 2.198
    N =  16   frequency 1.288   decay 2.150
    N =  24   frequency 1.278   decay 2.101
    N =  32   frequency 1.273   decay 2.077
    N =  48   frequency 1.268   decay 2.052
    N =  64   frequency 1.264   decay 2.039
    mode 1, N = 128: ratio 0.824 ... 1.000 (below 1 only at the smallest gamma, where the
    error, ~1e-13, is round-off; -> 1 elsewhere)

``tests/test_galerkin.py`` runs a coarse version of the same grid (``ratios``) and
asserts the bound.
"""

from __future__ import annotations

import numpy as np

from fem_tether.galerkin import (
    TRUNCATION_CONSTANT,
    FlowParameters,
    GalerkinModel,
    linear_steady_matrix,
    string_eigenvalue,
)

#: The hose of the bundled flow cases (the ratios depend on gamma, k and N only).
LENGTH, TENSION, RHO_T, RHO_F = 100.0, 40.0, 0.5, 0.3


def ratios(modes: int, fractions, zetas=(0.0, 0.01, 0.05, 0.2)) -> tuple[float, float]:
    """Largest (frequency, decay-rate) ratio of the true error to the asymptotic law.

    Parameters
    ----------
    modes : int
        N.
    fractions : iterable of float
        c_0 / c_div (> 0).
    zetas : iterable of float
        Damping ratios.

    Returns
    -------
    (float, float)
        The decay-rate ratio is 0 when every zeta is 0.
    """
    c_div = np.sqrt(TENSION / RHO_F)
    k_max = max(1, modes // 4)
    worst_f = worst_d = 0.0
    for zeta in zetas:
        for frac in fractions:
            p = FlowParameters(LENGTH, TENSION, RHO_T, RHO_F, 1.0e5, frac * c_div, 0.0, 0.0, zeta)
            model = GalerkinModel.from_params(p, modes)
            s = np.linalg.eigvals(linear_steady_matrix(model))
            s = s[s.imag > 0.0]
            s = s[np.argsort(s.imag)]  # ascending frequency: mode 1, 2, ...
            law = TRUNCATION_CONSTANT * p.gyroscopic_parameter**2 / modes**3
            for k in range(1, k_max + 1):
                exact = string_eigenvalue(p, k)
                worst_f = max(worst_f, abs(s[k - 1].imag - exact.imag) / exact.imag / (k**2 * law))
                if zeta > 0.0 and k == 1:
                    worst_d = max(
                        worst_d, abs(s[k - 1].real - exact.real) / abs(exact.real) / (k**2 * law)
                    )
    return worst_f, worst_d


def main() -> None:
    fractions = np.concatenate([np.linspace(0.001, 0.99, 100), [0.995, 0.999]])
    for n in (2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64):
        f, d = ratios(n, fractions)
        print(f"N = {n:3d}   frequency {f:.3f}   decay {d:.3f}")
    constant = []
    for frac in fractions:
        p = FlowParameters(LENGTH, TENSION, RHO_T, RHO_F, 1.0e5, frac * np.sqrt(TENSION / RHO_F))
        s = np.linalg.eigvals(linear_steady_matrix(GalerkinModel.from_params(p, 128)))
        w1 = np.min(s.imag[s.imag > 0.0])
        exact = string_eigenvalue(p, 1).imag
        r = (w1 - exact) / exact / (TRUNCATION_CONSTANT * p.gyroscopic_parameter**2 / 128**3)
        constant.append(r)
    print(f"mode 1, N = 128: ratio {min(constant):.3f} ... {max(constant):.3f}")


if __name__ == "__main__":
    main()
