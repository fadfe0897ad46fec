"""Cost of the US Standard Atmosphere 1976 model per call (it is evaluated at every drag update and output).

Prints the cost of one scalar call of density, pressure and properties below and above 86 km, and the
cost per point of a vectorised call. A measurement, not a test: no bound is asserted.

Run: python benchmarks/us76_calls.py
"""

from __future__ import annotations

import timeit

import numpy as np

from ggncs_mb.environment.us76 import USStandardAtmosphere1976


def main() -> None:
    atm = USStandardAtmosphere1976()
    atm.density(400e3)  # build the table outside the timing
    for label, z in (("35 km", 35000.0), ("400 km", 400000.0)):
        for name in ("density", "pressure", "properties"):
            fn = getattr(atm, name)
            cost = min(timeit.repeat(lambda fn=fn, z=z: fn(z), number=20000, repeat=5)) / 20000
            print(f"{name}({label}): {cost * 1e6:.2f} us per call")
    z = np.linspace(0.0, 1e6, 100000)
    per_point = min(timeit.repeat(lambda: atm.density(z), number=5, repeat=3)) / 5 / z.size
    print(f"density(array of 1e5 altitudes): {per_point * 1e9:.0f} ns per point")


if __name__ == "__main__":
    main()
