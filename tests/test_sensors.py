"""Tests of the sensor models.

References: the ideal sensor is the truth itself; Allan-deviation relations from IEEE Std 952-1997,
Annex C, estimated with the independent ``allantools`` package; noise magnitudes against chi-square
bounds of the sample variance; geometry by hand. Statistical checks use a fixed seed (so they are
repeatable) and bounds at a 99.9 % two-sided confidence level per check (P_FAIL = 1e-3), so that a
correct model with another seed would fail any one of them only once in a thousand.
"""

import math

import allantools
import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.spatial.transform import Rotation
from scipy.stats import chi2

from ggncs_mb.avionics import sensors
from ggncs_mb.avionics.ports import Truth
from ggncs_mb.frames.quaternion import quat_from_axis_angle, quat_to_matrix

P_FAIL = 1e-3
AU = 1.495978707e11
R_EARTH = 6378137.0


def chi2_ratio_bounds(dof: float) -> tuple[float, float]:
    """Bounds on (sample variance / true variance) for a chi-square estimate with ``dof`` degrees of
    freedom, two-sided at confidence 1 - P_FAIL."""
    return chi2.ppf(P_FAIL / 2, dof) / dof, chi2.ppf(1 - P_FAIL / 2, dof) / dof


def assert_variance(samples: np.ndarray, sigma: float, what: str) -> None:
    """Zero-mean samples whose mean square must match sigma^2: sum(x^2)/sigma^2 ~ chi2(n)."""
    n = samples.size
    ratio = float(np.mean(samples**2)) / sigma**2
    low, high = chi2_ratio_bounds(n)
    assert low < ratio < high, f"{what}: variance ratio {ratio:.4f} outside chi2({n}) bounds [{low:.4f}, {high:.4f}]"


def make_truth(t: float = 0.0, **overrides) -> Truth:
    """A generic, non-degenerate truth: all vectors with distinct non-zero components."""
    q_IB = quat_from_axis_angle([0.3, -0.5, 0.8], 0.7)
    values = {
        "t": t,
        "r_I": np.array([4.1e6, -3.2e6, 4.4e6]),
        "v_I": np.array([-2.1e3, 5.3e3, 4.6e3]),
        "q_IB": q_IB,
        "C_IB": quat_to_matrix(q_IB),
        "omega_B": np.array([0.011, -0.023, 0.0047]),
        "specific_force_B": np.array([1.3e-3, -2.2e-4, 9.1e-4]),
        "sun_I": AU * np.array([0.2, 0.3, 0.93]),
        "illumination": 1.0,
        "magnetic_field_I": np.array([1.7e-5, -2.6e-5, 3.1e-5]),
    }
    values.update(overrides)
    return Truth(**values)


def q_with_C(C_IB: np.ndarray) -> dict:
    """Truth attitude fields for a given C_IB (through scipy, independent of the module)."""
    xyzw = Rotation.from_matrix(C_IB).as_quat()
    return {"q_IB": np.roll(xyzw, 1), "C_IB": C_IB}


def rng_state(rng: np.random.Generator) -> dict:
    return rng.bit_generator.state


# --------------------------------------------------------------------------------------------------
# Ideal sensors and reproducibility
# --------------------------------------------------------------------------------------------------

IDEAL_CASES = [
    (sensors.Gyro, lambda tr: tr.omega_B),
    (sensors.Accelerometer, lambda tr: tr.specific_force_B),
    (sensors.Magnetometer, lambda tr: tr.C_IB.T @ tr.magnetic_field_I),
    (sensors.StarTracker, lambda tr: tr.q_IB),
    (sensors.GpsReceiver, lambda tr: np.concatenate([tr.r_I, tr.v_I])),
    # The true Sun angles: atan2 of the true direction's components in S (= B for the default mounting),
    # with the C library's atan2 (numpy's vectorised arctan2 may differ by an ulp).
    (
        sensors.SunSensor,
        lambda tr: np.array(
            [
                math.atan2((tr.C_IB.T @ tr.sun_I)[0], (tr.C_IB.T @ tr.sun_I)[2]),
                math.atan2((tr.C_IB.T @ tr.sun_I)[1], (tr.C_IB.T @ tr.sun_I)[2]),
            ]
        ),
    ),
]


@pytest.mark.parametrize(("cls", "truth_value"), IDEAL_CASES, ids=lambda c: getattr(c, "__name__", ""))
def test_default_sensor_is_ideal_and_draws_nothing(cls, truth_value):
    # Reference: the truth itself, compared byte for byte; the generator's state must not move.
    rng = np.random.default_rng(123)
    state = rng_state(rng)
    sensor = cls(rng)
    angles = np.linspace(0.0, 2.0, 5)
    for k, angle in enumerate(angles):
        q = quat_from_axis_angle([0.3, -0.5, 0.8], angle)
        truth = make_truth(t=0.1 * k, q_IB=q, C_IB=quat_to_matrix(q))
        m = sensor.measure(truth)
        assert m.valid
        assert m.t == truth.t
        expected = np.asarray(truth_value(truth), dtype=float)
        assert m.value.tobytes() == expected.tobytes()
    assert rng_state(rng) == state


NOISY = {
    "gyro": lambda rng: sensors.Gyro(
        rng, angle_random_walk=1e-4, bias_instability=1e-5, rate_random_walk=1e-6, bias=1e-4, scale_factor=1e-3
    ),
    "accelerometer": lambda rng: sensors.Accelerometer(
        rng, velocity_random_walk=1e-4, bias_instability=1e-5, acceleration_random_walk=1e-6
    ),
    "magnetometer": lambda rng: sensors.Magnetometer(rng, noise=1e-7),
    "star_tracker": lambda rng: sensors.StarTracker(rng, noise_cross_boresight=1e-5, noise_about_boresight=1e-4),
    "sun_sensor": lambda rng: sensors.SunSensor(rng, noise=1e-3),
    "gps": lambda rng: sensors.GpsReceiver(rng, position_noise=5.0, velocity_noise=0.05),
}


@pytest.mark.parametrize("kind", NOISY)
def test_same_seed_same_output_other_seed_differs(kind):
    def run(seed: int) -> np.ndarray:
        sensor = NOISY[kind](np.random.default_rng(seed))
        return np.array([sensor.measure(make_truth(t=0.1 * k)).value for k in range(20)])

    assert np.array_equal(run(7), run(7))
    # Different streams: with continuous noise, equal draws have probability zero.
    assert not np.any(run(7)[1:] == run(8)[1:])


@pytest.mark.parametrize(
    ("factory", "message"),
    [
        (lambda rng: sensors.Gyro(rng, angle_random_walk=-1.0), "angle_random_walk"),
        (lambda rng: sensors.Gyro(rng, bias_correlation_time_s=0.0), "bias_correlation_time_s"),
        (lambda rng: sensors.Gyro(rng, saturation=0.0), "saturation"),
        (lambda rng: sensors.Gyro(rng, misalignment=np.eye(3)), "diagonal"),
        (lambda rng: sensors.Accelerometer(rng, velocity_random_walk=-1e-3), "velocity_random_walk"),
        (lambda rng: sensors.Magnetometer(rng, noise=-1e-9), "noise"),
        (lambda rng: sensors.Magnetometer(rng, quantisation=-1e-9), "quantisation"),
        (lambda rng: sensors.StarTracker(rng, noise_about_boresight=-1e-5), "noise_about_boresight"),
        (lambda rng: sensors.StarTracker(rng, C_BS=2.0 * np.eye(3)), "C_BS"),
        (lambda rng: sensors.StarTracker(rng, sun_exclusion_angle=4.0), "sun_exclusion_angle"),
        (lambda rng: sensors.SunSensor(rng, fov_half_angle=2.0), "fov_half_angle"),
        (lambda rng: sensors.GpsReceiver(rng, velocity_noise=float("nan")), "velocity_noise"),
    ],
)
def test_invalid_parameters_are_refused(factory, message):
    with pytest.raises(ValueError, match=message):
        factory(np.random.default_rng(0))


def test_inertial_sensor_timing():
    # The first call has no interval, hence no white noise; a repeated time returns the same sample;
    # time going backwards is an error.
    gyro = sensors.Gyro(np.random.default_rng(1), angle_random_walk=1e-3)
    first = gyro.measure(make_truth(t=5.0))
    assert np.array_equal(first.value, make_truth().omega_B)
    second = gyro.measure(make_truth(t=5.1))
    assert not np.array_equal(second.value, make_truth().omega_B)
    assert gyro.measure(make_truth(t=5.1)) is second
    with pytest.raises(ValueError, match="backwards"):
        gyro.measure(make_truth(t=5.0))


# --------------------------------------------------------------------------------------------------
# Gyro: Allan deviation (IEEE Std 952-1997 Annex C, estimated with allantools)
# --------------------------------------------------------------------------------------------------


def gyro_series(gyro: sensors.Gyro, rate_hz: float, n: int) -> np.ndarray:
    """(n, 3) outputs at a constant true rate of zero, at ``rate_hz``."""
    zero = np.zeros(3)
    q = np.array([1.0, 0.0, 0.0, 0.0])
    C = np.eye(3)
    dt = 1.0 / rate_hz
    return np.array([gyro.measure(Truth(k * dt, zero, zero, q, C, zero)).value for k in range(n)])


def pooled_avar_check(
    data: np.ndarray, rate_hz: float, taus: np.ndarray, expected_adev: np.ndarray, alphas: tuple[int, ...]
) -> None:
    """The overlapping Allan variance, averaged over the three (independent) axes, against the expected
    value, within chi-square bounds of 3 x edf degrees of freedom. edf: Greenhall's algorithm
    (allantools.edf_greenhall) for overlapping ADEV and each noise type alpha in ``alphas`` (the
    smallest is used: the widest bound)."""
    n = data.shape[0]
    avar = []
    for axis in range(3):
        taus_out, adev, _, _ = allantools.oadev(data[:, axis], rate=rate_hz, data_type="freq", taus=taus)
        assert np.allclose(taus_out, taus)
        avar.append(adev**2)
    avar = np.mean(avar, axis=0)
    for tau, value, expected in zip(taus, avar, expected_adev, strict=True):
        m = round(tau * rate_hz)
        edf = min(allantools.edf_greenhall(alpha=a, d=2, m=m, N=n, overlapping=True) for a in alphas)
        low, high = chi2_ratio_bounds(3 * edf)
        ratio = value / expected**2
        assert low < ratio < high, f"tau={tau}: AVAR ratio {ratio:.4f} outside [{low:.4f}, {high:.4f}] (edf {edf:.0f})"


def test_gyro_angle_random_walk_allan_deviation():
    # IEEE 952 C: white rate noise of ARW coefficient N has sigma(tau) = N / sqrt(tau). 100 Hz, 1 h.
    # Noise type: white FM (alpha = 0); at tau = 10 s the pooled edf is ~1600, a bound of about +-12 % in
    # AVAR (+-6 % in ADEV); at tau = 1 s ~16 000, +-4 %.
    n_arw = 2e-4
    rate = 100.0
    gyro = sensors.Gyro(np.random.default_rng(2024), angle_random_walk=n_arw)
    data = gyro_series(gyro, rate, 360_001)[1:]  # the first sample has no white noise by design
    taus = np.array([1.0, 2.0, 5.0, 10.0])
    pooled_avar_check(data, rate, taus, n_arw / np.sqrt(taus), alphas=(0,))


def test_gauss_markov_peak_factor_from_closed_form():
    # Independent check of the module's constants: maximise the IEEE 952 Annex C Allan variance of
    # exponentially correlated noise, sigma^2 (T/tau) [2 - (T/tau)(3 - 4 e^{-tau/T} + e^{-2 tau/T})],
    # written here in that form rather than the module's. Tolerance: optimiser tolerance.
    def avar(x: float) -> float:
        return (1.0 / x) * (2.0 - (1.0 / x) * (3.0 - 4.0 * math.exp(-x) + math.exp(-2.0 * x)))

    best = minimize_scalar(lambda x: -avar(x), bounds=(0.1, 10.0), method="bounded", options={"xatol": 1e-10})
    assert best.x == pytest.approx(sensors.GM_ADEV_PEAK_TAU_RATIO, rel=1e-7)
    assert math.sqrt(avar(best.x)) == pytest.approx(sensors.GM_ADEV_PEAK_FACTOR, rel=1e-12)
    assert pytest.approx(0.664, abs=5e-4) == sensors.FLICKER_ADEV_FACTOR


def test_gyro_bias_instability_allan_peak():
    # Requirement: the Allan deviation of the bias-instability process peaks at 0.664 B. 10 Hz with
    # T_c = 10 s (peak near 19 s) for 20 000 s: ~1000 peak-tau lengths. The GM process is between
    # white FM (above the peak) and random-walk FM (below it): the edf is taken as the smaller of
    # the two, the wider bound (pooled edf ~2900: about +-4 % in ADEV at the peak).
    b = 1e-5
    t_c = 10.0
    rate = 10.0
    gyro = sensors.Gyro(np.random.default_rng(77), bias_instability=b, bias_correlation_time_s=t_c)
    data = gyro_series(gyro, rate, 200_000)
    tau_peak = round(1.8926 * t_c * rate) / rate
    pooled_avar_check(data, rate, np.array([tau_peak]), np.array([0.664 * b]), alphas=(0, -2))
    # The peak is where the estimate is largest on a grid from 0.1 T_c to 20 T_c: the closed form is
    # 6 % below the peak at tau = T_c and 9 % below at 4 T_c, wider than the estimate's scatter.
    grid = np.unique(np.round(np.geomspace(0.1 * t_c, 20.0 * t_c, 25) * rate)) / rate
    adev = np.mean([allantools.oadev(data[:, a], rate=rate, data_type="freq", taus=grid)[1] ** 2 for a in range(3)], 0)
    tau_max = grid[np.argmax(adev)]
    assert t_c <= tau_max <= 4.0 * t_c


def test_gyro_rate_random_walk_allan_deviation():
    # IEEE 952 C: rate random walk K has sigma(tau) = K sqrt(tau / 3) (the sampled walk adds
    # K^2 dt^2 / (6 tau), below 1e-4 relative here). 1 Hz for 100 000 s; random-walk FM (alpha = -2),
    # edf from Greenhall's algorithm; pooled AVAR bounds about +-12 % at 200 s, -35/+45 % at 2000 s.
    k_rrw = 3e-6
    rate = 1.0
    gyro = sensors.Gyro(np.random.default_rng(5), rate_random_walk=k_rrw)
    data = gyro_series(gyro, rate, 100_000)
    taus = np.array([200.0, 500.0, 1000.0, 2000.0])
    pooled_avar_check(data, rate, taus, k_rrw * np.sqrt(taus / 3.0), alphas=(-2,))


def test_gyro_scale_misalignment_bias_analytic():
    # measured = (I + diag(sf) + M) omega + bias, written out per component by hand.
    omega = np.array([0.1, -0.2, 0.05])
    sf = np.array([1e-3, -2e-3, 5e-4])
    m = np.zeros((3, 3))
    m[0, 1], m[2, 0] = 2e-3, -1e-3
    bias = np.array([1e-5, 2e-5, -3e-5])
    gyro = sensors.Gyro(np.random.default_rng(0), bias=bias, scale_factor=sf, misalignment=m)
    value = gyro.measure(make_truth(omega_B=omega)).value
    expected = np.array(
        [
            (1 + 1e-3) * 0.1 + 2e-3 * (-0.2) + 1e-5,
            (1 - 2e-3) * (-0.2) + 2e-5,
            (1 + 5e-4) * 0.05 - 1e-3 * 0.1 - 3e-5,
        ]
    )
    np.testing.assert_allclose(value, expected, rtol=1e-14, atol=1e-17)


# --------------------------------------------------------------------------------------------------
# Star tracker
# --------------------------------------------------------------------------------------------------

# Mounting: sensor z (boresight) along body -y, sensor x along body x (a rotation of +90 deg about x).
C_BS_TRACKER = Rotation.from_rotvec([math.pi / 2, 0.0, 0.0]).as_matrix()


def test_star_tracker_noise_in_sensor_frame():
    # The error rotation in S, extracted with scipy: dC = C_BS^T C_IB^T C_IB_meas C_BS, its rotation
    # vector per axis against the configured std (cross: x, y; about boresight: z), chi2(n) bounds.
    cross, about = 2e-5, 3e-4
    tracker = sensors.StarTracker(
        np.random.default_rng(11), C_BS=C_BS_TRACKER, noise_cross_boresight=cross, noise_about_boresight=about
    )
    truth = make_truth()
    deltas = []
    for k in range(3000):
        m = tracker.measure(make_truth(t=k * 0.1))
        assert m.valid
        C_meas = Rotation.from_quat(np.roll(m.value, -1)).as_matrix()
        dC = C_BS_TRACKER.T @ truth.C_IB.T @ C_meas @ C_BS_TRACKER
        deltas.append(Rotation.from_matrix(dC).as_rotvec())
    deltas = np.array(deltas)
    assert_variance(deltas[:, 0], cross, "about S x")
    assert_variance(deltas[:, 1], cross, "about S y")
    assert_variance(deltas[:, 2], about, "about S z")


def test_star_tracker_sun_exclusion():
    # Identity attitude and mounting: boresight = I z. Sun in the y-z plane at angle phi from z;
    # exclusion 45 deg. Planet far from the boresight (spacecraft above the pole: centre at -z).
    tracker = sensors.StarTracker(np.random.default_rng(0), sun_exclusion_angle=math.radians(45.0))
    attitude = q_with_C(np.eye(3))
    r_I = np.array([0.0, 0.0, 7.0e6])
    for phi_deg, valid in [(40.0, False), (50.0, True), (0.0, False), (180.0, True)]:
        phi = math.radians(phi_deg)
        sun_I = AU * np.array([0.0, math.sin(phi), math.cos(phi)])
        m = tracker.measure(make_truth(r_I=r_I, sun_I=sun_I, **attitude))
        assert m.valid is valid, phi_deg
        assert np.all(np.isnan(m.value)) is not valid
    # Without an ephemeris the Sun check is skipped.
    assert tracker.measure(make_truth(r_I=r_I, sun_I=None, **attitude)).valid


def test_star_tracker_earth_limb_exclusion():
    # r_I = 7000 km along x: the planet centre is at -x, its angular radius asin(R/r) = 65.66 deg.
    # Boresight (B z) tilted towards -x by theta (rotation of -theta about y): angle to the centre
    # 90 - theta, limb angle 90 - theta - 65.66 deg. Exclusion 15 deg: blind for theta > 9.34 deg.
    r = 7.0e6
    limb_radius_deg = math.degrees(math.asin(R_EARTH / r))
    tracker = sensors.StarTracker(np.random.default_rng(0), earth_exclusion_angle=math.radians(15.0))
    for theta_deg in [0.0, 9.0, 9.7, 20.0, 24.3, 60.0]:
        C_IB = Rotation.from_rotvec([0.0, -math.radians(theta_deg), 0.0]).as_matrix()
        assert C_IB[0, 2] == pytest.approx(-math.sin(math.radians(theta_deg)))  # boresight tilts to -x
        limb_deg = 90.0 - theta_deg - limb_radius_deg
        m = tracker.measure(make_truth(r_I=np.array([r, 0.0, 0.0]), sun_I=None, **q_with_C(C_IB)))
        assert m.valid is (limb_deg >= 15.0), theta_deg


# --------------------------------------------------------------------------------------------------
# Sun sensor
# --------------------------------------------------------------------------------------------------

# B -> I: +90 deg about z (B x -> I y, B y -> -I x). Mounting: S x = B y, S y = B z, S z = B x.
C_IB_SUN = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
C_BS_SUN = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def sun_I_for_angles(alpha: float, beta: float) -> np.ndarray:
    # By hand: S x in I = C_IB (B y) = -I x; S y = C_IB (B z) = I z; S z = C_IB (B x) = I y. A Sun
    # direction (tan a, tan b, 1) in S is (-tan a, 1, tan b) in I, and atan2 gives back (a, b).
    return AU * np.array([-math.tan(alpha), 1.0, math.tan(beta)])


def test_sun_sensor_known_geometry_and_fov():
    sensor = sensors.SunSensor(np.random.default_rng(0), C_BS=C_BS_SUN, fov_half_angle=math.radians(45.0))
    m = sensor.measure(make_truth(sun_I=sun_I_for_angles(0.2, -0.1), **q_with_C(C_IB_SUN)))
    assert m.valid
    np.testing.assert_allclose(m.value, [0.2, -0.1], rtol=0, atol=1e-15)  # a few ulp of the angles
    # Off-boresight angle atan(sqrt(tan^2 a + tan^2 b)): 0.7 rad = 40.1 deg inside, 0.8 rad = 45.8 deg outside.
    assert sensor.measure(make_truth(sun_I=sun_I_for_angles(0.7, 0.0), **q_with_C(C_IB_SUN))).valid
    outside = sensor.measure(make_truth(sun_I=sun_I_for_angles(0.8, 0.0), **q_with_C(C_IB_SUN)))
    assert not outside.valid
    assert np.all(np.isnan(outside.value))
    # Sun behind the sensor (S z negative): I y negative.
    assert not sensor.measure(make_truth(sun_I=-sun_I_for_angles(0.0, 0.0), **q_with_C(C_IB_SUN))).valid


def test_sun_sensor_eclipse_and_no_ephemeris():
    sensor = sensors.SunSensor(np.random.default_rng(0), C_BS=C_BS_SUN)
    geometry = {"sun_I": sun_I_for_angles(0.1, 0.1), **q_with_C(C_IB_SUN)}
    assert sensor.measure(make_truth(illumination=0.6, **geometry)).valid
    assert not sensor.measure(make_truth(illumination=0.4, **geometry)).valid
    assert not sensor.measure(make_truth(illumination=0.0, **geometry)).valid
    assert not sensor.measure(make_truth(sun_I=None, q_IB=geometry["q_IB"], C_IB=C_IB_SUN)).valid


def test_sun_sensor_noise_std():
    sigma = 2e-3
    sensor = sensors.SunSensor(np.random.default_rng(3), C_BS=C_BS_SUN, noise=sigma)
    truth = make_truth(sun_I=sun_I_for_angles(0.2, -0.1), **q_with_C(C_IB_SUN))
    errors = np.array([sensor.measure(truth).value for _ in range(3000)]) - np.array([0.2, -0.1])
    assert_variance(errors[:, 0], sigma, "alpha")
    assert_variance(errors[:, 1], sigma, "beta")


# --------------------------------------------------------------------------------------------------
# Magnetometer and accelerometer
# --------------------------------------------------------------------------------------------------


def test_magnetometer_bias_scale_misalignment_analytic():
    # Identity attitude: field_B = field_I. Per component by hand: (1 + sf_i) B_i + sum_j M_ij B_j + b_i.
    field = np.array([2e-5, -1e-5, 3e-5])
    m = np.zeros((3, 3))
    m[1, 2] = 4e-3
    mag = sensors.Magnetometer(
        np.random.default_rng(0), bias=[1e-7, 2e-7, -3e-7], scale_factor=[1e-2, 0.0, -2e-2], misalignment=m
    )
    value = mag.measure(make_truth(magnetic_field_I=field, **q_with_C(np.eye(3)))).value
    expected = [1.01 * 2e-5 + 1e-7, -1e-5 + 4e-3 * 3e-5 + 2e-7, 0.98 * 3e-5 - 3e-7]
    np.testing.assert_allclose(value, expected, rtol=1e-14)


def test_magnetometer_rotates_into_body_frame():
    # B -> I is +90 deg about z (C_IB_SUN): field I x seen along B -y; I y along B x.
    mag = sensors.Magnetometer(np.random.default_rng(0))
    value = mag.measure(make_truth(magnetic_field_I=np.array([3e-5, 1e-5, -2e-5]), **q_with_C(C_IB_SUN))).value
    np.testing.assert_allclose(value, [1e-5, -3e-5, -2e-5], rtol=0, atol=1e-20)


def test_magnetometer_without_field_model_is_invalid():
    m = sensors.Magnetometer(np.random.default_rng(0), noise=1e-7).measure(make_truth(magnetic_field_I=None))
    assert not m.valid
    assert m.value.shape == (3,)
    assert np.all(np.isnan(m.value))


def test_magnetometer_noise_std():
    sigma = 5e-8
    mag = sensors.Magnetometer(np.random.default_rng(9), noise=sigma)
    truth = make_truth()
    errors = np.array([mag.measure(truth).value for _ in range(3000)]) - truth.C_IB.T @ truth.magnetic_field_I
    for axis in range(3):
        assert_variance(errors[:, axis], sigma, f"axis {axis}")


def test_magnetometer_quantisation_and_saturation():
    lsb, limit = 1e-8, 4.5e-5
    mag = sensors.Magnetometer(np.random.default_rng(4), noise=3e-8, quantisation=lsb, saturation=limit)
    for k in range(50):
        field = np.array([1e-5 + 1.3e-9 * k, -2.77e-5, 3.3e-6 * k])
        value = mag.measure(make_truth(magnetic_field_I=field, **q_with_C(np.eye(3)))).value
        counts = value / lsb
        np.testing.assert_allclose(counts, np.round(counts), rtol=0, atol=1e-6)  # whole LSBs (fp of the product)
        assert np.all(np.abs(value) <= limit)
    # A field beyond the range reads the largest whole LSB count within it, with the sign kept.
    value = mag.measure(make_truth(magnetic_field_I=np.array([1e-3, -1e-3, 0.0]), **q_with_C(np.eye(3)))).value
    np.testing.assert_allclose(value[:2], [4500 * lsb, -4500 * lsb], rtol=1e-12)


def test_accelerometer_bias_scale_quantisation_saturation():
    f_B = np.array([0.02, -0.5, 3.0])
    acc = sensors.Accelerometer(
        np.random.default_rng(0), bias=[1e-3, -2e-3, 0.0], scale_factor=[1e-2, 0.0, 0.0], saturation=2.0
    )
    value = acc.measure(make_truth(specific_force_B=f_B)).value
    np.testing.assert_allclose(value, [1.01 * 0.02 + 1e-3, -0.5 - 2e-3, 2.0], rtol=1e-14)
    lsb = 1e-4
    acc_q = sensors.Accelerometer(np.random.default_rng(0), quantisation=lsb)
    value = acc_q.measure(make_truth(specific_force_B=np.array([1.23456e-2, -3.3333e-3, 0.0]))).value
    np.testing.assert_allclose(value, [123 * lsb, -33 * lsb, 0.0], rtol=1e-12, atol=1e-18)


def test_accelerometer_velocity_random_walk_std():
    # Per-sample std VRW / sqrt(dt) at a constant dt of 0.05 s; the first sample has no white noise.
    vrw, dt = 2e-4, 0.05
    acc = sensors.Accelerometer(np.random.default_rng(21), velocity_random_walk=vrw)
    f_B = make_truth().specific_force_B
    values = np.array([acc.measure(make_truth(t=k * dt)).value for k in range(3001)])[1:]
    errors = values - f_B
    for axis in range(3):
        assert_variance(errors[:, axis], vrw / math.sqrt(dt), f"axis {axis}")


# --------------------------------------------------------------------------------------------------
# GPS
# --------------------------------------------------------------------------------------------------


def test_gps_noise_std():
    sigma_r, sigma_v = 7.5, 0.04
    gps = sensors.GpsReceiver(np.random.default_rng(31), position_noise=sigma_r, velocity_noise=sigma_v)
    truth = make_truth()
    errors = np.array([gps.measure(truth).value for _ in range(3000)]) - np.concatenate([truth.r_I, truth.v_I])
    for axis in range(3):
        assert_variance(errors[:, axis], sigma_r, f"position axis {axis}")
        assert_variance(errors[:, 3 + axis], sigma_v, f"velocity axis {axis}")
