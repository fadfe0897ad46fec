"""Running a built system: solver settings, the output schedule, progress and clean stops.

The run advances exudyn's solver from one instant of the schedule to the next (``SolveSteps`` with
a new end time; a fixed-step solver takes exactly the steps one uninterrupted run would). The
schedule is the union of the output instants and the update instants of every held load (each
environment perturbation at its own interval). Between two instants nothing of Python is called:
at an update instant the due perturbations are evaluated on the true state and their force and
torque are set into exudyn's built-in loads, which hold them until the next update (zero-order
hold); at an output instant the channels are read: the state, environment, load and avionics
channels at once, and for the multi-body and geodetic channels only what they are derived from
(coordinates, rates, references), derived per batch of :data:`OUTPUT_BATCH` samples with numpy and
then appended to the results (also when the run stops early).

A ``[[simulation.stop]]`` condition (:mod:`ggncs_mb.stops`), checked at every output instant after
its sample, ends the run there: status 'stopped', with the stop record in the summary.

Ctrl-C (SIGINT) or SIGTERM ends the run after the current output interval; what was computed
stays in the results file, whose status then says 'interrupted'. During a run both signals only
raise a flag that the loop reads between intervals: a KeyboardInterrupt raised while exudyn's C++
solver runs would surface as a SystemError from inside it.

Progress is opt-in: ``progress=True`` (or ``"bar"``) draws a bar on a terminal, ``"lines"`` prints a
line to stderr at every tenth of the duration (for logs and batch jobs).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import signal
import sys
import threading
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass

import exudyn as exu
import numpy as np
from numpy.typing import NDArray
from tqdm import tqdm

from .assembly import BuiltSpacecraft, BuiltSystem
from .environment.engine import EngineLoad
from .environment.perturbations import BodyState, EnvironmentContext
from .environment.user_load import UserLoad, UserLoadError
from .outputs.avionics import avionics_channels, avionics_sample, make_truth
from .outputs.channels import BatchedGroup, ChannelSpec
from .outputs.environment import FlightOutputs, GeodeticOutputs, environment_channels
from .outputs.state import STATE_CHANNELS, held_load_channels, state_sample
from .results import MemoryRecorder, ResultsWriter
from .scenario.schema import SimulationSection
from .stops import StopMonitor, event_time

OUTPUT_BATCH = 256  # output samples derived at once (and the most an interrupted run holds unwritten)

_SOLVER_TYPES = {
    "dopri5": exu.DynamicSolverType.DOPRI5,
    "rk67": exu.DynamicSolverType.RK67,
    "rk44": exu.DynamicSolverType.RK44,
    "generalized_alpha": exu.DynamicSolverType.GeneralizedAlpha,
}


class SimulationError(RuntimeError):
    """The solver could not continue."""


@dataclass(frozen=True)
class RunSummary:
    status: str  # 'completed', 'interrupted' or 'stopped' (a [[simulation.stop]] condition fired)
    end_time_s: float
    wall_time_s: float
    samples: int
    stop: dict[str, object] | None = None  # the stop record (ggncs_mb.stops.StopMonitor.check)

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.end_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf


def update_times(load: object, duration: float) -> NDArray[np.float64]:
    """Instants at which a held load is re-evaluated: its own list, or every ``update_interval``."""
    own = getattr(load, "update_times", None)
    if own is not None:
        return np.asarray(own(duration), dtype=float)
    interval = load.update_interval
    return np.arange(math.floor(duration / interval + 1e-9) + 1) * interval


def schedule(duration: float, output_step: float, load_times: list[NDArray[np.float64]]
             ) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_]]:
    """Instants of the run, whether each is an output instant, and which held loads update there.

    ``load_times``: the update instants of each held load. Returns (times, is_output (n,), due (n, k)).
    The last instant is the end of the run, an output instant.
    """
    outputs = output_times(duration, output_step)
    rounded = [np.round(np.asarray(t, dtype=float), 9) for t in load_times]
    times = np.unique(np.concatenate([np.round(outputs, 9), *rounded]))
    times = times[(times >= 0.0) & (times <= duration + 1e-9)]
    is_output = np.isin(times, np.round(outputs, 9))
    due = np.zeros((len(times), len(load_times)), dtype=bool)
    for k, t in enumerate(rounded):
        due[:, k] = np.isin(times, t)
    return times, is_output, due


def output_times(duration: float, step: float) -> NDArray[np.float64]:
    """0, step, 2 step, ... and the duration itself as the last instant."""
    n = math.floor(duration / step + 1e-9)
    times = np.arange(n + 1) * step
    if duration - times[-1] > 1e-9 * max(1.0, duration):
        times = np.append(times, duration)
    return times


def solver_settings(sim: SimulationSection) -> exu.SimulationSettings:
    """exudyn settings of one output interval (the run moves the end time along)."""
    settings = exu.SimulationSettings()
    ti = settings.timeIntegration
    ti.solverType = _SOLVER_TYPES[sim.solver]
    ti.startTime = 0.0
    ti.endTime = sim.output_step_s
    step = sim.step_s if sim.step_s is not None else sim.output_step_s
    ti.numberOfSteps = max(1, round(sim.output_step_s / step))
    ti.verboseMode = 0
    ti.automaticStepSize = sim.solver == "dopri5"
    ti.initialStepSize = min(1.0, step)  # a first trial step of a whole output interval can leave the orbit
    ti.relativeTolerance = sim.relative_tolerance
    ti.absoluteTolerance = sim.absolute_tolerance
    ti.explicit.computeEndOfStepAccelerations = False  # -19 % time; accelerations are not output
    ti.generalizedAlpha.spectralRadius = sim.spectral_radius
    # Newton's absolute residual tolerance: exudyn's 1e-10 cannot be met with coordinates of 7e6 m
    # (an orbit) and small steps (measured: Newton failed at 1 ms with appendages on revolute
    # joints); 1e-6 leaves the result as it was to 1e-7 of the joint angle's range.
    ti.newton.absoluteTolerance = 1e-6
    if sim.newton_tolerance is not None:
        ti.newton.absoluteTolerance = ti.newton.relativeTolerance = sim.newton_tolerance
    if sim.solver != "generalized_alpha":
        # The explicit solvers factorise the mass matrix at every stage: Eigen's partial-pivot LU
        # measured 1.5x faster than exudyn's default on the seed's flexible example (24 coordinates).
        # It does not report a singular matrix; the run checks that the state stays finite instead.
        settings.linearSolver.solverType = exu.LinearSolverType.EigenDense
    settings.solution.file.write = False  # results go to the HDF5 file, not exudyn's text file
    settings.solution.sensors.writePeriod = 1e30
    return settings


SPARSE_ABOVE_COORDINATES = 64  # the break-even of dense and sparse LU for independent rigid bodies


def linear_solver(sim: SimulationSection, coordinates: int, spacecraft: int,
                  default: exu.LinearSolverType) -> exu.LinearSolverType:
    """The linear solver of a run: ``default`` (solver_settings' choice), except for an explicit
    solver on a system of several spacecraft with more than SPARSE_ABOVE_COORDINATES coordinates,
    which gets Eigen's sparse LU. Unlinked spacecraft make a block-diagonal mass matrix, which the
    explicit solvers factorise at every stage: dense LU costs n^3 there, sparse LU n. Measured
    (benchmarks/formation.py, CPU time, rigid satellites of 6 coordinates): sparse/dense 1.27 at 6,
    1.02 at 24, 1.23 at 48, 0.71 at 96, 0.51 at 192 coordinates; 64 satellites ran 4.7x faster. A
    single spacecraft keeps the dense LU (its flexible appendages couple every mode to its node:
    sparse was 1.36x slower on the seed's flexible example, 24 coordinates)."""
    if sim.solver != "generalized_alpha" and spacecraft > 1 and coordinates > SPARSE_ABOVE_COORDINATES:
        return exu.LinearSolverType.EigenSparse
    return default


def _engine_mass_channel(sc: BuiltSpacecraft) -> bool:
    """Whether the run adds a ``mass`` channel for the engines (the thrusters' avionics channels have one)."""
    return any(isinstance(load.perturbation, EngineLoad) for load in sc.held_loads) and not (
        sc.avionics is not None and sc.avionics.thrusters)


def _one_instant_flight(mbs: exu.MainSystem, group: FlightOutputs):
    """The flight parameters of a body state now, as FlightOutputs derives them (its channels by name;
    one-wide ones as floats)."""
    def flight(state: BodyState) -> dict[str, object]:
        derived = group.derive([group.capture(mbs, state)])
        return {name: float(value[0, 0]) if value.shape[1] == 1 else value[0].copy() for name, value in derived.items()}

    return flight


class _InterruptFlag:
    def __init__(self) -> None:
        self.raised = False

    def __call__(self, signum: int, frame: object) -> None:
        self.raised = True


@contextlib.contextmanager
def _sigint_as_flag() -> Iterator[_InterruptFlag]:
    """While active, Ctrl-C (SIGINT) and SIGTERM set the yielded flag instead of raising or
    ending the process (main thread only)."""
    flag = _InterruptFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return
    previous = {signum: signal.signal(signum, flag) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield flag
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


class _ProgressLines:
    """A line on stderr at every tenth of the simulated duration: simulated and wall time, ETA."""

    def __init__(self, duration: float, start: float) -> None:
        self.duration, self.start, self.next_tenth = duration, start, 1

    def update(self, t: float) -> None:
        if self.duration <= 0 or t < self.next_tenth * self.duration / 10 * (1 - 1e-12):
            return
        self.next_tenth = min(int(10 * t / self.duration * (1 + 1e-12)), 10) + 1
        wall = time.perf_counter() - self.start
        left = wall * (self.duration - t) / t if t > 0 else math.inf
        print(f"ggncs: {100 * t / self.duration:3.0f} %  {t:.6g} of {self.duration:.6g} s simulated, "
              f"{wall:.3g} s wall, about {left:.3g} s left", file=sys.stderr, flush=True)


def _make_solver(solver: str) -> exu.MainSolverExplicit | exu.MainSolverImplicitSecondOrder:
    if solver == "generalized_alpha":
        return exu.MainSolverImplicitSecondOrder()
    return exu.MainSolverExplicit()


class Simulation:
    """One run of a built system."""

    def __init__(self, built: BuiltSystem):
        self.built = built
        self.sim = built.scenario.simulation
        self.held = [(sc, load) for sc in built.spacecraft for load in sc.held_loads]
        self.controls = [control for sc in built.spacecraft for control in sc.build.controls()]
        self.controls += [built_link.link for built_link in built.links]  # switched at their events
        self.avionics = [sc for sc in built.spacecraft if sc.avionics is not None]
        # channel groups captured at each output and derived per batch (ggncs_mb.outputs.channels)
        self.batched: list[tuple[BuiltSpacecraft, BatchedGroup]] = []
        for sc in built.spacecraft:
            if built.probe is not None and built.probe.atmosphere is not None:
                self.batched.append((sc, FlightOutputs.of(built, sc)))
            elif built.probe is not None:
                self.batched.append((sc, GeodeticOutputs(built.rotation, built.planet)))
            self.batched += [(sc, group) for group in sc.build.batched(sc)]
        self.times, self.is_output, self.due = schedule(
            self.sim.duration_s, self.sim.output_step_s,
            [update_times(load.perturbation, self.sim.duration_s) for _, load in self.held]
            + [control.update_times(self.sim.duration_s) for control in self.controls]
            + [sc.avionics.update_times(self.sim.duration_s) for sc in self.avionics])
        self.stops = StopMonitor(built)
        self._bind_force_blocks()

    def _bind_force_blocks(self) -> None:
        """Give the engines the run's events (:func:`ggncs_mb.stops.event_time`, their spacecraft's) and
        the user loads the flight parameters of a state (the FlightOutputs computation of one instant;
        None without an atmosphere)."""
        built = self.built
        for sc in built.spacecraft:
            flight = None
            if built.probe is not None and built.probe.atmosphere is not None:
                flight = _one_instant_flight(self.built.mbs, FlightOutputs.of(built, sc))
            for load in sc.held_loads:
                if isinstance(load.perturbation, EngineLoad):
                    load.perturbation.event_time = (lambda kind, qualifier, name=sc.name:
                                                    event_time(built, kind, name, qualifier))
                elif isinstance(load.perturbation, UserLoad):
                    load.perturbation.flight = flight

    def _set_propellant(self, sc: BuiltSpacecraft) -> None:
        """The propellant left in the thrusters' tank (those that track it) and in each engine's."""
        thrusters = sum(t.propellant_mass for t in sc.avionics.thrusters if math.isfinite(t.propellant_mass)) \
            if sc.avionics is not None else 0.0
        engines = [m for load in sc.held_loads if isinstance(load.perturbation, EngineLoad)
                   for m in load.perturbation.propellant_kg()]
        sc.build.set_propellant(self.built.mbs, thrusters, engines)

    def channels(self) -> dict[str, list[ChannelSpec]]:
        """State, environment and held-load channels of every spacecraft."""
        environment = environment_channels(self.built.probe)
        out = {}
        for sc in self.built.spacecraft:
            specs = [*STATE_CHANNELS, *environment, *held_load_channels(sc.held_loads)]
            specs += sc.build.channels()
            for owner, outputs in self.batched:
                if owner is sc:
                    specs += outputs.channels()
            if sc.avionics is not None:
                specs += avionics_channels(sc)
            if _engine_mass_channel(sc):
                specs.append(ChannelSpec("mass", 1, "kg", "", "total mass of the spacecraft (its engines burn)"))
            for built_link in self.built.links:
                if built_link.owner == sc.name:
                    specs += built_link.channels()
            out[sc.name] = specs
        for group in self.built.system_outputs:
            for name, specs in group.channels().items():
                out[name] += specs
        return out

    def body_state(self, sc: BuiltSpacecraft) -> BodyState:
        # the mass is the whole spacecraft's: the field forces (third bodies, harmonics) pull all of it
        return sc.build.body_state(self.built.mbs)

    def context(self, t: float) -> EnvironmentContext:
        b = self.built
        return EnvironmentContext(t, b.epoch, b.planet, b.rotation, b.ephemeris)

    def update_loads(self, t: float, due: NDArray[np.bool_], ctx: EnvironmentContext) -> None:
        """Evaluate the held loads due at t on the current state and set them into exudyn."""
        states: dict[str, BodyState] = {}
        for k, (sc, load) in enumerate(self.held):
            if not due[k]:
                continue
            if sc.name not in states:
                state = self.body_state(sc)
                states[sc.name] = dataclasses.replace(state, inertia_B=sc.build.gradient_inertia_B(self.built.mbs,
                                                                                                    state))
            try:
                force_I, torque_B = load.perturbation.evaluate(ctx, states[sc.name])
            except UserLoadError:
                raise
            except Exception as exc:
                if not getattr(load.perturbation, "user_code", False):
                    raise
                where = traceback.extract_tb(exc.__traceback__)[-1]
                raise SimulationError(f"at t = {t:.6g} s the user load {load.perturbation.field} of {sc.name} "
                                      f"failed: {type(exc).__name__}: {exc} ({where.filename}, line {where.lineno})"
                                      ) from None
            load.set(self.built.mbs, force_I, torque_B)
        for sc in self.built.spacecraft:
            if sc.name in states:
                sc.build.loads_changed(self.built.mbs, sc.loads())
                if sc.build.mass_changes and any(isinstance(load.perturbation, EngineLoad) for load in sc.held_loads):
                    self._set_propellant(sc)

    def update_avionics(self, t: float, due: NDArray[np.bool_], ctx: EnvironmentContext) -> None:
        """Run each due spacecraft's sensors, GNC and actuators on its true state; set what the
        actuators apply into exudyn (held loads, wheel motor torques, the mass after a burn)."""
        mbs = self.built.mbs
        for sc, is_due in zip(self.avionics, due, strict=True):
            if not is_due:
                continue
            state = self.body_state(sc)
            truth = make_truth(self.built, sc, ctx, state)
            try:
                applied = sc.avionics.step(t, truth)
            except Exception as exc:  # a block (a user's GNC class, say) failed: stop, keep what was computed
                where = traceback.extract_tb(exc.__traceback__)[-1]
                raise SimulationError(f"at t = {t:.6g} s the avionics of {sc.name} failed: {type(exc).__name__}: "
                                      f"{exc} ({where.filename}, line {where.lineno})") from None
            sc.actuator_load.set(mbs, state.C_IB @ applied.force_B, applied.torque_B)
            sc.build.loads_changed(mbs, sc.loads())
            sc.build.set_wheel_torques(mbs, t, applied.wheel_torques)
            if sc.build.mass_changes:
                self._set_propellant(sc)

    def update_controls(self, t: float, due: NDArray[np.bool_]) -> None:
        for control, is_due in zip(self.controls, due, strict=True):
            if is_due:
                try:
                    control.apply(self.built.mbs, t)
                except RuntimeError as exc:
                    raise SimulationError(f"at t = {t:.6g} s: {exc}") from None

    def sample(self, ctx: EnvironmentContext | None = None) -> tuple[dict[tuple[str, str], NDArray[np.float64]],
                                                                    list[tuple]]:
        """The channels of every spacecraft now: those read at once, and the captures from which
        :meth:`derive` makes the batched ones."""
        out: dict[tuple[str, str], NDArray[np.float64]] = {}
        states: dict[str, BodyState] = {}
        probe = self.built.probe
        for sc in self.built.spacecraft:
            state = states[sc.name] = self.body_state(sc)
            own = state_sample(state, sc.held_loads)
            if probe is not None and ctx is not None:
                own.update(probe.evaluate(ctx, state))
            out.update({(sc.name, key): value for key, value in own.items()})
            out.update({(sc.name, key): value for key, value in sc.build.sample(self.built.mbs, state).items()})
            if sc.avionics is not None:
                out.update({(sc.name, key): value for key, value in avionics_sample(sc, state).items()})
            if _engine_mass_channel(sc):
                out[(sc.name, "mass")] = np.array([sc.total_mass])
        for built_link in self.built.links:
            out.update({(built_link.owner, key): value for key, value in built_link.sample(self.built.mbs).items()})
        captures = [outputs.capture(self.built.mbs, states[sc.name]) for sc, outputs in self.batched]
        return out, captures

    def derive(self, pending: list[tuple[float, dict, list[tuple]]]) -> list[tuple[float, dict]]:
        """Whole samples (time, every channel) from samples as :meth:`sample` gave them."""
        if not pending:
            return []
        rows = [dict(immediate) for _, immediate, _ in pending]
        for g, (sc, outputs) in enumerate(self.batched):
            for key, values in outputs.derive([captures[g] for _, _, captures in pending]).items():
                for row, value in zip(rows, values, strict=True):
                    row[(sc.name, key)] = value
        if self.built.system_outputs:  # from every spacecraft's rows, once they are whole
            times = np.array([t for t, _, _ in pending])
            for group in self.built.system_outputs:
                for key, values in group.derive(times, rows).items():
                    for row, value in zip(rows, values, strict=True):
                        row[key] = value
        return [(t, row) for (t, _, _), row in zip(pending, rows, strict=True)]

    def _emit(self, writer: ResultsWriter | MemoryRecorder | None, pending: list) -> None:
        """Derive the pending samples and hand them to the writer."""
        if writer is not None:
            for t, row in self.derive(pending):
                writer.append(t, row)
        pending.clear()

    def run(self, writer: ResultsWriter | MemoryRecorder | None = None, progress: bool | str = False) -> RunSummary:
        """Integrate to the end (or to Ctrl-C or SIGTERM), appending each output instant to ``writer``.

        ``progress``: False (default), True or "bar" (a bar on stderr), "lines" (a line every 10 %)."""
        mbs = self.built.mbs
        settings = solver_settings(self.sim)
        settings.linearSolver.solverType = linear_solver(self.sim, mbs.systemData.ODE2Size(),
                                                         len(self.built.spacecraft), settings.linearSolver.solverType)
        solver = _make_solver(self.sim.solver)
        start = time.perf_counter()
        samples = 0
        status = "completed"
        stop: dict[str, object] | None = None
        t_done = 0.0
        bar = tqdm(total=float(self.sim.duration_s), unit="s sim", disable=progress not in (True, "bar"),
                   leave=False, bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} s [{elapsed}<{remaining}]")
        lines = _ProgressLines(float(self.sim.duration_s), start) if progress == "lines" else None
        times, is_output, due = self.times, self.is_output, self.due
        if any(sc.build.needs_accelerations for sc in self.built.spacecraft):
            settings.timeIntegration.explicit.computeEndOfStepAccelerations = True  # the grids' accelerations
        if any(sc.build.mass_changes for sc in self.built.spacecraft):
            settings.timeIntegration.reuseConstantMassMatrix = False  # the mass changes as thrusters and engines burn
        pending: list[tuple[float, dict, list[tuple]]] = []
        n_held, n_controls = len(self.held), len(self.controls)
        controls = slice(n_held, n_held + n_controls)
        avionics = slice(n_held + n_controls, None)
        initialized = False
        try:
            with _sigint_as_flag() as interrupt:
                ctx = self.context(0.0)
                self.update_controls(0.0, due[0, controls])
                self.update_loads(0.0, due[0, :n_held], ctx)
                self.update_avionics(0.0, due[0, avionics], ctx)
                if not solver.InitializeSolver(mbs, settings):
                    raise SimulationError(f"exudyn could not initialise the solver: {solver.GetErrorString()}")
                initialized = True
                if writer is not None:
                    pending.append((0.0, *self.sample(ctx)))
                samples = 1
                stop = self._check_stop(0.0, ctx)
                if stop is not None:
                    status = "stopped"
                for i in range(1 if stop is None else len(times), len(times)):
                    if interrupt.raised:
                        status = "interrupted"
                        break
                    t_next = float(times[i])
                    solver.it.endTime = t_next
                    try:
                        solved = solver.SolveSteps(mbs, settings)
                    except exu.ExudynError as exc:  # InternalError, SolverError, ...: one line, the run's place
                        text = next((ln.strip() for ln in str(exc).splitlines() if ln.strip()), "no error text")
                        raise SimulationError(f"exudyn stopped at t = {solver.it.currentTime:.6g} s with "
                                              f"{type(exc).__name__}: {text}") from exc  # --debug shows both
                    if not solved:
                        raise SimulationError(f"solver {self.sim.solver} failed at t = {solver.it.currentTime:.6g} s: "
                                              f"{solver.GetErrorString() or 'no error text'}")
                    if not np.isfinite(mbs.systemData.GetODE2Coordinates()).all():
                        raise SimulationError(f"the state is no longer finite at t = {t_next:.6g} s: a singular mass "
                                              "matrix (a massless body or mode) or a step too long for the system's "
                                              "highest frequency")
                    ctx = self.context(t_next)
                    if due[i].any():  # first, so that a sample shows the loads held from its instant on
                        self.update_controls(t_next, due[i, controls])
                        self.update_loads(t_next, due[i, :n_held], ctx)
                        self.update_avionics(t_next, due[i, avionics], ctx)
                    if is_output[i]:
                        if writer is not None:
                            pending.append((t_next, *self.sample(ctx)))
                            if len(pending) >= OUTPUT_BATCH:
                                self._emit(writer, pending)
                        samples += 1
                        bar.update(t_next - t_done)
                        t_done = t_next
                        if lines is not None:
                            lines.update(t_done)
                        stop = self._check_stop(t_next, ctx)
                        if stop is not None:
                            status = "stopped"
                            break
        except KeyboardInterrupt:  # a Ctrl-C outside the flag's reach (not the main thread)
            status = "interrupted"
        finally:
            self._emit(writer, pending)  # what was computed is kept, whatever stopped the run
            bar.close()
            if initialized:  # FinalizeSolver of a solver never initialised raises, hiding what stopped the run
                solver.FinalizeSolver(mbs, settings)
        return RunSummary(status, t_done, time.perf_counter() - start, samples, stop)

    def _check_stop(self, t: float, ctx: EnvironmentContext) -> dict[str, object] | None:
        """The stop record of the first [[simulation.stop]] condition that fires at output instant t."""
        if not self.stops:
            return None
        return self.stops.check(t, {sc.name: self.body_state(sc) for sc in self.built.spacecraft}, ctx)
