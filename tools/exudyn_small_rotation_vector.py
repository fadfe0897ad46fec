"""Show exudyn's rotation-vector node losing accuracy while its rotation vector is near zero.

A rigid body (800, 900, 1000 kg m^2) on a rotation-vector node (NodeType.RotationRotationVector,
Lie-group integration, RK44 at 1 ms) carries a spinning rotor's momentum h(t) = h0 + h' t in its
own axes (h0 = [0, 11.1, 11.1] N m s, a motor torque of 0.2 N m along the rotor's axis): a
RigidBodySpringDamper to ground applies the gyrostat torque -omega x h - h' to the body. The
torque is internal to body plus rotor, so H_I = C_IB (J omega + h) is conserved exactly.

The script prints the largest change of H_I over 0.3 s for the body's initial rotation vector
(about x) of 0, 1e-6, 1e-4 rad and 1 deg. Measured on this machine (exudyn 1.13.6): 8.8e-7 N m s
from the identity, 8.4e-8 from 1e-6 rad, 1.3e-9 from 1e-4 rad, 1e-11 (round-off) from 1 deg. The
loss happens while the rotation vector is small (the first ~0.1 s here, while the body has turned
less than ~1e-5 rad), is the same at 1 ms and 0.1 ms steps, and is an attitude error: in ggncs's
gyrostat build the attitude q_IB is 1.07e-6 rad off the G-frame reference (scipy DOP853 at 1e-12)
after that time, started from the identity, and agrees with it to 1e-8 started from 1 deg.
ggncs's `validate` starts at the identity attitude, so its gyrostat momentum row shows it
(tests/test_gyrostat.py::test_validate_gyrostat_momentum_row_meets_its_bound).

For exudyn's developers; run: python tools/exudyn_small_rotation_vector.py
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn.utilities import MarkerBodyRigid, RigidBodyInertia, RigidBodySpringDamper, RotationVector2RotationMatrix

INERTIA = np.diag([800.0, 900.0, 1000.0])
H0 = np.array([0.0, 11.1, 11.1])  # N m s, in the body's axes
H_DOT = -0.2 * np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)  # N m: the motor's reaction, on the body


def momentum_change(initial_rotation_x_rad: float, duration: float = 0.3, steps: int = 300) -> float:
    """Largest |H_I(t) - H_I(0)| (N m s) over the run, from the states at the start of each step."""
    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.CreateGround()
    body = mbs.CreateRigidBody(inertia=RigidBodyInertia(mass=1000.0, inertiaTensor=INERTIA),
                               nodeType=exu.NodeType.RotationRotationVector, referencePosition=[0.0, 0.0, 0.0],
                               referenceRotationMatrix=RotationVector2RotationMatrix([initial_rotation_x_rad, 0, 0]),
                               gravity=[0.0, 0.0, 0.0], returnDict=True)
    node = body["nodeNumber"]
    samples: dict[float, np.ndarray] = {}

    def gyrostat_torque(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
                        rotJ0, rotJ1, offset):
        omega_B = -np.asarray(angularVelocity)  # relative to the ground, in the body's axes
        h_B = H0 + H_DOT * t
        if t not in samples:  # the first stage of a step: the state at its start
            C_IB = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.RotationMatrix)).reshape(3, 3)
            samples[t] = C_IB @ (INERTIA @ omega_B + h_B)
        return [0.0, 0.0, 0.0, *(-np.cross(omega_B, h_B) - H_DOT)]

    on_body = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body["bodyNumber"], localPosition=[0.0, 0.0, 0.0]))
    on_ground = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    mbs.AddObject(RigidBodySpringDamper(markerNumbers=[on_body, on_ground], stiffness=np.zeros((6, 6)),
                                        damping=np.zeros((6, 6)), springForceTorqueUserFunction=gyrostat_torque))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.endTime = duration
    settings.timeIntegration.numberOfSteps = steps
    settings.timeIntegration.verboseMode = 0
    settings.solution.file.write = False
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)
    h_I = np.array([samples[t] for t in sorted(samples)])
    return float(np.max(np.linalg.norm(h_I - h_I[0], axis=1)))


def main() -> None:
    for rotation in (0.0, 1e-6, 1e-4, np.radians(1.0)):
        print(f"initial rotation {rotation:8.2e} rad: largest change of the conserved momentum "
              f"{momentum_change(rotation):.2e} N m s (|H| = {np.linalg.norm(H0):.1f} N m s)")


if __name__ == "__main__":
    main()
