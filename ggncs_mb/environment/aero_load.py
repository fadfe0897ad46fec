"""The aerodynamic force and moment of an aerodynamic database on one body, as a held environment
load (the ``Perturbation`` protocol of ``perturbations.py``; no exudyn).

From the body's true state: the velocity relative to the (co-rotating) atmosphere, the Mach number
(the atmosphere's speed of sound), the dynamic pressure 1/2 rho V^2, the angles of attack and
sideslip in the table's frame T, the table's coefficients, then the force in I at the centre of mass
and the torque in B about it (the table's moment plus r_ref x F).

The scenario's ``[vehicles.NAME.aerodynamics]`` makes one per spacecraft (``make_aero_load`` in
``scenario/instantiate.py``); its channels are ``force_aerodynamics_I`` and ``torque_aerodynamics_B``,
and an accelerometer feels it. Left out: the body rate relative to the rotating atmosphere (omega_B is taken as the rate
relative to the air: the planet's 7.3e-5 rad/s is far below a capsule's rates), winds other than
co-rotation, and an evaluation at every solver stage (held over ``update_interval``, as the other
environment loads; each evaluation costs about 0.2 ms).

The hold (``hold``): a moment sampled at an update and held constant over the interval h lags the
attitude by h/2 on average, which for a statically stable body is negative pitch damping: the linear
oscillator theta'' = -w^2 theta under a held -w^2 theta_k grows by (1 + w^2 h^2 / 2)^(1/2) per
interval, a damping ratio of about -w h / 4 (the Apollo capsule at peak dynamic pressure, w ~ 6
rad/s, flips apex-forward with h = 0.02 s). ``"midpoint"`` (the default) evaluates the table at the
attitude half an interval on, C_IB exp([omega_B x] h/2), the body's own rotation over h/2 at its
rate (the rate, position and speed are taken as they are): the held moment -w^2 (theta_k + h/2
theta'_k) makes the oscillator's one-interval map area-preserving (determinant exactly 1), so the
hold adds no energy to a pitch oscillation at any h below the map's stability limit w h < 2.
``"sample"`` evaluates it at the update's own attitude (the other environment loads' way).
``tests/test_aero_hold.py`` checks both growth rates against these closed forms.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from .aerodatabase import AeroDatabase
from .atmosphere import Atmosphere
from .flight import relative_velocity_I

FloatArray = NDArray[np.float64]


@dataclass
class AerodynamicLoad:
    """``database`` on a body: ``C_BT`` takes table-frame components to B, ``reference_B_m`` is the
    table's moment reference point from the body's centre of mass, in B."""

    atmosphere: Atmosphere
    database: AeroDatabase
    C_BT: ArrayLike = field(default_factory=lambda: np.eye(3))
    reference_B_m: ArrayLike = (0.0, 0.0, 0.0)
    corotating: bool = True
    update_interval: float = 1.0
    name: str = "aerodynamics"
    hold: str = "midpoint"  # or "sample": the attitude the held load is evaluated at (module docstring)

    def __post_init__(self) -> None:
        self.C_BT = np.asarray(self.C_BT, dtype=float)
        self.reference_B_m = np.asarray(self.reference_B_m, dtype=float)

    def evaluate(self, ctx, body) -> tuple[FloatArray, FloatArray]:
        """(force_I in N at the centre of mass, torque_B in N m about it)."""
        lat, lon, alt = ctx.geodetic(body.r_I)
        state = self.atmosphere.state(alt, lat, lon, ctx.utc)
        density = float(state.density)
        v_rel_B = body.C_IB.T @ relative_velocity_I(body.r_I, body.v_I, ctx.C_FI, ctx.planet.rotation_rate,
                                                    self.corotating)
        speed = float(np.linalg.norm(v_rel_B))
        if density == 0.0 or speed == 0.0:
            return np.zeros(3), np.zeros(3)
        omega_B = np.asarray(body.omega_B, dtype=float)
        # C_BM: the body frame M half a hold on, reached by turning at omega_B (identity for "sample")
        C_BM = (Rotation.from_rotvec(0.5 * self.update_interval * omega_B).as_matrix() if self.hold == "midpoint"
                else np.eye(3))
        v_rel_B = C_BM.T @ v_rel_B  # in M's axes from here on
        v_rel_T = self.C_BT.T @ v_rel_B
        omega_T = self.C_BT.T @ omega_B
        force_T, moment_T = self.database.force_moment_B(speed / float(state.speed_of_sound), v_rel_T,
                                                         0.5 * density * speed**2, omega_T)
        force_B = self.C_BT @ force_T
        # torque in M's axes: body-fixed components, held in B; the force goes to I through M's attitude
        torque_B = self.C_BT @ moment_T + np.cross(self.reference_B_m, force_B)
        return body.C_IB @ (C_BM @ force_B), torque_B
