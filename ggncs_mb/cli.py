"""The ``ggncs`` command: run, check, plot and export.

A user error (a bad scenario, a missing file, an unknown channel, an output folder that cannot
take the results) prints one message naming the file and the field and exits with status 2,
without a traceback and before anything is written. Any other failure (the solver, exudyn, a
bug) is one line and exit status 1; ``--debug`` shows its traceback. Ctrl-C and SIGTERM stop a
run, keep what it computed and exit with 130.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from pathlib import Path

EXIT_SIMULATION_FAILED = 1
EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130


class UserError(Exception):
    """Something the user can fix; its text is the whole message."""


def _load(path: str, allow_user_code: bool = False):
    from .scenario.loader import ScenarioError, load_scenario

    try:
        return load_scenario(path, allow_user_code), Path(path).read_text(encoding="utf-8")
    except ScenarioError as exc:
        raise UserError(str(exc)) from None


def _load_results(path: str):
    from .results import Results, ResultsFormatError

    try:
        return Results.load(path)
    except ResultsFormatError as exc:
        raise UserError(str(exc)) from None


def cmd_run(args: argparse.Namespace) -> int:
    scenario, text = _load(args.scenario, args.allow_user_code)
    from .environment.user_load import UserLoadError
    from .pipeline import run_scenario
    from .runner import OutputPathError, ResultsTooLargeError, file_stem
    from .scenario.instantiate_avionics import AvionicsBuildError
    from .simulation import SimulationError
    from .stops import describe_stop

    stem = file_stem(scenario.scenario.name)
    out_dir = Path(args.output) if args.output else Path("results") / stem
    progress = False if args.quiet else "bar" if sys.stderr.isatty() else "lines"
    try:
        outcome = run_scenario(scenario, out_dir, scenario_text=text, progress=progress, plots=not args.no_plots,
                               keep_failed=args.keep_failed)
    except OutputPathError as exc:  # before anything is built or written
        raise UserError(f"-o: {exc}" if args.output else str(exc)) from None
    except ResultsTooLargeError as exc:  # before the run, nothing written
        raise UserError(f"{args.scenario}: {exc}") from None
    except AvionicsBuildError as exc:  # raised while building, before the results file exists
        raise UserError(f"{args.scenario}: {exc}") from None
    except UserLoadError as exc:  # a user load's class returned no force and moment: the scenario's error
        if args.debug:
            raise
        raise UserError(f"{args.scenario}: {exc}") from None
    except Exception as exc:  # SimulationError (the solver, exudyn, a GNC class) or a bug: one line, exit 1
        if args.debug:
            raise
        what = (str(exc) if isinstance(exc, SimulationError) else
                f"{type(exc).__name__}: " + next((ln.strip() for ln in str(exc).splitlines() if ln.strip()), ""))
        kept = (f"what was computed is in {out_dir / (stem + '.h5')} (status 'failed')" if args.keep_failed
                else "no results were written (--keep-failed keeps what was computed)")
        print(f"ggncs: the run failed: {what}; {kept}", file=sys.stderr)
        return EXIT_SIMULATION_FAILED
    s = outcome.summary
    print(f"{s.status}: {s.end_time_s:.6g} s simulated in {s.wall_time_s:.3g} s "
          f"({s.realtime_factor:.4g} simulated s per wall s), {s.samples} samples")
    if s.stop is not None:
        print(f"stopped: {describe_stop(s.stop)}")
    print(f"results: {outcome.results_path}")
    for path in outcome.plot_paths:
        print(f"plot:    {path}")
    for name, why in outcome.plots_skipped.items():
        print(f"plot skipped: {name}: {why}")
    if outcome.csv_path:
        print(f"csv:     {outcome.csv_path}")
    return 0 if s.status in ("completed", "stopped") else EXIT_INTERRUPTED


def cmd_check(args: argparse.Namespace) -> int:
    from .scenario.parachute_schema import start_trigger_warnings

    scenario, _ = _load(args.scenario, args.allow_user_code)
    print(describe(scenario))
    for note in start_trigger_warnings(scenario):  # valid, but likely not what was meant
        print(f"warning: {note}")
    return 0


def describe(scenario) -> str:
    """A human-readable summary of a valid scenario."""
    import numpy as np

    from .builds.choice import choose_build
    from .frames.kepler import cartesian_to_kepler, orbital_period
    from .scenario.instantiate import make_gravity, make_planet
    from .scenario.stop_schema import stop_surface

    planet = make_planet(scenario)
    gravity = make_gravity(scenario)
    sim = scenario.simulation
    g = scenario.environment.gravity
    lines = [
        f"scenario {scenario.scenario.name!r}: {scenario.scenario.description}".rstrip(": "),
        f"  epoch         {scenario.epoch_utc} UTC",
        f"  central body  {planet.name} (GM {planet.gm:.10g} m^3/s^2, R {planet.equatorial_radius / 1e3:.3f} km)",
        f"  gravity       {g.model}" + (f" to J{g.degree}, pole {np.round(gravity.pole_I, 6).tolist()} in I"
                                        if g.model == "zonal" else "")
        + (f" {g.degree}x{g.order if g.order is not None else g.degree}, held {g.update_interval_s:g} s"
           if g.model == "spherical_harmonics" else "")
        + (", gravity-gradient torque" if g.gravity_gradient_torque else ""),
        *environment_lines(scenario),
        f"  simulation    {sim.duration_s:.6g} s with {sim.solver}"
        + (f", step {sim.step_s:g} s" if sim.step_s else f", tolerances rel {sim.relative_tolerance:g} "
           f"abs {sim.absolute_tolerance:g}") + f", output every {sim.output_step_s:g} s",
    ]
    for stop in sim.stop:  # checked at every output instant (ggncs_mb.stops)
        if stop.when == "ground_impact":
            what = f"terrain {stop.terrain_height_m:g} m above the {stop_surface(stop, planet)}"
        elif stop.when == "altitude_below":
            what = f"altitude {stop.value_m:g} m" + (" above the areoid" if stop_surface(stop, planet) == "areoid"
                                                     else "")
        elif stop.when == "mach_below":
            what = f"Mach {stop.value:g}"
        else:
            owner = ("parachute" if stop.event.startswith("parachute_") else "engine"
                     if stop.event.startswith("engine_") else "link")
            what = f"{stop.delay_s:g} s after " + (f"mode {stop.mode!r}" if stop.event == "mode"
                                                    else f"{stop.event} of {getattr(stop, owner) or 'any ' + owner}")
        lines.append(f"  stop          {stop.when}: {what}" + (f" ({stop.spacecraft})" if stop.spacecraft else "")
                     + ", at the output instants")
    for sc in scenario.spacecraft:
        body = scenario.vehicle_of(sc).body
        r, v = scenario.initial_orbit(sc, planet.gm)
        lines.append(f"  spacecraft {sc.name!r}: central body {body.mass_properties(scenario.base_dir)[0]:g} kg"
                     + (f" (vehicle {sc.vehicle!r}" + (f", overriding {', '.join(override_paths(sc.vehicle_overrides))}"
                                                      if sc.vehicle_overrides else "") + ")" if sc.vehicle else ""))
        if sc.orbit.type == "relative":
            lines.append(f"    starts at {sc.orbit.position_L_m} m, {sc.orbit.velocity_L_m_s} m/s in the LVLH frame of "
                         f"{sc.orbit.to!r}")
        if sc.attitude.frame == "spacecraft":
            lines.append(f"    attitude given relative to the central-body frame of {sc.attitude.to!r}")
        if np.linalg.norm(np.cross(r, v)) > 0:
            el = cartesian_to_kepler(r, v, planet.gm)
            period = orbital_period(el.a, planet.gm) if el.e < 1 else math.nan
            lines.append(f"    orbit a {el.a / 1e3:.3f} km, e {el.e:.6f}, i {math.degrees(el.i):.4f} deg, "
                         f"periapsis altitude {(el.a * (1 - el.e) - planet.equatorial_radius) / 1e3:.1f} km, "
                         f"period {period / 3600:.4f} h")
        else:
            lines.append(f"    state r {np.round(r / 1e3, 3).tolist()} km, v {np.round(v, 3).tolist()} m/s "
                         "(no orbital plane)")
        vehicle = scenario.vehicle_of(sc)
        choice = choose_build(vehicle)
        lines.append(f"    build {choice.kind}: {choice.reason}")
        for appendage in vehicle.appendages:
            joint = appendage.joint
            how = "fixed" if joint.type == "fixed" else f"revolute, {joint.state} at {joint.angle_deg:g} deg"
            if joint.state == "spring":
                how += f", k {joint.stiffness_N_m_rad:g} N m/rad, c {joint.damping_N_m_s_rad:g} N m s/rad"
            elif joint.state == "driven":
                drive = joint.drive
                how += f", drive {drive.mode} " + (f"{drive.rate_deg_s:g} deg/s" if drive.mode == "rate"
                                                    else f"profile of {len(drive.profile_s_deg)} points")
            what = (f"rigid, {appendage.mass_kg:g} kg" if appendage.type == "rigid"
                    else f"flexible, modes from {appendage.modes_file}")
            lines.append(f"    appendage {appendage.name!r}: {what}; joint {how} at {joint.position_G_m} m in G")
        for wheel in vehicle.wheels:
            lines.append(f"    wheel {wheel.name!r}: axis {wheel.axis_G} in G, spin inertia "
                         f"{wheel.spin_inertia_kg_m2:g} kg m^2, {wheel.speed_rpm:g} rpm")
        for load in sc.loads:
            until = f" to {load.end_s:g} s" if load.end_s is not None else ""
            if load.type == "wheel_torque":
                lines.append(f"    load: motor torque {load.torque_N_m:g} N m on wheel {load.wheel!r} from "
                             f"{load.start_s:g} s{until}")
            else:
                lines.append(f"    load: torque {load.torque_G_N_m} N m in G from {load.start_s:g} s{until}")
        for port in vehicle.docking_ports:
            where = (f"at {port.position_G_m} m in G" if port.appendage is None
                     else f"on appendage {port.appendage!r} at {port.position_A_m} m in its frame A")
            lines.append(f"    docking port {port.name!r}: {port.type} {where}"
                         + (f", contact ring of {port.contact.points} points at {port.contact.ring_radius_m:g} m, "
                            f"{port.contact.stiffness_N_m:g} N/m and {port.contact.damping_N_s_m:g} N s/m each, "
                            "no friction" if port.contact is not None
                            else ", no contact (passes through until captured)"))
        lines += avionics_lines(vehicle, sc, scenario.user_code_allowed)
    for link in scenario.links:
        lines.append(f"  link {link.link_name!r}: {link.type} {link.chaser_port} -> {link.target_port}, "
                     f"{link.initially} at the start, capture checked every {link.update_interval_s:g} s"
                     + ("" if link.latch is None else ", rigid latch (a joint on all six axes)" if link.latch.rigid
                        else ", latch (a stiffer spring)")
                     + (f", released at {link.release_at_s:g} s" if link.release_at_s is not None else "")
                     + (f" with a {link.separation_stiffness_N_m:g} N/m separation spring of "
                        f"{link.separation_stroke_m:g} m stroke" if link.separation_stiffness_N_m > 0 else "")
                     + " (exudyn items: a RigidBodySpringDamper for the rotation; central SpringDampers for a diagonal "
                     "translation, else the RigidBodySpringDamper, which then does not conserve angular momentum)")
    pairs = scenario.relative_pairs()
    for chief in dict.fromkeys(chief for chief, _ in pairs):
        lines.append(f"  relative      {', '.join(d for c, d in pairs if c == chief)} about {chief!r} (LVLH, "
                     "curvilinear, range, relative elements)")
    return "\n".join(lines)


def _actuator_detail(actuator) -> str:
    if actuator.type == "reaction_wheels":
        return f"wheels {', '.join(actuator.wheels)}"
    if actuator.type == "thrusters":
        return (f"{len(actuator.thrusters)} x {actuator.thrust_N:g} N, Isp {actuator.specific_impulse_s:g} s, "
                f"{actuator.propellant_kg:g} kg propellant")
    ideal = actuator.errors.model_dump() == type(actuator.errors)().model_dump()
    limit = (f"max {actuator.max_dipole_A_m2:g} A m^2" if actuator.type == "magnetorquers" else
             f"max {actuator.max_torque_N_m:g} N m" if actuator.max_torque_N_m is not None else "no limit")
    return f"{limit}, " + ("ideal" if ideal else "with command errors")


def avionics_lines(vehicle, sc, user_code_allowed: bool = False) -> list[str]:
    """Sensors, actuators and the GNC of one spacecraft, with their rates and error terms."""
    lines = []
    for sensor in vehicle.sensors:
        errors = [name for name, value in sensor.model_dump(exclude={
            "type", "name", "rate_hz", "delay_s", "orientation", "bias_correlation_time_s", "target", "position_G_m",
            "target_point_m", "field_of_view_deg", "min_range_m", "max_range_m", "range_rate", "link"}).items()
                  if value not in (0.0, None, [0.0] * 2, [0.0] * 3, [0.0] * 6)
                  and not (isinstance(value, dict) and not any(value.values()))]  # air data's noise, bias
        target = getattr(sensor, "target", None) or getattr(sensor, "link", None)
        lines.append(f"    sensor {sensor.name!r}: {sensor.type} at {sensor.rate_hz:g} Hz"
                     + (f" on {target!r}" if target else "")
                     + (f", delay {sensor.delay_s:g} s" if sensor.delay_s else "")
                     + (f"; errors: {', '.join(errors)}" if errors else "; ideal"))
    for actuator in vehicle.actuators:
        lines.append(f"    actuator {actuator.name!r}: {actuator.type} at {actuator.rate_hz:g} Hz, "
                     f"{_actuator_detail(actuator)}")
    gnc = sc.gnc
    if gnc is not None:
        if gnc.custom_class is not None:
            lines.append(f"    gnc: user class {gnc.custom_class} at {gnc.rate_hz:g} Hz"
                         + ("" if user_code_allowed else " (not imported: --allow-user-code imports and checks it)"))
        else:
            nav = gnc.navigation
            modes = ", ".join(f"{m.name} ({m.guidance}" + (f", {m.translation.type}" if m.translation else "") + ")"
                              for m in gnc.modes)
            relative = (f", relative {gnc.relative_navigation} to {gnc.target!r}"
                        if gnc.relative_navigation != "none" else "")
            lines.append(f"    gnc at {gnc.rate_hz:g} Hz: attitude {nav.attitude}, orbit {nav.orbit}{relative}; "
                         f"modes {modes}; {len(gnc.events)} events")
    return lines


def override_paths(overrides: dict, where: str = "") -> list[str]:
    """The field paths a vehicle_overrides table sets ('body.mass_kg', 'sensors.gyro.rate_hz')."""
    paths = []
    for key, value in overrides.items():
        path = f"{where}.{key}" if where else str(key)
        paths += override_paths(value, path) if isinstance(value, dict) and value else [path]
    return paths


def environment_lines(scenario) -> list[str]:
    from .scenario.instantiate import ephemeris_model

    env = scenario.environment
    lines = []
    if env.third_body.bodies:
        lines.append(f"  third bodies  {', '.join(env.third_body.bodies)} ({ephemeris_model(scenario)}), "
                     f"held {env.third_body.update_interval_s:g} s")
    a = env.atmosphere
    if a.model != "none":
        extra = f" F10.7 {a.f107_sfu:g}/{a.f107a_sfu:g} sfu, Ap {a.ap}" if a.model == "nrlmsis" else ""
        from .scenario.instantiate import atmosphere_height_reference

        lines.append(f"  atmosphere    {a.model}{extra}, {'co-rotating' if a.corotating else 'at rest'}, "
                     f"heights above the {atmosphere_height_reference(scenario)}, held {a.update_interval_s:g} s")
    m = env.magnetic_field
    if m.model != "none":
        lines.append(f"  magnetic      {m.model}" + (f" to degree {m.degree}" if m.model == "igrf" else "")
                     + f", held {m.update_interval_s:g} s")
    r = env.solar_radiation
    if r.pressure:
        lines.append(f"  radiation     pressure, {r.shadow} shadow, {r.flux_1au_w_m2:g} W/m^2 at 1 AU, "
                     f"held {r.update_interval_s:g} s")
    from .environment.flight import STANDARD_GRAVITY

    for table, vehicle in scenario.vehicle_tables():
        if vehicle.parachutes:
            chutes = ", ".join(f"{p.name} ({'/'.join(f'{a:g}' for a in p.drag_areas)} m^2, {_trigger_text(p.trigger)})"
                               for p in vehicle.parachutes)
            lines.append(f"  parachutes    {table}: {chutes}, held "
                         f"{min(p.update_interval_s for p in vehicle.parachutes):g} s")
            for p in vehicle.parachutes:
                if p.canopy is not None:
                    c = p.canopy
                    lines.append(f"    canopy      {p.name}: a body of {c.mass_kg:g} kg on a {c.riser} riser of "
                                 f"{c.riser_length_m:g} m, {c.riser_stiffness_N_m:g} N/m, {c.riser_damping_N_s_m:g} "
                                 "N s/m; its drag held over each solver step")
        for e in vehicle.engines:
            burn = e.propellant_kg * STANDARD_GRAVITY * e.isp_s / e.thrust_N
            lines.append(f"  engine        {table}: {e.name}, {e.thrust_N:g} N, Isp {e.isp_s:g} s, "
                         f"{e.propellant_kg:g} kg ({burn:.4g} s burn), ignition {_ignition_text(e.ignition)}")
        for u in vehicle.user_loads:
            lines.append(f"  user load     {table}: {u.name}, class {u.custom_class} (force in {u.force_frame}), "
                         f"held {u.update_interval_s:g} s"
                         + ("" if scenario.user_code_allowed else " (not imported: --allow-user-code imports and "
                            "checks it)"))
    return lines


def _ignition_text(ignition) -> str:
    """An engine's ignition in words."""
    if ignition.at_s is not None:
        return f"at {ignition.at_s:g} s"
    after = ignition.after
    which = next((f" {v}" for v in after.qualifier().values()), "")
    return f"{after.delay_s:g} s after {after.event}{which}"


def _trigger_text(trigger) -> str:
    if trigger.mode is not None:
        return f"on entering GNC mode {trigger.mode}"
    if trigger.after is not None:
        return f"{trigger.after.delay_s:g} s after {trigger.after.parachute} {trigger.after.event}"
    field = next(name for name in type(trigger).model_fields if getattr(trigger, name) is not None)
    return f"{field} {getattr(trigger, field):g}"


def cmd_plot(args: argparse.Namespace) -> int:
    results = _load_results(args.results)
    from .post.plots import PLOTTERS, PlotUnavailableError, make_plots

    unknown = [n for n in (args.only or []) if n not in PLOTTERS]
    if unknown:
        raise UserError(f"--only: unknown plot {', '.join(unknown)}; known: {', '.join(PLOTTERS)}")
    out_dir = Path(args.output) if args.output else Path(args.results).parent
    skipped: dict[str, str] = {}
    from .scenario.loader import ScenarioError

    try:  # without --only: the scenario's plot list, leaving out (and naming) those without data
        paths = make_plots(results, out_dir, args.only, skipped=skipped, strict=bool(args.only))
    except PlotUnavailableError as exc:
        raise UserError(f"{args.results}: {exc}") from None
    except ScenarioError as exc:  # the scenario stored in the results, from another version of the schema
        raise UserError(f"{args.results}: its stored scenario does not load: {exc}") from None
    for name, why in skipped.items():
        print(f"plot skipped: {name}: {why}")
    for path in paths:
        print(f"plot: {path}")
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    results = _load_results(args.results)
    keys = args.channels or [f"{sc}/{ch}" for sc, chs in results.channels.items() for ch in chs]
    for key in keys:
        spacecraft, _, name = key.partition("/")
        if spacecraft not in results.channels or name not in results.channels[spacecraft]:
            known = ", ".join(f"{sc}/{ch}" for sc, chs in results.channels.items() for ch in chs)
            raise UserError(f"{args.results}: no channel {key!r}; expected one of {known}")
    out = Path(args.output) if args.output else Path(args.results).with_suffix(".csv")
    print(f"csv: {results.export_csv(out, keys)}")
    return 0


def cmd_env(args: argparse.Namespace) -> int:
    from .post import environment_figures as figures

    out = Path(args.output)
    if args.figure == "sun":
        year = args.year or 2001
        if args.ephemeris == "de421" and not 1900 <= year <= 2050:
            raise UserError(f"--year: DE421 covers 1900-2050, got {year}")
        path, seasons = figures.sun_year(year, out / f"sun_{year}.png")
        if args.ephemeris == "de421":
            from .environment.ephemerides import seasons_de421

            precise = {name: figures.tt_jd_to_utc(jd) for name, jd in seasons_de421(year).items()}
            print(f"{'':18s} {'DE421, apparent place':23s} {'low-order series':23s} low-order - DE421")
            for name, when in seasons.items():
                print(f"{figures.SEASON_LABELS[name]:18s} {precise[name]:%Y-%m-%d %H:%M:%S} UTC  "
                      f"{when:%Y-%m-%d %H:%M:%S} UTC  {(when - precise[name]).total_seconds():+8.0f} s")
        else:
            for name, when in seasons.items():
                print(f"{figures.SEASON_LABELS[name]:18s} {when:%Y-%m-%d %H:%M:%S} UTC")
    elif args.figure == "magnetic":
        year = args.year or 1995
        if not 1900 <= year <= 2030:
            raise UserError(f"--year: the IGRF covers 1900-2030, got {year}")
        path = figures.magnetic_intensity_map(float(year), out / f"magnetic_{year}.png", args.model or "igrf")
    else:
        path = figures.atmosphere_profile(out / "us76_profile.png")
    print(f"plot: {path}")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    scenario, _ = _load(args.scenario)
    try:
        from validation.compare import compare, write_report
    except ModuleNotFoundError as exc:
        if exc.name != "validation":
            raise
        raise UserError("validate needs the validation/ package (install ggncs-mb from its source tree)") from None
    try:
        if args.stack:  # the docked stack of a docking scenario, free-floating, captured at the mated pose
            from validation.compare_docked import stack_part

            scenario = stack_part(scenario, args.duration)
        results, data = compare(scenario, args.duration)
    except ValueError as exc:
        raise UserError(f"{args.scenario}: {exc}") from None
    if args.stack:
        data["reference"] = data.get("reference", "") + (
            f" The stack part of the scenario (ggncs validate --stack): its two spacecraft free-floating, mated, "
            f"the link {scenario.links[0].initially} from the start, {scenario.simulation.duration_s:g} s with "
            f"{scenario.simulation.solver}.")
    from .runner import file_stem

    out = Path(args.output) if args.output else Path("results") / file_stem(scenario.scenario.name)
    report = write_report(scenario, args.scenario, results, data, out)
    width = max(len(c.name) for c in results)
    for c in results:
        if c.skipped:
            print(f"skip  {c.name:{width}s} {'-':>10s}  not compared: {c.skipped}")
        else:
            print(f"{c.status:4s}  {c.name:{width}s} {c.error:10.2e}  (tolerance {c.tolerance:.0e})")
    print(f"report: {report}")
    return 0 if all(c.passed for c in results) else 1


def cmd_sweep_docking(args: argparse.Namespace) -> int:
    scenario, _ = _load(args.scenario)
    from .runner import file_stem
    from .sweep import SweepInputError, sweep_docking

    out = Path(args.output) if args.output else Path("results") / file_stem(scenario.scenario.name)
    if out.exists() and not out.is_dir():
        raise UserError(f"-o: {out} is a file, expected a folder")
    try:
        results, table, figure = sweep_docking(scenario, args.closing_speed, args.lateral, args.misalignment, out,
                                               distance_m=args.distance, duration_s=args.duration,
                                               processes=args.jobs, link_name=args.link)
    except SweepInputError as exc:
        message = str(exc)
        raise UserError(message if message.startswith("--") else f"{args.scenario}: {message}") from None
    width = max(len(r.outcome) for r in results)
    print(f"{'closing [m/s]':>13s} {'lateral [m]':>11s} {'misalign [deg]':>14s}  {'outcome':{width}s} "
          f"{'peak force [N]':>14s} {'peak moment [N m]':>17s}")
    for r in results:
        print(f"{r.closing_speed_m_s:13.4g} {r.lateral_m:11.4g} {r.misalignment_deg:14.4g}  {r.outcome:{width}s} "
              f"{r.peak_force_N:14.4g} {r.peak_moment_N_m:17.4g}")
    print(f"table: {table}")
    print(f"plot:  {figure}")
    return 0


def cmd_modes(args: argparse.Namespace) -> int:
    from .flexible.modeset import ModeSet, ModeSetError
    from .flexible.nastran import NastranImportError, format_mode_table, read_nastran_modes

    files = [Path(f) for f in args.files]
    if len(files) == 1 and files[0].suffix.lower() == ".op4":
        return _craig_bampton_modes(files[0], args.units)
    try:
        if len(files) == 1 and files[0].suffix.lower() in (".h5", ".hdf5"):
            modeset = ModeSet.load(files[0])
        elif len(files) == 2:
            bdf, op2 = sorted(files, key=lambda p: p.suffix.lower() == ".op2")
            modeset = read_nastran_modes(bdf, op2, args.units, interface_grid=args.interface_grid,
                                         bar_rotary_inertia=args.bar_rotary_inertia)
        else:
            raise UserError("expected a mode-set file (.h5) or a BDF and its OP2")
    except (ModeSetError, NastranImportError, FileNotFoundError) as exc:
        raise UserError(str(exc)) from None
    from .flexible.ffrf_checks import format_dropped_terms

    print(format_mode_table(modeset))
    problem = modeset.appendage_problem()
    import textwrap

    print(textwrap.fill(f"as an appendage: refused: {problem}", 118, subsequent_indent="  ") if problem else
          f"as an appendage: cantilevered at grid {modeset.interface_grid}, no rigid-body mode")
    print(format_dropped_terms(modeset))
    if args.save:
        print(f"saved: {modeset.save(args.save)}")
    return 0


def _craig_bampton_modes(path: Path, units: str | None) -> int:
    """``ggncs modes FILE.op4``: the sizes and fixed-interface frequencies of a Craig-Bampton OP4 (the
    frequencies do not depend on the unit system), and why it cannot be an appendage."""
    import textwrap

    from .flexible.nastran import NastranImportError, craig_bampton_appendage_problem, read_op4_craig_bampton

    try:
        cb = read_op4_craig_bampton(path, units or "m-kg-s")
    except NastranImportError as exc:
        raise UserError(str(exc)) from None
    print(f"{path.name}: Craig-Bampton matrices, {cb.n_boundary} boundary DOF ({cb.n_boundary // 6} grids), "
          f"{cb.n_modal} fixed-interface modes")
    for k, f in enumerate(cb.frequencies_hz, start=1):
        print(f"  {k:4d} {f:12.4f} Hz")
    print(textwrap.fill(f"as an appendage: refused: {craig_bampton_appendage_problem(path, units or 'm-kg-s')}",
                        118, subsequent_indent="  "))
    return 0


def parser() -> argparse.ArgumentParser:
    from .scenario.schema import PLOT_NAMES

    p = argparse.ArgumentParser(prog="ggncs", description="Spacecraft GNC simulation with multi-body dynamics "
                                "on exudyn. Scenarios are TOML files; results are HDF5.")
    from . import __version__

    p.add_argument("--version", action="version", version=f"ggncs-mb {__version__}")
    p.add_argument("--debug", action="store_true", help="show the traceback of a failure")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="run a scenario and write results, plots and CSV",
                         description="Validate, build and run a scenario. Writes DIR/<name>.h5 and the plots "
                                     "the scenario asks for. Ctrl-C stops the run and keeps what was computed.")
    run.add_argument("scenario", help="scenario file (TOML)")
    run.add_argument("-o", "--output", metavar="DIR", help="output folder (default: results/<scenario name>)")
    run.add_argument("--no-plots", action="store_true", help="write the results file only")
    run.add_argument("-q", "--quiet", action="store_true", help="no progress (a bar on a terminal, else a line "
                                                                "every 10 %%)")
    run.add_argument("--keep-failed", action="store_true", help="keep the results of a run that fails (status "
                                                                "'failed'); by default a failed run leaves none")
    run.add_argument("--allow-user-code", action="store_true", help="import and run the scenario's "
                                                                    "gnc.custom_class and user loads (Python code)")
    run.set_defaults(func=cmd_run)

    check = sub.add_parser("check", help="validate a scenario and print a summary",
                           description="Validate a scenario file without running it; print what it describes.")
    check.add_argument("scenario", help="scenario file (TOML)")
    check.add_argument("--allow-user-code", action="store_true", help="import and check the scenario's "
                                                                      "gnc.custom_class and user loads (Python code)")
    check.set_defaults(func=cmd_check)

    plot = sub.add_parser("plot", help="draw the plots of a results file",
                          description="Draw PNG plots from a results file (no simulation is re-run).")
    plot.add_argument("results", help="results file (.h5) written by 'ggncs run'")
    plot.add_argument("-o", "--output", metavar="DIR", help="output folder (default: beside the results)")
    plot.add_argument("--only", nargs="+", metavar="PLOT",
                      help=f"draw these plots (default: the scenario's outputs.plots, those with data): "
                           f"{', '.join(PLOT_NAMES)}")
    plot.set_defaults(func=cmd_plot)

    export = sub.add_parser("export", help="write channels of a results file to CSV",
                            description="Write time and the chosen channels ('spacecraft/channel') to CSV.")
    export.add_argument("results", help="results file (.h5)")
    export.add_argument("channels", nargs="*", metavar="CHANNEL", help="e.g. molniya/position_I (default: all)")
    export.add_argument("-o", "--output", metavar="FILE", help="CSV file (default: results name with .csv)")
    export.set_defaults(func=cmd_export)

    env = sub.add_parser("env", help="figures of the environment models (seed Figs. 4 and 5, US76)",
                         description="sun: the Sun around the Earth over a year with the equinoxes and solstices "
                                     "(default 2001, seed Fig. 4); magnetic: total field intensity at the surface "
                                     "(default 1995, seed Fig. 5); atmosphere: the US76 profile.")
    env.add_argument("figure", choices=["sun", "magnetic", "atmosphere"])
    env.add_argument("--year", type=int, help="year of the figure")
    env.add_argument("--model", choices=["igrf", "dipole"], help="magnetic field model (default igrf)")
    env.add_argument("--ephemeris", choices=["low_order", "de421"], default="low_order",
                     help="sun: also print the equinoxes and solstices from JPL DE421 with the apparent-place "
                          "reduction (light time, aberration, precession-nutation), to the second")
    env.add_argument("-o", "--output", metavar="DIR", default=".", help="output folder (default: here)")
    env.set_defaults(func=cmd_env)

    validate = sub.add_parser("validate", help="compare exudyn's build with the independent G-frame reference",
                              description="Build a free-floating scenario in exudyn and in the G-frame reference "
                                          "(validation/gframe.py), compare the mass matrix, coupled eigenfrequencies, "
                                          "time histories and energy balance, write a Markdown report with figures; "
                                          "two spacecraft on a docking link that starts captured are compared as a "
                                          "docked stack (validation/gframe_docked.py: stack frequencies, port "
                                          "relative motion, hub rates, modes); exit status 1 when a comparison "
                                          "fails.")
    validate.add_argument("scenario", help="scenario file (TOML)")
    validate.add_argument("-o", "--output", metavar="DIR", help="report folder (default: results/<scenario name>)")
    validate.add_argument("--duration", type=float, help="shorter run than the scenario's (s)")
    validate.add_argument("--stack", action="store_true",
                          help="compare the docked stack of a docking scenario: its two spacecraft free-floating "
                               "(environment, GNC, sensors and actuators out, the propellant in the central body), "
                               "mated, the link captured (latched, with a latch) from the start, the chaser arriving "
                               "at half the capture envelope's rates, DOPRI5 for a fixed-step solver; 1 s unless "
                               "--duration")
    validate.set_defaults(func=cmd_validate)

    sweep = sub.add_parser("sweep-docking", help="run a docking scenario over a grid of approach conditions",
                           description="Run the scenario's docking approach for every closing speed x lateral "
                                       "offset x misalignment (the chaser placed anew in front of the target's "
                                       "port each time): capture or failed capture and the peak link load per "
                                       "case, written to sweep_docking.csv, and a map (sweep_docking.png, one "
                                       "panel per misalignment).")
    sweep.add_argument("scenario", help="scenario file (TOML) with a [[links]] docking link")
    sweep.add_argument("--closing-speed", type=float, nargs="+", required=True, metavar="M_S",
                       help="closing speeds along the docking axis (m/s, > 0)")
    sweep.add_argument("--lateral", type=float, nargs="+", default=[0.0], metavar="M",
                       help="lateral offsets along the target port's x axis (m; default 0)")
    sweep.add_argument("--misalignment", type=float, nargs="+", default=[0.0], metavar="DEG",
                       help="the chaser's port turned about its y axis (deg; default 0)")
    sweep.add_argument("--distance", type=float, metavar="M", help="axial port-to-port distance at the start "
                                                                   "(m; default: the scenario's)")
    sweep.add_argument("--duration", type=float, metavar="S", help="length of each run (s; default the scenario's)")
    sweep.add_argument("--link", metavar="NAME", help="the docking link (default: the first)")
    sweep.add_argument("-j", "--jobs", type=int, default=1, help="cases run at once, each in its own process")
    sweep.add_argument("-o", "--output", metavar="DIR", help="output folder (default: results/<scenario name>)")
    sweep.set_defaults(func=cmd_sweep_docking)

    modes = sub.add_parser("modes", help="the mode table and checks of a mode set or a NASTRAN BDF + OP2",
                           description="Print frequencies, generalized masses, effective mass fractions about the "
                                       "interface, and the checks (mass orthogonality, total mass, effective mass "
                                       "sums) of a mode-set file or of NASTRAN normal-modes results.")
    modes.add_argument("files", nargs="+", metavar="FILE", help="a .h5 mode set, a .bdf/.dat and its .op2, or a "
                                                                 "Craig-Bampton .op4")
    modes.add_argument("--units", help="NASTRAN unit system: m-kg-s, mm-kg-s, mm-t-s, in-lbf-s, ft-slug-s "
                                       "(default: the deck's PARAM,UNITSYS; both and different is an error)")
    modes.add_argument("--interface-grid", type=int, help="grid where the appendage attaches (default: the one "
                                                          "grid clamped in all six DOF)")
    modes.add_argument("--bar-rotary-inertia", action="store_true",
                       help="add the CBAR/CBEAM bending rotary inertia rho I L / 2 per end to the lumped mass "
                            "(as the importer's bar_rotary_inertia=True; Simcenter 2022 runs have it)")
    modes.add_argument("--save", metavar="FILE", help="write the imported mode set (SI) to this .h5 file")
    modes.set_defaults(func=cmd_modes)
    for command in sub.choices.values():  # also after the command; SUPPRESS keeps the top level's value
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                             help="show the traceback of a failure")
    return p


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt  # SIGTERM as Ctrl-C (a run's loop handles both itself, keeping its results)


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    import threading

    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return args.func(args)
    except UserError as exc:
        print(f"ggncs: error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("ggncs: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader went away (``ggncs modes ... | head``): nothing to say to it
        # Python flushes stdout again at exit: point it at devnull so that no second error is printed
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except Exception as exc:  # a failure that is not the user's input: one line, the traceback on request
        if args.debug:
            raise
        text = next((line.strip() for line in str(exc).splitlines() if line.strip()), "")
        print(f"ggncs: failed: {type(exc).__name__}{': ' + text if text else ''} (--debug shows the traceback)",
              file=sys.stderr)
        return EXIT_SIMULATION_FAILED
    finally:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
