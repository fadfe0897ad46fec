"""Fully normalised spherical-harmonic gravity field in the planet-fixed frame F.

Potential (positive convention, U = -potential energy per unit mass, J/kg = m^2/s^2)::

    U(r_F) = GM / r * sum_{n=0}^{N} (R / r)^n sum_{m=0}^{min(n, M)} Pbar_nm(sin phi) (Cbar_nm cos m lam
                                                                                      + Sbar_nm sin m lam)

with phi, lam the planet-fixed (geocentric) latitude and longitude of r_F, Cbar_00 = 1, and Pbar_nm the fully
normalised associated Legendre functions (no Condon-Shortley phase), normalised so that the mean of
(Pbar_nm cos m lam)^2 over the sphere is one (the geodesy convention of the GGM03S and GMM-2B files)::

    Pbar_nm = sqrt((2 - delta_m0) (2n + 1) (n - m)! / (n + m)!) P_nm.

The acceleration is grad U (m/s^2), in F, at Cartesian positions r_F (m) in F.

Formulation: Pines (1973), normalised. With s, t, u = x/r, y/r, z/r (the direction cosines in F),
Pines writes cos^m(phi) e^{i m lam} = (s + i t)^m = r_m + i i_m and Pbar_nm(u) = cos^m(phi) Abar_nm(u), where
Abar_nm is the normalised m-th derivative of the Legendre polynomial P_n. Every factor is then a polynomial in
s, t, u, so the expressions have no singularity at the poles (no division by cos phi anywhere), and the
gradient is the derivative with respect to r at fixed s, t, u plus the part of the derivative with respect to
(s, t, u) tangent to the sphere, ``grad U = dU/dr r_hat + (grad_stu U - (r_hat . grad_stu U) r_hat) / r``.

Abar_nm follows the standard forward column recursion of the fully normalised Legendre functions (the ratio
Pbar_nm / Abar_nm = cos^m phi is the same along a column m, so the recursion coefficients are the same)::

    Abar_00 = 1, Abar_11 = sqrt(3), Abar_mm = sqrt((2m + 1) / (2m)) Abar_{m-1,m-1}    (constants)
    Abar_nm = sqrt((2n + 1)(2n - 1) / ((n - m)(n + m))) u Abar_{n-1,m}
              - sqrt((2n + 1)(n + m - 1)(n - m - 1) / ((2n - 3)(n + m)(n - m))) Abar_{n-2,m},   n > m

and dAbar_nm/du = sqrt((2 - delta_m0)(n - m)(n + m + 1) / 2) Abar_{n,m+1}. Without the cos^m phi factor there
is nothing to underflow, and |Abar_nm| is largest at u = +-1: about 2e25 at degree 120, 6e37 at 180, 3e75 at
360, 1e209 at 1000 (overflow somewhere between degree 1000 and 1500), so the recursion is safe far past the
degrees used here (checked against pyshtools to degree 180 and an 80-digit sum at 60, finite at 360), and the
pole u = +-1 is an ordinary point.

References:
  S. Pines, "Uniform representation of the gravitational potential and its derivatives",
  AIAA Journal 11(11), 1508-1511, 1973.
  J. B. Lundberg and B. E. Schutz, "Recursion formulas of Legendre functions for use with nonsingular
  geopotential models", Journal of Guidance, Control, and Dynamics 11(1), 31-38, 1988 (normalised Pines).
  W. A. Heiskanen and H. Moritz, "Physical Geodesy", 1967, sec. 1-14 (normalisation).

Coefficient files: the Basilisk ``supportData/LocalGravData`` layout (GGM03S.txt, GGM2BData.txt): a header line
``R [m], GM [m^3/s^2], rotation rate [rad/s], max degree, max order, normalisation flag, ...`` and then rows
``n, m, C, S, sigma_C, sigma_S``, comma separated. See :func:`read_gravity_file`.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dtbtrs

FloatArray = NDArray[np.float64]

__all__ = (
    "GravityCoefficients",
    "GravityFileError",
    "SphericalHarmonicGravity",
    "read_gravity_file",
    "write_truncated_gravity_file",
)


# ---------------------------------------------------------------------------------------------------------------
# Coefficient files
# ---------------------------------------------------------------------------------------------------------------


class GravityFileError(ValueError):
    """A coefficient file that does not have the expected layout; the message names the file and line."""

    def __init__(self, path: str | os.PathLike[str], line: int | None, message: str) -> None:
        self.path = str(path)
        self.line = line
        where = f"{self.path}, line {line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")


@dataclass(frozen=True, eq=False)
class GravityCoefficients:
    """Fully normalised Stokes coefficients of a gravity field, as read from a file.

    ``C[n, m]``, ``S[n, m]`` (and their formal errors ``sigma_C``, ``sigma_S``) for 0 <= m <= n <= ``degree``,
    zero for m > ``order`` and for m > n; ``C[0, 0]`` is 1 (also when the file has no row for it). Arrays are
    read-only. ``radius`` (m) is the reference radius of the coefficients, ``gm`` (m^3/s^2) the gravitational
    parameter, ``rotation_rate`` (rad/s) the value in the file header (not used by the field itself).
    """

    radius: float
    gm: float
    rotation_rate: float
    degree: int
    order: int
    C: FloatArray
    S: FloatArray
    sigma_C: FloatArray
    sigma_S: FloatArray
    source: str = ""

    def truncated(self, degree: int, order: int | None = None) -> GravityCoefficients:
        """The same field to ``degree`` and ``order`` (default: min(degree, this order)), both <= this field's."""
        order = min(degree, self.order) if order is None else order
        _check_degree_order(degree, order, self.degree, self.order, self.source or "coefficients")
        arrays = []
        for a in (self.C, self.S, self.sigma_C, self.sigma_S):
            b = np.array(a[: degree + 1, : degree + 1])
            b[:, order + 1 :] = 0.0
            b.setflags(write=False)
            arrays.append(b)
        return GravityCoefficients(self.radius, self.gm, self.rotation_rate, degree, order, *arrays,
                                   source=self.source)


def _check_degree_order(degree: int, order: int, max_degree: int, max_order: int, what: str) -> None:
    if isinstance(degree, bool) or not isinstance(degree, int | np.integer) or degree < 0:
        raise ValueError(f"{what}: degree must be a non-negative integer, got {degree!r}")
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 0:
        raise ValueError(f"{what}: order must be a non-negative integer, got {order!r}")
    if degree > max_degree:
        raise ValueError(f"{what}: degree {degree} requested but the field goes only to degree {max_degree}")
    if order > max_order:
        raise ValueError(f"{what}: order {order} requested but the field goes only to order {max_order}")
    if order > degree:
        raise ValueError(f"{what}: order {order} must not exceed degree {degree}")


_INT_RE = re.compile(r"^[+-]?\d+$")
_HEADER_NAMES = ("reference radius R [m]", "GM [m^3/s^2]", "rotation rate [rad/s]", "max degree", "max order",
                 "normalisation flag")
_ROW_NAMES = ("degree n", "order m", "C", "S", "sigma C", "sigma S")


def _shown(text: str) -> str:
    """A field as a message shows it: a short one as it is, a longer one by its length only (the
    file may be any file, and its text is not echoed)."""
    return repr(text) if len(text) <= 16 else f"a field of {len(text)} characters"


def _parse_float(text: str, path: str | os.PathLike[str], line: int, name: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise GravityFileError(path, line, f"field {name!r}: expected a number, got {_shown(text)}") from None
    if not math.isfinite(value):
        raise GravityFileError(path, line, f"field {name!r}: expected a finite number, got {_shown(text)}")
    return value


def _parse_int(text: str, path: str | os.PathLike[str], line: int, name: str) -> int:
    if not _INT_RE.match(text):
        raise GravityFileError(path, line, f"field {name!r}: expected an integer, got {_shown(text)}")
    return int(text)


def _parse_header(text: str, path: str | os.PathLike[str]) -> tuple[float, float, float, int, int]:
    fields = [f.strip() for f in text.split(",")]
    if fields and fields[-1] == "":
        fields.pop()
    if len(fields) < 6:
        raise GravityFileError(path, 1, f"header: expected at least 6 comma-separated fields "
                               f"({', '.join(_HEADER_NAMES)}, ...), got {len(fields)}")
    radius = _parse_float(fields[0], path, 1, _HEADER_NAMES[0])
    gm = _parse_float(fields[1], path, 1, _HEADER_NAMES[1])
    rate = _parse_float(fields[2], path, 1, _HEADER_NAMES[2])
    max_degree = _parse_int(fields[3], path, 1, _HEADER_NAMES[3])
    max_order = _parse_int(fields[4], path, 1, _HEADER_NAMES[4])
    norm = _parse_int(fields[5], path, 1, _HEADER_NAMES[5])
    if radius <= 0.0:
        raise GravityFileError(path, 1, f"header: reference radius must be positive, got {radius}")
    if gm <= 0.0:
        raise GravityFileError(path, 1, f"header: GM must be positive, got {gm}")
    if max_degree < 0 or max_order < 0 or max_order > max_degree:
        raise GravityFileError(path, 1, f"header: expected 0 <= max order <= max degree, got max degree "
                               f"{max_degree}, max order {max_order}")
    if norm != 1:
        raise GravityFileError(path, 1, f"header: normalisation flag 1 (fully normalised coefficients) expected, "
                               f"got {norm}; only fully normalised files are supported")
    return radius, gm, rate, max_degree, max_order


def read_gravity_file(path: str | os.PathLike[str], degree: int | None = None,
                      order: int | None = None) -> GravityCoefficients:
    """Read a fully normalised coefficient file (GGM03S / GMM-2B layout of Basilisk's ``supportData``).

    Line 1: ``R [m], GM [m^3/s^2], rotation rate [rad/s], max degree, max order, normalisation flag, ...``
    (extra fields ignored; the flag must be 1). Then one row per coefficient, ``n, m, C, S, sigma_C, sigma_S``,
    comma separated, blank lines allowed. Every (n, m) with 2 <= n <= ``degree`` and m <= min(n, ``order``) must
    be present; rows of degree 0 and 1 may be absent (then C_00 = 1 and the degree-1 terms are zero, the origin
    being the centre of mass). Rows above the requested degree/order are still checked, then dropped.

    ``degree`` and ``order`` (default: the file's; ``order`` defaults to ``min(degree, file's max order)``)
    choose a truncation no larger than the file's. Raises :class:`GravityFileError` (a ``ValueError``) naming
    the file, the line and what was expected, ``FileNotFoundError`` for a missing file, and ``ValueError``
    for a degree/order larger than the file's.
    """
    p = Path(path)
    with open(p, encoding="ascii", errors="strict") as f:
        try:
            lines = f.read().splitlines()
        except UnicodeDecodeError as exc:
            raise GravityFileError(p, None, f"expected a plain ASCII text file ({exc})") from None
    if not lines or not lines[0].strip():
        raise GravityFileError(p, 1, "empty file or empty first line: expected the header line "
                               f"({', '.join(_HEADER_NAMES)}, ...)")
    radius, gm, rate, max_degree, max_order = _parse_header(lines[0], p)
    degree = max_degree if degree is None else degree
    order = min(degree, max_order) if order is None else order
    _check_degree_order(degree, order, max_degree, max_order, str(p))

    size = max_degree + 1
    arrays = np.zeros((4, size, size))
    seen = np.zeros((size, size), dtype=np.int64)  # line number of the row of (n, m), 0 if none yet
    for number, text in enumerate(lines[1:], start=2):
        if not text.strip():
            continue
        fields = [f.strip() for f in text.split(",")]
        if len(fields) != 6:
            raise GravityFileError(p, number, f"expected 6 comma-separated fields ({', '.join(_ROW_NAMES)}), "
                                   f"got {len(fields)}: {text.strip()!r}")
        n = _parse_int(fields[0], p, number, _ROW_NAMES[0])
        m = _parse_int(fields[1], p, number, _ROW_NAMES[1])
        if not 0 <= n <= max_degree:
            raise GravityFileError(p, number, f"degree n = {n} outside 0..{max_degree} (max degree in the header)")
        if not 0 <= m <= min(n, max_order):
            raise GravityFileError(p, number, f"order m = {m} outside 0..{min(n, max_order)} "
                                   f"(0 <= m <= min(n, max order {max_order}) for n = {n})")
        if seen[n, m]:
            raise GravityFileError(p, number, f"duplicate row for n = {n}, m = {m} (first on line {seen[n, m]})")
        seen[n, m] = number
        for k in range(4):
            arrays[k, n, m] = _parse_float(fields[k + 2], p, number, _ROW_NAMES[k + 2])

    present = seen[: degree + 1, : order + 1] > 0
    needed = np.tril(np.ones_like(present))
    needed[:2] = False
    missing = np.argwhere(needed & ~present)
    if missing.size:
        n, m = (int(v) for v in missing[0])
        raise GravityFileError(p, None, f"no row for n = {n}, m = {m} ({len(missing)} rows missing up to degree "
                               f"{degree}, order {order}); expected every 2 <= n <= {degree}, m <= min(n, {order})")
    if not seen[0, 0]:
        arrays[0, 0, 0] = 1.0
    full = GravityCoefficients(radius, gm, rate, max_degree, max_order, *arrays, source=str(p))
    return full.truncated(degree, order)


def write_truncated_gravity_file(source: str | os.PathLike[str], destination: str | os.PathLike[str],
                                 degree: int, order: int | None = None) -> None:
    """Copy the coefficient file ``source`` to ``destination`` truncated to ``degree`` and ``order``.

    The file is first read (and so checked) with :func:`read_gravity_file`. The header line is kept character
    for character except for the max degree and max order fields (right-aligned in the same width), and the
    rows with n <= degree and m <= order are copied unchanged, so no coefficient is re-rounded.
    """
    order = degree if order is None else order
    read_gravity_file(source, degree, order)
    lines = Path(source).read_text(encoding="ascii").splitlines(keepends=True)
    header = lines[0].split(",")
    for index, value in ((3, degree), (4, order)):
        old = header[index]
        width = len(old.rstrip())
        header[index] = f"{value:>{width}d}" + old[width:] if len(str(value)) <= width else f" {value}"
    out = [",".join(header)]
    for text in lines[1:]:
        if not text.strip():
            continue
        n, m = (int(v) for v in text.split(",")[:2])
        if n <= degree and m <= order:
            out.append(text)
    Path(destination).write_text("".join(out), encoding="ascii")


# ---------------------------------------------------------------------------------------------------------------
# Field
# ---------------------------------------------------------------------------------------------------------------


class SphericalHarmonicGravity:
    """Gravity field of fully normalised coefficients ``C``, ``S`` to ``degree`` and ``order``, in frame F.

    ``gm`` (m^3/s^2) and ``radius`` (m, reference radius of the coefficients); ``C[n, m]``, ``S[n, m]`` arrays
    of at least (degree + 1, order + 1), of which only 0 <= m <= min(n, order), n <= degree are used.
    ``C[0, 0]`` must be 1: the central term is GM / r exactly (rescale ``gm`` for another value).

    ``include_central``: whether :meth:`potential` and :meth:`acceleration` include the central term GM / r.
    ``exclude_zonal_through``: the zonal terms C_n0 with 1 <= n <= this degree are left out of every method
    (e.g. 6 when point mass and J2..J6 are evaluated elsewhere); 0 keeps them all.
    :meth:`perturbation` and :meth:`perturbation_potential` never include the central term: they are computed
    without it (not as a difference), so they keep full relative accuracy.

    All methods take r_F, positions in the planet-fixed frame F (m), of shape (3,) or (..., 3), and are
    vectorised over the leading axes. The origin r_F = 0 raises ``ValueError``. Instances are immutable.

    Implementation: rho_n Abar_nm (rho_n = GM/r (R/r)^n) for all (n, m) at once, then one batched matrix product
    per call with the coefficients (rows C, S, (n+1) C, (n+1) S, m C, m S and the dAbar/du factors), then one
    with the longitude factors (s + i t)^m. The recursion runs over n with numpy operations over m and the
    positions; for a few positions (``_BANDED_MAX`` or fewer) the same recursion is handed to LAPACK ``dtbtrs``
    as one unit lower-triangular banded system (its forward substitution is the recursion), which avoids the
    Python loop over n. Many positions are taken in blocks whose work arrays hold about 2^21 numbers each.
    """

    _BANDED_MAX = 8  # positions up to which the recursion goes through dtbtrs (faster below, slower above)

    __slots__ = ("_a", "_a_t", "_b", "_b_t", "_coef", "_diag", "_gm", "_include_central", "_radius", "degree",
                 "exclude_zonal_through", "order")

    def __init__(self, gm: float, radius: float, C: ArrayLike, S: ArrayLike, degree: int, order: int, *,
                 include_central: bool = True, exclude_zonal_through: int = 0) -> None:
        C = np.asarray(C, dtype=float)
        S = np.asarray(S, dtype=float)
        if not (math.isfinite(gm) and gm > 0.0 and math.isfinite(radius) and radius > 0.0):
            raise ValueError(f"gm and radius must be positive and finite, got gm={gm!r}, radius={radius!r}")
        if C.ndim != 2 or S.ndim != 2:
            raise ValueError("C and S must be 2-d arrays indexed [n, m]")
        _check_degree_order(degree, order, min(C.shape[0], S.shape[0]) - 1,
                            min(C.shape[1], S.shape[1], C.shape[0], S.shape[0]) - 1, "SphericalHarmonicGravity")
        if C[0, 0] != 1.0:
            raise ValueError(f"C[0, 0] must be 1 (the central term is GM / r), got {C[0, 0]!r}; rescale gm")
        if isinstance(exclude_zonal_through, bool) or not isinstance(exclude_zonal_through, int | np.integer) \
                or exclude_zonal_through < 0:
            raise ValueError(f"exclude_zonal_through must be an integer >= 0, got {exclude_zonal_through!r}")
        L, M = int(degree), int(order)
        c = np.array(C[: L + 1, : M + 1])
        s = np.array(S[: L + 1, : M + 1])
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(s))):
            raise ValueError("C and S must be finite")
        upper = np.arange(M + 1)[None, :] > np.arange(L + 1)[:, None]
        c[upper] = 0.0
        s[upper] = 0.0
        s[:, 0] = 0.0
        c[0, 0] = 0.0  # the central term is added in closed form
        c[1 : exclude_zonal_through + 1, 0] = 0.0

        # Recursion coefficients [m, n], m = 0..M+1 (column M+1 gives dAbar/du of column M), n = 0..L.
        mm = np.arange(M + 2, dtype=float)[:, None]
        nn = np.arange(L + 1, dtype=float)[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.sqrt((2 * nn + 1) * (2 * nn - 1) / ((nn - mm) * (nn + mm)))
            b = np.sqrt((2 * nn + 1) * (nn + mm - 1) * (nn - mm - 1) / ((2 * nn - 3) * (nn + mm) * (nn - mm)))
        a = np.where(nn > mm, a, 0.0)
        b = np.where(nn > mm + 1, b, 0.0)
        diag = np.ones(M + 2)  # Abar_mm, constants
        for k in range(1, M + 2):
            diag[k] = diag[k - 1] * (math.sqrt(3.0) if k == 1 else math.sqrt((2 * k + 1) / (2 * k)))

        # Contraction rows [m', q, n] for m' = 0..M+1, applied to rho_n Abar_nm':
        #   q = 0, 1: C, S            -> U            with (r_m, i_m)
        #   q = 2, 3: (n+1) C, (n+1) S -> -r dU/dr     with (r_m, i_m)
        #   q = 4, 5: m C, m S         -> dU/ds, dU/dt with (r_{m-1}, i_{m-1})
        #   q = 6, 7: k C, k S of column m' - 1, k = sqrt((2 - delta_m0)(n - m)(n + m + 1) / 2) -> dU/du
        coef = np.zeros((M + 2, 8, L + 1))
        ct, st = c.T, s.T  # [m, n]
        mcol = np.arange(M + 1, dtype=float)[:, None]
        kk = np.sqrt(np.clip((nn - mcol) * (nn + mcol + 1), 0.0, None) * np.where(mcol == 0, 0.5, 1.0))
        coef[: M + 1, 0], coef[: M + 1, 1] = ct, st
        coef[: M + 1, 2], coef[: M + 1, 3] = ct * (nn + 1), st * (nn + 1)
        coef[: M + 1, 4], coef[: M + 1, 5] = ct * mcol, st * mcol
        coef[1:, 6], coef[1:, 7] = ct * kk, st * kk
        a_t = np.ascontiguousarray(a.T)[:, :, None]  # [n, m, 1] for the loop over n
        b_t = np.ascontiguousarray(b.T)[:, :, None]
        for arr in (a, b, a_t, b_t, diag, coef):
            arr.setflags(write=False)
        self._a = a
        self._b = b
        self._a_t = a_t
        self._b_t = b_t
        self._diag = diag
        self._coef = coef
        self._gm = float(gm)
        self._radius = float(radius)
        self._include_central = bool(include_central)
        self.degree = L
        self.order = M
        self.exclude_zonal_through = int(exclude_zonal_through)

    def __setattr__(self, name: str, value: object) -> None:
        if hasattr(self, name):
            raise AttributeError(f"{type(self).__name__} is immutable")
        object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(gm={self._gm!r}, radius={self._radius!r}, degree={self.degree}, "
                f"order={self.order}, include_central={self._include_central}, "
                f"exclude_zonal_through={self.exclude_zonal_through})")

    @classmethod
    def from_coefficients(cls, coefficients: GravityCoefficients, degree: int | None = None,
                          order: int | None = None, *, include_central: bool = True,
                          exclude_zonal_through: int = 0) -> SphericalHarmonicGravity:
        """The field of ``coefficients`` (e.g. from :func:`read_gravity_file`) to ``degree``/``order``."""
        degree = coefficients.degree if degree is None else degree
        order = min(degree, coefficients.order) if order is None else order
        _check_degree_order(degree, order, coefficients.degree, coefficients.order, "from_coefficients")
        return cls(coefficients.gm, coefficients.radius, coefficients.C, coefficients.S, degree, order,
                   include_central=include_central, exclude_zonal_through=exclude_zonal_through)

    @property
    def gm(self) -> float:
        """Gravitational parameter, m^3/s^2."""
        return self._gm

    @property
    def radius(self) -> float:
        """Reference radius of the coefficients, m."""
        return self._radius

    @property
    def include_central(self) -> bool:
        """Whether :meth:`potential` and :meth:`acceleration` include GM / r."""
        return self._include_central

    # -- evaluation -------------------------------------------------------------------------------------------

    def _scaled_legendre(self, rn: FloatArray, u: FloatArray, banded: bool) -> FloatArray:
        """rho_n Abar_nm(u) as [m, n, k], m = 0..M+1, n = 0..L, for the K positions; rho_n = GM/r (R/r)^n."""
        L, M = self.degree, self.order
        K = rn.shape[0]
        q = self._radius / rn
        rho = np.empty((L + 1, K))
        rho[0] = self._gm / rn
        if L:
            rho[1:] = q
            np.cumprod(rho, axis=0, out=rho)
        top = min(L, M + 1)
        diagonal = np.arange(top + 1)
        if banded:
            # Unknowns ordered (m, k, n). With x_n = rho_n Abar_nm: x_n - a q u x_{n-1} + b q^2 x_{n-2} = rho_m
            # Abar_mm delta_nm, a unit lower-triangular system of bandwidth 2 (LAPACK band storage, uplo L).
            size = (M + 2) * K * (L + 1)
            band = np.zeros((size, 3))  # transposed: band.T is the Fortran-ordered (3, size) array
            band[:-1, 1] = (-self._a[:, None, :] * (q * u)[None, :, None]).reshape(-1)[1:]
            band[:-2, 2] = (self._b[:, None, :] * (q * q)[None, :, None]).reshape(-1)[2:]
            rhs = np.zeros((M + 2, K, L + 1))
            rhs[diagonal, :, diagonal] = self._diag[diagonal, None] * rho[diagonal]
            x, info = dtbtrs(band.T, rhs.reshape(-1, 1), uplo="L", diag="U", overwrite_b=1)
            if info != 0:  # pragma: no cover - a unit triangular system cannot be singular
                raise FloatingPointError(f"dtbtrs failed, info = {info}")
            return x.reshape(M + 2, K, L + 1).transpose(0, 2, 1)
        # Layout [n, m, k] so that each step of the loop over n works on one contiguous (m, k) block.
        A = np.zeros((L + 1, M + 2, K))
        A[diagonal, diagonal, :] = self._diag[diagonal, None]
        a, b = self._a_t, self._b_t
        tmp = np.empty((M + 2, K))
        for n in range(1, L + 1):
            j = min(n, M + 2)  # columns m < min(n, M + 2) take the recursion; m = n is the constant diagonal
            row = A[n, :j]
            np.multiply(a[n, :j], u, out=row)
            row *= A[n - 1, :j]
            if n >= 2:
                np.multiply(b[n, :j], A[n - 2, :j], out=tmp[:j])
                row -= tmp[:j]
        A *= rho[:, None, :]
        return A.transpose(1, 0, 2)

    def _evaluate(self, r_F: ArrayLike, gradient: bool) -> tuple[FloatArray, FloatArray | None, FloatArray,
                                                                  FloatArray, tuple[int, ...]]:
        """Non-central potential (K,) and acceleration (K, 3) at the K positions; also |r| (K,), r_F (K, 3)."""
        pos = np.asarray(r_F, dtype=float)
        if pos.shape[-1:] != (3,):
            raise ValueError(f"r_F must have shape (3,) or (..., 3), got {pos.shape}")
        lead = pos.shape[:-1]
        pos = pos.reshape(-1, 3)
        K = pos.shape[0]
        rn = np.sqrt(np.einsum("ki,ki->k", pos, pos))
        if np.any(rn == 0.0):
            raise ValueError("r_F = 0: the field is singular at the centre")
        unit = pos / rn[:, None]
        chunk = self._chunk()
        if chunk >= K:
            potential, acc = self._evaluate_block(rn, unit, gradient)
            return potential, acc, rn, pos, lead
        potential = np.empty(K)
        acc = np.empty((K, 3)) if gradient else None
        for start in range(0, K, chunk):
            part = slice(start, start + chunk)
            potential[part], a = self._evaluate_block(rn[part], unit[part], gradient)
            if acc is not None:
                acc[part] = a
        return potential, acc, rn, pos, lead

    def _chunk(self) -> int:
        """Positions per block: keeps each [m, n, k] work array near 2^21 elements (16 MB)."""
        return max(16, (1 << 21) // ((self.order + 2) * (self.degree + 1)))

    def _evaluate_block(self, rn: FloatArray, unit: FloatArray, gradient: bool) -> tuple[FloatArray,
                                                                                          FloatArray | None]:
        """Non-central potential (K,) and acceleration (K, 3) or None, from |r_F| (K,) and r_F / |r_F| (K, 3)."""
        K = rn.shape[0]
        M = self.order
        G = self._scaled_legendre(rn, unit[:, 2], banded=K <= self._BANDED_MAX)  # [m, n, k]

        # (s + i t)^m as [m, p, k]: p = 0, 1: r_m, i_m; p = 2, 3: r_{m-1}, i_{m-1} (zero for m = 0).
        z = np.empty((M + 1, K), dtype=complex)
        z[0] = 1.0
        if M:
            z[1:] = unit[:, 0] + 1j * unit[:, 1]
            np.cumprod(z, axis=0, out=z)
        trig = np.zeros((M + 2, 4, K))
        trig[: M + 1, 0], trig[: M + 1, 1] = z.real, z.imag
        trig[1:, 2], trig[1:, 3] = z.real, z.imag
        rows = 8 if gradient else 2
        sums = np.matmul(self._coef[:, :rows], G)  # [m, q, k]
        # t[k, q, p] = sum_m sums[m, q, k] trig[m, p, k]
        t = np.matmul(sums.transpose(2, 1, 0), trig.transpose(2, 0, 1))
        potential = t[:, 0, 0] + t[:, 1, 1]
        if not gradient:
            return potential, None
        r_dU_dr = -(t[:, 2, 0] + t[:, 3, 1])
        grad_stu = np.stack([t[:, 4, 2] + t[:, 5, 3], t[:, 5, 2] - t[:, 4, 3], t[:, 6, 2] + t[:, 7, 3]], axis=-1)
        radial = r_dU_dr - np.einsum("ki,ki->k", unit, grad_stu)
        acc = (unit * radial[:, None] + grad_stu) / rn[:, None]
        return potential, acc

    def potential(self, r_F: ArrayLike) -> FloatArray:
        """Potential U (J/kg, positive convention) at r_F (m, frame F); central term iff ``include_central``."""
        u, _, rn, _, lead = self._evaluate(r_F, gradient=False)
        if self._include_central:
            u = u + self._gm / rn
        return u.reshape(lead)

    def perturbation_potential(self, r_F: ArrayLike) -> FloatArray:
        """Potential (J/kg) of the non-central terms alone (zonal exclusion applied) at r_F (m, frame F)."""
        u, _, _, _, lead = self._evaluate(r_F, gradient=False)
        return u.reshape(lead)

    def acceleration(self, r_F: ArrayLike) -> FloatArray:
        """Acceleration grad U (m/s^2, frame F) at r_F (m, frame F); central term iff ``include_central``."""
        return self.potential_and_acceleration(r_F)[1]

    def perturbation(self, r_F: ArrayLike) -> FloatArray:
        """Acceleration (m/s^2, frame F) of the non-central terms: the total minus -GM r_F / |r_F|^3."""
        _, acc, _, _, lead = self._evaluate(r_F, gradient=True)
        assert acc is not None
        return acc.reshape((*lead, 3))

    def potential_and_acceleration(self, r_F: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """(U, grad U) in one pass: shapes (...) and (..., 3); central term iff ``include_central``."""
        u, acc, rn, pos, lead = self._evaluate(r_F, gradient=True)
        assert acc is not None
        if self._include_central:
            u = u + self._gm / rn
            acc = acc - (self._gm / rn**3)[:, None] * pos
        return u.reshape(lead), acc.reshape((*lead, 3))
