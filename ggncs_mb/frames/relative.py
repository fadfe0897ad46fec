"""Relative motion of a deputy spacecraft about a chief: the chief's LVLH frame, curvilinear
coordinates, range and range rate, relative orbital elements.

Every function takes the chief's and the deputy's inertial states (r_I in m, v_I in m/s, frame I
of the central body) as arrays of shape (3,) or (n, 3) (one row per output sample) and works on
all samples at once.

Frames and conventions (those of :mod:`ggncs_mb.frames.orbital`):

- L is the chief's LVLH frame: z_L = -r/|r| (nadir), y_L = -h/|h| (minus the orbit normal),
  x_L = y_L x z_L (the transverse direction, along the velocity on a circular orbit). So a deputy
  *ahead* of the chief has x_L > 0, one *above* it (farther from the central body) z_L < 0, one on
  the side of the orbit normal y_L < 0.
- The relative velocity is the rate seen in the rotating frame L (what Clohessy-Wiltshire and
  Hill's equations describe): rho_dot_L = C_LI (v_d - v_c) - omega_LI x rho_L, with
  omega_LI = [0, -|h|/r^2, 0] in L, plus, when the chief's acceleration a_I is given, the frame's
  turning about its z axis that a force out of the chief's orbit plane causes (r a_n / |h|,
  :func:`ggncs_mb.frames.orbital.lvlh_angular_velocity`). Without it that term is left out: J2 on
  an inclined orbit, about 1e-6 rad/s in LEO, so 1 mm/s at 1 km (the output channels have no
  acceleration and leave it out).
- Curvilinear coordinates (the cylindrical/spherical ones of Alfriend et al., "Spacecraft
  Formation Flying", 2010, sec. 5.4): the deputy's position is written in spherical coordinates
  about the chief's orbit plane, radius R = |r_d|, in-plane angle theta from the chief's radius
  vector (positive toward x_L), out-of-plane angle phi (positive toward the orbit normal). Then
  along-track arc s = r_c theta, cross-track arc c = r_c phi, radial difference dr = R - r_c;
  returned in L's axes and senses as [s, -c, -dr], so that for a close deputy they agree with the
  rectilinear rho_L to second order in |rho| / r_c.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .kepler import true_to_mean_anomaly
from .orbital import lvlh_angular_velocity, lvlh_matrix

FloatArray = NDArray[np.float64]

ROE_NAMES = ("delta_a", "delta_lambda", "delta_ex", "delta_ey", "delta_ix", "delta_iy")
EQUATORIAL_NODE_TOLERANCE = 1e-11  # |z x h| / |h| below this: the node is taken along x_I (as frames.kepler does)


def _arrays(*values: ArrayLike) -> list[FloatArray]:
    return [np.asarray(v, dtype=float) for v in values]


def _frame_rate(r_I: FloatArray, v_I: FloatArray) -> FloatArray:
    """|h| / r^2 of the chief (rad/s): the rate of L about -y_L for forces in the orbit plane."""
    h = np.cross(r_I, v_I)
    return np.linalg.norm(h, axis=-1) / np.sum(r_I * r_I, axis=-1)


def _to_L(C_LI: FloatArray, x_I: FloatArray) -> FloatArray:
    return np.einsum("...ij,...j->...i", C_LI, x_I)


def _rotating_state_L(r_c: FloatArray, v_c: FloatArray, x_I: FloatArray, xdot_I: FloatArray,
                      a_c: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
    """A vector x_I and its inertial rate, as components in L and their rate seen in L."""
    C_LI = lvlh_matrix(r_c, v_c)
    x_L = _to_L(C_LI, x_I)
    if a_c is None:
        w = _frame_rate(r_c, v_c)
        omega_L = np.stack([np.zeros_like(w), -w, np.zeros_like(w)], axis=-1)
    else:
        omega_L = lvlh_angular_velocity(r_c, v_c, a_c)
    return x_L, _to_L(C_LI, xdot_I) - np.cross(omega_L, x_L)


def relative_state_L(r_chief_I: ArrayLike, v_chief_I: ArrayLike, r_deputy_I: ArrayLike, v_deputy_I: ArrayLike,
                     a_chief_I: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
    """(rho_L m, rho_dot_L m/s): the deputy's position relative to the chief in the chief's LVLH
    frame L, and its rate seen in the rotating frame L (see the module docstring; ``a_chief_I``,
    m/s^2 in I, adds the frame's turning about z_L under out-of-plane forces)."""
    r_c, v_c, r_d, v_d = _arrays(r_chief_I, v_chief_I, r_deputy_I, v_deputy_I)
    return _rotating_state_L(r_c, v_c, r_d - r_c, v_d - v_c, a_chief_I)


def curvilinear_state_L(r_chief_I: ArrayLike, v_chief_I: ArrayLike, r_deputy_I: ArrayLike, v_deputy_I: ArrayLike,
                        a_chief_I: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
    """(q_L m, q_dot_L m/s): the deputy's curvilinear coordinates about the chief in L's axes,
    q_L = [along-track arc s, -cross-track arc c, -radial difference dr] (module docstring), and
    their time derivatives (``a_chief_I`` as in :func:`relative_state_L`).

    The in-plane angle theta is in (-pi, pi]: a deputy more than half an orbit away jumps sign."""
    r_c, v_c, r_d, v_d = _arrays(r_chief_I, v_chief_I, r_deputy_I, v_deputy_I)
    p_L, pdot_L = _rotating_state_L(r_c, v_c, r_d, v_d, a_chief_I)  # the deputy's own position, about the centre
    # p in the chief's radial (X = -z_L), transverse (Y = x_L) and normal (Z = -y_L) axes
    X, Y, Z = -p_L[..., 2], p_L[..., 0], -p_L[..., 1]
    Xd, Yd, Zd = -pdot_L[..., 2], pdot_L[..., 0], -pdot_L[..., 1]
    R = np.sqrt(X * X + Y * Y + Z * Z)
    Rd = (X * Xd + Y * Yd + Z * Zd) / R
    rho2 = X * X + Y * Y  # squared distance from the orbit normal through the centre
    theta = np.arctan2(Y, X)
    theta_d = (X * Yd - Y * Xd) / rho2
    phi = np.arcsin(Z / R)
    phi_d = (Zd * R - Z * Rd) / (R * np.sqrt(rho2))
    rc = np.linalg.norm(r_c, axis=-1)
    rc_d = np.sum(r_c * v_c, axis=-1) / rc
    s, s_d = rc * theta, rc_d * theta + rc * theta_d
    c, c_d = rc * phi, rc_d * phi + rc * phi_d
    dr, dr_d = R - rc, Rd - rc_d
    return np.stack([s, -c, -dr], axis=-1), np.stack([s_d, -c_d, -dr_d], axis=-1)


def range_and_rate(r_chief_I: ArrayLike, v_chief_I: ArrayLike, r_deputy_I: ArrayLike, v_deputy_I: ArrayLike
                   ) -> tuple[FloatArray, FloatArray]:
    """(range m, range rate m/s) between chief and deputy (frame-free: |rho| and d|rho|/dt)."""
    r_c, v_c, r_d, v_d = _arrays(r_chief_I, v_chief_I, r_deputy_I, v_deputy_I)
    rho, rho_dot = r_d - r_c, v_d - v_c
    distance = np.linalg.norm(rho, axis=-1)
    return distance, np.sum(rho * rho_dot, axis=-1) / distance


def _quasi_nonsingular_elements(r: FloatArray, v: FloatArray, mu: float
                                ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """(a, u mean argument of latitude, e_x, e_y, i, raan) of states r, v, from vectors so that a
    circular orbit is no special case. The node is z_I x h, or x_I on an equatorial orbit."""
    h = np.cross(r, v)
    hn = np.linalg.norm(h, axis=-1)
    rn = np.linalg.norm(r, axis=-1)
    a = 1.0 / (2.0 / rn - np.sum(v * v, axis=-1) / mu)
    e_vec = np.cross(v, h) / mu - r / rn[..., None]
    node = np.stack([-h[..., 1], h[..., 0], np.zeros_like(hn)], axis=-1)
    nn = np.linalg.norm(node, axis=-1)
    equatorial = nn < EQUATORIAL_NODE_TOLERANCE * hn
    node = np.where(equatorial[..., None], np.array([1.0, 0.0, 0.0]), node / np.where(equatorial, 1.0, nn)[..., None])
    m = np.cross(h / hn[..., None], node)  # in the plane, 90 deg ahead of the node
    e_x, e_y = np.sum(e_vec * node, axis=-1), np.sum(e_vec * m, axis=-1)
    u_true = np.arctan2(np.sum(r * m, axis=-1), np.sum(r * node, axis=-1))
    e = np.hypot(e_x, e_y)
    nu = u_true - np.arctan2(e_y, e_x)  # any periapsis angle will do at e = 0: then M = nu
    mean_minus_true = np.angle(np.exp(1j * (true_to_mean_anomaly(np.mod(nu, 2 * np.pi), e) - nu)))
    i = np.arccos(np.clip(h[..., 2] / hn, -1.0, 1.0))
    raan = np.where(equatorial, 0.0, np.arctan2(node[..., 1], node[..., 0]))
    return a, u_true + mean_minus_true, e_x, e_y, i, raan


def _wrap_pi(angle: FloatArray) -> FloatArray:
    return np.angle(np.exp(1j * angle))


def relative_orbital_elements(r_chief_I: ArrayLike, v_chief_I: ArrayLike, r_deputy_I: ArrayLike,
                              v_deputy_I: ArrayLike, mu: float) -> FloatArray:
    """D'Amico's quasi-nonsingular relative orbital elements of the deputy (osculating, from the
    Kepler elements of each state about mu; shape (..., 6), in :data:`ROE_NAMES` order):

    - delta_a = (a_d - a_c) / a_c,
    - delta_lambda = (u_d - u_c) + (raan_d - raan_c) cos i_c  (u = argp + M, mean argument of latitude),
    - delta_ex = e_d cos(argp_d) - e_c cos(argp_c),  delta_ey = e_d sin(argp_d) - e_c sin(argp_c),
    - delta_ix = i_d - i_c,  delta_iy = (raan_d - raan_c) sin i_c;

    angles in rad (delta_lambda wrapped to (-pi, pi]). From S. D'Amico, "Autonomous Formation
    Flying in Low Earth Orbit", PhD thesis, TU Delft 2010, eq. 2.2. Nonsingular for circular
    orbits, singular for an equatorial chief: there the node is taken along x_I (so raan = 0, argp
    is the longitude of periapsis and u the mean longitude) and delta_iy is 0 whatever the deputy's
    node."""
    r_c, v_c, r_d, v_d = _arrays(r_chief_I, v_chief_I, r_deputy_I, v_deputy_I)
    a_c, u_c, ex_c, ey_c, i_c, raan_c = _quasi_nonsingular_elements(r_c, v_c, mu)
    a_d, u_d, ex_d, ey_d, i_d, raan_d = _quasi_nonsingular_elements(r_d, v_d, mu)
    d_raan = _wrap_pi(raan_d - raan_c)
    return np.stack([(a_d - a_c) / a_c, _wrap_pi(u_d - u_c + d_raan * np.cos(i_c)), ex_d - ex_c, ey_d - ey_c,
                     i_d - i_c, d_raan * np.sin(i_c)], axis=-1)
