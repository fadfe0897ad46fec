"""A link between two spacecraft ports (ggncs_mb.links): the protocol carries a block of its own
kind into the system, its channels into the results, and it can be switched off; a system-level
channel group (made from both spacecraft's rows) measures the separation.

The link here is a test type only (no link kind ships yet): a linear spring-damper along the line
between the two central bodies' rigid-body ports. Reference: two free masses m1, m2 joined by a
spring k oscillate in their separation at omega = sqrt(k / mu), mu = m1 m2 / (m1 + m2) (any
mechanics text; e.g. Goldstein, Classical Mechanics, 3rd ed., section 3.1 on the reduced mass).
"""

from __future__ import annotations

import math

import numpy as np
from exudyn.utilities import ObjectConnectorSpringDamper

from ggncs_mb.assembly import build
from ggncs_mb.links import BuiltLink, Link, LinkSpec, PortRef
from ggncs_mb.outputs.channels import ChannelSpec, SystemGroup
from ggncs_mb.results import MemoryRecorder
from ggncs_mb.simulation import Simulation
from tests.helpers import make_scenario

K = 30.0  # N/m
M1, M2 = 100.0, 50.0
REST = 10.0  # m
STRETCH = 0.1  # m at the start
OFF_AT = 30.0  # s, when the second run switches the spring off


class SpringLink:
    """A test link: an exudyn spring-damper between two markers, its tension as a channel, switched
    off at ``off_at``."""

    def __init__(self, name: str, stiffness: float, rest_length: float, off_at: float | None = None):
        self.name, self.stiffness, self.rest_length, self.off_at = name, stiffness, rest_length, off_at
        self.connector: int | None = None
        self.markers: tuple[int, int] | None = None

    def add(self, mbs, first_marker: int, second_marker: int) -> None:
        self.markers = (first_marker, second_marker)
        self.connector = int(mbs.AddObject(ObjectConnectorSpringDamper(
            markerNumbers=[first_marker, second_marker], referenceLength=self.rest_length,
            stiffness=self.stiffness, damping=0.0)))

    def channels(self) -> list[ChannelSpec]:
        return [ChannelSpec("active", 1, "-", "", "1 while the spring acts")]

    def sample(self, mbs) -> dict[str, np.ndarray]:
        return {"active": np.array([float(mbs.GetObjectParameter(self.connector, "activeConnector"))])}

    def set_active(self, mbs, active: bool) -> None:
        mbs.SetObjectParameter(self.connector, "activeConnector", bool(active))

    def update_times(self, duration: float) -> np.ndarray:
        return np.array([self.off_at]) if self.off_at is not None and self.off_at <= duration else np.zeros(0)

    def apply(self, mbs, t: float) -> None:
        if self.off_at is not None and t >= self.off_at - 1e-9:
            self.set_active(mbs, False)


class SeparationGroup:
    """A system-level channel group (ggncs_mb.outputs.channels.SystemGroup): the distance from
    spacecraft a to b, stored under a, derived per batch from both spacecraft's rows."""

    def channels(self) -> dict[str, list[ChannelSpec]]:
        return {"a": [ChannelSpec("separation", 1, "m", "", "distance to b")]}

    def derive(self, times, rows):
        r_a = np.array([row[("a", "position_I")] for row in rows])
        r_b = np.array([row[("b", "position_I")] for row in rows])
        return {("a", "separation"): np.linalg.norm(r_b - r_a, axis=1)[:, None]}


def _pair(duration: float):
    """Two rigid spacecraft 10.1 m apart along-track in a 7000 km circular orbit, same velocity."""
    mu_earth = 3.986004415e14
    r = 7000e3
    v = math.sqrt(mu_earth / r)
    orbits = [{"type": "cartesian", "position_km": [r / 1e3, 0.0, 0.0], "velocity_km_s": [0.0, v / 1e3, 0.0]},
              {"type": "cartesian", "position_km": [r / 1e3, (REST + STRETCH) / 1e3, 0.0],
               "velocity_km_s": [0.0, v / 1e3, 0.0]}]
    vehicles = {"a": {"body": {"mass_kg": M1, "inertia_kg_m2": [10.0, 12.0, 8.0]}},
                "b": {"body": {"mass_kg": M2, "inertia_kg_m2": [5.0, 6.0, 4.0]}}}
    return make_scenario(vehicles=vehicles,
                         spacecraft=[{"name": "a", "vehicle": "a", "orbit": orbits[0]},
                                     {"name": "b", "vehicle": "b", "orbit": orbits[1]}],
                         simulation={"duration_s": duration, "output_step_s": 0.01, "solver": "rk44",
                                     "step_s": 0.01})


def _separation(recorder) -> np.ndarray:
    return np.linalg.norm(recorder["b/position_I"] - recorder["a/position_I"], axis=1)


def test_a_spring_link_oscillates_at_the_reduced_mass_frequency():
    """The separation oscillates about the rest length at sqrt(k / mu) (0.9487 rad/s), measured
    from its upward zero crossings over 9 periods. Tolerance 1e-4 relative: the crossings are
    interpolated linearly between samples 0.01 s apart (an error near 1e-5 of a period); RK44 at
    0.01 s is far below that; the orbit's tidal and Coriolis terms shift the frequency by about
    n^2 / omega^2 = 1.3e-6 (n the orbital rate)."""
    link = SpringLink("spring", K, REST)
    assert isinstance(link, Link)
    built = build(_pair(60.0), links=[LinkSpec(link, PortRef("a", "body"), PortRef("b", "body"))])
    assert isinstance(built.links[0], BuiltLink) and built.links[0].owner == "a"
    group = SeparationGroup()
    assert isinstance(group, SystemGroup)
    built.system_outputs.append(group)  # the place for channels made from several spacecraft
    recorder = MemoryRecorder()
    assert Simulation(built).run(recorder).status == "completed"
    t = np.asarray(recorder.t)
    x = recorder["a/separation"][:, 0] - REST
    assert abs(x[0] - STRETCH) < 1e-9
    up = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    crossings = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    omega = 2 * np.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0])
    expected = math.sqrt(K / (M1 * M2 / (M1 + M2)))
    assert len(crossings) >= 9
    assert abs(omega / expected - 1.0) < 1e-4, (omega, expected)
    assert np.allclose(recorder["a/link_spring_active"], 1.0)


def test_a_link_switched_off_at_its_event_stops_acting():
    """Switched off at 30 s, the spring no longer acts: the separation then changes at the constant
    rate it had at that instant (two free masses; the orbit's relative motion over 10 s, about
    n^2 d t^2 = 1e-6 m, is below the 1e-4 m allowed)."""
    link = SpringLink("spring", K, REST, off_at=OFF_AT)
    built = build(_pair(40.0), links=[LinkSpec(link, PortRef("a"), PortRef("b"))])
    recorder = MemoryRecorder()
    assert Simulation(built).run(recorder).status == "completed"
    t = np.asarray(recorder.t)
    active = recorder["a/link_spring_active"][:, 0]
    assert np.all(active[t < OFF_AT - 1e-9] == 1.0) and np.all(active[t > OFF_AT + 1e-9] == 0.0)
    after = t >= OFF_AT - 1e-9
    d = _separation(recorder)[after]
    line = np.polyval(np.polyfit(t[after], d, 1), t[after])
    assert np.max(np.abs(d - line)) < 1e-4
    assert np.ptp(d) > 1e-3  # it does move (the spring was not at rest when switched off)
