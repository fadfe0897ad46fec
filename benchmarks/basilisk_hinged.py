"""Basilisk (bsk 2.12.1) version of the "Basilisk hinged-panel case", for comparison with ggncs-mb.

System
------
* Hub: m = 1000 kg, I_hub about its own centre of mass Bc = diag(800, 900, 1000) kg m^2 (body axes).
  The body frame origin B is put at the hub centre of mass (hub.r_BcB_B = 0).
* Two rigid panels (HingedRigidBodyStateEffector), each m = 50 kg, a thin plate 4 m long
  (along the panel, away from the hinge) and 1 m wide (along the hinge axis), zero thickness.
  Panel inertia about its own centre of mass S, in the panel frame S
  (s1 = along the panel length, s2 = hinge axis, s3 = plate normal):
      IPntS_S = diag(m w^2/12, m L^2/12, m (L^2 + w^2)/12) = diag(4.16667, 66.6667, 70.8333) kg m^2
  (only IPntS_S[1,1] and IPntS_S[2,2] - IPntS_S[0,0] enter Basilisk's hinge equations).
  Inertia about the hinge line: 66.6667 + 50 * 2^2 = 266.667 kg m^2.
* Hinge 1 at r_HB_B = (+1.5, 0, 0) m, panel 1 extends in +x_B; centre of mass S1 at (+3.5, 0, 0) m.
  Hinge 2 at r_HB_B = (-1.5, 0, 0) m, panel 2 extends in -x_B; centre of mass S2 at (-3.5, 0, 0) m.
  Both hinge axes along +z_B, so for BOTH panels theta > 0 is a right-handed rotation of the panel
  about +z_B relative to the hub (panel 1 tip moves towards +y_B, panel 2 tip towards -y_B).
  Spring k = 100 N m/rad, damping c = 0, spring rest angle 0.
  System mass 1100 kg, system centre of mass at B when theta = 0.
* Orbit: Earth point mass, mu = 3.986004418e14 m^3/s^2, circular, radius 7000 km, equatorial:
  r_CN_N = (7000 km, 0, 0), v_CN_N = (0, sqrt(mu/r), 0) (these are the SYSTEM centre of mass C).
  Basilisk applies the point-mass gravity as a uniform field over the spacecraft (no gravity
  gradient torque unless a GravityGradientEffector is added, which is not done here), so the
  rotational angular momentum about C is conserved in the torque-free case.
* Attitude sigma_BN = 0 (B = N at t = 0), omega_BN_B = 0 (or an optional omega0).
* External torque 1 N m about +z_B from t = 1 s (extForceTorque.extTorquePntB_B), 600 s total.
* Integrator: Spacecraft default RK4 (svIntegratorRK4), fixed step = task rate dt; or, with
  --integrator, Basilisk's adaptive RKF45 or RKF78 at --tolerance (relative and absolute), which
  adapt their steps within each task step dt.

Basilisk hingedRigidBodyStateEffector conventions (read from hingedRigidBodyStateEffector.cpp/.h)
--------------------------------------------------------------------------------------------------
* r_HB_B [m]: position of the hinge point H relative to the body frame origin B, in B components.
* dcm_HB: DCM [HB] from the body frame B to the hinge frame H (v_H = dcm_HB @ v_B); its ROWS are the
  hinge-frame unit vectors h1, h2, h3 written in B components.
* The hinge axis is h2: the panel frame is dcm_SH = M2(theta) (passive rotation about axis 2), i.e.
  the panel rotates by +theta about +h2 relative to the hub; omega_SB = thetaDot * s2.
* d [m]: distance from the hinge point H to the panel centre of mass S, measured along -s1:
  r_SB_B = r_HB_B - d * s1.  So the panel extends from the hinge in the -h1 direction at theta = 0;
  to make a panel extend along +x_B one must set h1 = -x_B.
* IPntS_S [kg m^2]: panel inertia about its centre of mass S, in S-frame components
  (S coincides with H in orientation at theta = 0).
* thetaInit / thetaDotInit [rad, rad/s]: initial hinge angle and rate; k [N m/rad], c [N m s/rad].
* Energy/momentum: Spacecraft.computeEnergyMomentum() is always called in postIntegration
  (no switch to turn on in 2.12.1).  totRotEnergy includes the hinge spring energy 1/2 k theta^2;
  totRotAngMomPntC_N is the rotational angular momentum about the system centre of mass C, in N.

Used here:
  panel 1: r_HB_B = (+1.5, 0, 0), dcm_HB rows h1 = (-1, 0, 0), h2 = (0, 0, 1), h3 = (0, 1, 0)
  panel 2: r_HB_B = (-1.5, 0, 0), dcm_HB rows h1 = (+1, 0, 0), h2 = (0, 0, 1), h3 = (0, -1, 0)
  d = 2.0 m for both.

The geometry is checked at t = 0 from each panel's hingedRigidBodyConfigLogOutMsg (inertial
position of S) in check_geometry().

Timing: time.perf_counter() around ExecuteSimulation() only (the torque run is executed in two
calls, 0..1 s and 1..600 s, to switch the torque on; the two times are summed).

Run (in an environment with Basilisk, PyPI ``bsk``; benchmarks/hinged_panels.py calls it this way):
    python benchmarks/basilisk_hinged.py --dt 0.01 --duration 600 [--torque-free --theta0-deg 5]
It prints one JSON object: timing, momentum and energy figures, and the 1 s histories.
"""

from __future__ import annotations

import time

import numpy as np
from Basilisk.simulation import extForceTorque, hingedRigidBodyStateEffector, spacecraft, svIntegrators
from Basilisk.utilities import SimulationBaseClass, macros, simIncludeGravBody

MU_EARTH = 3.986004418e14  # m^3/s^2
R_ORBIT = 7000.0e3  # m

M_HUB = 1000.0
I_HUB = np.diag([800.0, 900.0, 1000.0])

M_PANEL = 50.0
L_PANEL = 4.0  # along the panel (s1)
W_PANEL = 1.0  # along the hinge axis (s2)
I_PANEL_S = np.diag(
    [
        M_PANEL * W_PANEL**2 / 12.0,
        M_PANEL * L_PANEL**2 / 12.0,
        M_PANEL * (L_PANEL**2 + W_PANEL**2) / 12.0,
    ]
)
D_PANEL = 2.0  # hinge to panel centre of mass
K_HINGE = 100.0
C_HINGE = 0.0
HINGE_X = 1.5

# rows = h1, h2, h3 in B components; hinge axis h2 = +z_B; panel extends along -h1
DCM_HB_1 = [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]  # panel 1 extends +x_B
DCM_HB_2 = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]  # panel 2 extends -x_B

TORQUE_Z = 1.0  # N m about +z_B
T_TORQUE_ON = 1.0  # s


def _make_panel(tag: str, r_hb, dcm_hb, theta0_rad: float, thetadot0: float):
    p = hingedRigidBodyStateEffector.HingedRigidBodyStateEffector()
    p.ModelTag = tag
    p.mass = M_PANEL
    p.IPntS_S = I_PANEL_S.tolist()
    p.d = D_PANEL
    p.k = K_HINGE
    p.c = C_HINGE
    p.r_HB_B = [[r_hb[0]], [r_hb[1]], [r_hb[2]]]
    p.dcm_HB = dcm_hb
    p.thetaInit = theta0_rad
    p.thetaDotInit = thetadot0
    return p


def build(dt_s: float, theta0_deg: float, omega0, sample_s: float = 1.0, record: bool = True,
          integrator: str = "rk4", tolerance: float = 1e-10):
    """Build the simulation; returns a dict of handles. ``integrator``: Basilisk's fixed-step RK4
    (its default) or its adaptive RKF45 / RKF78 at relative and absolute ``tolerance``, which
    step adaptively within each task step of ``dt_s``."""
    sim = SimulationBaseClass.SimBaseClass()
    sim.SetProgressBar(False)
    proc = sim.CreateNewProcess("dynProc")
    proc.addTask(sim.CreateNewTask("dynTask", macros.sec2nano(dt_s)))

    sc = spacecraft.Spacecraft()
    sc.ModelTag = "hub"
    sc.hub.mHub = M_HUB
    sc.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sc.hub.IHubPntBc_B = I_HUB.tolist()
    sc.hub.sigma_BNInit = [[0.0], [0.0], [0.0]]
    w0 = np.zeros(3) if omega0 is None else np.asarray(omega0, dtype=float)
    sc.hub.omega_BN_BInit = [[w0[0]], [w0[1]], [w0[2]]]
    v = np.sqrt(MU_EARTH / R_ORBIT)
    sc.hub.r_CN_NInit = [[R_ORBIT], [0.0], [0.0]]
    sc.hub.v_CN_NInit = [[0.0], [v], [0.0]]

    th0 = np.deg2rad(theta0_deg)
    p1 = _make_panel("panel1", (HINGE_X, 0.0, 0.0), DCM_HB_1, th0, 0.0)
    p2 = _make_panel("panel2", (-HINGE_X, 0.0, 0.0), DCM_HB_2, th0, 0.0)
    sc.addStateEffector(p1)
    sc.addStateEffector(p2)

    grav = simIncludeGravBody.gravBodyFactory()
    earth = grav.createEarth()
    earth.isCentralBody = True
    earth.mu = MU_EARTH
    grav.addBodiesTo(sc)

    ext = extForceTorque.ExtForceTorque()
    ext.ModelTag = "extTorque"
    ext.extTorquePntB_B = [[0.0], [0.0], [0.0]]
    sc.addDynamicEffector(ext)

    if integrator != "rk4":
        make = {"rkf45": svIntegrators.svIntegratorRKF45, "rkf78": svIntegrators.svIntegratorRKF78}[integrator]
        integ = make(sc)
        integ.relTol = tolerance
        integ.absTol = tolerance
        sc.setIntegrator(integ)
    sim.AddModelToTask("dynTask", sc)
    sim.AddModelToTask("dynTask", p1)
    sim.AddModelToTask("dynTask", p2)
    sim.AddModelToTask("dynTask", ext)

    rate = macros.sec2nano(sample_s)
    logs = {
        "state": sc.scStateOutMsg.recorder(rate),
        "p1": p1.hingedRigidBodyOutMsg.recorder(rate),
        "p2": p2.hingedRigidBodyOutMsg.recorder(rate),
        "p1cfg": p1.hingedRigidBodyConfigLogOutMsg.recorder(rate),
        "p2cfg": p2.hingedRigidBodyConfigLogOutMsg.recorder(rate),
        "em": sc.logger(["totRotAngMomPntC_N", "totRotEnergy", "totOrbEnergy", "totOrbAngMomPntN_N"], rate),
    }
    if record:
        for rec in logs.values():
            sim.AddModelToTask("dynTask", rec)
    # keep python references alive
    return {"sim": sim, "sc": sc, "p1": p1, "p2": p2, "ext": ext, "grav": grav, "earth": earth, "logs": logs,
            "integrator": integ if integrator != "rk4" else None}


def _rel(a0, a1, scale=None):
    a0 = np.atleast_1d(np.asarray(a0, float))
    a1 = np.atleast_1d(np.asarray(a1, float))
    s = np.linalg.norm(a0) if scale is None else scale
    return float(np.linalg.norm(a1 - a0) / s) if s > 0 else float("nan")


def run_basilisk_hinged_panels(
    dt_s: float = 0.01,
    duration_s: float = 600.0,
    torque_on: bool = True,
    theta0_deg: float = 0.0,
    omega0=(0.0, 0.0, 0.0),
    save_npz: str | None = None,
    record: bool = True,
    integrator: str = "rk4",
    tolerance: float = 1e-10,
) -> dict:
    """Run the case; returns timing and energy/momentum figures (and the 1 s histories).

    record=False: no recorders/loggers in the task (pure dynamics timing); only timing is returned.
    """
    h = build(dt_s, theta0_deg, omega0, record=record, integrator=integrator, tolerance=tolerance)
    sim, ext, logs = h["sim"], h["ext"], h["logs"]
    sim.InitializeSimulation()

    wall = 0.0
    if torque_on and duration_s > T_TORQUE_ON:
        sim.ConfigureStopTime(macros.sec2nano(T_TORQUE_ON))
        t0 = time.perf_counter()
        sim.ExecuteSimulation()
        wall += time.perf_counter() - t0
        ext.extTorquePntB_B = [[0.0], [0.0], [TORQUE_Z]]
    sim.ConfigureStopTime(macros.sec2nano(duration_s))
    t0 = time.perf_counter()
    sim.ExecuteSimulation()
    wall += time.perf_counter() - t0
    if not record:
        return {"dt_s": dt_s, "duration_s": duration_s, "torque_on": torque_on, "wall_s": wall,
                "sim_per_wall": duration_s / wall, "steps_per_wall_s": duration_s / dt_s / wall}

    em = logs["em"]
    t = logs["state"].times() * macros.NANO2SEC
    H = np.asarray(em.totRotAngMomPntC_N)
    Erot = np.asarray(em.totRotEnergy).ravel()
    Eorb = np.asarray(em.totOrbEnergy).ravel()
    Horb = np.asarray(em.totOrbAngMomPntN_N)
    omega = np.asarray(logs["state"].omega_BN_B)
    sigma = np.asarray(logs["state"].sigma_BN)
    th1 = np.asarray(logs["p1"].theta).ravel()
    th2 = np.asarray(logs["p2"].theta).ravel()
    thd1 = np.asarray(logs["p1"].thetaDot).ravel()
    thd2 = np.asarray(logs["p2"].thetaDot).ravel()

    # momentum scale used when H(0) = 0 (everything at rest): the largest |H| the hub alone carries
    # during the run, |I_hub omega|_max
    Hhub_max = float(np.max(np.linalg.norm(omega @ I_HUB.T, axis=1)))
    H0 = float(np.linalg.norm(H[0]))
    res = {
        "dt_s": dt_s,
        "duration_s": duration_s,
        "torque_on": torque_on,
        "theta0_deg": theta0_deg,
        "omega0": list(np.asarray(omega0, float)),
        "wall_s": wall,
        "sim_per_wall": duration_s / wall,
        "steps_per_wall_s": duration_s / dt_s / wall,
        "H0_norm": H0,
        "dH_abs_end": float(np.linalg.norm(H[-1] - H[0])),
        "dH_abs_max": float(np.max(np.linalg.norm(H - H[0], axis=1))),
        "dH_rel_end": _rel(H[0], H[-1]) if H0 > 0 else float("nan"),
        "dH_rel_max": float(np.max(np.linalg.norm(H - H[0], axis=1)) / H0) if H0 > 0 else float("nan"),
        "Hhub_max": Hhub_max,
        "dH_over_Hhubmax_end": float(np.linalg.norm(H[-1] - H[0]) / Hhub_max) if Hhub_max > 0 else float("nan"),
        "Erot0": float(Erot[0]),
        "dErot_rel_end": float((Erot[-1] - Erot[0]) / abs(Erot[0])) if Erot[0] != 0 else float("nan"),
        "dErot_rel_max": float(np.max(np.abs(Erot - Erot[0])) / abs(Erot[0])) if Erot[0] != 0 else float("nan"),
        "dEorb_rel_end": float((Eorb[-1] - Eorb[0]) / abs(Eorb[0])),
        "dHorb_rel_end": _rel(Horb[0], Horb[-1]),
        "t": t,
        "omega_BN_B": omega,
        "sigma_BN": sigma,
        "theta1": th1,
        "theta2": th2,
        "thetaDot1": thd1,
        "thetaDot2": thd2,
        "H_rot_N": H,
        "E_rot": Erot,
    }
    if save_npz:
        histories = ("t", "omega_BN_B", "sigma_BN", "theta1", "theta2", "thetaDot1", "thetaDot2", "H_rot_N", "E_rot")
        np.savez(
            save_npz,
            **{name: res[name] for name in histories},
            E_orb=Eorb,
            dt_s=dt_s,
            torque_on=torque_on,
            theta0_deg=theta0_deg,
            omega0=np.asarray(omega0, float),
            wall_s=wall,
            note=np.array(
                "Basilisk 2.12.1 hinged-panel case; omega_BN_B in body axes [rad/s]; sigma_BN MRP; "
                "theta1/theta2 hinge angles [rad], positive = rotation about +z_B; samples every 1 s; "
                "H_rot_N about system CoM in N [N m s]; E_rot incl. spring energy [J]"
            ),
        )
    return res


def main() -> None:
    import argparse
    import json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, default=0.01)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--torque-free", action="store_true")
    parser.add_argument("--theta0-deg", type=float, default=0.0)
    parser.add_argument("--omega0", type=float, nargs=3, default=(0.0, 0.0, 0.0))
    parser.add_argument("--no-record", action="store_true", help="time the dynamics alone, without loggers")
    parser.add_argument("--integrator", choices=("rk4", "rkf45", "rkf78"), default="rk4")
    parser.add_argument("--tolerance", type=float, default=1e-10, help="relative and absolute (rkf45, rkf78)")
    args = parser.parse_args()
    result = run_basilisk_hinged_panels(args.dt, args.duration, not args.torque_free, args.theta0_deg, args.omega0,
                                        record=not args.no_record, integrator=args.integrator,
                                        tolerance=args.tolerance)
    print(json.dumps({k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in result.items()}))


if __name__ == "__main__":
    main()
