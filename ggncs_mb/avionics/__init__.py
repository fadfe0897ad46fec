"""Sensors, actuators and GNC: pure blocks (no exudyn) with documented ports.

- ``ports``: the data that flows between the dynamics and the blocks (truth, measurements, commands).
- ``streams``: independent, reproducible random streams, one per block.
- ``sensors``, ``actuators``: hardware models with their error sources and ideal versions.
- ``navigation``, ``guidance``, ``control``, ``mission``: the GNC library; ``gnc`` composes them.
"""
