"""Independent, reproducible random streams: one per block, from the scenario's seed.

Each block draws from its own ``numpy.random.Generator`` (PCG64) seeded by the scenario seed and a
key made of the block's path (e.g. ``"sat1/sensors/gyro"``). The same seed gives the same run bit
for bit; two blocks never share a stream, and adding a block does not change the others' draws.
"""

from __future__ import annotations

import zlib

import numpy as np


def block_stream(seed: int, path: str) -> np.random.Generator:
    """The random generator of the block at ``path`` under the scenario ``seed``."""
    key = zlib.crc32(path.encode("utf-8"))
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(key,))))
