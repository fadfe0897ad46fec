"""Show exudyn's rotation-vector node integrating the attitude wrongly while its rotation vector is near zero.

A rigid body (800, 900, 1000 kg m^2) on a rotation-vector node (NodeType.RotationRotationVector,
the Lie-group integration the explicit solvers use; RK44 at 1 ms) starts at rest under a constant
body-fixed torque of 0.2 N m about (0, -1, -1)/sqrt(2) and turns by about 1e-5 rad in 0.3 s. The
script prints the attitude error after 0.3 s against Euler's equations and dC/dt = C skew(omega)
integrated with scipy (DOP853, rtol 1e-13), for an initial rotation about x of 0, 1e-6, 1e-4 rad
and 1 deg.

Measured on this machine (exudyn 1.13.6): 1.0e-6 rad from the identity (a tenth of the rotation
itself), 3.5e-9 from 1e-6 rad, 4e-11 from 1e-4 rad, 3e-13 from 1 deg. From the identity the error
grows as the step shrinks: 1.2e-8 rad at 10 ms, 1.0e-6 at 1 ms, 9.5e-6 at 0.1 ms, where the body
does not turn at all; as if rotation increments below ~1e-8 rad were lost while the rotation vector
is near zero (the precision of an angle taken from a rotation matrix near the identity). The same
family as tools/exudyn_lie_group_drift.py (a slow pitch from an attitude at rest, the error
growing with the number of steps). ggncs's
`validate` starts at the identity attitude: in the gyrostat build the wheel's 15.7 N m s turn
with that error in I, and the angular momentum row fails its 1e-9
(tests/test_gyrostat.py::test_validate_gyrostat_momentum_row_meets_its_bound).

For exudyn's developers; run: python tools/exudyn_small_rotation_vector.py
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn.utilities import LoadTorqueVector, MarkerBodyRigid, RigidBodyInertia, RotationVector2RotationMatrix
from scipy.integrate import solve_ivp

INERTIA_B = np.diag([800.0, 900.0, 1000.0])  # kg m^2
TORQUE_B = -0.2 * np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)  # N m, body-fixed
DURATION_S = 0.3


def exudyn_attitude(initial_rotation_x_rad: float, steps: int = 300) -> np.ndarray:
    """C_IB after DURATION_S from exudyn (RK44, rotation-vector node)."""
    mbs = exu.SystemContainer().AddSystem()
    body = mbs.CreateRigidBody(inertia=RigidBodyInertia(mass=1000.0, inertiaTensor=INERTIA_B),
                               nodeType=exu.NodeType.RotationRotationVector, referencePosition=[0.0, 0.0, 0.0],
                               referenceRotationMatrix=RotationVector2RotationMatrix([initial_rotation_x_rad, 0, 0]),
                               gravity=[0.0, 0.0, 0.0], returnDict=True)
    marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body["bodyNumber"], localPosition=[0.0, 0.0, 0.0]))
    mbs.AddLoad(LoadTorqueVector(markerNumber=marker, loadVector=list(TORQUE_B), bodyFixed=True))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.endTime = DURATION_S
    settings.timeIntegration.numberOfSteps = steps
    settings.timeIntegration.verboseMode = 0
    settings.solution.file.write = False
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)
    return np.asarray(mbs.GetNodeOutput(body["nodeNumber"], exu.OutputVariableType.RotationMatrix)).reshape(3, 3)


def reference_attitude(C0_IB: np.ndarray) -> np.ndarray:
    """C_IB after DURATION_S: Euler's equations and dC/dt = C skew(omega), scipy DOP853."""
    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        C, w = y[:9].reshape(3, 3), y[9:]
        skew = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        return np.concatenate([(C @ skew).ravel(), np.linalg.solve(INERTIA_B, TORQUE_B - np.cross(w, INERTIA_B @ w))])
    solution = solve_ivp(rhs, (0.0, DURATION_S), np.concatenate([C0_IB.ravel(), np.zeros(3)]), method="DOP853",
                         rtol=1e-13, atol=1e-15)
    return solution.y[:9, -1].reshape(3, 3)


def main() -> None:
    for rotation in (0.0, 1e-6, 1e-4, np.radians(1.0)):
        C0 = RotationVector2RotationMatrix([rotation, 0.0, 0.0])
        C_ref, C_exu = reference_attitude(C0), exudyn_attitude(rotation)
        E = C_ref.T @ C_exu
        error = 0.5 * np.linalg.norm([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
        turned = np.arccos(np.clip((np.trace(C_ref @ C0.T) - 1.0) / 2.0, -1.0, 1.0))
        print(f"initial rotation {rotation:8.2e} rad: turned {turned:.2e} rad in {DURATION_S:g} s, "
              f"exudyn's attitude error {error:.2e} rad")


if __name__ == "__main__":
    main()
