"""What exudyn's translational FFRF body leaves out of a mode set, in numbers (no exudyn).

ObjectFFRFreducedOrder holds the grids' translations only. Its modal mass is Psi_T^T M_T Psi_T (the
lumped grid masses and the translational mode components); the grids' rotational inertias and the
rotational mode components are dropped. The builder keeps the mode set's modal stiffness
omega^2 mu, so the cantilevered frequencies of the FFRF body are those of the generalized problem
diag(omega^2 mu) x = lambda (Psi_T^T M_T Psi_T) x.

A mode that moves the grids' rotations only (a torsion mode of a beam whose grids carry no translation,
translational share of its generalized mass below :data:`MIN_TRANSLATIONAL_SHARE`) has no mass in that
body: its FFRF frequency is unbounded. Such modes are left out of the eigenproblem (which would otherwise
be singular and print nonsense for every mode), get NaN as FFRF frequency and are reported in words.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from .modeset import RIGID_BODY_FREQUENCY_RATIO, ModeSet

# Below this share of a mode's generalized mass in the grid translations, the translational FFRF body would
# put that mode more than 1000 times above its frequency (f_FFRF / f = share^-1/2 for an uncoupled mode):
# "no translational modal mass"; the float32 OP2 shapes leave ~1e-8 of stray translation in such modes.
MIN_TRANSLATIONAL_SHARE = 1e-6


@dataclass(frozen=True)
class DroppedTerms:
    rotational_inertia_share: float  # of the trace of the appendage's inertia about the interface
    generalized_mass_share: np.ndarray  # (n_modes,) of each mode's generalized mass carried by rotations
    ffrf_frequencies_hz: np.ndarray  # (n_modes,) cantilevered, as the FFRF body has them; NaN: no translational mass


def dropped_terms(modeset: ModeSet) -> DroppedTerms:
    masses = modeset.grid_masses
    r = modeset.positions_A - modeset.positions_A[modeset.interface_index]
    point_inertias = np.einsum("ki,ki->k", r, r)[:, None, None] * np.eye(3) - np.einsum("ki,kj->kij", r, r)
    translational_inertia = np.einsum("k,kij->ij", masses, point_inertias)
    rotational = modeset.grid_inertias.sum(axis=0)
    total = np.trace(translational_inertia) + np.trace(rotational)
    T = modeset.shapes[:, :, :3]
    R = modeset.shapes[:, :, 3:]
    m_trans = np.einsum("ikl,k,jkl->ij", T, masses, T)
    m_rot = np.einsum("ikl,klm,jkm->ij", R, modeset.grid_inertias, R)
    share = np.diag(m_rot) / np.maximum(np.diag(m_trans) + np.diag(m_rot), 1e-300)
    stiffness = modeset.omega**2 * modeset.generalized_masses
    d_trans = np.diag(m_trans)
    carried = d_trans > MIN_TRANSLATIONAL_SHARE * (d_trans + np.diag(m_rot))
    frequencies = np.full(modeset.n_modes, np.nan)  # NaN: no translational mass, unbounded in the FFRF body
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
    return DroppedTerms(float(np.trace(rotational) / total) if total > 0 else 0.0, share, frequencies)


def format_dropped_terms(modeset: ModeSet) -> str:
    d = dropped_terms(modeset)
    lines = ["what the translational FFRF body in exudyn leaves out:",
             f"  grid rotational inertia: {100 * d.rotational_inertia_share:.3f} % of the inertia about the interface",
             "  mode   f [Hz]   f FFRF [Hz]   shift    rotational share of the generalized mass"]
    f_max = float(np.max(modeset.frequencies_hz)) if modeset.n_modes else 0.0
    for k, (f, g, s) in enumerate(zip(modeset.frequencies_hz, d.ffrf_frequencies_hz, d.generalized_mass_share,
                                      strict=True)):
        if not np.isfinite(g):
            what = "  no translational modal mass: the translational FFRF body cannot carry this mode"
            lines.append(f"  {k + 1:4d} {f:9.4f} {what} {100 * s:8.3f} %")
        elif f <= RIGID_BODY_FREQUENCY_RATIO * f_max or f == 0.0:
            lines.append(f"  {k + 1:4d} {f:9.4f} {g:12.4f}  rigid-body mode {100 * s:10.3f} %")
        else:
            lines.append(f"  {k + 1:4d} {f:9.4f} {g:12.4f} {100 * (g - f) / f:+8.3f} % {100 * s:10.3f} %")
    return "\n".join(lines)
