"""Sensor models: what each sensor reports, given the true state, with its error sources.

Every sensor has a ``name`` and a ``measure(truth) -> Measurement`` called once per output sample
at the sensor's own rate; ``truth.t`` is the sample time. Sensors that carry a state (the drifting
bias of a gyro or accelerometer) advance it by the time since their previous call; the first call
initialises it. A sensor draws random numbers only from the ``rng`` given to its constructor, and
only when an error source that needs them is switched on. Every error parameter defaults to zero, so a
default-constructed sensor is ideal: it reports the truth exactly and draws nothing.

A sensor without an output (blinded, out of its field of view, no field model) returns
``valid=False`` with a value of NaNs and draws no random numbers for that sample.

Units are SI (rad, s, m, T); a parameter in another unit names it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..frames.quaternion import matrix_to_quat, quat_conjugate, quat_multiply, quat_normalize
from ..frames.rotation import cross3
from .ports import Measurement, Truth

FloatArray = NDArray[np.float64]

# Peak of the Allan deviation of a first-order Gauss-Markov process, as a fraction of its steady-state
# standard deviation sigma, and the ratio tau/T_c where it occurs (derivation in `_InertialSensor`).
GM_ADEV_PEAK_FACTOR = 0.6173642831444414
GM_ADEV_PEAK_TAU_RATIO = 1.8926178601723587
# Allan deviation of flicker (1/f) rate noise of bias-instability coefficient B: 0.664 B (IEEE Std 952-1997, C.1).
FLICKER_ADEV_FACTOR = math.sqrt(2.0 * math.log(2.0) / math.pi)


# --------------------------------------------------------------------------------------------------
# Parameter checks and shared error helpers
# --------------------------------------------------------------------------------------------------


def _nonnegative(value: float, name: str) -> float:
    value = float(value)
    if not math.isfinite(value) or value < 0.0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value}")
    return value


def _positive_or_none(value: float | None, name: str) -> float | None:
    if value is None:
        return None
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0 or None, got {value}")
    return value


def _angle_or_none(value: float | None, name: str) -> float | None:
    if value is None:
        return None
    value = float(value)
    if not 0.0 <= value <= math.pi:
        raise ValueError(f"{name} must be an angle in [0, pi] rad or None, got {value}")
    return value


def _vector3(value: ArrayLike, name: str) -> FloatArray:
    """A 3-vector from a scalar (the same on each axis) or 3 components."""
    array = np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array}")
    return array


def _misalignment_matrix(value: ArrayLike, name: str) -> FloatArray:
    matrix = np.asarray(value, dtype=float)
    if matrix.shape == ():
        if matrix != 0.0:
            raise ValueError(f"{name} must be a 3x3 matrix (or 0), got {value}")
        return np.zeros((3, 3))
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise ValueError(f"{name} must be a finite 3x3 matrix, got shape {matrix.shape}")
    if np.any(np.diag(matrix) != 0.0):
        raise ValueError(f"{name} must have a zero diagonal (per-axis gain errors are the scale factor)")
    return matrix.copy()


def _rotation_matrix(value: ArrayLike | None, name: str) -> FloatArray:
    if value is None:
        return np.eye(3)
    matrix = np.asarray(value, dtype=float)
    if matrix.shape != (3, 3):
        raise ValueError(f"{name} must be a 3x3 rotation matrix, got shape {matrix.shape}")
    if not np.allclose(matrix.T @ matrix, np.eye(3), atol=1e-9) or np.linalg.det(matrix) <= 0.0:
        raise ValueError(f"{name} must be a proper rotation matrix (orthonormal, det +1)")
    return matrix.copy()


def _gain_matrix(scale_factor: FloatArray, misalignment: FloatArray) -> FloatArray | None:
    """I + diag(scale_factor) + misalignment, or None when it is the identity (so the ideal path is exact)."""
    if not np.any(scale_factor) and not np.any(misalignment):
        return None
    return np.eye(3) + np.diag(scale_factor) + misalignment


def _apply_scale_misalignment(gain: FloatArray | None, x: FloatArray) -> FloatArray:
    """(I + diag(sf) + M) @ x, in the frame of ``x``; a copy of ``x`` when ``gain`` is None."""
    if gain is None:
        return np.array(x, dtype=float)
    return gain @ x


def _quantise_saturate(x: FloatArray, lsb: float, limit: float | None) -> FloatArray:
    """Rounds each component to the nearest multiple of ``lsb`` (0: no rounding) and clips it to
    +-``limit`` (None: no clipping). With both, the clip is at the largest multiple of the LSB not
    above ``limit``, so every output stays a whole number of LSBs."""
    if lsb > 0.0:
        x = lsb * np.round(x / lsb)
        if limit is not None:
            limit = lsb * math.floor(limit / lsb)
    if limit is not None:
        x = np.clip(x, -limit, limit)
    return x


def _invalid(t: float, size: int) -> Measurement:
    return Measurement(t=t, value=np.full(size, np.nan), valid=False)


def _angle_between(a: FloatArray, b: FloatArray) -> float:
    """Angle (rad) between two non-zero vectors, accurate at small and large angles."""
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), float(np.dot(a, b)))


def _small_rotation_quat(delta: FloatArray) -> FloatArray:
    """Unit quaternion of the rotation by the rotation vector ``delta`` (rad), exact at any size."""
    angle = float(np.linalg.norm(delta))
    if angle == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    half = 0.5 * angle
    return np.concatenate([[math.cos(half)], (math.sin(half) / angle) * delta])


# --------------------------------------------------------------------------------------------------
# Inertial sensors: gyro and accelerometer
# --------------------------------------------------------------------------------------------------


class _InertialSensor:
    """Three-axis inertial sensor error model shared by :class:`Gyro` and :class:`Accelerometer`.

    measured = (I + diag(sf) + M) @ true + b_const + b_GM + b_RW + w, then quantised and saturated.

    - ``b_const``: constant bias.
    - ``w``: white noise of density ``white`` (per root second), per-sample std ``white / sqrt(dt)``
      with ``dt`` the time since the previous call; the first call has no previous interval and so no
      white noise.
    - ``b_GM``: bias instability B as a first-order Gauss-Markov process of correlation time T_c,
      exactly discretised: b <- exp(-dt/T_c) b + sigma sqrt(1 - exp(-2 dt/T_c)) n; its first value is
      drawn from the stationary N(0, sigma^2).
    - ``b_RW``: random walk of coefficient K, increments K sqrt(dt) n; starts at 0.

    Choice of sigma. IEEE Std 952-1997 (Annex C) gives the Allan deviation of flicker rate noise of
    bias-instability coefficient B as the flat floor sqrt(2 ln 2 / pi) B = 0.664 B. A Gauss-Markov
    process of autocorrelation R(t) = sigma^2 exp(-|t| / T_c) has, with ``V(tau)`` the variance of
    its integral over an interval tau, V(tau) = 2 sigma^2 T_c^2 (x - 1 + exp(-x)), x = tau / T_c, and
    AVAR(tau) = (4 V(tau) - V(2 tau)) / (2 tau^2) (the two adjacent tau-averages), hence the closed
    form (IEEE 952 Annex C, exponentially correlated noise)

        AVAR(tau) = sigma^2 f(x),   f(x) = (2x - 3 + 4 exp(-x) - exp(-2x)) / x^2.

    f rises as 2x/3 for small x (a rate random walk of K^2 = 2 sigma^2 / T_c) and falls as 2/x for
    large x (white rate noise of N^2 = 2 sigma^2 T_c); its single maximum, where f'(x) = 0, i.e.
    x^2 f'(x) = 2 - 4 exp(-x) + 2 exp(-2x) - 2 x f(x) = 0, is at x* = 1.892618 (solved numerically),
    with sqrt(f(x*)) = 0.617364 (``GM_ADEV_PEAK_FACTOR``). So sigma = 0.664 B / 0.617364 = 1.076 B
    puts the Allan deviation peak of the process at the flicker floor 0.664 B, at tau = 1.89 T_c.
    Unlike true flicker noise the floor is not flat: choose T_c near the tau of the real device's
    Allan minimum divided by 1.89.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        name: str,
        bias: ArrayLike,
        white: float,
        white_name: str,
        bias_instability: float,
        bias_correlation_time_s: float,
        random_walk: float,
        random_walk_name: str,
        scale_factor: ArrayLike,
        misalignment: ArrayLike,
        quantisation: float,
        saturation: float | None,
    ) -> None:
        self.name = str(name)
        self._rng = rng
        self._bias = _vector3(bias, "bias")
        self._has_bias = bool(np.any(self._bias))
        self._white = _nonnegative(white, white_name)
        self._bias_instability = _nonnegative(bias_instability, "bias_instability")
        if not math.isfinite(bias_correlation_time_s) or bias_correlation_time_s <= 0.0:
            raise ValueError(f"bias_correlation_time_s must be > 0, got {bias_correlation_time_s}")
        self._tau_c = float(bias_correlation_time_s)
        self._gm_sigma = self._bias_instability * FLICKER_ADEV_FACTOR / GM_ADEV_PEAK_FACTOR
        self._random_walk = _nonnegative(random_walk, random_walk_name)
        self._gain = _gain_matrix(
            _vector3(scale_factor, "scale_factor"), _misalignment_matrix(misalignment, "misalignment")
        )
        self._lsb = _nonnegative(quantisation, "quantisation")
        self._limit = _positive_or_none(saturation, "saturation")
        self._n_draws = (self._white > 0.0) + (self._gm_sigma > 0.0) + (self._random_walk > 0.0)
        self._t_prev: float | None = None
        self._last = Measurement(t=math.nan, value=np.full(3, np.nan), valid=False)
        self._b_gm = np.zeros(3)
        self._b_rw = np.zeros(3)

    def _true_value(self, truth: Truth) -> FloatArray:
        raise NotImplementedError

    def measure(self, truth: Truth) -> Measurement:
        """The measured vector in B at ``truth.t`` (meaning and unit: see the subclass)."""
        t = float(truth.t)
        value = _apply_scale_misalignment(self._gain, self._true_value(truth))
        if self._t_prev is None:
            if self._gm_sigma > 0.0:
                self._b_gm = self._gm_sigma * self._rng.standard_normal(3)
        else:
            dt = t - self._t_prev
            if dt < 0.0:
                raise ValueError(f"{self.name}: time went backwards ({self._t_prev} -> {t})")
            if dt == 0.0:
                return self._last
            # One draw per sample for all active sources (rows: white, Gauss-Markov, random walk).
            if self._n_draws:
                draws = self._rng.standard_normal((self._n_draws, 3))
                row = 0
                if self._white > 0.0:
                    value = value + (self._white / math.sqrt(dt)) * draws[row]
                    row += 1
                if self._gm_sigma > 0.0:
                    phi = math.exp(-dt / self._tau_c)
                    drive = self._gm_sigma * math.sqrt(-math.expm1(-2.0 * dt / self._tau_c))
                    self._b_gm = phi * self._b_gm + drive * draws[row]
                    row += 1
                if self._random_walk > 0.0:
                    self._b_rw = self._b_rw + (self._random_walk * math.sqrt(dt)) * draws[row]
        self._t_prev = t
        if self._has_bias:
            value = value + self._bias
        if self._gm_sigma > 0.0:
            value = value + self._b_gm
        if self._random_walk > 0.0:
            value = value + self._b_rw
        if self._lsb > 0.0 or self._limit is not None:
            value = _quantise_saturate(value, self._lsb, self._limit)
        self._last = Measurement(t=t, value=value)
        return self._last


class Gyro(_InertialSensor):
    """Three-axis rate gyro. Output: the angular velocity of B relative to I, in B (3, rad/s).

    Error model (IEEE Std 952-1997 terms), all zero by default:

    - ``bias``: constant bias (rad/s; scalar or 3-vector).
    - ``angle_random_walk`` N (rad/sqrt(s)): white rate noise, per-sample std N / sqrt(dt); Allan
      deviation N / sqrt(tau).
    - ``bias_instability`` B (rad/s): a first-order Gauss-Markov bias of correlation time
      ``bias_correlation_time_s`` whose Allan deviation peaks at 0.664 B (derivation in
      ``_InertialSensor``: sigma = 1.076 B, peak at tau = 1.89 T_c).
    - ``rate_random_walk`` K (rad/s^1.5): bias random walk, increments K sqrt(dt); Allan deviation
      K sqrt(tau / 3).
    - ``scale_factor`` (dimensionless; scalar or 3-vector) and ``misalignment`` (3x3, rad, zero
      diagonal: ``misalignment[i, j]`` is the sensitivity of output axis i to the rate about body
      axis j, small-angle): measured = (I + diag(sf) + M) @ omega_B + biases + noise.
    - ``quantisation``: LSB (rad/s, 0 = none); ``saturation``: the largest |rate| per axis
      (rad/s, None = none); see ``_quantise_saturate``.

    ``dt`` is the time since the previous call; the first call has no white noise (no interval yet).
    """

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "gyro",
        *,
        bias: ArrayLike = 0.0,
        angle_random_walk: float = 0.0,
        bias_instability: float = 0.0,
        bias_correlation_time_s: float = 100.0,
        rate_random_walk: float = 0.0,
        scale_factor: ArrayLike = 0.0,
        misalignment: ArrayLike = 0.0,
        quantisation: float = 0.0,
        saturation: float | None = None,
    ) -> None:
        super().__init__(
            rng,
            name,
            bias,
            angle_random_walk,
            "angle_random_walk",
            bias_instability,
            bias_correlation_time_s,
            rate_random_walk,
            "rate_random_walk",
            scale_factor,
            misalignment,
            quantisation,
            saturation,
        )

    def _true_value(self, truth: Truth) -> FloatArray:
        return truth.omega_B


class Accelerometer(_InertialSensor):
    """Three-axis accelerometer at the centre of mass. Output: the specific force (non-gravitational
    acceleration) in B (3, m/s^2), from ``truth.specific_force_B``.

    Error model, all zero by default, the same structure as :class:`Gyro`:

    - ``bias`` (m/s^2; scalar or 3-vector).
    - ``velocity_random_walk`` (m/s/sqrt(s)): white noise, per-sample std VRW / sqrt(dt).
    - ``bias_instability`` (m/s^2) with ``bias_correlation_time_s``: Gauss-Markov bias whose Allan
      deviation peaks at 0.664 B.
    - ``acceleration_random_walk`` (m/s^2.5): bias random walk, increments ARW sqrt(dt).
    - ``scale_factor``, ``misalignment``: as for the gyro.
    - ``quantisation`` (LSB, m/s^2, 0 = none); ``saturation`` (largest |a| per axis, m/s^2, None = none).
    """

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "accelerometer",
        *,
        bias: ArrayLike = 0.0,
        velocity_random_walk: float = 0.0,
        bias_instability: float = 0.0,
        bias_correlation_time_s: float = 100.0,
        acceleration_random_walk: float = 0.0,
        scale_factor: ArrayLike = 0.0,
        misalignment: ArrayLike = 0.0,
        quantisation: float = 0.0,
        saturation: float | None = None,
    ) -> None:
        super().__init__(
            rng,
            name,
            bias,
            velocity_random_walk,
            "velocity_random_walk",
            bias_instability,
            bias_correlation_time_s,
            acceleration_random_walk,
            "acceleration_random_walk",
            scale_factor,
            misalignment,
            quantisation,
            saturation,
        )

    def _true_value(self, truth: Truth) -> FloatArray:
        return truth.specific_force_B


# --------------------------------------------------------------------------------------------------
# Magnetometer
# --------------------------------------------------------------------------------------------------


class Magnetometer:
    """Three-axis magnetometer. Output: the magnetic field in B (3, T).

    measured = (I + diag(sf) + M) @ (C_IB^T @ B_I) + bias + w, quantised and saturated, with:

    - ``bias`` (T; scalar or 3-vector), ``noise`` (white noise std per sample and axis, T),
    - ``scale_factor``, ``misalignment`` (as for :class:`Gyro`),
    - ``quantisation`` (LSB, T, 0 = none), ``saturation`` (largest |B| per axis, T, None = none).

    ``valid=False`` when the truth has no field model (``truth.magnetic_field_I is None``).
    """

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "magnetometer",
        *,
        bias: ArrayLike = 0.0,
        noise: float = 0.0,
        scale_factor: ArrayLike = 0.0,
        misalignment: ArrayLike = 0.0,
        quantisation: float = 0.0,
        saturation: float | None = None,
    ) -> None:
        self.name = str(name)
        self._rng = rng
        self._bias = _vector3(bias, "bias")
        self._has_bias = bool(np.any(self._bias))
        self._noise = _nonnegative(noise, "noise")
        self._gain = _gain_matrix(
            _vector3(scale_factor, "scale_factor"), _misalignment_matrix(misalignment, "misalignment")
        )
        self._lsb = _nonnegative(quantisation, "quantisation")
        self._limit = _positive_or_none(saturation, "saturation")

    def measure(self, truth: Truth) -> Measurement:
        """The measured field in B (T) at ``truth.t``."""
        if truth.magnetic_field_I is None:
            return _invalid(truth.t, 3)
        field_B = truth.C_IB.T @ truth.magnetic_field_I
        value = _apply_scale_misalignment(self._gain, field_B)
        if self._has_bias:
            value = value + self._bias
        if self._noise > 0.0:
            value = value + self._noise * self._rng.standard_normal(3)
        if self._lsb > 0.0 or self._limit is not None:
            value = _quantise_saturate(value, self._lsb, self._limit)
        return Measurement(t=truth.t, value=value)


# --------------------------------------------------------------------------------------------------
# Star tracker and Sun sensor
# --------------------------------------------------------------------------------------------------


class StarTracker:
    """Star tracker. Output: the measured attitude q_IB (4, scalar first, scalar part >= 0 when noisy;
    the truth's own quaternion when ideal).

    - ``C_BS``: mounting, sensor frame S to body B (default identity); the boresight is the S z axis.
    - ``noise_cross_boresight`` (rad): std of the error rotation about S x and about S y.
    - ``noise_about_boresight`` (rad): std of the error rotation about S z.
    - ``sun_exclusion_angle`` (rad, None = no check): no output when the angle between the boresight
      and the Sun direction is below it (the check is skipped when ``truth.sun_I`` is None).
    - ``earth_exclusion_angle`` (rad, None = no check): no output when the angle between the boresight
      and the planet's limb, angle to the planet centre (at -r_I) minus asin(R / |r_I|) with
      R = ``truth.planet_radius``, is below it (negative when the boresight is on the disc).

    The error is a small rotation delta = [dx, dy, dz] (rad, rotation vector, independent Gaussian
    components) of the sensor frame, expressed in S:  C_IB_meas = C_IB @ C_BS @ dC(delta) @ C_BS^T,
    with dC(delta) the rotation matrix of delta (S' measured to S true), computed exactly
    as q_IB_meas = q_IB * q_BS * dq(delta) * q_SB.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "star_tracker",
        *,
        C_BS: ArrayLike | None = None,
        noise_cross_boresight: float = 0.0,
        noise_about_boresight: float = 0.0,
        sun_exclusion_angle: float | None = None,
        earth_exclusion_angle: float | None = None,
    ) -> None:
        self.name = str(name)
        self._rng = rng
        self._C_BS = _rotation_matrix(C_BS, "C_BS")
        self._q_BS = matrix_to_quat(self._C_BS)
        self._q_SB = quat_conjugate(self._q_BS)
        self._boresight_B = self._C_BS[:, 2].copy()
        self._sigma = np.array(
            [
                _nonnegative(noise_cross_boresight, "noise_cross_boresight"),
                _nonnegative(noise_cross_boresight, "noise_cross_boresight"),
                _nonnegative(noise_about_boresight, "noise_about_boresight"),
            ]
        )
        self._noisy = bool(np.any(self._sigma))
        self._sun_exclusion = _angle_or_none(sun_exclusion_angle, "sun_exclusion_angle")
        self._earth_exclusion = _angle_or_none(earth_exclusion_angle, "earth_exclusion_angle")
        self.uses_sun = self._sun_exclusion is not None  # whether truth.sun_I matters to it

    def blinded(self, truth: Truth) -> bool:
        """True when the Sun or the planet's limb is inside its exclusion angle from the boresight."""
        if self._sun_exclusion is None and self._earth_exclusion is None:
            return False
        boresight_I = truth.C_IB @ self._boresight_B
        if (
            self._sun_exclusion is not None
            and truth.sun_I is not None
            and _angle_between(boresight_I, truth.sun_I) < self._sun_exclusion
        ):
            return True
        if self._earth_exclusion is not None:
            r = float(np.linalg.norm(truth.r_I))
            angular_radius = math.asin(min(1.0, truth.planet_radius / r))
            limb_angle = _angle_between(boresight_I, -truth.r_I) - angular_radius
            if limb_angle < self._earth_exclusion:
                return True
        return False

    def measure(self, truth: Truth) -> Measurement:
        """The measured attitude q_IB at ``truth.t``, or NaNs with ``valid=False`` when blinded."""
        if self.blinded(truth):
            return _invalid(truth.t, 4)
        if not self._noisy:
            return Measurement(t=truth.t, value=np.array(truth.q_IB, dtype=float))
        delta_S = self._sigma * self._rng.standard_normal(3)
        dq = _small_rotation_quat(delta_S)
        q_meas = quat_multiply(quat_multiply(truth.q_IB, self._q_BS), quat_multiply(dq, self._q_SB))
        return Measurement(t=truth.t, value=quat_normalize(q_meas))


class SunSensor:
    """Fine two-axis Sun sensor. Output: [alpha, beta] (2, rad) = [atan2(s_x, s_z), atan2(s_y, s_z)]
    of the Sun direction s in the sensor frame S, plus white noise.

    - ``C_BS``: mounting, sensor frame S to body B (default identity); the boresight is the S z axis.
    - ``fov_half_angle`` (rad, default pi/2, at most pi/2): the Sun is seen when its angle from the
      boresight is below it.
    - ``noise``: std of the white noise on each angle (rad).

    ``valid=False`` when the Sun is outside the field of view, in eclipse (``truth.illumination`` <
    0.5), or without an ephemeris (``truth.sun_I`` is None).
    """

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "sun_sensor",
        *,
        C_BS: ArrayLike | None = None,
        fov_half_angle: float = math.pi / 2.0,
        noise: float = 0.0,
    ) -> None:
        self.name = str(name)
        self._rng = rng
        self._C_BS = _rotation_matrix(C_BS, "C_BS")
        fov_half_angle = float(fov_half_angle)
        if not 0.0 < fov_half_angle <= math.pi / 2.0:
            raise ValueError(f"fov_half_angle must be in (0, pi/2] rad, got {fov_half_angle}")
        self._fov = fov_half_angle
        self._noise = _nonnegative(noise, "noise")

    def measure(self, truth: Truth) -> Measurement:
        """The two Sun angles in S (rad) at ``truth.t``, or NaNs with ``valid=False``."""
        if truth.sun_I is None or truth.illumination < 0.5:
            return _invalid(truth.t, 2)
        s_S = self._C_BS.T @ (truth.C_IB.T @ truth.sun_I)
        if math.atan2(math.hypot(s_S[0], s_S[1]), s_S[2]) >= self._fov:
            return _invalid(truth.t, 2)
        value = np.array([math.atan2(s_S[0], s_S[2]), math.atan2(s_S[1], s_S[2])])
        if self._noise > 0.0:
            value = value + self._noise * self._rng.standard_normal(2)
        return Measurement(t=truth.t, value=value)


# --------------------------------------------------------------------------------------------------
# GPS receiver
# --------------------------------------------------------------------------------------------------


class GpsReceiver:
    """GNSS receiver. Output: [r_I (3, m), v_I (3, m/s)] of the centre of mass, plus white noise.

    - ``position_noise`` (m): std per axis and sample; ``velocity_noise`` (m/s): likewise.

    A real receiver reports its navigation solution in an Earth-fixed frame (WGS 84 / ITRF); this
    model reports in the inertial frame I directly, so the GNC need not transform it. The antenna
    lever arm, clock errors, latency and the time correlation of real GNSS errors are not modelled.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "gps",
        *,
        position_noise: float = 0.0,
        velocity_noise: float = 0.0,
    ) -> None:
        self.name = str(name)
        self._rng = rng
        self._sigma = np.repeat(
            [_nonnegative(position_noise, "position_noise"), _nonnegative(velocity_noise, "velocity_noise")], 3
        )
        self._noisy = bool(np.any(self._sigma))

    def measure(self, truth: Truth) -> Measurement:
        """The measured [r_I, v_I] (m, m/s) at ``truth.t``."""
        value = np.concatenate([truth.r_I, truth.v_I]).astype(float)
        if self._noisy:
            value = value + self._sigma * self._rng.standard_normal(6)
        return Measurement(t=truth.t, value=value)


# --------------------------------------------------------------------------------------------------
# Relative sensors: range/bearing to another spacecraft, relative GPS
# --------------------------------------------------------------------------------------------------


class RelativeRangeBearing:
    """Range and bearing of a target spacecraft (a lidar or a camera with ranging). Output:
    [range (m), azimuth (rad), elevation (rad), range rate (m/s)] of the target point seen from the
    sensor, in the sensor frame S; the range rate is NaN unless ``range_rate`` is set.

    Geometry: the sensor sits at ``position_B`` (m, from the chaser's centre of mass, in B) with its
    frame S given by ``C_BS`` (boresight z_S); the target point is ``target_point_B`` (m, from the
    target's centre of mass, in the target's body frame). With u_S the line of sight from the sensor
    to that point in S, u_S = range [cos(el) sin(az), sin(el), cos(el) cos(az)], i.e.
    az = atan2(u_x, u_z), el = atan2(u_y, hypot(u_x, u_z)). The range rate is d(range)/dt, the
    line-of-sight component of the point's velocity relative to the sensor's (both moving with their
    bodies' rates).

    Errors (all zero by default): range noise of std sqrt(range_noise^2 + (range_noise_fraction
    range)^2) (m), ``angle_noise`` (rad, each angle), ``range_rate_noise`` (m/s), and constant
    biases ``range_bias`` (m), ``angle_bias`` ([az, el], rad), ``range_rate_bias`` (m/s); all white
    and Gaussian, independent between samples.

    No output (``valid=False``) when the target's truth is missing, when the true line of sight is
    outside the field of view (its angle from the boresight at least ``fov_half_angle``) or the true
    range outside [``min_range``, ``max_range``]. Left out: occultation by the Earth or the target's
    own shape, lighting, the sensor's latency within the sample, multipath and outliers.
    """

    WIDTH = 4

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "range_bearing",
        *,
        target: str,
        C_BS: ArrayLike | None = None,
        position_B: ArrayLike = 0.0,
        target_point_B: ArrayLike = 0.0,
        range_noise: float = 0.0,
        range_noise_fraction: float = 0.0,
        angle_noise: float = 0.0,
        range_bias: float = 0.0,
        angle_bias: ArrayLike = (0.0, 0.0),
        fov_half_angle: float = math.pi,
        min_range: float = 0.0,
        max_range: float | None = None,
        range_rate: bool = False,
        range_rate_noise: float = 0.0,
        range_rate_bias: float = 0.0,
    ) -> None:
        self.name = str(name)
        self.target = str(target)
        self._rng = rng
        self._C_BS = _rotation_matrix(C_BS, "C_BS")
        self._position_B = _vector3(position_B, "position_B")
        self._point_T = _vector3(target_point_B, "target_point_B")
        self._sigma_r = _nonnegative(range_noise, "range_noise")
        self._sigma_frac = _nonnegative(range_noise_fraction, "range_noise_fraction")
        self._sigma_angle = _nonnegative(angle_noise, "angle_noise")
        self._bias = np.array([float(range_bias), *np.broadcast_to(np.asarray(angle_bias, dtype=float), (2,)),
                               float(range_rate_bias)])
        if not np.all(np.isfinite(self._bias)):
            raise ValueError(f"biases must be finite, got {self._bias}")
        fov = float(fov_half_angle)
        if not 0.0 < fov <= math.pi:
            raise ValueError(f"fov_half_angle must be in (0, pi] rad, got {fov}")
        self._fov = fov
        self._min_range = _nonnegative(min_range, "min_range")
        self._max_range = _positive_or_none(max_range, "max_range")
        if self._max_range is not None and self._max_range <= self._min_range:
            raise ValueError(f"max_range ({self._max_range}) must exceed min_range ({self._min_range})")
        self.range_rate = bool(range_rate)
        self._sigma_rr = _nonnegative(range_rate_noise, "range_rate_noise")
        self._noisy = bool(self._sigma_r or self._sigma_frac or self._sigma_angle
                           or (self.range_rate and self._sigma_rr))

    @property
    def C_BS(self) -> FloatArray:
        return self._C_BS.copy()

    @property
    def position_B(self) -> FloatArray:
        return self._position_B.copy()

    def line_of_sight(self, truth: Truth) -> tuple[FloatArray, FloatArray] | None:
        """The true line of sight u_S (m) from the sensor to the target point and its rate du/dt
        expressed in S (m/s, the rate in I of the vector, in S components); None without the truth."""
        target = truth.targets.get(self.target)
        if target is None:
            return None
        point_I = target.r_I + target.C_IB @ self._point_T
        point_v_I = target.v_I + target.C_IB @ cross3(target.omega_B, self._point_T)
        sensor_I = truth.r_I + truth.C_IB @ self._position_B
        sensor_v_I = truth.v_I + truth.C_IB @ cross3(truth.omega_B, self._position_B)
        C_SI = self._C_BS.T @ truth.C_IB.T
        return C_SI @ (point_I - sensor_I), C_SI @ (point_v_I - sensor_v_I)

    def measure(self, truth: Truth) -> Measurement:
        """[range, azimuth, elevation, range rate] at ``truth.t``, or NaNs with ``valid=False``."""
        seen = self.line_of_sight(truth)
        if seen is None:
            return _invalid(truth.t, self.WIDTH)
        u_S, w_S = seen
        rng = float(np.linalg.norm(u_S))
        if rng <= 0.0 or rng < self._min_range or (self._max_range is not None and rng > self._max_range):
            return _invalid(truth.t, self.WIDTH)
        if _angle_between(u_S, np.array([0.0, 0.0, 1.0])) >= self._fov:
            return _invalid(truth.t, self.WIDTH)
        az = math.atan2(u_S[0], u_S[2])
        el = math.atan2(u_S[1], math.hypot(u_S[0], u_S[2]))
        rr = float(u_S @ w_S) / rng if self.range_rate else math.nan
        value = np.array([rng, az, el, rr]) + self._bias
        if self._noisy:
            n = self._rng.standard_normal(4 if self.range_rate else 3)
            sigma_range = math.hypot(self._sigma_r, self._sigma_frac * rng)
            value[:3] += np.array([sigma_range, self._sigma_angle, self._sigma_angle]) * n[:3]
            if self.range_rate:
                value[3] += self._sigma_rr * n[3]
        if not self.range_rate:
            value[3] = math.nan
        return Measurement(t=truth.t, value=value)


class RelativeGps:
    """Relative GNSS (a differential carrier-phase solution between the chaser's and the target's
    receivers). Output: [r_t - r_c (3, m), v_t - v_c (3, m/s)] in I, the target's centre of mass from
    the chaser's, plus a constant bias (``position_bias``, ``velocity_bias``: 3-vectors or scalars)
    and white Gaussian noise (``position_noise`` m, ``velocity_noise`` m/s, std per axis and sample)
    of the difference.

    ``valid=False`` when the target's truth is missing. Left out: antenna lever arms, the integer
    ambiguity (taken as fixed), time correlation of the carrier-phase error, multipath, outages.
    """

    WIDTH = 6

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "relative_gps",
        *,
        target: str,
        position_noise: float = 0.0,
        velocity_noise: float = 0.0,
        position_bias: ArrayLike = 0.0,
        velocity_bias: ArrayLike = 0.0,
    ) -> None:
        self.name = str(name)
        self.target = str(target)
        self._rng = rng
        self._sigma = np.repeat(
            [_nonnegative(position_noise, "position_noise"), _nonnegative(velocity_noise, "velocity_noise")], 3
        )
        self._noisy = bool(np.any(self._sigma))
        self._bias = np.concatenate(
            [_vector3(position_bias, "position_bias"), _vector3(velocity_bias, "velocity_bias")]
        )

    def measure(self, truth: Truth) -> Measurement:
        """The measured [r_t - r_c, v_t - v_c] (m, m/s, I) at ``truth.t``."""
        target = truth.targets.get(self.target)
        if target is None:
            return _invalid(truth.t, self.WIDTH)
        value = np.concatenate([target.r_I - truth.r_I, target.v_I - truth.v_I]) + self._bias
        if self._noisy:
            value = value + self._sigma * self._rng.standard_normal(6)
        return Measurement(t=truth.t, value=value)


class DockingStatus:
    """A docking mechanism's status indicators (its capture and latch switches): output [state,
    failed] of the docking link named ``link``, state 0 free, 1 captured (the capture latches
    closed, the link on), 2 latched (the structural latches closed), and failed 1 after a contact
    outside the capture envelope until the next capture. Exact (switches, no noise); ``valid=False``
    when the run has no such link. Left out: switch bounce and a separate contact sensor."""

    WIDTH = 2

    def __init__(self, name: str = "docking_status", *, link: str) -> None:
        self.name = str(name)
        self.link = str(link)

    def measure(self, truth: Truth) -> Measurement:
        """The indicators [state, failed] of the link at ``truth.t``."""
        indicators = truth.docking.get(self.link)
        if indicators is None:
            return _invalid(truth.t, self.WIDTH)
        return Measurement(t=truth.t, value=np.array(indicators, dtype=float))


# --------------------------------------------------------------------------------------------------
# Air data
# --------------------------------------------------------------------------------------------------


class AirData:
    """Air data: the flight parameters the GNC may read. Output (9): [geodetic altitude (m), Mach
    number, dynamic pressure (Pa), air-relative speed (m/s), flight-path angle (rad), angle of attack
    (rad), sideslip (rad), bank angle (rad), load factor], the order of :attr:`QUANTITIES`.

    The true values are ``truth.flight``, the one-sample flight parameters of
    :func:`ggncs_mb.environment.flight.flight_parameters` that the run computes once per instant with
    the settings of the flight output channels (conventions in that module: velocity relative to the
    co-rotating air, angles of Stevens & Lewis, load factor |f| / g0 of the non-gravitational specific
    force, as the accelerometer's truth has it: the held loads and the actuators' force as held up to
    this instant, before the actuators' update at it). The sensor never computes them itself.

    Errors (all zero by default, then the output is the truth exactly): per quantity a constant
    ``bias`` and white Gaussian ``noise`` (std), each a 9-vector (or a scalar for all), and for the
    Mach number and the dynamic pressure a proportional part ``mach_noise_fraction``,
    ``dynamic_pressure_noise_fraction`` (std as a fraction of the true value, added in quadrature).
    No output (``valid=False``) below ``min_dynamic_pressure`` (Pa) or without an atmosphere.

    What it models: a flush air-data system (FADS: pressure ports on the forebody, the Shuttle's
    SEADS, Mars Science Laboratory's MEADS) solving its pressures for alpha, beta, q and Mach, with an
    inertial navigation supplying altitude, flight-path and bank angles and the load factor, as one
    error budget per quantity. Its accuracy is stated as errors of that form: MEADS was designed to
    give alpha and beta within 0.5 deg and q within 2 % above 850 Pa (the requirement as Karlgaard et
    al. report it, "Mars Science Laboratory Entry Atmospheric Data System Trajectory and Atmosphere
    Reconstruction", J. Spacecraft and Rockets 51(4), 2014), hence the proportional q error and the
    dynamic-pressure floor below which the port pressures are too small to solve. Left out: the
    pressure model itself (port geometry, Newtonian or CFD calibration, transducer thermal drift),
    errors correlated between quantities or in time (a bank angle from a drifting INS), the lag of
    the pneumatic lines. The bank angle of a vertical relative velocity is NaN (and the output valid).
    """

    QUANTITIES = ("altitude", "mach", "dynamic_pressure", "airspeed", "flight_path_angle", "angle_of_attack",
                  "sideslip", "bank_angle", "load_factor")
    WIDTH = 9

    def __init__(
        self,
        rng: np.random.Generator,
        name: str = "air_data",
        *,
        noise: ArrayLike = 0.0,
        bias: ArrayLike = 0.0,
        mach_noise_fraction: float = 0.0,
        dynamic_pressure_noise_fraction: float = 0.0,
        min_dynamic_pressure: float = 0.0,
    ) -> None:
        self.name = str(name)
        self._rng = rng
        self._noise = np.broadcast_to(np.asarray(noise, dtype=float), (self.WIDTH,)).copy()
        self._bias = np.broadcast_to(np.asarray(bias, dtype=float), (self.WIDTH,)).copy()
        if not np.all(np.isfinite(self._noise)) or np.any(self._noise < 0.0):
            raise ValueError(f"noise must be finite and >= 0, got {self._noise}")
        if not np.all(np.isfinite(self._bias)):
            raise ValueError(f"bias must be finite, got {self._bias}")
        self._fraction = np.zeros(self.WIDTH)
        self._fraction[1] = _nonnegative(mach_noise_fraction, "mach_noise_fraction")
        self._fraction[2] = _nonnegative(dynamic_pressure_noise_fraction, "dynamic_pressure_noise_fraction")
        self._min_q = _nonnegative(min_dynamic_pressure, "min_dynamic_pressure")
        self._noisy = bool(np.any(self._noise) or np.any(self._fraction))
        self.uses_flight = True  # the run fills truth.flight at its sampling instants

    def true_value(self, truth: Truth) -> FloatArray | None:
        """The 9 true quantities of ``truth.flight`` (None without it)."""
        flight = truth.flight
        if flight is None:
            return None
        return np.array([float(np.asarray(getattr(flight, q)).ravel()[0]) for q in self.QUANTITIES])

    def measure(self, truth: Truth) -> Measurement:
        """The measured quantities at ``truth.t``, or NaNs with ``valid=False``."""
        value = self.true_value(truth)
        if value is None or not value[2] >= self._min_q:
            return _invalid(truth.t, self.WIDTH)
        true = value.copy()
        value = value + self._bias
        if self._noisy:
            sigma = np.hypot(self._noise, self._fraction * np.abs(true))
            value = value + sigma * self._rng.standard_normal(self.WIDTH)
        if math.isfinite(value[7]) and (self._noisy or self._bias[7]):
            value[7] = math.remainder(value[7], 2.0 * math.pi)  # the bank angle stays in [-pi, pi]
        return Measurement(t=truth.t, value=value)
