"""Targets and tuning of the Exudyn cross-checks (each with the measurement it rests on)."""

from __future__ import annotations

#: The FEM's accuracy on its default mesh (its own target), in a consistency check.
FEM_ACCURACY = 1e-8
#: The frame models' refinement study (2N elements) runs up to this many elements: its
#: dense coupled eigenproblem costs ~3 s at 80 elements, ~13 s at 160 (2 cores, loaded)
FRAME_REFINEMENT_MAX = 96
#: Kirchhoff's stretching term (and the Duffing reference) against Exudyn's full cable:
#: the shift differs by O(T/EA) of itself, this many times (measured 1.7 on a Dyneema
#: rope, EA/T = 370, at two amplitudes a factor 10 apart)
KIRCHHOFF_GAP = 3.0
#: Galerkin modes used for the reference history (pulsating flow converges slowly in
#: the number of modes: the rho_F c_t (l/2 - x) term of eq. (26); measured 8 modes
#: -24 %, 16 modes -5 %, 32 modes 0.05 % from the converged growth rate).
GALERKIN_MODES_STEADY = 8
GALERKIN_MODES_PULSATING = 32
#: Pulsation periods per RMS window of the growth-rate fit.
GROWTH_WINDOW_PERIODS = 2.0
#: The RMS comparison is made over the window in which its error model stays below this
#: (the verification ceiling: a 1 % RMS difference is a phase error of 0.01 rad).
RMS_TARGET = 1e-2
#: ... which must hold at least this many periods of the first mode.
RMS_MIN_PERIODS = 2.0
#: Rotating tether: modes reported and fitted per plane, and the schedule's targets.
ROTATING_FIT_MODES = 3
ROTATING_EXTRA = 2
ROTATING_SPECTRAL_RADIUS = 0.9
#: Record: at least this many periods of the lowest fitted mode, and long enough for
#: the fit's bias (a mode left out, of relative amplitude ROTATING_LEFT_OUT_SHARE) to
#: stay below FIT_TARGET. The release is the first three string shapes, so the modes
#: above the five fitted carry a few per cent at most (measured: the fit leaves 0.3 %
#: of the history, bundled case); the tolerance uses the share the fit actually left.
ROTATING_MIN_PERIODS = 20.0
ROTATING_FIT_TARGET = 5e-5
ROTATING_LEFT_OUT_SHARE = 0.03
#: Step: the in-plane period error of the reported modes below STEP_TARGET, and at
#: least this many steps per period of the highest fitted frequency.
ROTATING_STEP_TARGET = 1e-4
ROTATING_STEPS_PER_PERIOD = 40
#: Most steps a rotating transient may take (cost ~1-3 ms per step with 16 elements).
ROTATING_MAX_STEPS = 30_000
#: Geometric nonlinearity of the spinning release over its stretching estimate (the
#: tip mass moving radially as the tether bows out: measured 8x on a 100 km tether).
NONLINEAR_FACTOR = 20.0
#: A fit whose residual exceeds this fraction of the signal does not represent it.
FIT_RESIDUAL_LIMIT = 0.05
