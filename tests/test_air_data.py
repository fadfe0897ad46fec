"""The air_data sensor (``avionics/sensors.py`` AirData, ``type = "air_data"``) and the mission
manager's quantities taken from it (``mach``, ``altitude_m``, ``dynamic_pressure_pa``), with the
parachute deploy command on a mission mode (``trigger = { mode = ... }``).

References: a hand-computed geometry (a body yawed 90 deg, its air-relative velocity given so that
alpha, beta, gamma and the bank angle follow from the definitions of Stevens & Lewis, written out in
the test) on a spherical planet with an isothermal exponential atmosphere, whose speed of sound
sqrt(gamma g H) and density rho0 exp(-h / H) are closed forms; the normal distribution's sample
mean and standard deviation for the noise; the Mach crossing found from the recorded trajectory for
the mode switch and the deploy.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import tomli_w

from ggncs_mb.avionics.ports import Truth
from ggncs_mb.avionics.sensors import AirData
from ggncs_mb.cli import main
from ggncs_mb.environment.atmosphere import ExponentialAtmosphere
from ggncs_mb.environment.flight import flight_parameters
from ggncs_mb.runner import run_events
from ggncs_mb.scenario import load_scenario
from ggncs_mb.scenario.loader import ScenarioError
from tests.helpers import make_scenario, run_in_memory, scenario_dict

GM, R = 3.986004418e14, 6371.0e3
SPHERE = {"name": "custom", "custom": {"gm_m3_s2": GM, "equatorial_radius_km": R / 1e3, "flattening": 0.0,
                                      "rotation_period_h": 1e12}}
RHO0, H = 1.225, 7200.0
ATMOSPHERE = {"model": "exponential", "rho0_kg_m3": RHO0, "scale_height_km": H / 1e3, "corotating": False,
              "update_interval_s": 0.05}
FLIGHT_CHANNELS = ("altitude", "mach", "dynamic_pressure", "airspeed", "flight_path_angle", "angle_of_attack",
                   "sideslip", "bank_angle", "load_factor")


def test_air_data_of_a_hand_computed_state_and_attitude():
    """A 400 kg cannonball (CD 2, 1.5 m^2) 40 km above a sphere (R = 6371 km, no flattening: the
    geodetic altitude is |r| - R, up is r / |r|) on the I x axis, yawed 90 deg about z_I (x_B = y_I,
    y_B = -x_I, z_B = z_I), flying at V = 3000 m/s along V (-sin 10, cos 30 cos 10, sin 30 cos 10) in
    I: in B that is V (cos 30 cos 10, sin 10, sin 30 cos 10), so alpha = 30 deg and beta = 10 deg;
    the vertical component is V (-sin 10): gamma = -10 deg; z_W = -sin(alpha) x_B + cos(alpha) z_B is
    horizontal and y_W = z_W x x_W has the component cos 10 > 0 downward: bank +90 deg (right wing
    down). Mach V / sqrt(1.4 g H) with g = GM / R^2 (the isothermal atmosphere at T = g H / R_gas),
    q = rho0 exp(-h / H) V^2 / 2, load factor q CD A / (m g0) (the cannonball's drag, the only
    non-gravitational force). The first sample (t = 0) is the initial state exactly; the tolerance
    is round-off through exudyn's frame and the geodetic conversion (1e-9 relative, 1e-9 rad)."""
    h, V, m, cd, area = 40e3, 3000.0, 400.0, 2.0, 1.5
    s10, c10, s30, c30 = math.sin(math.radians(10)), math.cos(math.radians(10)), 0.5, math.sqrt(3) / 2
    v_I = V * np.array([-s10, c30 * c10, s30 * c10])
    c45 = math.sqrt(0.5)
    scenario = make_scenario(
        central_body=SPHERE, environment={"gravity": {"model": "point_mass"}, "atmosphere": ATMOSPHERE},
        vehicles={"bus": {"body": {"mass_kg": m, "inertia_kg_m2": [50.0, 50.0, 50.0],
                                   "surface": {"model": "cannonball", "area_m2": area, "drag_coefficient": cd}},
                          "sensors": [{"type": "air_data", "name": "fads", "rate_hz": 10.0}]}},
        spacecraft=[{"name": "probe", "vehicle": "bus",
                     "orbit": {"type": "cartesian", "position_km": [(R + h) / 1e3, 0.0, 0.0],
                               "velocity_km_s": list(v_I / 1e3)},
                     "attitude": {"q_IB": [c45, 0.0, 0.0, c45]}}],
        simulation={"duration_s": 0.2, "output_step_s": 0.1})
    _, rec = run_in_memory(scenario)
    got = rec["probe/sensor_fads"][0]
    q = 0.5 * RHO0 * math.exp(-h / H) * V**2
    expected = [h, V / math.sqrt(1.4 * GM / R**2 * H), q, V, math.radians(-10.0), math.radians(30.0),
                math.radians(10.0), math.radians(90.0), q * cd * area / (m * 9.80665)]
    np.testing.assert_allclose(got[[0, 1, 2, 3, 8]], np.array(expected)[[0, 1, 2, 3, 8]], rtol=1e-9)
    np.testing.assert_allclose(got[4:8], expected[4:8], rtol=0.0, atol=1e-9)


def _truth(t: float = 0.0, altitude: float = 20e3, airspeed: float = 800.0) -> Truth:
    """A truth whose flight parameters come from flight_parameters of a state on a sphere at rest."""
    r_I = np.array([R + altitude, 0.0, 0.0])
    v_I = airspeed * np.array([-0.3, 0.9, 0.0]) / math.hypot(0.3, 0.9)
    flight = flight_parameters(r_I, v_I, np.eye(3), np.eye(3), rotation_rate=0.0, equatorial_radius=R,
                               flattening=0.0, atmosphere=ExponentialAtmosphere(RHO0, 0.0, H), corotating=False,
                               specific_force_B=[0.0, 0.0, -20.0])
    return Truth(t, r_I, v_I, np.array([1.0, 0.0, 0.0, 0.0]), np.eye(3), np.zeros(3), flight=flight)


def test_noise_and_bias_statistics():
    """4000 samples of a sensor with a bias and white noise on every quantity, and proportional noise on
    Mach and q: the sample mean is the truth plus the bias within 4.5 standard errors sigma / sqrt(N),
    and the sample standard deviation the model's sigma (absolute and proportional parts in
    quadrature) within 6 % (its own standard error is sigma / sqrt(2 N) = 1.1 %: over 5 of them).
    An ideal sensor returns the truth exactly and draws nothing from its stream."""
    truth = _truth()
    noise = np.array([20.0, 0.01, 50.0, 2.0, 1e-3, 5e-3, 4e-3, 1e-2, 0.05])
    bias = np.array([-30.0, 0.02, 100.0, -1.0, 2e-3, -8e-3, 1e-3, 0.0, 0.1])
    sensor = AirData(np.random.default_rng(7), "fads", noise=noise, bias=bias, mach_noise_fraction=0.01,
                     dynamic_pressure_noise_fraction=0.02)
    true = np.array([float(np.ravel(getattr(truth.flight, q))[0]) for q in AirData.QUANTITIES])
    samples = np.array([sensor.measure(dataclasses.replace(truth, t=0.1 * k)).value for k in range(4000)])
    sigma = noise.copy()
    sigma[1] = math.hypot(noise[1], 0.01 * true[1])
    sigma[2] = math.hypot(noise[2], 0.02 * true[2])
    assert np.all(np.abs(samples.mean(axis=0) - (true + bias)) < 4.5 * sigma / math.sqrt(4000))
    np.testing.assert_allclose(samples.std(axis=0, ddof=1), sigma, rtol=0.06)
    rng = np.random.default_rng(7)
    ideal = AirData(rng, "ideal")
    state = rng.bit_generator.state
    assert np.array_equal(ideal.measure(truth).value, true) and rng.bit_generator.state == state


def test_no_output_below_the_dynamic_pressure_floor_or_without_flight_parameters():
    """Below ``min_dynamic_pressure`` (a FADS's ports too weakly loaded) and without flight parameters
    (no atmosphere) the sensor gives NaNs with valid = False; above the floor it measures."""
    truth = _truth(airspeed=100.0)
    q = float(np.ravel(truth.flight.dynamic_pressure)[0])
    assert not AirData(np.random.default_rng(1), min_dynamic_pressure=1.01 * q).measure(truth).valid
    assert AirData(np.random.default_rng(1), min_dynamic_pressure=0.99 * q).measure(truth).valid
    empty = Truth(0.0, truth.r_I, truth.v_I, truth.q_IB, truth.C_IB, truth.omega_B)
    result = AirData(np.random.default_rng(1)).measure(empty)
    assert not result.valid and np.all(np.isnan(result.value))


POLAR_KM = 6378.137 * (1.0 - 1.0 / 298.257223563)


def entry_with_deploy(**gnc_changes) -> dict:
    """A 500 kg cannonball (1 m^2, CD 2.2) 30 km above the Earth's north pole diving at 1.5 km/s (and
    0.2 km/s sideways) through an isothermal exponential atmosphere (1.225 kg/m^3, H = 7.2 km, at rest),
    its drag held 0.05 s; ideal star tracker, gyro and air data at 10 Hz, a 10 Hz library GNC holding
    the inertial attitude with modes 'entry', 'descent', 'slow' and 'low', events switching to
    'descent' when the air data's Mach falls below 2.1, from there to 'slow' below 8 kPa of dynamic
    pressure and from there to 'low' below 18.5 km, and a 5 m^2 drogue (linear, 0.5 s) deployed on
    entering 'descent'. Outputs every 0.1 s, on the GNC's cycles, for 14 s."""
    sensors = [{"type": "star_tracker", "name": "st", "rate_hz": 10.0},
               {"type": "gyro", "name": "gyro", "rate_hz": 10.0},
               {"type": "air_data", "name": "fads", "rate_hz": 10.0}]
    gnc = {"rate_hz": 10.0, "navigation": {"star_tracker": "st", "gyro": "gyro", "air_data": "fads"},
           "modes": [{"name": m, "guidance": "inertial"} for m in ("entry", "descent", "slow", "low")],
           "events": [{"to_mode": "descent", "quantity": "mach", "below": 2.1},
                      {"to_mode": "slow", "quantity": "dynamic_pressure_pa", "below": 8000.0, "from_mode": "descent"},
                      {"to_mode": "low", "quantity": "altitude_m", "below": 18500.0, "from_mode": "slow"}],
           "control": {"natural_frequency_hz": 0.5}, **gnc_changes}
    return scenario_dict(
        environment={"gravity": {"model": "point_mass"}, "atmosphere": {**ATMOSPHERE, "scale_height_km": 7.2}},
        vehicles={"bus": {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, 100.0, 100.0],
                                   "surface": {"model": "cannonball", "area_m2": 1.0}},
                          "sensors": sensors, "actuators": [{"type": "torquer", "name": "tq", "rate_hz": 10.0}],
                          "parachutes": [{"name": "drogue", "drag_area_m2": 5.0, "inflation_time_s": 0.5,
                                          "trigger": {"mode": "descent"}}]}},
        spacecraft=[{"name": "lander", "vehicle": "bus",
                     "orbit": {"type": "cartesian", "position_km": [0.3, 0.0, POLAR_KM + 30.0],
                               "velocity_km_s": [0.2, 0.0, -1.5]}, "gnc": gnc}],
        simulation={"duration_s": 14.0, "output_step_s": 0.1})


@pytest.fixture(scope="module")
def deploy_run():
    from ggncs_mb.scenario import scenario_from_dict

    return run_in_memory(scenario_from_dict(entry_with_deploy()))


def test_zero_error_air_data_equals_the_flight_channels(deploy_run):
    """An ideal air-data sensor sampling at every output instant (no delay) reads what the flight
    output channels record there, every quantity, before and after the drogue opens (both come from
    one call, FlightOutputs.parameters, with the same state and specific force: equal to round-off)."""
    _, rec = deploy_run
    measured = rec["lander/sensor_fads"]
    recorded = np.column_stack([rec[f"lander/{name}"][:, 0] for name in FLIGHT_CHANNELS])
    np.testing.assert_allclose(measured, recorded, rtol=1e-12, atol=1e-12)
    assert recorded[:, 8].max() > 2.0 * recorded[0, 8]  # the drogue's load is in it


def test_mode_switch_on_mach_deploys_the_drogue_at_the_crossing(deploy_run):
    """The Mach number falls below 2.1 between two output instants (found by linear interpolation of
    the recorded mach channel): the GNC, whose cycles are the output instants, switches to 'descent' at
    the first cycle after it (the first instant whose recorded Mach is below 2.1), so the switch lies
    within one GNC period after the crossing; the drogue's trigger event is at the switch instant and
    its inflated event t_f = 0.5 s later; its drag area is 0 up to the switch and the linear law
    5 m^2 min(1, (t - t_switch) / t_f) at every later output instant (update instants of the load,
    the switch seen at the first update after it)."""
    built, rec = deploy_run
    t, mach = rec.t, rec["lander/mach"][:, 0]
    k = int(np.argmax(mach < 2.1))
    assert k > 0
    t_cross = t[k - 1] + (2.1 - mach[k - 1]) * (t[k] - t[k - 1]) / (mach[k] - mach[k - 1])
    log = built.spacecraft[0].avionics.gnc.mission.log
    assert (round(log[0][0], 9), *log[0][1:]) == (round(t[k], 9), "entry", "descent")
    assert t_cross <= log[0][0] < t_cross + 0.1
    events = {e["kind"]: e["time_s"] for e in run_events(built)}
    assert events["parachute_trigger"] == pytest.approx(t[k], abs=1e-9)
    assert events["parachute_inflated"] == pytest.approx(t[k] + 0.5, abs=1e-9)
    area = rec["lander/parachute_drogue_drag_area_m2"][:, 0]
    expected = np.where(t > t[k] + 1e-9, 5.0 * np.clip((t - t[k]) / 0.5, 0.0, 1.0), 0.0)
    np.testing.assert_allclose(area, expected, atol=1e-9)
    mode = rec["lander/gnc_mode"][:, 0]
    assert np.all(mode[:k] == 0) and mode[k] == 1


def test_modes_switch_on_measured_dynamic_pressure_and_altitude(deploy_run):
    """After 'descent', the GNC switches to 'slow' at the first of its cycles (the output instants)
    at which the recorded dynamic pressure is below 8 kPa, then to 'low' at the first at which the
    recorded altitude is below 18.5 km: the air data's q and altitude reach the mission manager as
    themselves (each switch between its crossing and one GNC period after it), and the recorded
    gnc_mode channel steps 0, 1, 2, 3 at those instants."""
    built, rec = deploy_run
    t = rec.t
    log = built.spacecraft[0].avionics.gnc.mission.log
    assert [entry[1:] for entry in log] == [("entry", "descent"), ("descent", "slow"), ("slow", "low")]
    previous = log[0][0]
    for (time, _, _), channel, threshold in zip(log[1:], ("dynamic_pressure", "altitude"), (8000.0, 18500.0),
                                                strict=True):
        value = rec[f"lander/{channel}"][:, 0]
        k = int(np.argmax((t >= previous - 1e-9) & (value < threshold)))
        assert time == pytest.approx(t[k], abs=1e-9) and value[k - 1] >= threshold and t[k] > previous + 0.5
        previous = time
    mode = rec["lander/gnc_mode"][:, 0]
    switches = [0] + [int(np.argmax(t >= time - 1e-9)) for time, _, _ in log]
    for index, (start, end) in enumerate(zip(switches, [*switches[1:], len(t)], strict=True)):
        assert np.all(mode[start:end] == index)


def _write(tmp_path, data) -> str:
    path = tmp_path / "s.toml"
    path.write_text(tomli_w.dumps(data))
    return str(path)


def _refusals() -> list[tuple[str, dict, str, str]]:
    no_air = entry_with_deploy()
    no_air["environment"]["atmosphere"] = {"model": "none"}
    no_air["vehicles"]["bus"]["parachutes"] = []
    no_air["vehicles"]["bus"]["body"].pop("surface")
    not_named = entry_with_deploy()
    not_named["spacecraft"][0]["gnc"]["navigation"].pop("air_data")
    wrong_type = entry_with_deploy()
    wrong_type["spacecraft"][0]["gnc"]["navigation"]["air_data"] = "gyro"
    negative = entry_with_deploy()
    negative["vehicles"]["bus"]["sensors"][2]["noise"] = {"mach": -0.1}
    return [
        ("air data without an atmosphere", no_air, "vehicles.bus.sensors[2]", "needs environment.atmosphere"),
        ("mach event without air data", not_named, "spacecraft[0].gnc.navigation.air_data",
         "events on altitude_m, dynamic_pressure_pa, mach need an air_data sensor named here"),
        ("air data naming a gyro", wrong_type, "spacecraft[0].gnc.navigation.air_data",
         "sensor 'gyro' is a gyro, not a air_data"),
        ("negative noise", negative, "vehicles.bus.sensors[2].noise.mach", "expected greater than or equal to 0"),
    ]


@pytest.mark.parametrize(("case", "data", "field", "what"), _refusals(), ids=[r[0] for r in _refusals()])
def test_bad_air_data_is_refused_naming_the_field(tmp_path, capsys, case, data, field, what):
    """Each is a scenario error at ``ggncs check`` (exit status 2) naming the field and what was expected."""
    assert_refused(tmp_path, data, field, what)


def assert_refused(tmp_path, data: dict, field: str, what: str) -> None:
    """``data`` written as a file is a scenario error naming ``field`` with ``what``; ``ggncs check`` exits 2."""
    path = _write(tmp_path, data)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert any(field in m and what in m for m in info.value.messages), info.value.messages
    assert main(["check", path]) == 2
