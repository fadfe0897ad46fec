"""The avionics' Sun about any central body (issue 10 item 7: a Mars scenario with avionics did not build,
the on-board Sun being always the geocentric low-order series).

Reference: JPL DE421 read directly with jplephem (the de421 package), the Mars system barycentre and
the Sun at the TDB of the epoch from erfa's own UTC -> TDB chain, composed in this file.
"""

from __future__ import annotations

import erfa
import numpy as np
import pytest

from ggncs_mb.assembly import onboard_sun
from ggncs_mb.environment.planets import MARS
from ggncs_mb.frames import Epoch
from ggncs_mb.frames.quaternion import quat_to_matrix
from ggncs_mb.scenario import ScenarioError, scenario_from_dict
from tests.helpers import run_in_memory, scenario_dict

EPOCH = (2020, 1, 1)


def mars_to_sun_de421_m(t_s: float) -> np.ndarray:
    """Sun relative to Mars (m, ICRF axes) at EPOCH + t_s seconds of TT, from jplephem directly."""
    import de421
    from jplephem import Ephemeris

    eph = Ephemeris(de421)
    utc = erfa.dtf2d("UTC", *EPOCH, 0, 0, 0.0)
    tt1, tt2 = erfa.taitt(*erfa.utctai(*utc))
    tt2 = tt2 + t_s / 86400.0
    jd1, jd2 = erfa.tttdb(tt1, tt2, erfa.dtdb(tt1, tt2, 0.0, 0.0, 0.0, 0.0))
    return (eph.position("sun", jd1, jd2) - eph.position("mars", jd1, jd2)).ravel() * 1e3


def test_onboard_sun_about_mars_is_de421():
    """The flight software's Sun about Mars is DE421's Mars -> Sun; 1 m covers the interpolation
    (1 mm) and round-off of a 2e11 m vector (the Mars barycentre is within 0.2 m of its centre)."""
    sun = onboard_sun(Epoch.from_iso("2020-01-01T00:00:00"), MARS)
    for t in (0.0, 3600.0, 86400.0 * 3.3):
        np.testing.assert_allclose(sun(t), mars_to_sun_de421_m(t), rtol=0.0, atol=1.0)


def _sun_pointer(central_body: dict, **environment) -> dict:
    vehicle = {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, 120.0, 80.0]},
               "sensors": [{"type": "star_tracker", "name": "st", "rate_hz": 2.0},
                           {"type": "gyro", "name": "gyro", "rate_hz": 10.0},
                           {"type": "sun_sensor", "name": "ss", "rate_hz": 2.0, "field_of_view_deg": 60.0}],
               "actuators": [{"type": "torquer", "name": "tq", "rate_hz": 10.0}]}
    gnc = {"rate_hz": 10.0, "navigation": {"star_tracker": "st", "gyro": "gyro"},
           "modes": [{"name": "sun", "guidance": "sun", "sun_axis_B": [0.0, 0.0, 1.0]}],
           "control": {"natural_frequency_hz": 0.05, "damping_ratio": 0.8}}
    data = scenario_dict(central_body=central_body, epoch_utc="2020-01-01T00:00:00", vehicles={"bus": vehicle},
                         environment={"gravity": {"model": "point_mass"}, **environment},
                         simulation={"duration_s": 120.0, "solver": "rk44", "step_s": 0.1, "output_step_s": 10.0})
    data["spacecraft"][0]["orbit"]["semi_major_axis_km"] = 4000.0
    data["spacecraft"][0]["gnc"] = gnc
    return data


def test_sun_sensing_about_a_body_with_no_place_for_the_sun_is_a_scenario_error():
    """A custom body without ``ephemeris_body``, or the geocentric low-order ephemeris about Mars,
    cannot place the Sun: a Sun sensor and Sun pointing are refused at load with the field named
    (they failed at run time with a TypeError, or never saw the Sun)."""
    custom = {"name": "custom", "custom": {"label": "planet_x", "gm_m3_s2": 3.986e14, "equatorial_radius_km": 3000.0,
                                           "rotation_period_h": 24.0}}
    with pytest.raises(ScenarioError, match=r"central_body\.custom\.ephemeris_body: needed to place the Sun"):
        scenario_from_dict(_sun_pointer(custom))
    with pytest.raises(ScenarioError, match=r"environment\.ephemeris: the low-order Sun and Moon are geocentric"):
        scenario_from_dict(_sun_pointer({"name": "mars"}, ephemeris="low_order"))


def test_a_mars_spacecraft_with_avionics_builds_and_points_at_the_sun():
    """A spacecraft about Mars with a star tracker, a gyro, a noiseless Sun sensor and a torquer,
    Sun-pointing its +z axis (the sensor's boresight). The Sun sensor's angles equal the DE421 Sun
    direction from the spacecraft in its true attitude (to 1e-9 rad: round-off of the angles), and
    the Sun-pointing law, steering on the on-board Sun, brings them to zero: within 2e-5 rad at the
    end, the parallax of the 4000 km orbit seen from the Sun (1.9e-5 rad; the GNC has no orbit
    estimate, so it takes the Sun's direction from the centre of Mars)."""
    _, rec = run_in_memory(scenario_from_dict(_sun_pointer({"name": "mars"})))
    angles = rec["sat/sensor_ss"]
    seen = np.all(np.isfinite(angles), axis=1)
    assert seen.sum() >= 10
    for k in np.flatnonzero(seen):
        s_I = mars_to_sun_de421_m(float(rec.t[k])) - rec["sat/position_I"][k]
        s_B = quat_to_matrix(rec["sat/q_IB"][k]).T @ s_I
        expected = [np.arctan2(s_B[0], s_B[2]), np.arctan2(s_B[1], s_B[2])]
        np.testing.assert_allclose(angles[k], expected, rtol=0.0, atol=1e-9)
    assert np.max(np.abs(angles[-1])) < 2e-5
