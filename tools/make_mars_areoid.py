"""Write ggncs_mb/data/mola_areoid_gmm2b_50.npz: the Mars areoid's undulation above the IAU 2009 ellipsoid.

The areoid (ggncs_mb/environment/areoid.py states the definition and the method): the surface of
constant gravity plus rotation potential of the shipped GMM-2B field (data/GGM2B_60.txt) to degree
and order 50, with Mars's IAU 2009 rotation rate, whose mean equatorial radius is 3396.000 km.
Grid: geodetic latitude -90..90 deg and east longitude -180..180 deg, every 1 deg (181 x 361 nodes),
undulations in metres as float32 (rounding under 0.1 mm). Run from the repository root:

    python tools/make_mars_areoid.py
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import numpy as np

from ggncs_mb.environment.areoid import (
    AREOID_DEGREE,
    AREOID_FILE,
    MOLA_MEAN_EQUATORIAL_RADIUS_M,
    areoid_potential,
    equipotential_height,
)
from ggncs_mb.environment.planets import MARS
from ggncs_mb.environment.spherical_harmonics import SphericalHarmonicGravity, read_gravity_file

OUT = Path(__file__).resolve().parent.parent / "ggncs_mb" / "data" / AREOID_FILE
STEP_DEG = 1.0


def main() -> None:
    coefficients = read_gravity_file(files("ggncs_mb.data").joinpath(MARS.gravity_field_file))
    gravity = SphericalHarmonicGravity.from_coefficients(coefficients, AREOID_DEGREE)
    a, f, omega = MARS.equatorial_radius, MARS.flattening, MARS.rotation_rate
    w0 = areoid_potential(gravity, omega, a, f)
    lat = np.linspace(-90.0, 90.0, round(180 / STEP_DEG) + 1)
    lon = np.linspace(-180.0, 180.0, round(360 / STEP_DEG) + 1)
    LAT, LON = np.meshgrid(np.radians(lat), np.radians(lon), indexing="ij")
    undulation = equipotential_height(gravity, omega, w0, LAT, LON, a, f)
    provenance = (f"Mars areoid: W = U + omega^2 (x^2 + y^2)/2 = W0 of GMM-2B (GGM2B_60.txt) to degree "
                  f"{AREOID_DEGREE}, omega = {omega!r} rad/s, mean equatorial radius "
                  f"{MOLA_MEAN_EQUATORIAL_RADIUS_M} m; undulation N (m) above the IAU 2009 ellipsoid "
                  f"a = {a} m, f = {f!r}, along its normal; made by tools/make_mars_areoid.py")
    np.savez_compressed(OUT, latitude_deg=lat.astype(np.float32), longitude_deg=lon.astype(np.float32),
                        undulation_m=undulation.astype(np.float32), w0=np.float64(w0),
                        degree=np.int64(AREOID_DEGREE), provenance=np.array(provenance))
    print(f"{OUT}: W0 = {w0!r} J/kg, N from {undulation.min():.1f} to {undulation.max():.1f} m, "
          f"{OUT.stat().st_size} bytes")


if __name__ == "__main__":
    main()
