"""What the Exudyn analysis computed, for figures and the report (:class:`ExudynCrossCheck`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from fem_tether.exudyn_models import (
    ExudynTransient,
)


@dataclass(frozen=True)
class ExudynCrossCheck:
    """Everything the Exudyn analysis computed (for figures and the report).

    Parameters
    ----------
    modes : dict of str to ExudynModes
        By plane.
    exact_omega : dict of str to ndarray [rad/s]
        The reference of each plane's eigen checks (closed form, or the FEM).
    transient : ExudynTransient or None
    galerkin : galerkin.GalerkinTransient or None
        The reference history (``galerkin_modes`` modes).
    galerkin_modes : int
    rotating : RotatingTransient or None
        The inertial-frame history of a rotating case.
    rotating_omega : dict of str to ndarray or None [rad/s]
        Its fitted frequencies by plane (rigid modes as 0).
    rotating_frame : RotatingFrameModes or None
        Rotating-frame eigenvalues of a rotating case.
    eigen_tolerance : dict of str to ndarray [-]
        Per-mode tolerance of each plane's eigen checks.
    rms_window : float or None [s]
        End of the window of the RMS comparison.
    """

    modes: dict
    exact_omega: dict
    transient: ExudynTransient | None = None
    galerkin: object | None = None
    galerkin_modes: int = 0
    rotating: object | None = None
    rotating_omega: dict | None = None
    rotating_frame: object | None = None
    eigen_tolerance: dict = field(default_factory=dict)
    rms_window: float | None = None
