"""Compare exudyn's build of a scenario with the independent G-frame reference (``ggncs validate``).

For the first spacecraft of a scenario, the same input data (central body, appendages from their
mode sets, joints, applied step torques) go to both formulations. The comparisons, each with its
tolerance:

- the system mass matrix at rest (exudyn's, on the central body's node coordinates and the modal
  coordinates, against the G-frame one on v_I, omega_G and the modal rates; equal at the identity
  attitude), relative to its largest entry: 1e-9;
- the coupled eigenfrequencies (exudyn's ComputeODE2Eigenvalues of the assembled system, against
  the G-frame linearisation): 1e-6 relative;
- the central body's angular rate and every modal coordinate over the run: 1e-6 of each channel's
  range;
- the energy balance |Delta E - W| / W of both: 1e-6.

Both hold the grids' rotary inertia, each its own way: exudyn's FFRF body through offset point
masses that follow the grids' rotations (ggncs_mb.flexible.point_masses), the reference through
each grid's rotation rate Phi_R eta_dot and its 3x3 inertia in the kinetic energy (and, for a mass
mounted off its grid, the FFRF body through a point at its centre of mass, the reference through the
grid's first moment in its kinetic energy and virtual power); the reference
without them (``translational_only``, the former FFRF body) is reported beside, as the size of the
rotary inertia. The row "coupled frequencies vs the mode set's cantilever frequencies / NASTRAN"
checks the FFRF bodies against the finite-element modes themselves (:func:`cantilever_frequencies`).
A spacecraft with moving joints or wheels is compared for the build it has: the
kinematic tree (rigid appendages), the joints build (flexible appendages on moving joints) or the
central body as a gyrostat (wheels beside flexible appendages); see the functions below for what
each comparison holds.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ggncs_mb.scenario.instantiate import load_appendage_modes
from ggncs_mb.scenario.schema import Scenario

from . import gframe

# A history whose range is at most this (in its SI unit: rad/s, rad, modal coordinate) in both
# formulations has no motion to compare; it is reported "no motion: not compared", never passed.
NO_MOTION_FLOOR = 1e-14


@dataclass(frozen=True)
class Comparison:
    """One row of the report: an error against its tolerance, or a row not compared (``skipped``
    says why; it neither passes nor fails the run)."""

    name: str
    error: float
    tolerance: float
    detail: str = ""
    skipped: str = ""

    @property
    def passed(self) -> bool:
        return bool(self.skipped) or bool(self.error <= self.tolerance)

    @property
    def status(self) -> str:
        return "skipped" if self.skipped else "pass" if self.passed else "FAIL"


def not_compared(name: str, reason: str) -> Comparison:
    """A row that is not compared, with the reason (shown in the table and the report)."""
    return Comparison(name, float("nan"), float("nan"), skipped=reason)


class IncomparableScenarioError(ValueError):
    """A scenario holds something the G-frame reference does not model; the message names each field."""


def environment_problems(scenario: Scenario) -> list[str]:
    """What in the scenario's ``[environment]`` the free-floating references cannot model, one entry per field."""
    problems = []
    env = scenario.environment
    if env.gravity.model != "none":
        problems.append(f"environment.gravity.model = {env.gravity.model!r}: the reference is free-floating "
                        "(no gravity, no gravity-gradient torque); use 'none'")
    if env.atmosphere.model != "none":
        problems.append(f"environment.atmosphere.model = {env.atmosphere.model!r}: the reference has no drag")
    if env.magnetic_field.model != "none":
        problems.append(f"environment.magnetic_field.model = {env.magnetic_field.model!r}: the reference has no "
                        "magnetic torques")
    if env.solar_radiation.pressure:
        problems.append("environment.solar_radiation.pressure = true: the reference has no radiation pressure")
    if env.third_body.bodies:
        problems.append(f"environment.third_body.bodies = {list(env.third_body.bodies)}: the reference has no "
                        "third bodies")
    return problems


def spacecraft_problems(scenario: Scenario, index: int, at_rest: bool = True) -> list[str]:
    """What in spacecraft ``index`` (its instance and vehicle) the G-frame reference cannot model;
    ``at_rest``: also that it must start at rest in the identity attitude (the one-spacecraft comparison)."""
    problems = []
    instance = scenario.spacecraft[index]
    here = f"spacecraft[{index}]"
    if instance.orbit.type not in ("cartesian", "relative"):
        problems.append(f"{here}.orbit.type = {instance.orbit.type!r}: validate starts from a cartesian "
                        "(or relative) state (no orbit: gravity 'none')")
    if at_rest and (instance.attitude.frame != "inertial" or any(x != 0.0 for x in instance.attitude.q_IB_si[1:])
                    or any(instance.attitude.omega_B_deg_s)):
        problems.append(f"{here}.attitude: validate starts both formulations at rest in the identity "
                        "attitude (frame 'inertial', no rotation, omega_B_deg_s = [0, 0, 0])")
    if instance.gnc is not None:
        problems.append(f"{here}.gnc [avionics]: the reference has no closed loop (GNC, actuators)")
    where = f"vehicles.{instance.vehicle}" if instance.vehicle is not None else f"{here}.body"
    vehicle = scenario.vehicle_of(instance)
    if vehicle.actuators:
        problems.append(f"{where}.actuators [avionics]: the reference has no actuators "
                        f"({', '.join(a.name for a in vehicle.actuators)})")
    if vehicle.engines:
        problems.append(f"{where}.engines: the reference has no engines and a constant mass "
                        f"({', '.join(e.name for e in vehicle.engines)})")
    if vehicle.user_loads:
        problems.append(f"{where}.user_loads: the reference has no user loads "
                        f"({', '.join(u.name for u in vehicle.user_loads)})")
    for k, app in enumerate(vehicle.appendages):
        if app.joint.state == "driven":
            problems.append(f"{where}.appendages[{k}].joint.state = 'driven' ({app.name}): the reference has no "
                            "drives; it covers fixed, locked, free and spring joints")
    for k, wheel in enumerate(vehicle.wheels):
        if wheel.viscous_friction_N_m_s_rad:
            problems.append(f"{where}.wheels[{k}].viscous_friction_N_m_s_rad ({wheel.name}): the reference's "
                            "wheels have no friction")
        for field in ("max_torque_N_m", "max_speed_rpm"):
            if getattr(wheel, field) is not None:
                problems.append(f"{where}.wheels[{k}].{field} ({wheel.name}): the reference's wheels have no "
                                "torque or speed limits")
    return problems


def incomparable(scenario: Scenario) -> list[str]:
    """What in ``scenario`` the G-frame reference (validation/gframe.py) cannot model, one entry per
    field: ``"<field>: <why>"``. The reference is a free-floating spacecraft (central body,
    rigid and modal appendages on fixed, locked, free and spring joints, wheels with motor torques
    from ``wheel_torque`` loads, ``step_torque`` loads), started at rest in the identity attitude.
    Two spacecraft joined by a docking link go to :func:`validation.compare_docked.incomparable_docked`."""
    problems = environment_problems(scenario)
    if len(scenario.spacecraft) > 1:
        problems.append(f"spacecraft: the reference holds one spacecraft, the scenario {len(scenario.spacecraft)} "
                        "(two joined by a [[links]] docking link are compared as a docked stack)")
    return problems + spacecraft_problems(scenario, 0)


def check_comparable(scenario: Scenario) -> None:
    """Raise :class:`IncomparableScenarioError` naming every field the reference cannot model."""
    problems = incomparable(scenario)
    if problems:
        raise IncomparableScenarioError("validate cannot compare this scenario with the G-frame reference:\n"
                                        + "\n".join(f"  - {problem}" for problem in problems))


def reference_joint(joint) -> gframe.Joint:
    """The G-frame joint of a scenario joint (driven joints have no counterpart there)."""
    angle = float(np.radians(joint.angle_deg))
    if joint.type == "fixed" or joint.state == "locked":
        return gframe.Joint(tuple(joint.position_G_m), joint.orientation.matrix(),
                            "fixed" if joint.type == "fixed" else "locked", angle=angle)
    if joint.state == "driven":
        raise ValueError("the G-frame reference has no drives: validate covers fixed, locked, free and spring joints")
    if joint.state == "spring":
        return gframe.Joint(tuple(joint.position_G_m), joint.orientation.matrix(), "spring",
                            stiffness=joint.stiffness_N_m_rad, damping=joint.damping_N_m_s_rad,
                            rest_angle=float(np.radians(joint.rest_angle_deg)), angle=angle)
    return gframe.Joint(tuple(joint.position_G_m), joint.orientation.matrix(), "free", angle=angle)


def _wheel_motor(loads, name: str):
    commands = [(load.torque_N_m, load.start_s, load.end_s if load.end_s is not None else np.inf)
                for load in loads if load.type == "wheel_torque" and load.wheel == name]

    def torque(t: float, x) -> float:
        return float(sum(tau for tau, start, end in commands if start <= t < end))
    return torque, [t for _, start, end in commands for t in (start, end) if np.isfinite(t)]


def reference_spacecraft(scenario: Scenario, translational: bool = False, index: int = 0) -> gframe.Spacecraft:
    """The G-frame model of the scenario's spacecraft ``index`` (the first by default): its appendages on
    their joints, its wheels (motor torques from its wheel_torque loads; their torque and speed limits are
    not modelled there). ``translational=True`` drops the grids' rotary inertia (the former
    translational-only FFRF body)."""
    instance = scenario.spacecraft[index]
    vehicle = scenario.vehicle_of(instance)
    body = vehicle.body
    mass, inertia, com_G = body.mass_properties(scenario.base_dir)
    hub = gframe.CentralBody(mass, inertia, tuple(com_G))
    appendages = []
    for app in vehicle.appendages:
        joint = reference_joint(app.joint)
        if app.type == "rigid":
            appendages.append(gframe.RigidAppendage(app.name, app.mass_kg, app.inertia_J,
                                                    tuple(app.center_of_mass_J_m), joint))
        else:
            modes = load_appendage_modes(app, scenario.base_dir)
            appendages.append(gframe.ModalAppendage(app.name, modes, joint, include_rotation=True))
    wheels, switches = [], []
    for wheel in vehicle.wheels:
        motor, times = _wheel_motor(instance.loads, wheel.name)
        switches += times
        wheels.append(gframe.MomentumWheel(wheel.name, tuple(wheel.axis_unit_G), wheel.spin_inertia_kg_m2,
                                           wheel.transverse_inertia_kg_m2, wheel.mass_kg, tuple(wheel.position_G_m),
                                           motor_torque=motor))
    loads: list = [gframe.StepLoad(torque_G=tuple(load.torque_G_N_m), t_on=load.start_s,
                                   t_off=load.end_s if load.end_s is not None else np.inf)
                   for load in instance.loads if load.type == "step_torque"]
    if switches:  # the motor torques jump there: make them integration breakpoints
        loads.append(gframe.FunctionLoad(lambda t, x: ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), breakpoints=tuple(switches)))
    craft = gframe.Spacecraft(hub, tuple(appendages), tuple(wheels), loads=tuple(loads))
    return gframe.translational_only(craft) if translational else craft


def exudyn_mass_matrix(built) -> np.ndarray:
    import exudyn as exu

    settings = exu.SimulationSettings()
    settings.timeIntegration.endTime = 1e-3
    settings.timeIntegration.numberOfSteps = 1
    settings.timeIntegration.solverType = exu.DynamicSolverType.RK44
    settings.solution.file.write = False
    solver = exu.MainSolverExplicit()
    solver.InitializeSolver(built.mbs, settings)
    solver.ComputeMassMatrix(built.mbs)
    matrix = np.asarray(solver.GetSystemMassMatrix())
    solver.FinalizeSolver(built.mbs, settings)
    sc = built.spacecraft[0]
    if sc.build.ports.node is not None:  # the central body's position coordinates from exudyn's turned frame E to I
        start = int(built.mbs.GetNodeODE2Index(sc.build.ports.node))
        T = np.eye(matrix.shape[0])
        T[start:start + 3, start:start + 3] = np.asarray(sc.build.C_IE).T  # dq_E = C_EI dq_I
        matrix = T.T @ matrix @ T
    return matrix


def compare(scenario: Scenario, duration: float | None = None) -> tuple[list[Comparison], dict]:
    """Run both formulations; returns the comparisons and the data for the report's figures."""

    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.simulation import Simulation

    if scenario.links:  # two spacecraft joined by a docking link: the docked-stack reference
        from .compare_docked import compare_docked

        return compare_docked(scenario, duration)
    check_comparable(scenario)
    scenario = scenario.model_copy(deep=True)
    if duration is not None:
        scenario.simulation.duration_s = duration
    built = build(scenario)
    sc = built.spacecraft[0]
    results: list[Comparison] = []
    data: dict = {}

    model = gframe.GFrameModel(reference_spacecraft(scenario))
    if sc.build.kind == "tree":  # minimal coordinates: the tree's own comparison
        return compare_tree(scenario, built, model, data), data
    if sc.build.moving_joints() or sc.build.wheel_speeds(built.mbs, 0.0):  # joints, or wheels as a gyrostat
        return compare_joints_and_gyrostat(scenario, built, model, data), data
    model_rot = gframe.GFrameModel(reference_spacecraft(scenario, translational=True))  # rotary inertia left out
    x0 = model.initial_state()

    M_exu = exudyn_mass_matrix(built)
    M_ref = model.mass_matrix(x0, translation_frame="I")
    mass_error = float(np.max(np.abs(M_exu - M_ref)) / np.max(np.abs(M_ref)))
    results.append(Comparison("system mass matrix at rest", mass_error, 1e-9,
                              f"{M_ref.shape[0]} x {M_ref.shape[1]}, relative to its largest entry"))

    values = np.asarray(built.mbs.ComputeODE2Eigenvalues(computeComplexEigenvalues=False, useAbsoluteValues=True)[0])
    f_exu = np.sqrt(np.abs(values)) / (2 * np.pi)
    f_ref = model.eigenfrequencies(x0)
    f_rot = model_rot.eigenfrequencies(model_rot.initial_state())
    elastic = f_ref > 1e-6
    if not np.any(elastic):
        results.append(not_compared("coupled eigenfrequencies", NO_FREQUENCIES))
    else:
        rel = np.abs(f_exu[: len(f_ref)][elastic] - f_ref[elastic]) / f_ref[elastic]
        results.append(Comparison("coupled eigenfrequencies", float(np.max(rel)), 1e-6,
                                  f"{int(np.sum(elastic))} elastic frequencies, {f_ref[elastic].min():.4g}-"
                                  f"{f_ref[elastic].max():.4g} Hz; without the grids' rotary inertia they would be off "
                                  f"by up to {np.max(np.abs(f_rot[elastic] - f_ref[elastic]) / f_ref[elastic]):.2%}"))
    data["frequencies"] = (f_exu[: len(f_ref)], f_ref, f_rot)
    cantilever = cantilever_frequencies(built, model, x0)
    if cantilever is not None:
        results.append(cantilever)

    recorder = MemoryRecorder()
    Simulation(built).run(recorder, progress=False)
    t = recorder.t
    ref = model.simulate(x0, scenario.simulation.duration_s, t_eval=t)
    ref_states = [model.unpack(x) for x in ref.x]
    omega_ref = np.array([s.omega_G for s in ref_states])
    omega_exu = recorder[f"{sc.name}/omega_B"]
    results.append(history("central body angular rate history", omega_exu, omega_ref,
                           "largest difference over the run, relative to the largest range of a component"))
    data["omega"] = (t, omega_exu, omega_ref)
    worst, modal = None, {}
    for app in sc.build.flexible_appendages():
        eta_ref = np.array([s.eta[app.name] for s in ref_states])
        eta_exu = recorder[f"{sc.name}/modal_{app.name}"]
        error = relative_difference(eta_exu, eta_ref)
        if error is not None:
            worst = error if worst is None else max(worst, error)
        modal[app.name] = (eta_exu, eta_ref)
    name = "modal coordinate histories"
    if not modal:
        results.append(not_compared(name, "no flexible appendage"))
    else:
        results.append(not_compared(name, NO_MOTION) if worst is None else Comparison(
            name, worst, 1e-6, "largest difference of any mode, relative to the largest modal range of its appendage"))
    data["modal"] = (t, modal)

    if not all(f"{sc.name}/{c}" in recorder for c in ("kinetic_energy", "elastic_energy", "power_external",
                                                       "power_damping", "angular_momentum_I")):
        for name in ("energy balance (exudyn)", "energy balance (reference)", "angular momentum (exudyn, torque-free)"):
            results.append(not_compared(name, "a single rigid body: its run outputs no energy, power or momentum"))
        return results, data
    energy = recorder[f"{sc.name}/kinetic_energy"][:, 0] + recorder[f"{sc.name}/elastic_energy"][:, 0]
    work, off_sample = work_across_switches(
        t, recorder[f"{sc.name}/power_external"][:, 0] + recorder[f"{sc.name}/power_damping"][:, 0],
        recorder[f"{sc.name}/omega_B"], scenario.spacecraft[0].loads)
    if off_sample is not None:
        for name in ("energy balance (exudyn)", "energy balance (reference)"):
            results.append(not_compared(name, off_sample))
    elif abs(work) > 0:
        results.append(Comparison("energy balance (exudyn)", abs((energy[-1] - energy[0]) - work) / abs(work), 1e-6,
                                  "|Delta(T + V) - W_external - W_damping| / |W|"))
        e_ref = np.array([model.energies(x)["total"] for x in (ref.x[0], ref.x[-1])])
        w_ref = ref.work[-1, 0] + ref.work[-1, 3]
        results.append(Comparison("energy balance (reference)", abs((e_ref[1] - e_ref[0]) - w_ref) / abs(w_ref), 1e-6,
                                  "the same balance of the G-frame run"))
    else:
        for name in ("energy balance (exudyn)", "energy balance (reference)"):
            results.append(not_compared(name, "no work done (W = 0 J): the balance is relative to |W|"
                                        + ("; no motion either" if np.max(np.abs(energy)) <= 0 else "")))
    results.append(momentum_row(recorder[f"{sc.name}/angular_momentum_I"], external_torques(scenario),
                                exchanged_momentum(recorder, sc.name)))
    return results, data


def work_across_switches(t: np.ndarray, power: np.ndarray, omega_B: np.ndarray, loads) -> tuple[float, str | None]:
    """The work of ``power`` (W) over the samples ``t`` (s): Simpson's rule on each stretch between the
    switching instants of the step torques, which jump there (across a jump Simpson errs by ~1e-3).

    A sample at a switching instant holds the power after the switch (the load is on from its
    ``start_s``, off from its ``end_s``); the stretch before ends at the power before it, which differs
    by the switched torque's power tau_B . omega_B (the rate is continuous). Returns the work and None,
    or NaN and the reason when a switch falls between samples (its stretch cannot be split there).
    """
    from scipy.integrate import simpson

    jumps: dict[int, np.ndarray] = {}  # sample index -> torque switched on there (B axes, N m)
    for load in loads:
        if load.type != "step_torque":
            continue
        for instant, sign in ((load.start_s, 1.0), (load.end_s, -1.0)):
            if instant is None or not t[0] < instant < t[-1]:
                continue
            k = int(np.argmin(np.abs(t - instant)))
            if abs(t[k] - instant) > 1e-9 * max(1.0, abs(instant)):
                return float("nan"), (f"a step torque switches at {instant:g} s, between output samples: put it on "
                                      "a sample (a multiple of output_step_s) for the energy balance")
            jumps[k] = jumps.get(k, np.zeros(3)) + sign * np.asarray(load.torque_G_N_m, dtype=float)
    work, start = 0.0, 0
    for k in sorted(jumps):
        stretch = power[start:k + 1].copy()
        stretch[-1] -= float(jumps[k] @ omega_B[k])  # the power just before the switch
        work += float(simpson(stretch, x=t[start:k + 1])) if k > start else 0.0
        start = k
    return work + (float(simpson(power[start:], x=t[start:])) if len(t) - start > 1 else 0.0), None


NO_FREQUENCIES = "no flexible appendage, spring or drive servo: rigid-body motion only, no frequency to compare"
NO_MOTION = f"no motion (range at most {NO_MOTION_FLOOR:g} in both formulations)"


def external_torques(scenario: Scenario) -> str | None:
    """Why the angular momentum of the first spacecraft is not conserved (its step torques), or None."""
    steps = [load for load in scenario.spacecraft[0].loads if load.type == "step_torque"]
    return f"{len(steps)} step_torque load(s) act on the central body" if steps else None


def exchanged_momentum(recorder, name: str) -> float:
    """The largest |I_system omega_B| over the run (N m s): the angular momentum the central body's
    rotation carries, which the parts exchange when the total starts at zero."""
    if f"{name}/system_inertia_G" not in recorder:
        return 0.0
    six = recorder[f"{name}/system_inertia_G"]
    inertia = six[:, [[0, 3, 4], [3, 1, 5], [4, 5, 2]]]
    return float(np.max(np.linalg.norm(np.einsum("kij,kj->ki", inertia, recorder[f"{name}/omega_B"]), axis=1)))


def momentum_row(h_I: np.ndarray, external: str | None, exchanged: float = 0.0) -> Comparison:
    """Conservation of the angular momentum about the centre of mass (exudyn's run), relative to its
    value at the start or, when that is zero, to ``exchanged`` (:func:`exchanged_momentum`); or why
    it is not compared."""
    name = "angular momentum (exudyn, torque-free)"
    if external is not None:
        return not_compared(name, f"{external} (the momentum is not conserved)")
    h0 = float(np.linalg.norm(h_I[0]))
    change = float(np.max(np.linalg.norm(h_I - h_I[0], axis=1)))
    if h0 > NO_MOTION_FLOOR:
        return Comparison(name, change / h0, 1e-9, "largest relative change")
    if exchanged > NO_MOTION_FLOOR:
        return Comparison(name, change / exchanged, 1e-9, "zero at the start: the largest |h| relative to the "
                                                          "largest |I_system omega_B| (the momentum exchanged)")
    if change <= NO_MOTION_FLOOR:
        return not_compared(name, "zero at the start and throughout, nothing turns: no scale for a change")
    return Comparison(name, float("inf"), 1e-9, f"zero at the start, {change:.3g} N m s later, nothing turns")


def cantilever_frequencies(built, model: gframe.GFrameModel, x0) -> Comparison | None:
    """Row "coupled frequencies vs the mode set's cantilever frequencies / NASTRAN": every flexible
    appendage of the first spacecraft clamped at its frame (exudyn: all coordinates but the modal ones
    held, through ComputeODE2Eigenvalues' constrainedCoordinates, joints then ignored; the reference: its
    mass and stiffness matrices at rest restricted to the modal rows) against the frequencies of the mode
    sets themselves, which the finite-element eigen-solve (NASTRAN's or the project's own) found with the
    grids' rotary inertia: 1e-6 relative. None without flexible appendages."""
    sc = built.spacecraft[0]
    flexible = sc.build.flexible_appendages()
    if not flexible:
        return None
    mbs = built.mbs
    modal = set()
    for app in flexible:
        start = int(mbs.GetNodeODE2Index(app.modal_node))
        modal.update(range(start, start + app.modeset.n_modes))
    size = int(mbs.systemData.ODE2Size())
    held = [k for k in range(size) if k not in modal]
    # with every other coordinate held, a joint's constraint equations have nothing left to act on
    values = np.asarray(mbs.ComputeODE2Eigenvalues(constrainedCoordinates=held, computeComplexEigenvalues=False,
                                                   useAbsoluteValues=True, ignoreAlgebraicEquations=True)[0])
    f_exu = np.sort(np.sqrt(np.abs(values)) / (2 * np.pi))
    M, K = model.mass_matrix(x0), model.stiffness_matrix()
    f_ref = []
    for app in flexible:
        rows = np.arange(6 + model.mode_slices[app.name].start, 6 + model.mode_slices[app.name].stop)
        lam = np.linalg.eigvals(np.linalg.solve(M[np.ix_(rows, rows)], K[np.ix_(rows, rows)])).real
        f_ref.append(np.sqrt(np.abs(lam)) / (2 * np.pi))
    f_ref = np.sort(np.concatenate(f_ref))
    f_fem = np.sort(np.concatenate([app.modeset.frequencies_hz for app in flexible]))
    error = float(max(np.max(np.abs(f_exu - f_fem) / f_fem), np.max(np.abs(f_ref - f_fem) / f_fem)))
    sources = sorted({app.modeset.source.split(";")[0].strip() or app.modeset.name for app in flexible})
    return Comparison("coupled frequencies vs the mode set's cantilever frequencies / NASTRAN", error, 1e-6,
                      f"{f_fem.size} modes of {len(flexible)} appendage(s) clamped at their frames, exudyn and "
                      f"the reference against the mode sets' frequencies, {f_fem.min():.4g}-{f_fem.max():.4g} Hz "
                      f"[{'; '.join(sources)}]")


def moving_frequencies(built, model: gframe.GFrameModel, x0) -> Comparison | None:
    """Coupled frequencies of a tree or a joints build (exudyn linearises it at the start, joints'
    springs and drive servos as stiffness, joint constraints projected out, velocity terms left out)
    against the reference's, which does the same; None without any stiffness."""
    values = np.asarray(built.mbs.ComputeODE2Eigenvalues(computeComplexEigenvalues=False,
                                                         useAbsoluteValues=True)[0])
    f_exu = np.sort(np.sqrt(np.abs(values)) / (2 * np.pi))
    f_ref = np.sort(model.eigenfrequencies(x0))
    f_ref = f_ref[f_ref > 1e-6]
    if f_ref.size == 0:
        return None  # no spring or servo: nothing but rigid-body motion
    f_exu = f_exu[-f_ref.size:]
    error = float(np.max(np.abs(f_exu - f_ref) / f_ref))
    return Comparison("coupled eigenfrequencies", error, 1e-6,
                      f"{f_ref.size} frequencies, {f_ref.min():.4g}-{f_ref.max():.4g} Hz "
                      "(modes, springs and drive servos)")


def moving_initial_state(model: gframe.GFrameModel, vehicle) -> np.ndarray:
    """The reference's initial state at rest with the vehicle's wheel speeds and joint rates."""
    speeds = {w.name: w.speed_rpm * np.pi / 30 for w in vehicle.wheels}
    rates = {a.name: np.radians(a.joint.rate_deg_s) for a in vehicle.appendages if a.joint.moves}
    return model.initial_state(wheel_speed=speeds, theta_dot=rates)


def inertia_at_start(channel_row: np.ndarray, model: gframe.GFrameModel, x0: np.ndarray) -> Comparison:
    """The system inertia (xx, yy, zz, xy, xz, yz, G) at the start against the reference's."""
    inertia = model.mass_properties(x0)["inertia_G"][[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
    return Comparison("system inertia at the start", float(np.max(np.abs(channel_row - inertia))
                                                           / np.max(np.abs(inertia))), 1e-9,
                      "largest component difference, relative to the largest")


def relative_difference(exu_values, ref_values) -> float | None:
    """The largest difference relative to the largest range of a component of the reference; None
    when neither formulation moves (both ranges at most NO_MOTION_FLOOR). A flat reference beside a
    moving exudyn run is relative to exudyn's range (an error near 1: a failure, not a pass)."""
    exu_values, ref_values = np.asarray(exu_values, dtype=float), np.asarray(ref_values, dtype=float)
    span_ref = float(np.max(np.ptp(ref_values, axis=0)))
    span_exu = float(np.max(np.ptp(exu_values, axis=0)))
    if max(span_ref, span_exu) <= NO_MOTION_FLOOR:
        return None
    span = span_ref if span_ref > NO_MOTION_FLOOR else span_exu
    return float(np.max(np.abs(exu_values - ref_values))) / span


def history(name: str, exu_values, ref_values, detail: str = "largest difference over the run, relative to "
                                                            "the largest range") -> Comparison:
    """A history against the reference's, relative to the largest range of a component: 1e-6;
    not compared when nothing moves."""
    error = relative_difference(exu_values, ref_values)
    return not_compared(name, NO_MOTION) if error is None else Comparison(name, error, 1e-6, detail)


def compare_tree(scenario: Scenario, built, model: gframe.GFrameModel, data: dict) -> list[Comparison]:
    """A spacecraft with moving joints or wheels (exudyn's kinematic tree) against the reference:
    mass properties and coupled frequencies at the start, histories of the hub rate, joint angles and
    wheel speeds, and the conservation of angular momentum and the energy balance of the exudyn run."""
    from scipy.integrate import simpson

    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.simulation import Simulation

    sc = built.spacecraft[0]
    x0 = moving_initial_state(model, scenario.vehicle_of(scenario.spacecraft[0]))
    recorder = MemoryRecorder()
    Simulation(built).run(recorder, progress=False)
    t = recorder.t
    ref = [model.unpack(x) for x in model.simulate(x0, scenario.simulation.duration_s, t_eval=t).x]
    results = [inertia_at_start(recorder[f"{sc.name}/system_inertia_G"][0], model, x0)]
    frequencies = moving_frequencies(built, model, x0)
    results.append(frequencies if frequencies is not None else not_compared("coupled eigenfrequencies",
                                                                            NO_FREQUENCIES))

    omega_ref = np.array([s.omega_G for s in ref])
    results.append(history("central body angular rate history", recorder[f"{sc.name}/omega_B"], omega_ref))
    data["omega"] = (t, recorder[f"{sc.name}/omega_B"], omega_ref)
    data["modal"] = (t, {})
    data["frequencies"] = ([], [], [])
    for joint in sc.build.tree.joints:
        if joint.kind == "wheel":
            results.append(history(f"wheel {joint.name} speed history",
                                   recorder[f"{sc.name}/wheel_speed_{joint.name}"][:, 0],
                                   np.array([s.wheel_speed[joint.name] for s in ref])))
        else:
            results.append(history(f"joint {joint.name} angle history",
                                   recorder[f"{sc.name}/joint_angle_{joint.name}"][:, 0],
                                   np.array([s.theta[joint.name] for s in ref])))
    energy = recorder[f"{sc.name}/kinetic_energy_about_com"][:, 0]
    work = simpson(recorder[f"{sc.name}/power_external"][:, 0] + recorder[f"{sc.name}/power_joints"][:, 0], x=t)
    external = simpson(recorder[f"{sc.name}/power_external"][:, 0], x=t)
    switching = any(load.type == "wheel_torque" for load in scenario.spacecraft[0].loads)
    if switching:
        results.append(not_compared("energy balance (exudyn)", "a wheel motor torque switches: its jump on a sample "
                                    "spoils the quadrature of the joint power to worse than 1e-6"))
    elif abs(external) > 0:
        results.append(Comparison("energy balance (exudyn)", abs((energy[-1] - energy[0]) - work) / abs(external),
                                  1e-6, "|Delta T - W_external - W_joints| / |W_external|"))
    elif np.max(energy) > 0:  # springs and wheels exchange energy with no work from outside
        results.append(Comparison("energy balance (exudyn)", abs((energy[-1] - energy[0]) - work) / np.max(energy),
                                  1e-6, "no external work: |Delta T - W_joints| / max T"))
    else:
        results.append(not_compared("energy balance (exudyn)", "no work done and no motion (W = 0 J, T = 0 J)"))
    results.append(momentum_row(recorder[f"{sc.name}/angular_momentum_I"], external_torques(scenario),
                                exchanged_momentum(recorder, sc.name)))
    return results


def compare_joints_and_gyrostat(scenario: Scenario, built, model: gframe.GFrameModel, data: dict) -> list[Comparison]:
    """A spacecraft built with joints (appendages on moving joints, generalized-alpha) or with its
    wheels as a gyrostat, against the reference: system inertia and coupled frequencies at the
    start (exudyn projects its joint constraints out with an SVD), histories of the hub rate, joint
    angles, wheel speeds and every modal coordinate, and the angular momentum of a torque-free run.
    Generalized-alpha is second-order accurate: at the steps a study uses the histories stay above
    1e-6 (tests/test_jointed.py gives the errors against the step), and the report says so."""
    from ggncs_mb.builds.base import spin_inertia
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.simulation import Simulation

    sc = built.spacecraft[0]
    vehicle = scenario.vehicle_of(scenario.spacecraft[0])
    x0 = moving_initial_state(model, vehicle)
    recorder = MemoryRecorder()
    Simulation(built).run(recorder, progress=False)
    t = recorder.t
    ref = [model.unpack(x) for x in model.simulate(x0, scenario.simulation.duration_s, t_eval=t).x]
    # the wheels' spin, left out of the channel
    spin = spin_inertia(sc.build.gyrostat)[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
    results = [inertia_at_start(recorder[f"{sc.name}/system_inertia_G"][0] + spin, model, x0)]

    frequencies = moving_frequencies(built, model, x0)  # exudyn projects its joint constraints out
    results.append(frequencies if frequencies is not None else not_compared("coupled eigenfrequencies",
                                                                            NO_FREQUENCIES))
    cantilever = cantilever_frequencies(built, model, x0)
    if cantilever is not None:
        results.append(cantilever)

    step = scenario.simulation.step_s or scenario.simulation.output_step_s
    order_note = (f"generalized-alpha at {step * 1e3:g} ms: second order, halving the step quarters this"
                  if sc.build.moving_joints() else "largest difference over the run, relative to the largest range")

    omega_ref = np.array([s.omega_G for s in ref])
    results.append(history("central body angular rate history", recorder[f"{sc.name}/omega_B"], omega_ref,
                           order_note))
    data["omega"] = (t, recorder[f"{sc.name}/omega_B"], omega_ref)
    data["frequencies"] = ([], [], [])
    modal = {}
    for name in sc.build.moving_joints():
        results.append(history(f"joint {name} angle history", recorder[f"{sc.name}/joint_angle_{name}"][:, 0],
                               np.array([s.theta[name] for s in ref]), order_note))
    for wheel in vehicle.wheels:
        results.append(history(f"wheel {wheel.name} speed history",
                               recorder[f"{sc.name}/wheel_speed_{wheel.name}"][:, 0],
                               np.array([s.wheel_speed[wheel.name] for s in ref]), order_note))
    for app in sc.build.flexible_appendages():
        eta_exu = recorder[f"{sc.name}/modal_{app.name}"]
        eta_ref = np.array([s.eta[app.name] for s in ref])
        modal[app.name] = (eta_exu, eta_ref)
        results.append(history(f"modal coordinates of {app.name}", eta_exu, eta_ref, order_note))
    data["modal"] = (t, modal)
    results.append(not_compared("energy balance (exudyn)", "this build outputs no power of its joints and wheel "
                                "motors: Delta E cannot be balanced"))
    # wheel motors are internal: only step torques change the momentum
    results.append(momentum_row(recorder[f"{sc.name}/angular_momentum_I"], external_torques(scenario),
                                exchanged_momentum(recorder, sc.name)))
    return results


def _cell(text: str) -> str:
    """Text for a Markdown table cell (a '|' in it would end the cell)."""
    return text.replace("|", "\\|")


def write_report(scenario: Scenario, source: str, results: list[Comparison], data: dict, out_dir: Path) -> Path:
    """A Markdown report with a table of the comparisons and the figures."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ggncs_mb.post.figure_files import save_figure

    out_dir.mkdir(parents=True, exist_ok=True)
    figures = []
    # one spacecraft: data["omega"] = (t, exudyn, reference); a docked stack: a dict of them by spacecraft name
    rates = data["omega"] if isinstance(data["omega"], dict) else {"": data["omega"]}
    for name, (t, omega_exu, omega_ref) in rates.items():
        fig, (ax, ax_err) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        for k in range(3):
            ax.plot(t, omega_exu[:, k], lw=1.0, label=f"exudyn omega_{'xyz'[k]}")
            ax.plot(t, omega_ref[:, k], "--", lw=1.0, label=f"G-frame omega_{'xyz'[k]}")
            ax_err.plot(t, omega_exu[:, k] - omega_ref[:, k], lw=0.8, label=f"omega_{'xyz'[k]}")
        title = f"Central body angular rate{f' of {name}' if name else ''}"
        ax.set(ylabel="angular rate omega_B [rad/s]", title=title)
        ax_err.set(ylabel="exudyn - reference [rad/s]", xlabel="time [s]")
        for a in (ax, ax_err):
            a.grid(True, lw=0.3)
            a.legend(fontsize=7)
        figures.append((title, save_figure(fig, out_dir / f"validate_omega{f'_{name}' if name else ''}.png")))
    tm, modal = data["modal"]
    if modal:
        fig, axes = plt.subplots(len(modal), 1, figsize=(9, 3 * len(modal)), sharex=True, squeeze=False)
        for ax, (name, (eta_exu, eta_ref)) in zip(axes[:, 0], modal.items(), strict=True):
            for k in range(eta_exu.shape[1]):
                ax.plot(tm, eta_exu[:, k] - eta_ref[:, k], lw=0.7, label=f"mode {k + 1}")
            ax.set(ylabel="exudyn - reference [-]", title=f"Modal coordinates of {name} (mode-set units)")
            ax.grid(True, lw=0.3)
            ax.legend(fontsize=6, ncol=5)
        axes[-1, 0].set_xlabel("time [s]")
        figures.append(("Modal coordinate differences", save_figure(fig, out_dir / "validate_modal.png")))
    f_exu, f_ref, f_rot = data["frequencies"]
    lines = [
        f"# Validation of {scenario.scenario.name}",
        "",
        f"Scenario `{source}`, {_dt.datetime.now(_dt.UTC):%Y-%m-%d %H:%M} UTC: exudyn's build against the independent "
        + data.get("reference", "G-frame formulation (validation/gframe.py), grid rotary inertia in both."),
        "",
        "| comparison | error | tolerance | result | detail |",
        "|---|---|---|---|---|",
        *[f"| {c.name} | — | — | not compared | {_cell(c.skipped)} |" if c.skipped else
          f"| {c.name} | {c.error:.2e} | {c.tolerance:.0e} | {c.status} | {_cell(c.detail)} |" for c in results],
        "",
        f"A history is compared relative to the largest range of a component of the reference; where both "
        f"formulations stay within {NO_MOTION_FLOOR:g} (SI units of the channel) it is not compared "
        "(no motion), and a row that is not compared says why.",
        "",
        *(["## Coupled eigenfrequencies (Hz)",
           "",
           "| # | exudyn | G-frame | G-frame without grid rotary inertia |",
           "|---|---|---|---|",
           *[f"| {k + 1} | {a:.6f} | {b:.6f} | {c:.6f} |"
             for k, (a, b, c) in enumerate(zip(f_exu, f_ref, f_rot, strict=True))],
           ""] if len(f_ref) else []),
        *[f"## {title}\n\n![{title}]({path.name})\n" for title, path in figures],
    ]
    path = out_dir / "validation_report.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path
