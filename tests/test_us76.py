"""Tests of the U.S. Standard Atmosphere 1976 (``pytest -q -s tests/test_us76.py`` shows the timings).

Reference documents (quoted as [TR459], [BOOK] below):

[TR459]  R. A. Minzner et al., "Defining Constants, Equations, and Abbreviated Tables of the 1975 U.S.
         Standard Atmosphere", NASA TR R-459, May 1976, https://ntrs.nasa.gov/citations/19760017709 .
         This is the defining report of the model published as "U.S. Standard Atmosphere, 1976"
         (same constants and equations).  Values below were read from the scanned report (tables 9,
         12, 13, 14, 15) and checked digit by digit against the page images.
[BOOK]   U.S. Standard Atmosphere, 1976, NOAA-S/T 76-1562 / NASA-TM-X-74335,
         https://ntrs.nasa.gov/citations/19770009539 .  The book itself was not available here; its
         values are taken from published transcriptions, named at each use, and agree with [TR459]
         wherever both exist.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ggncs_mb.environment import us76
from ggncs_mb.environment.us76 import M0, R0, USStandardAtmosphere1976

ATM = USStandardAtmosphere1976()
CSV_PATH = Path(__file__).resolve().parent / "data" / "environment-data" / "USStandardAtmosphere1976.csv"


def half_unit_rel(printed: str) -> float:
    """Relative half unit in the last printed digit of a number written in the reference, e.g. '2.076e-9'."""
    mantissa = printed.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0**-decimals / abs(float(mantissa))


def geometric(h_geopotential_m: np.ndarray) -> np.ndarray:
    """Geometric altitude (m) from geopotential altitude (m'), inverse of eq. 18."""
    return R0 * h_geopotential_m / (R0 - h_geopotential_m)


# ==============================================================================================
# 1. The shared published table, -5 km to 86 km every 500 m (temperature and density)
# ==============================================================================================
def read_shared_table() -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Altitude, temperature, density columns and the printed density strings of the shared CSV."""
    lines = CSV_PATH.read_text().strip().splitlines()
    assert lines[0].split(",") == ["Altitude", "Temperature", "Density"]
    rows = [line.split(",") for line in lines[2:]]  # two header rows
    alt, temp, rho = (np.array([float(r[i]) for r in rows]) for i in range(3))
    return alt, temp, rho, [r[2] for r in rows]


def test_shared_table_is_indexed_by_geopotential_altitude() -> None:
    """The CSV's altitude column is geopotential altitude H (m'), not geometric altitude.

    Evidence: T = 216.650 K exactly at 11000 (the tropopause is at H = 11 km', Z = 11.019 km) and the
    density there is the standard's value at H = 11 km' ([TR459] table 9: 3.639178e-1 kg/m^3); at
    geometric 11 km the standard gives 0.3648 kg/m^3.  All comparisons below convert H to Z.
    """
    alt, temp, rho, _ = read_shared_table()
    i = int(np.flatnonzero(alt == 11000.0)[0])
    assert temp[i] == 216.65
    assert rho[i] == pytest.approx(0.3639178, rel=2e-6)
    assert ATM.density(11000.0) == pytest.approx(0.36480, rel=1e-4)
    assert alt[0] == -5000.0 and alt[-1] == 86000.0 and np.all(np.diff(alt) == 500.0)


def test_shared_table_below_86km() -> None:
    """Density and temperature vs the shared CSV (source: Basilisk supportData, "tabulated from the 1976
    standard by a public calculator", see tests/data/environment-data/README.md).

    The CSV prints 6 significant figures.  Temperature: its column is the molecular-scale temperature
    T_M, since it ignores the M/M0 correction between 80 and 86 km exactly like the standard's own
    printed tables ([TR459] p. 17: "these values of M/M0 were not included in the program used for
    computing the tables of this Standard below 86 km"), so T_M must agree to half a unit of the
    printed digit, and kinetic T equals T_M * M/M0 (0 to -0.042 %).
    Density: the CSV's sixth digit is itself uncertain by one unit - at the layer bases where the
    standard prints 7 digits ([TR459] table 9) the CSV differs from it by up to 1 unit (20 km':
    CSV 0.0880349, standard 8.803480e-2) - so the tolerance is 1.5 units of the sixth digit
    (observed maximum 1.09 units, 3.8e-6 relative; the implementation itself matches table 9 to
    within one unit of the seventh digit, see test_layer_bases_table9).
    """
    alt, temp, rho, rho_str = read_shared_table()
    inside = alt <= 84852.0  # the standard's lower part ends at H = 84.852 km' (Z = 86 km)
    z = geometric(alt[inside])
    p = ATM.properties(z)
    t_unit = np.array([0.5 * 10.0 ** (math.floor(math.log10(t)) - 5) for t in temp[inside]])
    assert np.all(np.abs(p.molecular_scale_temperature - temp[inside]) <= t_unit)
    ratio = p.temperature / temp[inside]
    assert np.all(ratio[z < 80000.0] == pytest.approx(1.0, abs=1e-12))
    assert np.all((ratio <= 1.0 + 1e-12) & (ratio >= 1.0 - 4.3e-4))
    rel_err = np.abs(p.density / rho[inside] - 1.0)
    sixth_digit_rel = np.array([2.0 * half_unit_rel(f"{float(s):.5e}") for s in np.array(rho_str)[inside]])
    worst = float(np.max(rel_err / sixth_digit_rel))
    print(f"\n[CSV] density: max |rel err| = {rel_err.max():.2e} = {worst:.2f} units of the 6th digit")
    assert worst <= 1.5


def test_shared_table_rows_beyond_the_lower_atmosphere() -> None:
    """The last three CSV rows (H = 85, 85.5, 86 km' = Z 86.15-87.18 km) are outside the standard's
    lower part; the calculator simply continued the isothermal T_M = 186.946 K layer with M = M0.
    The standard defines these altitudes by the diffusion model, in which M decreases from 28.952
    to 28.946 kg/kmol, so T_M = T M0/M is 0.004-0.040 K above 186.946 K, and densities are within
    3e-5 of that extrapolation; the tolerances (0.05 K, 5e-5) are for that model difference, not for
    the table's precision.
    """
    alt, temp, rho, _ = read_shared_table()
    beyond = alt > 84852.0
    p = ATM.properties(geometric(alt[beyond]))
    assert np.all(np.abs(p.molecular_scale_temperature - temp[beyond]) < 0.05)
    assert np.all(np.abs(p.density / rho[beyond] - 1.0) < 5e-5)


def test_layer_bases_table9() -> None:
    """[TR459] table 9 (7 significant figures) at the base of each layer, H = 0 ... 84.852 km'.

    Tolerance: one unit of the 7th printed digit (the 1976 computation's last digit; observed at most
    0.52 units, 3.6e-7 relative at 47 km').  Pressures printed in mbar are converted to Pa.
    """
    h = np.array([0.0, 11.0, 20.0, 32.0, 47.0, 51.0, 71.0, 84.852]) * 1000.0
    t_m = [288.150, 216.650, 216.650, 228.650, 270.650, 270.650, 214.650, 186.946]
    p_mbar = ["1.013250e3", "2.263206e2", "5.474889e1", "8.680187e0", "1.109063e0", "6.693887e-1", "3.956420e-2",
              "3.733836e-3"]  # fmt: skip
    rho = ["1.224999e0", "3.639178e-1", "8.803480e-2", "1.322500e-2", "1.427532e-3", "8.616049e-4", "6.421099e-5",
           "6.957879e-6"]  # fmt: skip
    p = ATM.properties(geometric(h))
    assert np.all(np.abs(p.molecular_scale_temperature - t_m) <= 0.0005)
    assert p.temperature[-1] == pytest.approx(186.867, abs=0.0005)  # kinetic T at 86 km, table 9
    for i in range(h.size):
        assert p.pressure[i] == pytest.approx(float(p_mbar[i]) * 100.0, rel=2.0 * half_unit_rel(p_mbar[i]))
        assert p.density[i] == pytest.approx(float(rho[i]), rel=2.0 * half_unit_rel(rho[i]))


def test_speed_of_sound_below_86km() -> None:
    """Speed of sound, eq. 54, vs printed tables (2 decimals, tolerance half a unit = 0.005 m/s).

    Geometric altitudes 0.5-85 km: [BOOK] table III as transcribed in poliastro's tests
    (poliastro/tests/tests_earth/tests_atmosphere/test_coesa76.py, "data directly taken from
    table-III COESA76 report").  Layer bases 11-51 km': [TR459] table 12.  ([TR459] table 12 prints
    340.30 at sea level, 293.71 at 71 km' and 274.04 at 86 km, which disagree with its own eq. 54 by
    0.006-0.06 m/s - the last one uses kinetic instead of molecular-scale temperature - whereas the
    book's 340.29 m/s sea-level value agrees with eq. 54; those three are not used.)
    """
    z_book = np.array([0.5, 10.0, 24.0, 41.0, 50.0, 67.0, 85.0]) * 1000.0
    cs_book = [338.37, 299.53, 297.72, 318.94, 329.80, 302.57, 275.52]
    assert np.all(np.abs(ATM.speed_of_sound(z_book) - cs_book) <= 0.005)
    assert ATM.speed_of_sound(0.0) == pytest.approx(340.29, abs=0.005)
    h_tr = np.array([11.0, 20.0, 32.0, 47.0, 51.0]) * 1000.0
    assert np.all(np.abs(ATM.speed_of_sound(geometric(h_tr)) - [295.07, 295.07, 303.13, 329.80, 329.80]) <= 0.005)


# ==============================================================================================
# 2. Published values of the standard above 86 km
# ==============================================================================================
# [TR459] table 13 (T, T_M, P [mbar], rho), table 14 (N, M) at 14 geometric altitudes (km).
TABLE13 = {
    86: ("186.87", "186.95", "3.7338e-3", "6.958e-6", "1.447e20", "28.95"),
    91: ("186.87", "187.36", "1.5380e-3", "2.860e-6", "5.962e19", "28.89"),
    110: ("240.00", "254.93", "7.1040e-5", "9.708e-8", "2.144e18", "27.27"),
    120: ("360.00", "397.91", "2.5382e-5", "2.222e-8", "5.107e17", "26.20"),
    150: ("634.39", "762.34", "4.5421e-6", "2.076e-9", "5.186e16", "24.10"),
    200: ("854.56", "1161.84", "8.4732e-7", "2.541e-10", "7.182e15", "21.30"),
    300: ("976.01", "1594.82", "8.7699e-8", "1.916e-11", "6.508e14", "17.73"),
    400: ("995.83", "1804.53", "1.4517e-8", "2.802e-12", "1.056e14", "15.98"),  # M: see note below
    500: ("999.24", "2019.70", "3.0234e-9", "5.215e-13", "2.192e13", "14.33"),
    600: ("999.85", "2517.13", "8.2126e-10", "1.137e-13", "5.949e12", "11.51"),
    700: ("999.97", "3621.33", "3.1907e-10", "3.069e-14", "2.311e12", "8.00"),
    800: ("999.99", "5225.13", "1.7036e-10", "1.136e-14", "1.234e12", "5.54"),
    900: ("1000.00", "6577.15", "1.0873e-10", "5.759e-15", "7.876e11", "4.40"),
    1000: ("1000.00", "7351.17", "7.5137e-11", "3.561e-15", "5.442e11", "3.94"),
}
# [TR459] table 15: n(N2), n(O), n(O2), n(Ar), n(He), n(H) in m^-3 (None: not defined below 150 km).
TABLE15 = {
    86: ("1.130e20", "8.600e16", "3.031e19", "1.351e18", "7.582e14", None),
    91: ("4.643e19", "2.953e17", "1.234e19", "5.478e17", "3.419e14", None),
    110: ("1.641e18", "2.302e17", "2.621e17", "1.046e16", "5.821e13", None),
    120: ("3.726e17", "9.274e16", "4.395e16", "1.366e15", "3.888e13", None),
    150: ("3.124e16", "1.780e16", "2.750e15", "5.000e13", "2.106e13", "3.767e11"),
    200: ("2.925e15", "4.050e15", "1.918e14", "1.938e12", "1.310e13", "1.630e11"),
    300: ("9.593e13", "5.433e14", "3.942e12", "1.568e10", "7.566e12", "1.049e11"),
    400: ("4.669e12", "9.584e13", "1.252e11", "2.124e8", "4.868e12", "8.961e10"),
    500: ("2.592e11", "1.836e13", "4.607e9", "3.446e6", "3.215e12", "8.000e10"),
    600: ("1.575e10", "3.707e12", "1.880e8", "6.351e4", "2.154e12", "7.231e10"),
    700: ("1.038e9", "7.840e11", "8.410e6", "1.313e3", "1.461e12", "6.556e10"),
    800: ("7.377e7", "1.732e11", "4.105e5", "3.027e1", "1.001e12", "5.961e10"),
    900: ("5.641e6", "3.989e10", "2.177e4", "7.742e-1", "6.933e11", "5.434e10"),
    # n(H) at 1000 km is printed "4.067 +10" in [TR459], which contradicts its own profile (5.434e10 at
    # 900 km, scale height ~1000 km); [BOOK] table VIII has 4.967e10 (transcription in rayference/ussa1976
    # tests/test_core.py), used here.
    1000: ("4.626e5", "9.562e9", "1.251e3", "2.188e-2", "4.850e11", "4.967e10"),
}
# Note: [TR459] table 14 prints M = 15.93 at 400 km, contradicting its own table 13 (T M0 / T_M =
# 995.83 * 28.9644 / 1804.53 = 15.984) and rho N_A / N = 15.979; [BOOK] table I has 15.98 (COESA.jl
# transcription), used here.
P_FLOOR = 1.0e-4  # see test_table13_pressure
UNITS_4FIG = 1.25  # tolerance in units of the last printed figure for 4-figure values, see below


def within_printed(value: float, printed: str, units: float = UNITS_4FIG) -> bool:
    """True if value agrees with the printed number to ``units`` units of its last printed digit."""
    return abs(value / float(printed) - 1.0) <= units * 2.0 * half_unit_rel(printed)


@pytest.mark.parametrize("z_km", sorted(TABLE13))
def test_table13_temperature_density_weight(z_km: int) -> None:
    """T (2 decimals: half a unit, 0.005 K), and rho, N, M ([TR459] tables 13, 14, 4 significant
    figures).  The 1975 computation behind the tables carries its own numerical noise of ~1e-4 (its
    two printings differ by up to 5.7e-5 in pressure, and the residuals below scatter in sign with
    altitude), so 4-figure values are required to agree to 1.25 units of the last figure (at most
    1.25e-3 relative, typically 1e-4).  Observed: rho <= 0.63 units (400 km, +2.3e-4), N <= 0.73
    (900 km), M <= 0.45.  T_M (= T M0 / M, printed to 5-6 figures) checks M more finely: tolerance
    5e-5 relative (observed <= 3.3e-5).
    """
    t, t_m, _, rho, n_tot, m = TABLE13[z_km]
    p = ATM.properties(z_km * 1000.0)
    assert abs(p.temperature - float(t)) <= 0.005
    assert within_printed(p.density, rho)
    assert within_printed(p.number_density, n_tot)
    assert within_printed(p.mean_molecular_weight, m)
    assert p.molecular_scale_temperature == pytest.approx(float(t_m), rel=5e-5)


@pytest.mark.parametrize("z_km", sorted(TABLE13))
def test_table13_pressure(z_km: int) -> None:
    """Pressure vs [TR459] table 13 (5 figures, mbar).  The standard's two printings disagree in the fifth
    figure by up to 5.7e-5 (e.g. 300 km: 8.7699e-8 mbar in [TR459], 8.7704e-6 Pa in [BOOK] table I;
    1000 km: 7.5137 vs 7.5138), so the fifth digit is not reproducible and the tolerance is
    max(half unit, 1e-4).  Observed residual <= 5.1e-5.
    """
    p_mbar = TABLE13[z_km][2]
    tol = max(half_unit_rel(p_mbar), P_FLOOR)
    assert ATM.pressure(z_km * 1000.0) == pytest.approx(float(p_mbar) * 100.0, rel=tol)


@pytest.mark.parametrize("z_km", sorted(TABLE15))
def test_table15_number_densities(z_km: int) -> None:
    """Species number densities vs [TR459] table 15 (4 figures), 1.25 units of the last figure (see
    test_table13_temperature_density_weight).  Observed, in units of the last figure: N2 <= 0.51,
    O <= 0.74, O2 <= 0.50, Ar <= 0.65, He <= 0.65, H <= 1.09 (600 km, -1.5e-4; n(H) is 0.3-1.1 units
    low at 600-1000 km, where it depends only on the hydrostatic tau integral of eq. 40 - no
    equation choice was found that removes this; including the flux term makes it 0.2-0.3 % worse).
    These values exercise every part of the diffusion model: N2 (M0 to 100 km), O and O2 (N2
    background, transport terms), Ar and He (N2+O+O2 background, He thermal diffusion), H (escape
    flux below 500 km).
    """
    p = ATM.properties(z_km * 1000.0)
    got = (p.n_N2, p.n_O, p.n_O2, p.n_Ar, p.n_He, p.n_H)
    for name, value, printed in zip(us76.SPECIES, got, TABLE15[z_km], strict=True):
        if printed is None:
            assert value == 0.0, name
        else:
            assert within_printed(value, printed), (name, value, printed)


def test_book_table1_pressure_and_molecular_weight_86_to_1000km() -> None:
    """Pressure and M at 87 altitudes, [BOOK] table I, as transcribed in COESA.jl (D. Matz, MIT licence;
    Fortran port by J. Williams, coesa_module, "based on Regan"), cross-checked against [TR459] where
    both exist.  M: half a unit of the printed 4th figure (observed <= 0.98 of it).  P: tolerance 2e-4
    (observed <= 7.9e-5 everywhere except 290 km, +1.5e-4, where the transcribed 1.0683e-5 Pa is
    off the otherwise smooth 280-300 km profile; could not be checked against the book).
    """
    z = [86, 87, 88, 89, 90, 91, 93, 95, 97, 99, 101, 103, 105, 107, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118,
         119, 120, 125, 130, 135, 140, 145, 150, 160, 170, 180, 190, 200, 210, 220, 230, 240, 250, 260, 270, 280, 290,
         300, 310, 320, 330, 340, 350, 360, 370, 380, 390, 400, 410, 420, 430, 440, 450, 460, 470, 480, 490, 500, 525,
         550, 575, 600, 625, 650, 675, 700, 725, 750, 775, 800, 825, 850, 875, 900, 925, 950, 975, 1000]  # fmt: skip
    p_pa = [3.7338e-1, 3.1259e-1, 2.6173e-1, 2.1919e-1, 1.8359e-1, 1.5381e-1, 1.0801e-1, 7.5966e-2, 5.3571e-2,
            3.7948e-2, 2.7192e-2, 1.9742e-2, 1.4477e-2, 1.0751e-2, 8.1142e-3, 7.1042e-3, 6.2614e-3, 5.5547e-3,
            4.9570e-3, 4.4473e-3, 4.0096e-3, 3.6312e-3, 3.3022e-3, 3.0144e-3, 2.7615e-3, 2.5382e-3, 1.7354e-3,
            1.2505e-3, 9.3568e-4, 7.2028e-4, 5.6691e-4, 4.5422e-4, 3.0395e-4, 2.1210e-4, 1.5271e-4, 1.1266e-4,
            8.4736e-5, 6.4756e-5, 5.0149e-5, 3.9276e-5, 3.1059e-5, 2.4767e-5, 1.9894e-5, 1.6083e-5, 1.3076e-5,
            1.0683e-5, 8.7704e-6, 7.2285e-6, 5.9796e-6, 4.9630e-6, 4.1320e-6, 3.4498e-6, 2.8878e-6, 2.4234e-6,
            2.0384e-6, 1.7184e-6, 1.4518e-6, 1.2291e-6, 1.0427e-6, 8.8645e-7, 7.5517e-7, 6.4468e-7, 5.5155e-7,
            4.7292e-7, 4.0642e-7, 3.5011e-7, 3.0236e-7, 2.1200e-7, 1.5137e-7, 1.1028e-7, 8.2130e-8, 6.2601e-8,
            4.8865e-8, 3.9048e-8, 3.1908e-8, 2.6611e-8, 2.2599e-8, 1.9493e-8, 1.7036e-8, 1.5051e-8, 1.3415e-8,
            1.2043e-8, 1.0873e-8, 9.8635e-9, 8.9816e-9, 8.2043e-9, 7.5138e-9]  # fmt: skip
    m = [28.95, 28.95, 28.94, 28.93, 28.91, 28.89, 28.82, 28.73, 28.62, 28.48, 28.30, 28.10, 27.88, 27.64, 27.39, 27.27,
         27.14, 27.02, 26.90, 26.79, 26.68, 26.58, 26.48, 26.38, 26.29, 26.20, 25.80, 25.44, 25.09, 24.75, 24.42, 24.10,
         23.49, 22.90, 22.34, 21.81, 21.30, 20.83, 20.37, 19.95, 19.56, 19.19, 18.85, 18.53, 18.24, 17.97, 17.73, 17.50,
         17.29, 17.09, 16.91, 16.74, 16.57, 16.42, 16.27, 16.13, 15.98, 15.84, 15.70, 15.55, 15.40, 15.25, 15.08, 14.91,
         14.73, 14.54, 14.33, 13.76, 13.09, 12.34, 11.51, 10.62, 9.72, 8.83, 8.00, 7.24, 6.58, 6.01, 5.54, 5.16, 4.85,
         4.60, 4.40, 4.25, 4.12, 4.02, 3.94]  # fmt: skip
    p = ATM.properties(np.array(z) * 1000.0)
    assert np.all(np.abs(p.mean_molecular_weight - np.array(m)) <= 0.005)
    rel = np.abs(p.pressure / np.array(p_pa) - 1.0)
    print(f"\n[BOOK table I] max |rel err| P = {rel.max():.2e} at {z[int(np.argmax(rel))]} km")
    assert np.all(rel <= 2e-4)


def test_book_values_at_90_and_100km() -> None:
    """[BOOK] table I / table VIII at 90 and 100 km (not in [TR459]'s abbreviated tables).
    T, P, rho: 90 km (186.87 K, 0.18359 Pa, 3.416e-6 kg/m^3) and 100 km (195.08 K, 3.2011e-2 Pa,
    5.604e-7 kg/m^3) as used by S. Pietrobon's UASA2000 (pdas.com, uasa2000.dpr) and COESA.jl;
    number densities from [BOOK] table VIII as transcribed in rayference/ussa1976's tests.
    Tolerance: half a unit of the printed last digit (1e-4 floor for 5-figure pressures); observed
    <= 0.93 of it (O2 at 90 km).
    """
    book = {
        90: ("186.87", "1.8359e-1", "3.416e-6", ("5.547e19", "2.443e17", "1.479e19", "6.574e17", "3.976e14")),
        100: ("195.08", "3.2011e-2", "5.604e-7", ("9.210e18", "4.298e17", "2.151e18", "9.501e16", "1.133e14")),
    }
    for z_km, (t, pres, rho, species) in book.items():
        p = ATM.properties(z_km * 1000.0)
        assert abs(p.temperature - float(t)) <= 0.005
        assert p.pressure == pytest.approx(float(pres), rel=max(half_unit_rel(pres), P_FLOOR))
        assert p.density == pytest.approx(float(rho), rel=half_unit_rel(rho))
        for value, printed in zip((p.n_N2, p.n_O, p.n_O2, p.n_Ar, p.n_He), species, strict=True):
            assert value == pytest.approx(float(printed), rel=half_unit_rel(printed))


def test_hydrogen_flux_neglected_above_500km_as_the_standard_does() -> None:
    """[TR459] p. 29: above 500 km the flux integral of eq. 39 "can be neglected".  The published n(H)
    confirm that the tables were computed that way: with the neglect the residuals at 600-1000 km are
    <= 1.8e-4; keeping the flux term would lower n(H) by 0.2-0.3 %, i.e. 4-7 printed units.
    """
    tab = us76._upper_table()
    z = tab.nodes_z
    sel = z >= us76.Z11
    zz, n_bg = z[sel], tab.nodes_n[:5, sel].sum(axis=0)
    t, _ = us76._temperature_upper(zz, len(us76._BREAKS) - 2)
    tau = us76._cumulative_integral(us76._gravity(zz) * us76._MI[5] / (us76.R_STAR * t), tab.step)
    d_h = us76._A_DIFF[5] / n_bg * (t / 273.15) ** us76._B_DIFF[5]
    flux = us76._cumulative_integral(us76.PHI_H / d_h * (t / t[0]) ** 0.75 * np.exp(tau), tab.step)
    with_flux = (us76.N_H11 - flux) * (t[0] / t) ** 0.75 * np.exp(-tau)
    for z_km in (600, 700, 800, 900, 1000):
        i = int(np.argmin(np.abs(zz - z_km * 1000.0)))
        published = float(TABLE15[z_km][5])
        assert abs(tab.nodes_n[5, sel][i] / published - 1.0) < 2e-4
        assert with_flux[i] / published - 1.0 < -1.5e-3


# ==============================================================================================
# 3. Cross-check against the independent ussa1976 package (tests only)
# ==============================================================================================
@pytest.fixture(scope="module")
def ussa() -> tuple[np.ndarray, object]:
    ussa1976 = pytest.importorskip("ussa1976")
    z = np.concatenate([np.arange(0.0, 86000.0, 250.0), np.arange(87000.0, 1000001.0, 1000.0)])
    return z, ussa1976.compute(z=z, variables=["t", "p", "rho", "n"])


def test_ussa1976_below_86km(ussa: tuple[np.ndarray, object]) -> None:
    """Below 86 km both implement the same closed form.  Observed: T_M identical (ussa1976 does not
    apply the M/M0 correction to T, so its t equals our T_M); P and rho differ by <= 1.1e-5 because
    ussa1976 uses M0 = 28.964425 (the composition sum) instead of the defining 28.9644 (8.7e-7
    relative, amplified by the hydrostatic exponent up to ~12 at 86 km).  Tolerance 2e-5.
    """
    z, ds = ussa
    low = z < 86000.0
    p = ATM.properties(z[low])
    assert np.allclose(p.molecular_scale_temperature, ds.t.values[low], rtol=1e-12)
    assert np.allclose(p.pressure, ds.p.values[low], rtol=2e-5, atol=0)
    assert np.allclose(p.density, ds.rho.values[low], rtol=2e-5, atol=0)


def test_ussa1976_above_86km(ussa: tuple[np.ndarray, object]) -> None:
    """Above 86 km.  Temperature is analytic in both (observed <= 1.1e-6).  N2, O2, He follow the
    same equations; the observed differences (<= 1.9e-3, 1.9e-3, 2.3e-3) come from ussa1976's
    coarse grid (100 m trapezoid to 150 km, 100 log-spaced points above) and log-linear
    interpolation: tolerance 3e-3.  Ar: ussa1976 takes M = M(N2) above 100 km instead of the
    N2+O+O2 mixture ([TR459] p. 26): observed 5.0e-3, tolerance 6e-3.  O (and through it rho, P):
    ussa1976 uses M(N2) instead of M0 for the O background below 100 km, giving O 6.7 % high above
    100 km (its own test allows 10 %); integrating the standard's equations with that substitution
    reproduces ussa1976's O to < 7e-4.  Tolerance for O, rho, P: 7.5 %.  The next test shows that
    it is ussa1976, not this module, that departs from the published values.
    """
    z, ds = ussa
    up = z >= 86000.0
    p = ATM.properties(z[up])
    rel = {name: np.max(np.abs(ours / ds[var].sel(s=s).values[up] - 1.0)) if s else
           np.max(np.abs(ours / ds[var].values[up] - 1.0))
           for name, ours, var, s in [("T", p.temperature, "t", None), ("P", p.pressure, "p", None),
                                      ("rho", p.density, "rho", None), ("N2", p.n_N2, "n", "N2"),
                                      ("O", p.n_O, "n", "O"), ("O2", p.n_O2, "n", "O2"), ("Ar", p.n_Ar, "n", "Ar"),
                                      ("He", p.n_He, "n", "He")]}  # fmt: skip
    print("\n[ussa1976] max |rel diff| above 86 km: " + ", ".join(f"{k} {v:.1e}" for k, v in rel.items()))
    limits = {"T": 2e-6, "N2": 3e-3, "O2": 3e-3, "He": 3e-3, "Ar": 6e-3, "O": 0.075, "rho": 0.075, "P": 0.075}
    for name, limit in limits.items():
        assert rel[name] <= limit, (name, rel[name])


def test_ussa1976_is_further_from_the_published_values(ussa: tuple[np.ndarray, object]) -> None:
    """At the [TR459] table 13/15 altitudes above 100 km, ussa1976's O and rho are farther from the
    published values than ours (which are within the printed rounding), so the large O/rho tolerance
    of the cross-check reflects the other implementation."""
    ussa1976 = pytest.importorskip("ussa1976")
    z_km = [110, 120, 150, 200, 300, 400, 500, 600, 700, 800, 900, 1000]
    ds = ussa1976.compute(z=np.array(z_km) * 1000.0, variables=["rho", "n"])
    p = ATM.properties(np.array(z_km) * 1000.0)
    pub_o = np.array([float(TABLE15[k][1]) for k in z_km])
    pub_rho = np.array([float(TABLE13[k][3]) for k in z_km])
    assert np.all(np.abs(ds.n.sel(s="O").values / pub_o - 1) > np.abs(p.n_O / pub_o - 1))
    assert np.all(np.abs(ds.rho.values / pub_rho - 1) > np.abs(p.density / pub_rho - 1))


# ==============================================================================================
# 4. Continuity, monotonicity, accuracy of the tabulation, interface
# ==============================================================================================
AtmosphereFields = ("temperature", "pressure", "density", "speed_of_sound", "mean_molecular_weight",
                    "number_density", "n_N2", "n_O", "n_O2", "n_Ar", "n_He", "n_H")  # fmt: skip


@pytest.mark.parametrize("h_base", [11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0])
def test_continuity_lower_layer_boundaries(h_base: float) -> None:
    """T, P, rho continuous across the layer bases below 86 km: 1e-9 relative at +-1 um (the real
    change over 2 um is < 4e-10 of the value)."""
    z = float(geometric(np.array(h_base)))
    below, above = ATM.properties(z - 1e-6), ATM.properties(z + 1e-6)
    for field in ("temperature", "pressure", "density", "speed_of_sound"):
        assert getattr(above, field) == pytest.approx(getattr(below, field), rel=1e-9), field


@pytest.mark.parametrize("z_km", [80.0, 80.5, 83.0, 91.0, 95.0, 97.0, 100.0, 110.0, 115.0, 120.0, 500.0])
def test_continuity_upper_breakpoints(z_km: float) -> None:
    """All quantities continuous at the M/M0 table points and the breakpoints of the upper model
    (temperature regions, eddy-diffusion region, O transport term, M switch at 100 km, H flux at
    500 km): 1e-8 relative at +-1 um (adjacent table cells meet to rounding; the real change over
    2 um is < 4e-10).  Exception: at 110 km the standard's rounded ellipse constants (T_c, A, a)
    give 239.9997 K instead of T9 = 240 K, a jump of 3e-4 K (1.2e-6) in T and hence in P = N k T,
    and half of it in the speed of sound; those get 2e-6."""
    z = z_km * 1000.0
    below, above = ATM.properties(z - 1e-6), ATM.properties(z + 1e-6)
    t_dependent = ("temperature", "pressure", "speed_of_sound", "molecular_scale_temperature")
    for field in AtmosphereFields:
        b, a = getattr(below, field), getattr(above, field)
        if not math.isnan(b):
            tol = 2e-6 if z_km == 110.0 and field in t_dependent else 1e-8
            assert a == pytest.approx(b, rel=tol), field
    if z_km == 110.0:
        assert below.temperature == pytest.approx(239.9997, abs=5e-5) and above.temperature == pytest.approx(240.0)


def test_hydrogen_appears_at_150km() -> None:
    """n(H) is defined from 150 km ([TR459] p. 28) and zero below, so N and rho step up there by
    exactly n(H) (7.3e-6 and 3e-7 relative): the standard's own discontinuity."""
    below, above = ATM.properties(150000.0 - 1e-6), ATM.properties(150000.0)
    assert below.n_H == 0.0 and above.n_H == pytest.approx(3.767e11, rel=2.0 * half_unit_rel("3.767e11"))
    assert above.number_density - below.number_density == pytest.approx(above.n_H, rel=1e-4)
    assert above.density / below.density - 1.0 == pytest.approx(above.n_H * 1.00797 / us76.N_AVOGADRO / below.density,
                                                                rel=0.3)  # fmt: skip


def test_continuity_at_86km() -> None:
    """At 86 km the model switches from the closed form to the diffusion model.  The standard's lower
    part ends at H = 84.852 km', i.e. Z = 85999.953 m, and the upper part starts at Z = 86 km with
    the same values (appendix A), so the standard itself has a 4.7 cm altitude offset there: P, rho
    and N jump by 8e-6 to 1.1e-5.  T jumps by 1e-4 K (5e-7) because M/M0 is printed as 0.999579
    (T7 = 186.8673 K corresponds to 0.9995788).  T/M and hence the speed of sound are continuous."""
    below, above = ATM.properties(86000.0 - 1e-6), ATM.properties(86000.0)
    assert above.temperature == pytest.approx(below.temperature, rel=1e-6)
    assert above.mean_molecular_weight == pytest.approx(below.mean_molecular_weight, rel=1e-6)
    assert above.speed_of_sound == pytest.approx(below.speed_of_sound, rel=1e-6)
    for field in ("pressure", "density", "number_density"):
        assert getattr(above, field) == pytest.approx(getattr(below, field), rel=1.5e-5), field
    assert below.temperature == pytest.approx(186.8673, abs=2e-4)


def test_monotone_density_and_pressure() -> None:
    """Density and pressure strictly decrease from -5 km to 1000 km (10 m sampling); T stays positive."""
    z = np.linspace(us76.Z_MIN, us76.Z_MAX, 100501)
    p = ATM.properties(z)
    assert np.all(np.diff(p.density) < 0.0)
    assert np.all(np.diff(p.pressure) < 0.0)
    assert np.all(p.temperature > 180.0)


def test_tabulation_accuracy() -> None:
    """Interpolation + integration error of the 100 m table, far below 0.1 %: the table built with a
    100 m step, evaluated at the mid-points of its cells, against nodal values of a table integrated
    with a 25 m step (mid-points are nodes there).  Observed 1.9e-8 in ln(rho), ln(N), ln(n_i);
    tolerance 1e-6.  The 25 m and 12.5 m integrations agree to 3e-9 (convergence)."""
    fine = us76._upper_table(25.0)
    finer = us76._upper_table(12.5)
    mi = np.asarray(us76._MI)[:, None]

    def logs(tab: us76._UpperTable) -> np.ndarray:
        n = tab.nodes_n
        with np.errstate(divide="ignore"):
            return np.vstack([np.log((n * mi).sum(0) / us76.N_AVOGADRO), np.log(n.sum(0)), np.log(n)])

    ref = logs(fine)
    ref_finer = logs(finer)[:, ::2]
    finite = np.isfinite(ref)
    assert np.max(np.abs(ref[finite] - ref_finer[finite])) < 1e-8
    mid = us76._upper_table().nodes_z[:-1] + 50.0
    idx = np.searchsorted(fine.nodes_z, mid)
    assert np.allclose(fine.nodes_z[idx], mid)
    est = np.vstack(USStandardAtmosphere1976._upper_eval(mid, tuple(range(8))))
    ok = finite[:, idx]
    err = np.max(np.abs(est[ok] - ref[:, idx][ok]))
    print(f"\n[table] max interpolation+integration error in ln(quantity): {err:.1e}")
    assert err < 1e-6


def test_consistency_relations() -> None:
    """P = N k T, rho = sum(n_i M_i)/N_A, M = rho N_A / N and T_M = T M0/M hold at all altitudes.
    P = N k T to 3e-6 only: below 86 km N comes from eq. 41, N = N_A P / (R* T), and the standard's
    defined constants satisfy k N_A = R* only to 2.3e-6; above 86 km P = N k T exactly (eq. 33c)."""
    z = np.concatenate([np.linspace(-5000.0, 85999.0, 50), np.linspace(86000.0, 1e6, 200)])
    p = ATM.properties(z)
    assert pytest.approx(2.29e-6, abs=1e-8) == us76.K_BOLTZMANN * us76.N_AVOGADRO / us76.R_STAR - 1.0
    assert np.allclose(p.pressure, p.number_density * us76.K_BOLTZMANN * p.temperature, rtol=3e-6, atol=0)
    assert np.allclose(p.mean_molecular_weight, p.density * us76.N_AVOGADRO / p.number_density, rtol=1e-6)
    assert np.allclose(p.molecular_scale_temperature, p.temperature * M0 / p.mean_molecular_weight, rtol=1e-12)
    up = z >= 86000.0
    n = np.vstack([p.n_N2, p.n_O, p.n_O2, p.n_Ar, p.n_He, p.n_H])[:, up]
    assert np.allclose(n.sum(0), p.number_density[up], rtol=1e-7)
    assert np.allclose((n * np.asarray(us76._MI)[:, None]).sum(0) / us76.N_AVOGADRO, p.density[up], rtol=1e-7)
    assert np.all(np.isnan(p.n_O[~up]))


def test_speed_of_sound_above_86km_is_the_documented_extrapolation() -> None:
    """Above 86 km the module returns sqrt(1.4 R* T / M) with the local M (documented choice)."""
    p = ATM.properties(np.array([90e3, 300e3, 1000e3]))
    assert np.allclose(p.speed_of_sound, np.sqrt(1.4 * us76.R_STAR * p.temperature / p.mean_molecular_weight))


def test_scalar_and_array_interfaces_agree() -> None:
    """Scalar input gives float, array input an array of the same shape, with identical values."""
    z = np.array([[-5000.0, 0.0, 11019.0], [85999.0, 86000.0, 86000.5], [150000.0, 499999.0, 1e6]])
    methods = ("density", "temperature", "pressure", "speed_of_sound")
    for name in methods:
        arr = getattr(ATM, name)(z)
        assert isinstance(arr, np.ndarray) and arr.shape == z.shape
        for zi, vi in zip(z.flat, arr.flat, strict=True):
            scalar = getattr(ATM, name)(float(zi))
            assert isinstance(scalar, float)
            assert scalar == pytest.approx(vi, rel=1e-13), (name, zi)
    props = ATM.properties(z)
    for field, value in zip(props._fields, props, strict=True):
        assert value.shape == z.shape
        for zi, vi in zip(z.flat, value.flat, strict=True):
            s = getattr(ATM.properties(float(zi)), field)
            assert (math.isnan(s) and math.isnan(vi)) or s == pytest.approx(vi, rel=1e-13), (field, zi)
    assert isinstance(ATM.density(np.float64(1000.0)), float)
    assert isinstance(ATM.density(np.array(1000.0)), float)
    assert isinstance(ATM.density(5000), float)
    assert isinstance(ATM.properties(np.array(400e3)).density, float)
    assert ATM.density([0.0, 1000.0]).shape == (2,)


@pytest.mark.parametrize("bad", [us76.Z_MIN - 1e-3, 1000000.001, float("nan"), float("inf"), -1e7])
def test_out_of_range_raises(bad: float) -> None:
    """Altitudes outside [-5 km, 1000 km] (or NaN) raise ValueError, for scalars and arrays."""
    for name in ("density", "temperature", "pressure", "speed_of_sound", "properties"):
        with pytest.raises(ValueError, match="outside"):
            getattr(ATM, name)(bad)
        with pytest.raises(ValueError, match="outside"):
            getattr(ATM, name)(np.array([0.0, bad, 1000.0]))
    assert ATM.density(float(geometric(np.array(-5000.0)))) == pytest.approx(1.93047, rel=4e-6)  # CSV first row
    assert math.isfinite(ATM.density(1e6)) and math.isfinite(ATM.density(-5000.0))
