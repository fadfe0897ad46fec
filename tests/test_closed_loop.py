"""The closed loop in the simulation: sensors, GNC and actuators at their rates on the dynamics.

References: the analytic (sampled-data and continuous) response of a PD law on a rigid body;
conservation of the system's angular momentum (body plus wheels) when no external
torque acts; the wheels' configured limits; Tsiolkovsky's rocket equation dv = Isp g0 ln(m0/m)
for a burn in free space and the angular acceleration tau / I of the burnt-out spacecraft; the
seed's example 4.1 requirement (look down) with its stated pointing accuracy; determinism.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ggncs_mb.avionics.actuators import STANDARD_GRAVITY
from ggncs_mb.scenario import ScenarioError, load_scenario, scenario_from_dict
from tests.helpers import run_in_memory, scenario_dict

ROOT = Path(__file__).resolve().parents[1]
HUB = {"mass_kg": 400.0, "inertia_kg_m2": [300.0, 250.0, 200.0]}
IDEAL_SENSORS = [{"type": "star_tracker", "name": "st", "rate_hz": 10.0},
                 {"type": "gyro", "name": "gyro", "rate_hz": 10.0}]


def wheel(name, axis, speed_rpm=0.0, **extra):
    return {"name": name, "axis_G": axis, "mass_kg": 3.0, "spin_inertia_kg_m2": 0.05,
            "transverse_inertia_kg_m2": 0.03, "speed_rpm": speed_rpm, **extra}


def free_flyer(vehicle, gnc=None, duration=60.0, step=0.01, output=1.0, seed=0, loads=()):
    """A spacecraft in free space (no gravity, no environment): only its own actuators act."""
    instance = {"name": "sc", "vehicle": "v", "loads": list(loads),
                "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]}}
    if gnc is not None:
        instance["gnc"] = gnc
    return scenario_dict(environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
                         vehicles={"v": vehicle}, spacecraft=[instance],
                         simulation={"duration_s": duration, "solver": "rk44", "step_s": step, "output_step_s": output,
                                     "seed": seed})


def slew_gnc(angle_deg=20.0, **control):
    return {"rate_hz": 10.0, "navigation": {"star_tracker": "st", "gyro": "gyro"},
            "modes": [{"name": "point", "guidance": "inertial",
                       "target": {"euler_sequence": "321", "euler_angles_deg": [angle_deg, -angle_deg / 2, 5.0]}}],
            "control": {"natural_frequency_hz": 0.05, "damping_ratio": 0.8, **control}}


def wheeled(wheels, **assembly):
    return {"body": HUB, "wheels": wheels, "sensors": IDEAL_SENSORS,
            "actuators": [{"type": "reaction_wheels", "name": "rwa", "rate_hz": 10.0,
                           "wheels": [w["name"] for w in wheels], **assembly}]}


PYRAMID = [wheel(f"rw{k + 1}", [0.8165 * math.cos(k * math.pi / 2), 0.8165 * math.sin(k * math.pi / 2), 0.57735],
                 speed_rpm=(1000.0, -800.0, 600.0, -400.0)[k]) for k in range(4)]


def test_a_slew_on_reaction_wheels_keeps_the_total_angular_momentum():
    """Body plus wheels: with no external torque the system's momentum about its centre of mass is
    constant (issue target 1e-9 relative; RK44 at 10 ms holds it to round-off, measured 1e-14),
    while the wheels exchange momentum with the body to turn it 20 deg."""
    _, rec = run_in_memory(scenario_from_dict(free_flyer(wheeled(PYRAMID), slew_gnc(), duration=120.0)))
    h = rec["sc/angular_momentum_I"]
    assert np.max(np.linalg.norm(h - h[0], axis=1)) / np.linalg.norm(h[0]) < 1e-9
    speeds = np.hstack([rec[f"sc/wheel_speed_rw{k}"] for k in range(1, 5)])
    assert np.max(np.abs(speeds - speeds[0])) > 1.0  # rad/s: the wheels did the work
    assert np.degrees(rec["sc/pointing_error"][-1, 0]) < 1e-3


def test_wheel_torque_limit_holds_in_the_loop():
    wheels = [wheel(f"w{k}", list(axis), max_torque_N_m=0.02) for k, axis in enumerate(np.eye(3))]
    _, rec = run_in_memory(scenario_from_dict(free_flyer(wheeled(wheels), slew_gnc(60.0), duration=30.0,
                                                         output=0.1)))
    torques = np.hstack([rec[f"sc/wheel_torque_w{k}"] for k in range(3)])
    assert np.max(np.abs(torques)) == pytest.approx(0.02, rel=1e-12)  # reached, never passed
    commanded = rec["sc/gnc_torque_command_B"]
    assert np.max(np.abs(commanded)) > 0.1  # the law asked for far more


def test_wheel_speed_limit_holds_in_the_loop():
    """A wheel at its limit gets no torque that speeds it up; the assembly checks every 0.1 s, so the
    overshoot is at most max_torque / J x 0.1 s = 0.2 rad/s."""
    wheels = [wheel(f"w{k}", list(axis), speed_rpm=950.0 if k == 2 else 0.0, max_torque_N_m=0.1,
                    max_speed_rpm=1000.0) for k, axis in enumerate(np.eye(3))]
    gnc = slew_gnc(0.0)
    gnc["modes"][0]["target"] = {"euler_sequence": "321", "euler_angles_deg": [-90.0, 0.0, 0.0]}
    _, rec = run_in_memory(scenario_from_dict(free_flyer(wheeled(wheels), gnc, duration=30.0, output=0.1)))
    speed = rec["sc/wheel_speed_w2"][:, 0]
    limit = 1000.0 * math.pi / 30.0
    assert speed.max() >= limit - 0.5  # it got there
    assert speed.max() <= limit + 0.1 / 0.05 * 0.1 + 1e-9


BURN_GNC = ROOT / "tests" / "gnc_constant_thrust.py"


def test_a_burn_follows_the_rocket_equation_and_the_mass_update_reaches_the_dynamics():
    """Two 100 N thrusters along +x at full duty from 500 kg with 50 kg of propellant, Isp 100 s:
    the mass falls at 2 F / (Isp g0) and the velocity follows Isp g0 ln(m0 / m) (the mass is held
    over each 0.1 s PWM step: a left Riemann sum, 2e-5 relative). After burn-out a 1 N m torque
    about x accelerates the body at 1 / I_xx of the dry spacecraft, the tank's inertia gone."""
    isp, thrust, dry, propellant, tank_radius = 100.0, 100.0, 450.0, 50.0, 1.0
    vehicle = {"body": {"mass_kg": dry, "inertia_kg_m2": [300.0, 250.0, 200.0]},
               "sensors": [{"type": "accelerometer", "name": "acc", "rate_hz": 1.0}],
               "actuators": [{"type": "thrusters", "name": "rcs", "rate_hz": 1.0, "thrust_N": thrust,
                              "specific_impulse_s": isp, "pwm_resolution_s": 0.1, "command": "force",
                              "propellant_kg": propellant, "tank_radius_m": tank_radius,
                              "thrusters": [{"position_G_m": [-1.0, 0.5, 0.0], "direction_G": [1.0, 0, 0]},
                                            {"position_G_m": [-1.0, -0.5, 0.0], "direction_G": [1.0, 0, 0]}]}]}
    gnc = {"rate_hz": 1.0, "custom_class": f"{BURN_GNC}:ConstantThrust", "allow_user_code": True,
           "parameters": {"force_B_N": [1000.0, 0.0, 0.0]}}
    burn_time = propellant / (2 * thrust / (isp * STANDARD_GRAVITY))  # 245.2 s
    torque = {"type": "step_torque", "torque_G_N_m": [1.0, 0.0, 0.0], "start_s": 260.0}
    data = free_flyer(vehicle, gnc, duration=280.0, step=0.1, output=1.0, loads=[torque])
    _, rec = run_in_memory(scenario_from_dict(data, allow_user_code=True))
    t, mass = rec.t, rec["sc/mass"][:, 0]
    during = t < burn_time - 1.0
    expected_mass = dry + propellant - 2 * thrust / (isp * STANDARD_GRAVITY) * t[during]
    np.testing.assert_allclose(mass[during], expected_mass, rtol=1e-12)
    dv = np.linalg.norm(rec["sc/velocity_I"] - rec["sc/velocity_I"][0], axis=1)
    rocket = isp * STANDARD_GRAVITY * np.log((dry + propellant) / mass)
    np.testing.assert_allclose(dv[during][1:], rocket[during][1:], rtol=1e-4)
    # a constant-mass model would be off by 5 % at the end of the burn: the test can tell them apart
    assert abs(dv[during][-1] - 2 * thrust * t[during][-1] / (dry + propellant)) > 100 * 1e-4 * dv[during][-1]
    assert rec["sc/propellant_mass"][-1, 0] == 0.0
    # the ideal accelerometer reads the thrust over the mass (held over the second before its sample)
    reading = rec["sc/sensor_acc"][:, 0]
    inside = during & (t >= 2.0)
    np.testing.assert_allclose(reading[inside], 2 * thrust / mass[inside], rtol=5e-4)
    omega_x = rec["sc/omega_B"][:, 0]
    after = t >= 261.0
    alpha = np.polyfit(t[after], omega_x[after], 1)[0]
    assert alpha == pytest.approx(1.0 / 300.0, rel=1e-9)  # dry inertia; with the tank's it would be 1/320


REALISTIC = {"body": HUB, "sensors": [
    {"type": "star_tracker", "name": "st", "rate_hz": 4.0, "noise_cross_boresight_arcsec": 5.0,
     "noise_about_boresight_arcsec": 30.0},
    {"type": "gyro", "name": "gyro", "rate_hz": 10.0, "angle_random_walk_deg_rt_h": 0.01,
     "bias_deg_h": [1.0, 0.5, -0.5], "rate_random_walk_deg_h_rt_h": 0.01}],
    "actuators": [{"type": "torquer", "name": "tq", "rate_hz": 10.0, "errors": {"noise": 1e-4}}]}


def realistic_run(seed, sensors=None, initial_error_deg=(0.0, 0.0, 0.0)):
    vehicle = {**REALISTIC, "sensors": sensors or REALISTIC["sensors"]}
    gnc = slew_gnc(5.0)
    gnc["navigation"]["attitude"] = "filter"
    gnc["navigation"]["attitude_filter"] = {"initial_attitude_error_deg": list(initial_error_deg),
                                            "initial_attitude_sigma_deg": 3.0}
    _, rec = run_in_memory(scenario_from_dict(free_flyer(vehicle, gnc, duration=20.0, step=0.05, seed=seed)))
    return rec


def test_the_same_seed_gives_the_same_run_bit_for_bit_and_blocks_draw_from_their_own_streams():
    first, again, other = realistic_run(1), realistic_run(1), realistic_run(2)
    for channel in ("sc/q_IB", "sc/sensor_gyro", "sc/sensor_st", "sc/torque_actuators_B", "sc/gnc_q_IB_estimated"):
        np.testing.assert_array_equal(first[channel], again[channel])
    assert not np.array_equal(first["sc/sensor_gyro"], other["sc/sensor_gyro"])
    # a sensor added to the vehicle leaves the others' draws alone (its stream is keyed by its name);
    # the gyro's samples stay the same as long as its truth does: compare its first sample
    extra = realistic_run(1, REALISTIC["sensors"] + [{"type": "gps", "name": "gps", "rate_hz": 1.0,
                                                       "position_noise_m": 3.0}])
    np.testing.assert_array_equal(extra["sc/sensor_gyro"][0], first["sc/sensor_gyro"][0])
    np.testing.assert_array_equal(extra["sc/sensor_st"][0], first["sc/sensor_st"][0])


def test_the_attitude_filter_converges_in_the_loop_from_a_wrong_start():
    """The MEKF starts 2.7 deg off; with 4 Hz fixes of 5 / 30 arcsec (1 sigma) it is inside the
    tracker's 3-sigma about-boresight error (90 arcsec) within 10 s and stays there while the
    spacecraft slews on the estimate."""
    rec = realistic_run(4, initial_error_deg=(2.0, -1.0, 1.5))
    knowledge = np.degrees(rec["sc/attitude_knowledge_error"][:, 0])
    assert knowledge[0] > 2.5
    assert np.all(knowledge[rec.t >= 10.0] < 90.0 / 3600.0)


@pytest.fixture(scope="module")
def nadir_run():
    return run_in_memory(load_scenario(ROOT / "scenarios" / "nadir_pointing.toml"))


def test_nadir_pointing_settles_below_a_hundredth_of_a_degree_and_holds_it_for_an_orbit(nadir_run):
    """Seed example 4.1: ideal sensors and actuators, PD law. The issue asks for < 0.01 deg; over the
    12 h Molniya orbit (through perigee, where the local horizontal turns fastest) the error stays
    below it once the initial 26 deg offset has been taken out (settling time 4/(zeta wn) = 27 s)."""
    built, rec = nadir_run
    period = 2 * math.pi * math.sqrt(26555e3**3 / built.planet.gm)
    assert rec.t[-1] >= period - 1.0
    error = np.degrees(rec["molniya/pointing_error"][:, 0])
    assert error[0] > 20.0
    settled = rec.t >= 300.0
    assert np.max(error[settled]) < 0.01


def test_nadir_pointing_body_z_looks_at_the_centre_of_the_earth(nadir_run):
    """Independent of the GNC's own reference: the true body z axis against the true nadir."""
    _, rec = nadir_run
    C = np.array([_matrix(q) for q in rec["molniya/q_IB"]])
    z_I = C[:, :, 2]
    r = rec["molniya/position_I"]
    nadir = -r / np.linalg.norm(r, axis=1)[:, None]
    angle = np.degrees(np.arccos(np.clip(np.sum(z_I * nadir, axis=1), -1.0, 1.0)))
    assert np.max(angle[rec.t >= 300.0]) < 0.01


def _matrix(q):
    from ggncs_mb.frames.quaternion import quat_to_matrix

    return quat_to_matrix(q)


def errors_of(data) -> str:
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    return str(info.value)


def test_bad_block_parameters_are_scenario_errors_with_the_field_path(tmp_path):
    vehicle = wheeled(PYRAMID)
    bad_gyro = {**vehicle, "sensors": [IDEAL_SENSORS[0], {**IDEAL_SENSORS[1], "angle_random_walk_deg_rt_h": -0.1}]}
    text = errors_of(free_flyer(bad_gyro, slew_gnc()))
    assert "vehicles.v.sensors[1].angle_random_walk_deg_rt_h: expected greater than or equal to 0" in text
    no_axis = {**vehicle, "wheels": [{k: v for k, v in PYRAMID[0].items() if k != "axis_G"}, *PYRAMID[1:]]}
    assert "vehicles.v.wheels[0].axis_G" in errors_of(free_flyer(no_axis, slew_gnc()))
    unknown_wheel = {**vehicle, "actuators": [{**vehicle["actuators"][0], "wheels": ["rw1", "rw2", "rw9"]}]}
    assert "name wheels that the vehicle has not: rw9" in errors_of(free_flyer(unknown_wheel, slew_gnc()))
    wrong_sensor = slew_gnc()
    wrong_sensor["navigation"]["gyro"] = "st"
    assert "spacecraft[0].gnc.navigation.gyro: sensor 'st' is a star_tracker" in errors_of(
        free_flyer(vehicle, wrong_sensor))
    magnetometer = {**vehicle, "sensors": [*IDEAL_SENSORS, {"type": "magnetometer", "name": "mag", "rate_hz": 1.0}]}
    assert "vehicles.v.sensors[2]: a magnetometer needs environment.magnetic_field" in errors_of(
        free_flyer(magnetometer, slew_gnc()))
    from ggncs_mb.scenario.loader import avionics_problems

    delayed = {"body": HUB, "actuators": [{"type": "thrusters", "name": "rcs", "rate_hz": 1.0, "thrust_N": 1.0,
                                           "specific_impulse_s": 200.0, "delay_s": 0.1,
                                           "thrusters": [{"position_G_m": [0, 0, 0], "direction_G": [1, 0, 0]}]}]}
    assert any("actuators.rcs.delay_s: thrusters take their command" in problem
               for problem in avionics_problems(scenario_from_dict(free_flyer(delayed))))
    no_opt_in = {"custom_class": "x.py:Y", "parameters": {}}
    assert "allow_user_code = true" in errors_of(free_flyer(vehicle, no_opt_in))


def test_a_user_class_without_the_interface_is_refused_before_the_run(tmp_path):
    (tmp_path / "my_gnc.py").write_text("class Half:\n    def __init__(self, config):\n        pass\n")
    data = free_flyer(wheeled(PYRAMID), {"custom_class": "my_gnc.py:Half", "allow_user_code": True})
    import tomli_w

    path = tmp_path / "s.toml"
    path.write_bytes(tomli_w.dumps(data).encode())
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, allow_user_code=True)
    assert "spacecraft[0].gnc.custom_class: my_gnc.py:Half does not implement the GNC interface" in str(info.value)
    assert "no method step()" in str(info.value)
    result = subprocess.run([sys.executable, "-m", "ggncs_mb.cli", "run", str(path), "-o", str(tmp_path / "out"),
                             "--allow-user-code"],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and "does not implement the GNC interface" in result.stderr
    assert not (tmp_path / "out").exists()


def test_the_worked_example_of_a_user_gnc_runs(tmp_path):
    """examples/custom_gnc.toml: the user's class damps a 5.4 deg/s tumble and then holds."""
    _, rec = run_in_memory(load_scenario(ROOT / "examples" / "custom_gnc.toml", allow_user_code=True))
    assert rec["cubesat/user_phase"][-1, 0] == 1.0
    assert np.degrees(np.linalg.norm(rec["cubesat/omega_B"][-1])) < 0.01


def test_pd_hold_follows_the_analytic_closed_loop_response():
    """A rigid body (I_zz = 200 kg m^2, principal axis z) 2 deg off an inertial target about z, on
    ideal sensors and a torquer, with the PD law from natural_frequency_hz = 0.05, damping 0.5
    (Kp = I wn^2, Kd = 2 zeta wn I). References, both outside the library:

    - the exact sampled-data response: the torque held over each 0.1 s GNC period on a double
      integrator, phi+ = phi + T w + T^2 u / 2I, w+ = w + T u / I, u = -Kp 2 sin(phi/2) - Kd w (the
      law's quaternion error, 2 sin(phi/2) about one axis). RK44 at 10 ms integrates the held,
      piecewise-constant torque exactly up to round-off: bound 1e-6 of the 2 deg (measured 3e-8);
    - the continuous second-order system phi'' + 2 zeta wn phi' + wn^2 phi = 0:
      phi(t) = -phi0 exp(-zeta wn t) (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t), its overshoot
      exp(-pi zeta / sqrt(1 - zeta^2)) = 16.3 % at t = pi / wd = 11.5 s. The hold's half-period
      delay, wn T / 2 = 1.6 % of a radian of phase at wn, sets the bounds: 2 % of phi0 on the
      history (measured 0.95 %) and 0.005 on the overshoot (measured 16.6 %)."""
    fn, zeta, phi0, inertia, period = 0.05, 0.5, math.radians(2.0), 200.0, 0.1
    vehicle = {"body": HUB, "sensors": IDEAL_SENSORS,
               "actuators": [{"type": "torquer", "name": "tq", "rate_hz": 1.0 / period}]}
    gnc = {"rate_hz": 1.0 / period, "navigation": {"star_tracker": "st", "gyro": "gyro"},
           "modes": [{"name": "point", "guidance": "inertial",
                      "target": {"euler_sequence": "321", "euler_angles_deg": [2.0, 0.0, 0.0]}}],
           "control": {"natural_frequency_hz": fn, "damping_ratio": zeta}}
    _, rec = run_in_memory(scenario_from_dict(free_flyer(vehicle, gnc, duration=40.0, step=0.01, output=period)))
    t, q_IB = rec.t, rec["sc/q_IB"]
    # about z alone, to round-off (1.6e-14 measured: exudyn's frame is turned from I, ggncs_mb/bodies/rigid.py)
    assert np.max(np.abs(q_IB[:, 1:3])) < 1e-12
    phi = 2.0 * np.arctan2(q_IB[:, 3], q_IB[:, 0]) - phi0
    wn = 2.0 * math.pi * fn
    kp, kd = inertia * wn**2, 2.0 * zeta * wn * inertia
    angle, rate, sampled = -phi0, 0.0, [-phi0]
    for _ in range(len(t) - 1):
        u = -kp * 2.0 * math.sin(angle / 2.0) - kd * rate
        angle, rate = angle + period * rate + period**2 * u / (2.0 * inertia), rate + period * u / inertia
        sampled.append(angle)
    assert np.max(np.abs(phi - np.array(sampled))) < 1e-6 * phi0
    wd = wn * math.sqrt(1.0 - zeta**2)
    continuous = -phi0 * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1.0 - zeta**2) * np.sin(wd * t))
    assert np.max(np.abs(phi - continuous)) < 0.02 * phi0
    assert np.max(phi) / phi0 == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2)), abs=0.005)
    assert t[np.argmax(phi)] == pytest.approx(math.pi / wd, abs=0.5)


def test_the_flexible_arrays_vibration_shows_in_the_slew_at_the_coupled_frequency():
    """scenarios/flexible_slew.toml: the arrays ring when the slew's acceleration switches off at 20 s.
    During the coast (22-40 s) the body rate's ripple peaks at a coupled hub-and-arrays frequency
    of the free system computed by the independent G-frame reference (validation/gframe.py, its
    own formulation and eigen-solution; 0.456 Hz, not asserted as a number here). Tolerance 2 %:
    the 0.04 Hz attitude loop shifts it by about (0.04 / 0.456)^2 = 0.8 %, and an 18 s window
    resolves a zero-padded Hann peak to about 0.5 %. The closed loop itself is checked against
    the analytic PD response in test_pd_hold_follows_the_analytic_closed_loop_response."""
    from validation import gframe
    from validation.compare import reference_spacecraft

    scenario = load_scenario(ROOT / "scenarios" / "flexible_slew.toml")
    _, rec = run_in_memory(scenario)
    t, rate = rec.t, rec["flexsat/omega_B"][:, 2]
    coast = (t > 22.0) & (t < 40.0)
    ripple = rate[coast] - np.polyval(np.polyfit(t[coast], rate[coast], 1), t[coast])
    n = 2**16
    frequencies = np.fft.rfftfreq(n, t[1] - t[0])
    peak = frequencies[np.argmax(np.abs(np.fft.rfft(ripple * np.hanning(ripple.size), n)))]
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    reference = model.eigenfrequencies(model.initial_state())
    elastic = reference[reference > 1e-6]
    nearest = elastic[np.argmin(np.abs(elastic - peak))]
    assert peak == pytest.approx(nearest, rel=0.02)
    # the vibration is in the pointing: the error ripples while the reference coasts at 1 deg/s
    error = np.degrees(rec["flexsat/pointing_error"][:, 0])
    assert 1e-4 < np.max(error[coast]) < 0.05


def test_magnetic_momentum_dumping_unloads_the_wheels_and_balances_the_momentum():
    """Wheels holding 10 N m s, an inertial hold, magnetorquers in a tilted-dipole field (500 km,
    97 deg). Reference: the momentum balance dH/dt = m x B (no other external torque: point-mass
    gravity, no gravity gradient), the held torque summed over its 1 s updates; and the law's
    purpose: the wheels' momentum falls (to well under half in half an orbit at k = 2e-3 /s)."""
    wheels = [wheel(f"w{k}", list(axis), speed_rpm=(1500.0, -1000.0, 800.0)[k]) for k, axis in enumerate(np.eye(3))]
    vehicle = wheeled(wheels)
    vehicle["sensors"] = [{**sensor, "rate_hz": 1.0} for sensor in IDEAL_SENSORS] + [
        {"type": "magnetometer", "name": "mag", "rate_hz": 1.0}]
    vehicle["actuators"] = [{**vehicle["actuators"][0], "rate_hz": 1.0},
                            {"type": "magnetorquers", "name": "mtq", "rate_hz": 1.0, "max_dipole_A_m2": 50.0}]
    gnc = {"rate_hz": 1.0, "navigation": {"star_tracker": "st", "gyro": "gyro", "magnetometer": "mag"},
           "modes": [{"name": "hold", "guidance": "inertial", "momentum_dumping": True}],
           "control": {"natural_frequency_hz": 0.02, "damping_ratio": 0.8, "momentum_dumping_gain_1_s": 2e-3}}
    data = scenario_dict(
        environment={"gravity": {"model": "point_mass"}, "magnetic_field": {"model": "dipole"}},
        vehicles={"v": vehicle},
        spacecraft=[{"name": "sc", "vehicle": "v", "gnc": gnc,
                     "orbit": {"type": "kepler", "semi_major_axis_km": 6878.0, "eccentricity": 0.0,
                               "inclination_deg": 97.0, "true_anomaly_deg": 0.0}}],
        simulation={"duration_s": 3000.0, "solver": "rk44", "step_s": 0.5, "output_step_s": 1.0})
    _, rec = run_in_memory(scenario_from_dict(data))
    h_wheels = np.hstack([rec[f"sc/wheel_momentum_w{k}"] for k in range(3)])
    assert np.linalg.norm(h_wheels[-1]) < 0.6 * np.linalg.norm(h_wheels[0])
    H = rec["sc/angular_momentum_I"]
    torque_I = np.einsum("nij,nj->ni", np.array([_matrix(q) for q in rec["sc/q_IB"]]), rec["sc/torque_actuators_B"])
    impulse = np.cumsum(torque_I[:-1], axis=0) * 1.0  # each held for its 1 s interval
    change = H[1:] - H[0]
    # the body holds its attitude to ~1e-4 rad, so rotating the held body-axis torque with the sampled
    # attitude is good to that order of the change
    assert np.max(np.linalg.norm(change - impulse, axis=1)) < 1e-3 * np.max(np.linalg.norm(change, axis=1))


def test_thrust_on_a_spacecraft_with_wheels_moves_its_centre_of_mass_at_f_over_m():
    """Thrusters without propellant tracking on a kinematic-tree spacecraft: the held force acts on
    the system's centre of mass, a = F / M (Newton), while the wheels spin on."""
    vehicle = wheeled(PYRAMID)
    vehicle["actuators"] = [{"type": "thrusters", "name": "rcs", "rate_hz": 1.0, "thrust_N": 10.0,
                             "specific_impulse_s": 220.0, "pwm_resolution_s": 0.1, "command": "force",
                             "thrusters": [{"position_G_m": [-1.0, 0.0, 0.0], "direction_G": [1.0, 0, 0]}]}]
    gnc = {"rate_hz": 1.0, "custom_class": f"{BURN_GNC}:ConstantThrust", "allow_user_code": True,
           "parameters": {"force_B_N": [100.0, 0.0, 0.0]}}
    _, rec = run_in_memory(scenario_from_dict(free_flyer(vehicle, gnc, duration=10.0, step=0.01),
                                              allow_user_code=True))
    total_mass = HUB["mass_kg"] + 4 * 3.0
    # the thruster pushes along a line through the centre of mass: no torque, the body keeps its attitude
    dv = np.linalg.norm(rec["sc/velocity_I"][-1] - rec["sc/velocity_I"][0])
    assert dv == pytest.approx(10.0 * 10.0 / total_mass, rel=1e-6)


def test_a_user_gnc_that_raises_stops_the_run_and_keeps_the_results(tmp_path):
    """A bug in a user's class during the run: the CLI says where (file and line), exits with the
    simulation-failed status (no traceback), and the results file holds what was computed."""
    import h5py
    import tomli_w

    (tmp_path / "broken.py").write_text(
        "from ggncs_mb.avionics.ports import Commands\n\n\n"
        "class Broken:\n"
        "    def __init__(self, config):\n"
        "        self.telemetry_channels = []\n\n"
        "    def step(self, t, measurements):\n"
        "        if t > 2.0:\n"
        "            raise ZeroDivisionError('my bug')\n"
        "        return Commands()\n\n"
        "    def telemetry(self):\n"
        "        return {}\n")
    data = free_flyer(wheeled(PYRAMID), {"custom_class": "broken.py:Broken", "allow_user_code": True},
                      duration=10.0, output=0.5)
    path = tmp_path / "s.toml"
    path.write_bytes(tomli_w.dumps(data).encode())
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "ggncs_mb.cli", "run", str(path), "-o", str(out), "--no-plots",
                             "--allow-user-code", "--keep-failed"],
                            capture_output=True, text=True)
    assert result.returncode not in (0, 2)
    assert "Traceback" not in result.stderr
    assert "ZeroDivisionError: my bug" in result.stderr and "broken.py, line 10" in result.stderr
    with h5py.File(out / "test.h5") as results:
        assert results["time"][-1] >= 2.0
