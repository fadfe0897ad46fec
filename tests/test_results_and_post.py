"""Results file round trip, CSV export, and derived quantities (ground track, energy).

References: the results file must give back exactly what was written (h5py is the reference);
a geostationary satellite stays over one longitude (analytic: its period is the sidereal day);
the sub-satellite latitude of an inclined orbit peaks at the inclination (geometry);
the ground track against the Earth-fixed position computed directly with erfa.c2t06a.
"""

import csv

import erfa
import numpy as np
import pytest

from ggncs_mb import __version__
from ggncs_mb.assembly import build
from ggncs_mb.environment.planets import EARTH
from ggncs_mb.pipeline import run_scenario
from ggncs_mb.post.orbit import ground_track, orbital_energy, split_longitude
from ggncs_mb.results import ChannelSpec, MemoryRecorder, Results, ResultsWriter
from ggncs_mb.simulation import Simulation
from tests.helpers import make_scenario


def test_writer_round_trip_with_units_and_frames(tmp_path):
    spec = [ChannelSpec("x_I", 3, "m", "I", "a position"), ChannelSpec("s", 1, "-", "", "a scalar")]
    path = tmp_path / "r.h5"
    writer = ResultsWriter(path, {"scenario_toml": "x = 1", "epoch_utc": "2020-01-01T00:00:00"},
                           {"a": spec}, {"a": {"mass_kg": 3.0}})
    writer.FLUSH_EVERY = 7  # exercise several flushes
    rng = np.random.default_rng(1)
    data = rng.normal(size=(30, 4))
    for k in range(30):
        writer.append(k * 0.5, {("a", "x_I"): data[k, :3], ("a", "s"): data[k, 3:]})
    assert (tmp_path / "r.h5.part").exists() and not path.exists()
    writer.close("completed")
    res = Results.load(path)
    np.testing.assert_array_equal(res.time, np.arange(30) * 0.5)
    np.testing.assert_array_equal(res["a/x_I"], data[:, :3])
    ch = res.channel("a", "x_I")
    assert (ch.unit, ch.frame, ch.description) == ("m", "I", "a position")
    assert res.complete and res.spacecraft_attrs["a"]["mass_kg"] == 3.0
    with pytest.raises(KeyError, match="no channel a/y"):
        res.channel("a", "y")


def test_run_metadata_and_csv(tmp_path):
    scenario = make_scenario(outputs={"plots": [], "csv_channels": ["sat/velocity_I"]})
    outcome = run_scenario(scenario, tmp_path)
    res = Results.load(outcome.results_path)
    import exudyn

    assert res.metadata["ggncs_mb_version"] == __version__
    assert res.metadata["exudyn_version"] == exudyn.__version__
    assert res.metadata["epoch_utc"].startswith("2020-01-01T00:00:00")
    assert res.scenario() == scenario
    assert len(res.time) == 61 and res.time[-1] == 600.0
    with open(outcome.csv_path, newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0][1] == "sat/velocity_I[0] [m/s]"
    np.testing.assert_allclose(np.array(rows[1:], dtype=float)[:, 1:], res["sat/velocity_I"], rtol=1e-15)


def test_geostationary_satellite_stays_over_one_longitude():
    a = (EARTH.gm / 7.2921158553e-5**2) ** (1 / 3)  # sidereal rotation rate of the Earth (IERS)
    scenario = make_scenario(
        spacecraft=[{"name": "geo", "vehicle": "bus",
                     "orbit": {"type": "kepler", "semi_major_axis_km": a / 1e3, "eccentricity": 0.0,
                               "inclination_deg": 0.0}}],
        simulation={"duration_s": 86400.0, "output_step_s": 600.0})
    built = build(scenario)
    rec = MemoryRecorder()
    Simulation(built).run(rec, progress=False)
    track = ground_track(rec.t, rec["geo/position_I"], built.rotation, built.planet)
    lon = np.degrees(np.unwrap(track.longitude))
    # The GCRS equator is 0.1 deg off the equator of date in 2020 (precession): the drift in
    # longitude stays below 0.1 deg a day and the latitude swings by at most that tilt.
    assert np.ptp(lon) < 0.1
    assert np.max(np.abs(np.degrees(track.latitude))) < 0.15
    assert track.altitude == pytest.approx(a - EARTH.equatorial_radius, rel=1e-6)


def test_ground_track_against_erfa_directly():
    scenario = make_scenario(simulation={"duration_s": 6000.0, "output_step_s": 60.0})
    built = build(scenario)
    rec = MemoryRecorder()
    Simulation(built).run(rec, progress=False)
    track = ground_track(rec.t, rec["sat/position_I"], built.rotation, built.planet)
    # the sub-satellite latitude reaches the inclination (51.6 deg) up to the geodetic-geocentric difference
    assert np.degrees(np.max(track.latitude)) == pytest.approx(51.6, abs=0.25)
    k = 37
    epoch = built.epoch
    tt = erfa.taitt(*erfa.utctai(*erfa.dtf2d("UTC", 2020, 1, 1, 0, 0, 0.0)))
    tt2 = tt[1] + rec.t[k] / 86400.0
    utc = erfa.taiutc(*erfa.tttai(tt[0], tt2))
    C = erfa.c2t06a(tt[0], tt2, utc[0], utc[1], 0.0, 0.0)  # dUT1 = 0 as in the scenario
    lon, lat, _h = erfa.gc2gd(1, C @ rec["sat/position_I"][k])
    assert epoch.dut1_s == 0.0
    # 1e-10 rad: the documented bound of the interpolated precession-nutation matrix
    assert track.longitude[k] == pytest.approx(lon, abs=1e-10)
    assert track.latitude[k] == pytest.approx(lat, abs=1e-10)


def test_orbital_energy_of_a_circular_orbit():
    from ggncs_mb.environment.gravity import PointMassGravity

    r = np.array([[7e6, 0.0, 0.0]])
    v = np.array([[0.0, np.sqrt(EARTH.gm / 7e6), 0.0]])
    # vis-viva: E = -mu / 2a
    assert orbital_energy(r, v, PointMassGravity(EARTH.gm))[0] == pytest.approx(-EARTH.gm / 14e6, rel=1e-15)


def test_split_longitude_breaks_the_wrap():
    lon, _lat = split_longitude([170.0, 179.0, -179.0, -170.0], [0.0, 1.0, 2.0, 3.0])
    assert np.isnan(lon[2]) and len(lon) == 5
