"""What exudyn's translational FFRF body represents of a mode set, and what it would lose without
the grids' rotary inertia, in numbers (no exudyn).

ObjectFFRFreducedOrder holds translations of points only. The builder gives it the grids and, for
each grid's rotary inertia, offset points that follow the grid's rotation
(:mod:`ggncs_mb.flexible.point_masses`): its modal mass Psi^T M Psi is then the mode set's
generalized mass and, with the modal stiffness omega^2 mu, its cantilevered frequencies are those of
diag(omega^2 mu) x = lambda (Psi^T M Psi) x, the mode set's own. Without the offset points (the former
translational-only body, ``rotary_inertia="left_out"``) the modal mass would be Psi_T^T M_T Psi_T
(grid masses and translational components only) and the modes too stiff.

A mode that moves the grids' rotations only (a torsion mode of a beam whose grids carry no translation,
translational share of its generalized mass below :data:`MIN_TRANSLATIONAL_SHARE`) would have no mass in
the translational-only body: its frequency there is unbounded. Such modes are left out of that
eigenproblem (which would otherwise be singular and print nonsense for every mode), get NaN as
translational-only frequency and are reported in words.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from .modeset import RIGID_BODY_FREQUENCY_RATIO, ModeSet
from .point_masses import point_masses

# Below this share of a mode's generalized mass in the grid translations, the translational FFRF body would
# put that mode more than 1000 times above its frequency (f_FFRF / f = share^-1/2 for an uncoupled mode):
# "no translational modal mass"; the float32 OP2 shapes leave ~1e-8 of stray translation in such modes.
MIN_TRANSLATIONAL_SHARE = 1e-6


@dataclass(frozen=True)
class DroppedTerms:
    rotational_inertia_share: float  # of the trace of the appendage's inertia about the interface (beyond the grid
    # masses at the grids: rotary inertia and the first moments' part)
    generalized_mass_share: np.ndarray  # (n_modes,) of each mode's generalized mass carried by rotations
    ffrf_frequencies_hz: np.ndarray  # (n_modes,) cantilevered, translational-only FFRF body; NaN: no such mass
    point_mass_frequencies_hz: np.ndarray  # (n_modes,) cantilevered, as the FFRF body with offset points has them
    modal_mass_error: float  # max |Psi^T M Psi - diag(mu)| / max mu of the FFRF body's points
    grids_with_rotary_inertia: int
    n_points: int  # the FFRF body's points: grids and offset points
    grids_with_first_moment: int = 0  # grids whose mass is off the grid (offset CONM2), held at their centre of mass


def dropped_terms(modeset: ModeSet) -> DroppedTerms:
    masses = modeset.grid_masses
    r = modeset.positions_A - modeset.positions_A[modeset.interface_index]
    point_inertias = np.einsum("ki,ki->k", r, r)[:, None, None] * np.eye(3) - np.einsum("ki,kj->kij", r, r)
    translational_inertia = np.einsum("k,kij->ij", masses, point_inertias)
    # the inertia about the interface of the full 6x6 grid masses (first moments included)
    total = float(np.trace(modeset.rigid_body_mass(modeset.positions_A[modeset.interface_index])[3:, 3:]))
    T = modeset.shapes[:, :, :3]
    m_trans = np.einsum("ikl,k,jkl->ij", T, masses, T)
    m_rot = modeset.modal_mass() - m_trans  # rotary inertia and translation-rotation coupling of the grids
    share = np.diag(m_rot) / np.maximum(np.diag(m_trans) + np.diag(m_rot), 1e-300)
    stiffness = np.diag(modeset.omega**2 * modeset.generalized_masses)
    points = point_masses(modeset)
    m_points = points.modal_mass()
    lam_points = eigh(stiffness, m_points, eigvals_only=True)
    mu = modeset.generalized_masses
    return DroppedTerms(float(1.0 - np.trace(translational_inertia) / total) if total > 0 else 0.0, share,
                        _translational_only_frequencies(modeset.omega**2 * mu, m_trans, m_rot),
                        np.sqrt(np.clip(lam_points, 0.0, None)) / (2 * np.pi),
                        float(np.max(np.abs(m_points - np.diag(mu))) / np.max(mu)) if len(mu) else 0.0,
                        int(np.count_nonzero(np.any(modeset.grid_inertias != 0.0, axis=(1, 2)))), points.n_points,
                        int(np.count_nonzero(np.any(modeset.grid_first_moments != 0.0, axis=1))))


def _translational_only_frequencies(stiffness: np.ndarray, m_trans: np.ndarray, m_rot: np.ndarray) -> np.ndarray:
    """Cantilevered frequencies (Hz) of the body without the rotary inertia; NaN for a mode without translation."""
    d_trans = np.diag(m_trans)
    carried = d_trans > MIN_TRANSLATIONAL_SHARE * (d_trans + np.diag(m_rot))
    frequencies = np.full(len(stiffness), np.nan)
    if np.any(carried):
        # normalised to a unit-diagonal mass matrix so that the generalized problem is well scaled
        scale = 1.0 / np.sqrt(d_trans[carried])
        Mn = m_trans[np.ix_(carried, carried)] * np.outer(scale, scale)
        Kn = np.diag(stiffness[carried] * scale**2)
        try:
            lam = eigh(Kn, Mn, eigvals_only=True)
        except np.linalg.LinAlgError:  # translational parts of several modes (nearly) dependent
            from scipy.linalg import eigvals

            lam = np.real(eigvals(Kn, Mn))
            lam = np.sort(np.where(np.isfinite(lam), lam, np.nan))
        frequencies[carried] = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
    return frequencies


def format_dropped_terms(modeset: ModeSet) -> str:
    d = dropped_terms(modeset)
    lines = ["what the FFRF body in exudyn represents (and what it would leave out without offset points):",
             f"  grid rotational inertia: {100 * d.rotational_inertia_share:.3f} % of the inertia about the interface, "
             f"on {d.grids_with_rotary_inertia} grids,",
             f"    held by {d.n_points - modeset.n_grids} offset points beside the {modeset.n_grids} grids "
             "(no added degrees of freedom)",
             f"  modal mass of the points vs the generalized masses: {d.modal_mass_error:.2e} (relative)",
             f"  first moments (masses off their grid, e.g. offset CONM2): {d.grids_with_first_moment} grids, their "
             "mass held at their centre of mass (translation-rotation coupling kept)",
             "  mode   f [Hz]   f FFRF [Hz]   shift    rotational share of the generalized mass   "
             "f without rotary inertia [Hz]"]
    f_max = float(np.max(modeset.frequencies_hz)) if modeset.n_modes else 0.0
    for k, (f, p, g, s) in enumerate(zip(modeset.frequencies_hz, d.point_mass_frequencies_hz, d.ffrf_frequencies_hz,
                                         d.generalized_mass_share, strict=True)):
        without = f"{g:30.4f}" if np.isfinite(g) else "   no translational modal mass: unbounded"
        if f <= RIGID_BODY_FREQUENCY_RATIO * f_max or f == 0.0:
            lines.append(f"  {k + 1:4d} {f:9.4f} {p:12.4f}  rigid-body mode {100 * s:10.3f} %{without}")
        else:
            lines.append(f"  {k + 1:4d} {f:9.4f} {p:12.4f} {100 * (p - f) / f:+8.3f} % {100 * s:10.3f} %{without}")
    return "\n".join(lines)
