"""Report rows for a docked stack: a scenario's docking link (started captured) against the two-spacecraft
G-frame reference (validation/gframe_docked.py).

Rows: the stack's coupled eigenfrequencies (exudyn's ComputeODE2Eigenvalues of the assembled system
against the reference's linearisation about the start, which must be the mated rest pose), 1e-6 relative;
and, with ``transient=True``, each hub's angular rate, the ports' relative position in P and every
appendage's modal coordinates over the run, 1e-6 of each range. The reference's link is the project
link's physics (ggncs_mb/links/docking.py): its translational springs when the translational blocks are
diagonal and uncoupled, else the RigidBodySpringDamper's whole 6x6. Not yet a row of ``ggncs validate``
(which compares one spacecraft); left out: links that start free (contact and capture), latching.
"""

from __future__ import annotations

import numpy as np

from ggncs_mb.scenario.schema import Scenario

from .compare import Comparison, history, reference_spacecraft
from .gframe_docked import DockedStack, DockingLink, Port

C_FLIP = np.diag([1.0, -1.0, -1.0])  # the chaser's port turned 180 deg about x when mated (docking.py)


def _matrix6(value) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    return np.diag(arr) if arr.shape == (6,) else arr


def reference_docked_stack(scenario: Scenario, link_index: int = 0) -> tuple[DockedStack, np.ndarray, list[str]]:
    """The reference stack of the scenario's docking link ``link_index``, its initial state (the target's
    G origin moved to I's origin: nothing in a free stack depends on where it is, and 7000 km positions
    would put round-off into the link force) and the names [target, chaser]."""
    link = scenario.links[link_index]
    names = [link.target_port.split(".")[0], link.chaser_port.split(".")[0]]
    index = {sc.name: k for k, sc in enumerate(scenario.spacecraft)}
    crafts, ports = [], []
    for role, ref in zip(("target", "chaser"), (link.target_port, link.chaser_port), strict=True):
        sc_name, port_name = ref.split(".")
        instance = scenario.spacecraft[index[sc_name]]
        crafts.append(reference_spacecraft(scenario, index=index[sc_name]))
        port = next(p for p in scenario.vehicle_of(instance).docking_ports if p.name == port_name)
        C_GP = np.asarray(port.orientation.matrix(), dtype=float)
        ports.append(Port(tuple(port.position_G_m), C_GP if role == "target" else C_GP @ C_FLIP))
    K, D = _matrix6(link.stiffness), _matrix6(link.damping)
    diagonal = all(not np.any(M[0:3, 0:3] - np.diag(np.diag(M[0:3, 0:3]))) and not np.any(M[0:3, 3:6])
                   and not np.any(M[3:6, 0:3]) for M in (K, D))
    stack = DockedStack(crafts[0], crafts[1], ports[0], ports[1],
                        DockingLink(K, D, translation="springs" if diagonal else "connector"))
    states = []
    origin = None
    for name, model in zip(names, stack.models, strict=True):
        instance = scenario.spacecraft[index[name]]
        r_I = np.asarray(instance.orbit.position_km, dtype=float) * 1e3
        origin = r_I if origin is None else origin
        states.append(model.initial_state(r_I=r_I - origin, q_IG=instance.attitude.q_IB_si,
                                          v_I=np.asarray(instance.orbit.velocity_km_s, dtype=float) * 1e3,
                                          omega_G=np.radians(instance.attitude.omega_B_deg_s)))
    return stack, np.concatenate(states), names


def docked_stack_rows(scenario: Scenario, transient: bool = True) -> list[Comparison]:
    """The docked-stack rows (module docstring) of the scenario's first docking link."""
    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.simulation import Simulation

    stack, x0, (target, chaser) = reference_docked_stack(scenario)
    link = scenario.links[0]
    rows = []
    # exudyn linearises about the start with its velocities (their terms would move the frequencies by
    # ~1e-4 here): the frequencies are those of the same pose at rest
    at_rest = scenario.model_copy(deep=True)
    for instance in at_rest.spacecraft:
        instance.orbit.velocity_km_s = [0.0, 0.0, 0.0]
        instance.attitude.omega_B_deg_s = [0.0, 0.0, 0.0]
    values = np.asarray(build(at_rest).mbs.ComputeODE2Eigenvalues(computeComplexEigenvalues=False,
                                                         useAbsoluteValues=True)[0])
    f_exu = np.sort(np.sqrt(np.abs(values)) / (2 * np.pi))
    f_ref = stack.eigenfrequencies(x0)
    elastic = f_ref > 1e-6
    n = int(elastic.sum())
    rows.append(Comparison("docked stack coupled eigenfrequencies",
                           float(np.max(np.abs(f_exu[-n:] / f_ref[elastic] - 1.0))), 1e-6,
                           f"{n} frequencies, {f_ref[elastic].min():.4g}-{f_ref[elastic].max():.4g} Hz "
                           f"(link translation as {stack.link.translation})"))
    if not transient:
        return rows
    recorder = MemoryRecorder()
    Simulation(build(scenario)).run(recorder, progress=False)
    t = np.asarray(recorder.t)
    ref = stack.simulate(x0, float(t[-1]), t)
    rows.append(history("docked stack: port relative position in P",
                        recorder[f"{chaser}/link_{link.link_name}_relative_position_P"],
                        np.array([stack.relative(x)["dp"] for x in ref.x])))
    for k, (name, model) in enumerate(zip((target, chaser), stack.models, strict=True)):
        states = [model.unpack(stack.split(x)[k]) for x in ref.x]
        rows.append(history(f"docked stack: {name} angular rate", recorder[f"{name}/omega_B"],
                            np.array([s.omega_G for s in states])))
        for app in model.mode_slices:
            rows.append(history(f"docked stack: {name} {app} modal coordinates", recorder[f"{name}/modal_{app}"],
                                np.array([s.eta[app] for s in states])))
    return rows
