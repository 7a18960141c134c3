"""Assumptions and limits of each model (from the contract and the paper)."""

from __future__ import annotations

from fem_tether.report.blocks import Paragraph, Section, Table

_HEADER = ("assumption", "what it means for the numbers")

_FEM = (
    (
        "Cable law T = EA·ε with engineering strain ε = |dr/ds| − 1; s is the unstretched "
        "material coordinate; the equilibrium is the stretched one.",
        "Frequencies include the O(T/EA) stretch: for a fixed taut string "
        "ω_n = (nπ/L)·sqrt(T/(ρ(1 + T/EA))). The paper's formulas are the limit EA → ∞; "
        "for stiff tethers the difference is below 1e-4.",
    ),
    (
        "Small transverse vibrations about the equilibrium (linearised); body forces "
        "linearised about the stretched equilibrium: q = −Ω² in plane and 0 out of plane "
        "(rotating), GM/r³ − Ω² in plane and GM/r³ out of plane (orbiting).",
        "Amplitude-independent frequencies; large-amplitude (nonlinear) effects are the "
        "Galerkin and Exudyn transients' business.",
    ),
    (
        "Each plane is its own eigenproblem; `fem` leaves out Coriolis coupling (as the paper "
        "does), `fem_coriolis` includes it.",
        "In-plane `fem` frequencies are those of eq. (1); `fem_coriolis` shows how much the "
        "neglected Coriolis terms move them.",
    ),
    (
        "Transverse (string) modes only; axial modes are left out of the list. Rigid-body "
        "modes (|ω²| < 1e-8 of the largest reported) are listed as exactly 0.",
        "A free-tip rotating tether shows ω = 0 first in plane (its rigid swing).",
    ),
    (
        "Bending stiffness EI ≥ 0: EI = 0 is a perfectly flexible cable (C0 Lagrange "
        "elements, moment-free ends); EI > 0 adds C1 Hermite transverse elements on the same "
        "cable statics, ends pinned (moment-free).",
        "Bending raises the frequencies by about sqrt(1 + (nπ)² EI/(T L²)); the Galerkin and "
        "perturbation models have no bending.",
    ),
    (
        "With a fluid: plug flow at the steady speed c_0 along the material coordinate, "
        "gyroscopic term 2ρ_F c w_st kept, undamped; a quadratic eigenproblem.",
        "Valid below the divergence speed sqrt(p/ρ_F), p = T/(1 + T/EA); pulsation and "
        "damping are not in the modal frequencies (see the stability analysis).",
    ),
    (
        "Elements of order p; eigenvalue errors fall as h^(2p) (see Verification, EI = 0).",
        "The default mesh is chosen to meet the accuracy targets; `solver.elements` and "
        "`solver.order` change it.",
    ),
    (
        "Tension must be positive everywhere except at a free end.",
        "A slack tether has no string solution: exit 3 with the position and tension found.",
    ),
)

_PERTURBATION = (
    (
        "Eq. (1): inextensible string, tension T(x) and mass ρ(x) with small axial gradients "
        "δ(x), ε(x) (eqs. 2-3); only −Ω² of the centrifugal field, no Coriolis.",
        "First order in the gradient: the error of b_n grows like (M_T/M_E)², so the theory "
        "is an estimate whose accuracy falls as the tether gets heavier than its end mass "
        "(measured in the accuracy map of Section II).",
    ),
    (
        "Comparison functions V_n = sin(nπx/ℓ) (eq. 6): both ends held transversely.",
        "Only the `fixed` boundary is comparable; `free` cases are FEM/Exudyn only.",
    ),
    (
        "Centrifugal case (eq. 13): inner end at the rotation centre, end mass M_E with "
        "negligible relative displacement, uniform ρ.",
        "ω*² of eq. (7) uses the tip tension T_0 = M_E ℓ Ω².",
    ),
    (
        "Gravity gradient (eqs. 16-22): tether along the local vertical, circular orbit, "
        "point-mass Earth, system in equilibrium at Ω (eq. 16).",
        "ℓ/r_1 ≪ 1; eq. (21) additionally assumes Ω² r_1³/GM ≪ 1, which an orbiting system "
        "in equilibrium does not satisfy (Ω² r_1³/GM ≈ 1): use eq. (20).",
    ),
)

_GALERKIN = (
    (
        "Section III: uniform, straight, completely flexible tether; no gravity gradient or "
        "rotation; tube dimensions unchanged by pressure and motion; incompressible plug "
        "flow c(t) = c_0(1 + μ cos λt) (eq. 28).",
        "The transient and stability results apply to a fluid line between two fixed points.",
    ),
    (
        "Longitudinal inertia neglected (eq. 26): the axial strain is uniform along the "
        "tether, giving the (EA/2ℓ)∫(v'² + w'²)dx nonlinearity.",
        "Valid while axial waves are much faster than transverse ones (EA ≫ T).",
    ),
    (
        "Galerkin truncation to `transient.modes` pinned-pinned modes sin(rπx/ℓ) per plane; "
        "eq. (27) as corrected (see Errata).",
        "Converges as modes are added; the gyroscopic coupling links modes with r ± n odd.",
    ),
    (
        "No stretch: `length` and ρ as given, T_EFF = `value` (EA enters only the nonlinear term).",
        "Comparisons with the stretched FEM or Exudyn use stiff tethers or account for the "
        "O(T/EA) difference.",
    ),
    (
        "Damping κ_0 acts on the tether mass only, set from ζ so that κ_0 ρ_T/(ρ_F + ρ_T) = "
        "2ζω_1 with ω_1 of the line at rest.",
        "Reported frequencies are undamped; damping enters transients and Floquet multipliers.",
    ),
    (
        "Stability of the pulsating flow from Floquet multipliers of the linearised, "
        "time-periodic Galerkin model.",
        "A verdict on small motions about the straight line (linear stability); the "
        "nonlinear transient shows what the amplitude does.",
    ),
)

_EXUDYN = (
    (
        "ANCF cable elements (2D `ObjectANCFCable2D`, 3D `ObjectANCFCable`) with the same "
        "cable law T = EA(|r'| − 1); an independent code and discretisation.",
        "Agreement with the FEM is a code-to-code check, not a check against the paper.",
    ),
    (
        "Exudyn's own `ComputeODE2Eigenvalues` ignores velocity-proportional terms, so the "
        "models take M, K and D from Exudyn's linearised system and solve the state-space "
        "problem when D ≠ 0 (fluid line).",
        "Gyroscopic flow terms are in the Exudyn frequencies, as in the FEM's.",
    ),
    (
        "Exudyn has no rotating frame for cables: rotating-frame eigenvalues use the ANCF "
        "cables plus a consistent centrifugal/Coriolis term added as a generic ODE2 object; "
        "separately, an inertial-frame transient (hub spinning, tip held on the rotating "
        "radial line) is fitted for its frequencies.",
        "The added rotating-frame terms are ours, so that eigenvalue check is less "
        "independent than the inertial-frame transient, which is limited by the fit and the "
        "integrator's period error (bounded in the check tolerances).",
    ),
    (
        "Only where the case is representable; the `exudyn` analysis is opt-in. "
        "Gravity-gradient cases are refused (cable loads in Exudyn depend on time only, so "
        "the GM/r³ stiffness cannot be applied faithfully).",
        "Cases without it show no Exudyn numbers.",
    ),
)

_EXACT = (
    (
        "Taut string, fixed ends: ω_n = (nπ/L)·sqrt(T/(ρ(1 + T/EA))).",
        "Exact for the stretched cable model; the FEM must reach it to its discretisation error.",
    ),
    (
        "String conveying fluid at steady c, pinned ends, gyroscopic term included: "
        "ω_n = nπ(T − ρ_F c²)/(L·sqrt((ρ_F + ρ_T)T − ρ_F ρ_T c²)).",
        "Exact for the inextensible model; the paper's eq. (30) leaves out the gyroscopic term "
        "and is not exact with flow.",
    ),
)


def build() -> Section:
    """The assumptions-and-limits section."""
    return Section(
        "Assumptions and limits of each model",
        (
            Paragraph(
                "What each model leaves out, and what that means for a reader using its "
                "numbers. All quantities are SI; frequencies of rotating and orbiting "
                "tethers are seen in the rotating frame, in-plane = plane of rotation."
            ),
            Section("Cable finite elements (modal analysis)", (Table(_HEADER, _FEM),)),
            Section(
                "Perturbation theory (Section II, eqs. 1-22)", (Table(_HEADER, _PERTURBATION),)
            ),
            Section("Galerkin flow model (Section III, eqs. 23-30)", (Table(_HEADER, _GALERKIN),)),
            Section("Exudyn multibody models", (Table(_HEADER, _EXUDYN),)),
            Section("Exact reference solutions", (Table(_HEADER, _EXACT),)),
        ),
    )
