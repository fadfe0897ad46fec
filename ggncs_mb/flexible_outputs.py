"""Output channels of a spacecraft whose appendages share the central body's node (the node build):
energies, powers, mass properties, modal coordinates and grid motion.

At each output instant the run captures only what exudyn holds (the central body's velocity and
rate in B, each flexible appendage's modal coordinates and rates) and the few scalars that depend on
Python-side state then (the power of the held loads, the wheels' spin energy). The channels are
derived from a batch of captures at once (:mod:`ggncs_mb.flexible.energy`), where a numpy
call costs the same for one instant as for hundreds: per sample this measured 280 us one at a time
on the seed's flexible example (273 grids per wing) against some 20 us in batches.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from numpy.typing import NDArray

from .bodies.held_loads import held_loads_power
from .environment.perturbations import BodyState
from .flexible import energy as fe
from .frames.rotation import cross
from .outputs.appendages import SYSTEM_CHANNELS, flexible_appendage_channels, modal_coordinates
from .outputs.channels import ChannelSpec

FloatArray = NDArray[np.float64]
_ovt = exu.OutputVariableType

ENERGY_CHANNELS = (
    ("kinetic_energy", 1, "J", "", "kinetic energy of the central body and its appendages"),
    ("kinetic_energy_rigid", 1, "J", "", "its part from the rigid motion (modal rates zero)"),
    ("kinetic_energy_elastic", 1, "J", "", "its part from the modal rates alone (1/2 sum m |u'|^2)"),
    ("elastic_energy", 1, "J", "", "elastic energy of the flexible appendages"),
    ("power_external", 1, "W", "", "power of the applied, environment and actuator loads on the central body"),
    ("power_elastic", 1, "W", "", "power of the elastic forces"),
    ("power_damping", 1, "W", "", "power of the modal damping forces"),
)

_SIX = ([0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2])  # xx, yy, zz, xy, xz, yz of a 3x3 tensor


class NodeBuildOutputs:
    """Capture and batch derivation of the multi-body channels of one node-build spacecraft."""

    def __init__(self, sc):
        self.sc = sc
        self.rigid = [fe.RigidPart(app.mass, app.com_B, app.inertia_cm_B) for app in sc.rigid_appendages]
        self.flexible = [fe.FlexiblePart(app.point_masses, app.positions_B, app.shapes_B, app.stiffness,
                                         app.damping) for app in sc.flexible_appendages]
        self.grid_shapes = [{grid: app.grid_shapes_A(grid) for grid in app.output_grids}
                            for app in sc.flexible_appendages]

    def channels(self) -> list[ChannelSpec]:
        specs = []
        for app in self.sc.flexible_appendages:
            specs += flexible_appendage_channels(app)
        return specs + [ChannelSpec(*spec) for spec in ENERGY_CHANNELS] + list(SYSTEM_CHANNELS)

    def capture(self, mbs: exu.MainSystem, state: BodyState) -> tuple:
        """What the channels need of this instant: (v_B, omega_B, C_IB, the central body's mass and
        inertia (a burn changes them), P_external, the wheels' spin momentum in B and energy, and per
        flexible appendage eta, eta_dot and, with output grids, eta_ddot)."""
        sc = self.sc
        v_B = state.C_IB.T @ state.v_I
        p_external = held_loads_power(sc, state.v_I, state.omega_B, state.C_IB)
        spin_momentum_B, spin = np.zeros(3), 0.0
        if sc.gyrostat is not None:  # the wheels' spin, which their rigid parts leave out
            t = mbs.systemData.GetTime()
            spin_momentum_B = sc.gyrostat.momentum_B(t)
            spin = 0.5 * float(np.sum(sc.gyrostat.momenta(t) ** 2 / sc.gyrostat.spin_inertia))
        modal = []
        for app in sc.flexible_appendages:
            modal.append(modal_coordinates(mbs, app.modal_node, _ovt.Coordinates))
            modal.append(modal_coordinates(mbs, app.modal_node, _ovt.Coordinates_t))
            # explicit solvers compute accelerations only with computeEndOfStepAccelerations (the run sets it)
            modal.append(modal_coordinates(mbs, app.modal_node, _ovt.Coordinates_tt) if app.output_grids else None)
        return (v_B, state.omega_B.copy(), state.C_IB, sc.mass, sc.inertia_B, p_external, spin_momentum_B, spin,
                *modal)

    def derive(self, captures: list[tuple]) -> dict[str, FloatArray]:
        """The channels at the captured instants, each (K, width)."""
        count = len(captures)
        columns = list(zip(*captures, strict=True))
        v_B, omega_B, C_IB = np.array(columns[0]), np.array(columns[1]), np.array(columns[2])
        hub_mass, hub_inertia = np.array(columns[3]), np.array(columns[4])
        p_external, spin_momentum_B, spin = np.array(columns[5]), np.array(columns[6]), np.array(columns[7])
        flexible, out = [], {}
        elastic = np.zeros(count)
        p_elastic = np.zeros(count)
        p_damping = np.zeros(count)
        for k, (part, app, grids) in enumerate(zip(self.flexible, self.sc.flexible_appendages, self.grid_shapes,
                                                   strict=True)):
            eta, eta_dot = np.array(columns[8 + 3 * k]), np.array(columns[9 + 3 * k])
            flexible.append((part, eta, eta_dot))
            elastic += fe.elastic_energy(part, eta)
            p_elastic += fe.elastic_power(part, eta, eta_dot)
            p_damping += fe.damping_power(part, eta_dot)
            out[f"modal_{app.name}"] = eta
            out[f"modal_rate_{app.name}"] = eta_dot
            if grids:
                eta_ddot = np.array(columns[10 + 3 * k])
                for grid, shapes in grids.items():
                    out[f"grid_{app.name}_{grid}_u_A"] = eta @ shapes
                    out[f"grid_{app.name}_{grid}_v_A"] = eta_dot @ shapes
                    out[f"grid_{app.name}_{grid}_a_A"] = eta_ddot @ shapes
        # the central body, at the node's origin, with its mass and inertia of each instant
        hub = 0.5 * hub_mass * np.einsum("ki,ki->k", v_B, v_B) + 0.5 * np.einsum(
            "ki,kij,kj->k", omega_B, hub_inertia, omega_B)
        kinetic, kinetic_rigid, kinetic_elastic = fe.kinetic_energy_parts(v_B, omega_B, self.rigid, flexible)
        _, com_B, inertia_B, momentum_B = self.mass_and_momentum(v_B, omega_B, hub_mass, hub_inertia, flexible)
        momentum_I = np.einsum("kij,kj->ki", C_IB, momentum_B + spin_momentum_B)
        out.update({"kinetic_energy": kinetic + hub + spin, "kinetic_energy_rigid": kinetic_rigid + hub + spin,
                    "kinetic_energy_elastic": kinetic_elastic, "elastic_energy": elastic,
                    "power_external": p_external, "power_elastic": p_elastic, "power_damping": p_damping,
                    "angular_momentum_I": momentum_I, "system_com_G": com_B + self.sc.com_G,
                    "system_inertia_G": inertia_B[:, _SIX[0], _SIX[1]]})
        return {key: np.asarray(value, dtype=float).reshape(count, -1) for key, value in out.items()}

    def mass_and_momentum(self, v_B, omega_B, hub_mass, hub_inertia, flexible):
        """Per instant: mass, centre of mass (B, from the node), inertia about it (B) and angular
        momentum about it (B, without the wheels' spin). The central body sits at the node's origin
        with the mass and inertia of each instant: H_c = H_o - c x P about the system's centre c."""
        mass, first, second, own = fe.moments(self.rigid, [(part, eta) for part, eta, _ in flexible], len(v_B))
        mass = hub_mass + mass
        com, inertia = fe.about_centre(mass, first, second, own + hub_inertia)
        linear, angular = fe.momenta(v_B, omega_B, self.rigid, flexible)
        linear = linear + hub_mass[:, None] * v_B
        angular = angular + np.einsum("kij,kj->ki", hub_inertia, omega_B)
        return mass, com, inertia, angular - cross(com, linear)
