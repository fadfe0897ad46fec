"""Sun and Moon ephemerides: the seed's Test 1 and the low-order series against JPL DE421.

References: JPL DE421 (Folkner et al. 2008, read by jplephem from the de421 package); erfa for
aberration (erfa.ab), the precession-nutation matrix (erfa.pnm06a), nutation (erfa.nut06a) and
the obliquity (erfa.obl06); the instants of the 2001 equinoxes and solstices published by the US
Naval Observatory (Data Services, "Earth's Seasons"); Montenbruck & Gill (2000) section 3.3.2 for
the documented accuracy of the low-order series.
"""

import datetime as dt

import erfa
import numpy as np
import pytest
from scipy.optimize import brentq

from ggncs_mb.environment.ephemerides import (
    OBLIQUITY_J2000,
    DE421Ephemeris,
    LowOrderSunMoon,
    seasons_low_order,
)
from ggncs_mb.frames import Epoch

C_LIGHT_AU_DAY = 173.1446326846693


@pytest.fixture(scope="module")
def de421():
    import de421
    from jplephem import Ephemeris

    return Ephemeris(de421)


def apparent_solar_longitude_de421(eph, jd_tt):
    """Apparent geocentric ecliptic longitude of the Sun, true equinox and ecliptic of date, from DE421."""
    emrat = eph.EMRAT
    jd_tdb = jd_tt  # TDB - TT < 2 ms: far below the tolerance of a root in time
    earth = eph.position("earthmoon", jd_tdb) - eph.position("moon", jd_tdb) / (1 + emrat)
    emb_v = eph.position_and_velocity("earthmoon", jd_tdb)[1]
    earth_v = emb_v - eph.position_and_velocity("moon", jd_tdb)[1] / (1 + emrat)
    tau = 0.0
    for _ in range(3):  # light time
        sun = eph.position("sun", jd_tdb - tau)
        rel = (sun - earth).ravel()
        tau = np.linalg.norm(rel) / 149597870.7 / C_LIGHT_AU_DAY
    distance_au = np.linalg.norm(rel) / 149597870.7
    direction = rel / np.linalg.norm(rel)
    v_c = earth_v.ravel() / 86400.0 / 299792.458  # km/day -> fraction of c
    apparent = erfa.ab(direction, v_c, distance_au, np.sqrt(1 - np.dot(v_c, v_c)))
    true_of_date = erfa.pnm06a(2400000.5, jd_tt - 2400000.5) @ apparent
    _dpsi, deps = erfa.nut06a(2400000.5, jd_tt - 2400000.5)
    eps = erfa.obl06(2400000.5, jd_tt - 2400000.5) + deps
    x, y, z = true_of_date
    y_ecl = y * np.cos(eps) + z * np.sin(eps)
    return np.arctan2(y_ecl, x)


def true_season(eph, target_deg, guess_jd):
    def f(jd):
        d = apparent_solar_longitude_de421(eph, jd) - np.radians(target_deg)
        return (d + np.pi) % (2 * np.pi) - np.pi
    return brentq(f, guess_jd - 3, guess_jd + 3, xtol=1e-8)


def jd_tt_to_utc(jd_tt):
    tai = erfa.tttai(2400000.5, jd_tt - 2400000.5)
    utc = erfa.taiutc(*tai)
    y, m, d, hmsf = erfa.d2dtf("UTC", 0, *utc)
    h, mi, s, _ = hmsf.tolist()
    return dt.datetime(int(y), int(m), int(d), int(h), int(mi), int(s))


# USNO: 2001 Mar 20 13:31, Jun 21 07:38, Sep 22 23:04, Dec 21 19:21 UTC
USNO_2001 = {
    "march_equinox": (0, dt.datetime(2001, 3, 20, 13, 31)),
    "june_solstice": (90, dt.datetime(2001, 6, 21, 7, 38)),
    "september_equinox": (180, dt.datetime(2001, 9, 22, 23, 4)),
    "december_solstice": (270, dt.datetime(2001, 12, 21, 19, 21)),
}


def test_seed_test_1_seasons_of_2001(de421):
    low = seasons_low_order(2001)
    for name, (target, usno) in USNO_2001.items():
        true_jd = true_season(de421, target, low[name])
        true_utc = jd_tt_to_utc(true_jd)
        # The DE421 + erfa reference reproduces USNO's published minute.
        assert abs((true_utc - usno).total_seconds()) <= 60, (name, true_utc)
        # The low-order series (M&G 3.3.2, made apparent with aberration and the leading nutation
        # terms) errs by up to about 1 arcmin, i.e. 24 min of the Sun's motion; for 2001 it is off by
        # 2 to 12 min. The bound 15 min is the series' accuracy, not "a few minutes".
        minutes = abs(low[name] - true_jd) * 1440
        assert minutes < 15, (name, minutes)


def test_obliquity_agrees_with_erfa():
    # erfa.obl06 at J2000: the IAU 2006 mean obliquity 84381.406 arcsec; M&G's value is IAU 1976's 84381.448
    assert pytest.approx(erfa.obl80(2451545.0, 0.0), abs=1e-9) == OBLIQUITY_J2000
    assert pytest.approx(erfa.obl06(2451545.0, 0.0), abs=0.05 / 206264.8) == OBLIQUITY_J2000


@pytest.mark.parametrize("body,angle_arcmin,distance", [("sun", 1.0, 2e-4), ("moon", 6.0, 600e3)])
def test_low_order_series_against_de421(body, angle_arcmin, distance):
    epoch = Epoch.from_iso("2001-01-01T00:00:00")
    t = np.linspace(0.0, 2 * 365.25 * 86400.0, 400)
    low = LowOrderSunMoon(epoch).position_I(body, t)
    ref = DE421Ephemeris(epoch).position_I(body, t)
    cos = np.sum(low * ref, axis=1) / np.linalg.norm(low, axis=1) / np.linalg.norm(ref, axis=1)
    angle = np.degrees(np.arccos(np.clip(cos, -1, 1))) * 60
    # M&G 3.3.2: Sun to about 1 arcmin and 0.01-0.1 % in distance (2e-4 relative here); Moon to
    # several arcmin (6 arcmin bound) and about 500 km.
    assert angle.max() < angle_arcmin
    err = np.abs(np.linalg.norm(low, axis=1) - np.linalg.norm(ref, axis=1))
    assert (err / np.linalg.norm(ref, axis=1)).max() < distance if body == "sun" else err.max() < distance


def tdb_of_utc(year, month, day, hour=0, minute=0, second=0.0):
    """TDB two-part JD of a UTC instant by erfa's own chain (UTC -> TAI -> TT -> TDB, the TDB - TT
    series at the geocentre), composed here independently of ggncs_mb.frames.time."""
    utc = erfa.dtf2d("UTC", year, month, day, hour, minute, second)
    tt = erfa.taitt(*erfa.utctai(*utc))
    ut_fraction = (utc[0] - 0.5 + utc[1]) % 1.0  # UT1 ~ UTC: dtdb's diurnal terms are 2 us
    return erfa.tttdb(*tt, erfa.dtdb(*tt, ut_fraction, 0.0, 0.0, 0.0))


def earth_barycentric_km(eph, jd1, jd2):
    return (eph.position("earthmoon", jd1, jd2) - eph.position("moon", jd1, jd2) / (1.0 + eph.EMRAT)).ravel()


def test_de421_relative_positions(de421):
    """Positions relative to the central body against DE421's segments read directly with jplephem
    (the barycentric Sun, Mars system barycentre and Earth-Moon barycentre, the geocentric Moon),
    at the TDB of the epoch, and the Earth -> Sun vector against an independent ephemeris, erfa's
    epv00 (VSOP2000-based; documented 4.6 km worst-case error in the Earth's heliocentric position).
    Tolerance against jplephem: 1 m (the 600 s interpolation errs by 1 mm; the rest is round-off of
    a 2e11 m vector); against epv00: 10 km. Using UTC instead of TDB moves the Earth 2000 km."""
    epoch = Epoch.from_iso("2010-06-01T00:00:00")
    jd1, jd2 = tdb_of_utc(2010, 6, 1)
    sun = de421.position("sun", jd1, jd2).ravel()
    mars = de421.position("mars", jd1, jd2).ravel()
    earth = earth_barycentric_km(de421, jd1, jd2)
    mars_centred = DE421Ephemeris(epoch, "mars")
    earth_centred = DE421Ephemeris(epoch, "earth")
    np.testing.assert_allclose(mars_centred.position_I("sun", 0.0), (sun - mars) * 1e3, rtol=0.0, atol=1.0)
    np.testing.assert_allclose(mars_centred.position_I("earth", 0.0), (earth - mars) * 1e3, rtol=0.0, atol=1.0)
    np.testing.assert_allclose(earth_centred.position_I("sun", 0.0), (sun - earth) * 1e3, rtol=0.0, atol=1.0)
    heliocentric_earth_au = erfa.epv00(jd1, jd2)[0][0]
    au = 149597870700.0
    np.testing.assert_allclose(earth_centred.position_I("sun", 0.0), -heliocentric_earth_au * au, rtol=0.0,
                               atol=10e3)
    assert earth_centred.position_I("moon", np.zeros(4)).shape == (4, 3)


def test_de421_time_argument_is_tdb(de421):
    """The geocentric Moon at 2020-01-01 00:00 UTC, where TDB - UTC = 69.18 s (37 leap seconds +
    32.184 s + 1.6 ms): the Moon moves 1 km/s about the Earth, so a UTC time argument puts it
    ~70 km off. Reference: DE421's geocentric Moon segment read with jplephem at the TDB from
    erfa's chain (see tdb_of_utc). Tolerance 1 m: the interpolation's 1 mm and round-off, 1e-5 of
    the 70 km a wrong time scale makes."""
    epoch = Epoch.from_iso("2020-01-01T00:00:00")
    jd1, jd2 = tdb_of_utc(2020, 1, 1)
    reference = de421.position("moon", jd1, jd2).ravel() * 1e3
    eph = DE421Ephemeris(epoch, "earth")
    for t in (0.0, np.array([0.0])):
        np.testing.assert_allclose(np.reshape(eph.position_I("moon", t), 3), reference, rtol=0.0, atol=1.0)
    utc = erfa.dtf2d("UTC", 2020, 1, 1, 0, 0, 0.0)
    wrong = de421.position("moon", *utc).ravel() * 1e3
    assert np.linalg.norm(wrong - reference) > 50e3  # what the test tells apart


def test_interpolated_single_instants_match_de421_directly():
    # single instants are interpolated between 600 s nodes; arrays go straight to jplephem
    eph = DE421Ephemeris(Epoch.from_iso("2024-03-01T00:00:00"))
    t = np.random.default_rng(3).uniform(0.0, 3 * 86400.0, 50)
    direct = eph.position_I("moon", t)
    single = np.array([eph.position_I("moon", float(x)) for x in t])
    assert np.max(np.linalg.norm(single - direct, axis=1)) < 1e-3  # m: the documented bound
    sun = np.array([eph.position_I("sun", float(x)) for x in t])
    # jplephem resolves its time argument to some 0.5 us, in which the Earth moves 1.5 cm about the
    # Sun: that, not the interpolation, sets the 5 cm bound here
    assert np.max(np.linalg.norm(sun - eph.position_I("sun", t), axis=1)) < 0.05


def apparent_sun_longitude_erfa(jd_tt):
    """Apparent geocentric ecliptic longitude of the Sun (rad, true equinox of date) from erfa alone:
    the Earth and the Sun from erfa.epv00 (not DE421), light time, erfa.ab's aberration, the ICRS
    -> mean ecliptic of date matrix erfa.ecm06 and the nutation in longitude of erfa.nut06a (the
    Sun's latitude is under 1 arcsec, so adding dpsi to the mean longitude is exact to 1e-6 arcsec)."""
    d1, d2 = 2400000.5, jd_tt - 2400000.5
    _, pvb = erfa.epv00(d1, d2)
    tau = 0.0
    for _ in range(3):
        helio, bary = erfa.epv00(d1, d2 - tau)
        rel = (bary[0] - helio[0]) - pvb[0]
        tau = np.linalg.norm(rel) / C_LIGHT_AU_DAY
    distance = np.linalg.norm(rel)
    v = pvb[1] / C_LIGHT_AU_DAY
    x, y, _ = erfa.ecm06(d1, d2) @ erfa.ab(rel / distance, v, distance, np.sqrt(1 - v @ v))
    return np.mod(np.arctan2(y, x) + erfa.nut06a(d1, d2)[0], 2 * np.pi)


def test_apparent_sun_longitude_de421_against_erfa():
    """The library's apparent place of the Sun (DE421, its own aberration formula, erfa's
    precession-nutation matrix) against erfa's independent chain above, over 2001. epv00's Earth
    errs by at most 4.6 km (0.006 arcsec); measured agreement 0.01 arcsec; bound 0.05 arcsec, i.e.
    1.2 s of the Sun's motion (the CLI prints the seasons to the second)."""
    from ggncs_mb.environment.ephemerides import apparent_sun_longitude_de421

    for jd in 2451910.5 + np.linspace(0.0, 365.0, 13):
        diff = (apparent_sun_longitude_de421(jd) - apparent_sun_longitude_erfa(jd) + np.pi) % (2 * np.pi) - np.pi
        assert abs(np.degrees(diff) * 3600) < 0.05, (jd, np.degrees(diff) * 3600)


def test_env_sun_de421_prints_the_2001_seasons_to_the_second(tmp_path, capsys):
    """`ggncs env sun --ephemeris de421`: each DE421 instant printed to the second is (a) within
    30 s of USNO's published minute (USNO rounds to the minute) and (b) within 2 s of the root of
    erfa's independent apparent longitude (0.05 arcsec = 1.2 s, plus the printed second's rounding);
    the low-order instants beside them are the seed's series (within 15 min, its accuracy)."""
    from ggncs_mb.cli import main

    assert main(["env", "sun", "--year", "2001", "--ephemeris", "de421", "-o", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    labels = {"march_equinox": "March equinox", "june_solstice": "June solstice",
              "september_equinox": "September equinox", "december_solstice": "December solstice"}
    low = seasons_low_order(2001)
    for name, (target, usno) in USNO_2001.items():
        line = next(ln for ln in lines if ln.startswith(labels[name]))
        fields = line[len(labels[name]):].split()
        precise = dt.datetime.fromisoformat(f"{fields[0]}T{fields[1]}")
        low_order = dt.datetime.fromisoformat(f"{fields[3]}T{fields[4]}")
        assert abs((precise - usno).total_seconds()) <= 30, (name, precise)

        def offset(jd, target=target):
            return (apparent_sun_longitude_erfa(jd) - np.radians(target) + np.pi) % (2 * np.pi) - np.pi

        reference = jd_tt_to_utc(brentq(offset, low[name] - 1.0, low[name] + 1.0, xtol=1e-9))
        assert abs((precise - reference).total_seconds()) <= 2, (name, precise, reference)
        assert abs((low_order - precise).total_seconds()) < 15 * 60
    # DE421 spans 1900-2050: a year outside is refused (exit 2), with nothing written
    assert main(["env", "sun", "--year", "2100", "--ephemeris", "de421", "-o", str(tmp_path / "late")]) == 2
    assert not (tmp_path / "late").exists()
