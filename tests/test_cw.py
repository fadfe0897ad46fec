"""Clohessy-Wiltshire relative motion, CW targeting, translational guidance and control, on their own.

References, none of them computed by the code under test:
- the CW equations in the target's LVLH frame as W. Fehse writes them (Automated Rendezvous and
  Docking of Spacecraft, Cambridge University Press 2003, section 3.2; x V-bar, y -H-bar, z R-bar):
  xdd - 2 n zd = ax, ydd + n^2 y = ay, zdd + 2 n xd - 3 n^2 z = az, written again below as the
  matrix A whose exponential (scipy.linalg.expm) the state transition matrix must be;
- Fehse's closed-form impulsive and forced-motion transfers (section 3.3): the half-orbit radial
  hop of dx along V-bar takes two radial impulses of n dx / 4; a straight-line V-bar approach over
  dx takes 2 n |dx| of radial delta-v whatever its speed (plus 2 v to start and stop); a
  straight-line R-bar approach needs -2 n zdot along-track and -3 n^2 z radially;
- a nonlinear two-body integration of both orbits (scipy solve_ivp, rtol 1e-12) to show that the
  CW-targeted transfer misses by what the linearisation leaves out, an error that scales as
  |rho|^2 / r (second order in the separation);
- the closed-loop poles: for PD the designed s^2 + 2 zeta w s + w^2 (np.roots); for LQR the stable
  half of the Hamiltonian matrix's spectrum (a classical property of the algebraic Riccati
  equation's stabilising solution, independent of scipy's ARE solver).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from ggncs_mb.avionics.cw import cw_propagate, cw_stm, cw_two_impulse
from ggncs_mb.avionics.mission import Event, MissionManager
from ggncs_mb.avionics.translation_control import TranslationController
from ggncs_mb.avionics.translation_guidance import (
    CwTransfer,
    HoldPoint,
    StraightLineApproach,
    WaypointTransfers,
)
from tests.helpers import hand_built_relative_state

MU = 3.986004418e14
RADIUS = 6378137.0 + 450e3
N = math.sqrt(MU / RADIUS**3)


def fehse_a(n):
    """Fehse's CW equations (section 3.2) as a first-order system in [x, y, z, xd, yd, zd]."""
    a = np.zeros((6, 6))
    a[:3, 3:] = np.eye(3)
    a[3, 5] = 2 * n            # xdd = 2 n zd
    a[4, 1] = -n * n           # ydd = -n^2 y
    a[5, 3] = -2 * n           # zdd = -2 n xd + 3 n^2 z
    a[5, 2] = 3 * n * n
    return a


def fehse_b():
    return np.vstack([np.zeros((3, 3)), np.eye(3)])


@pytest.mark.parametrize("fraction", [0.01, 0.25, 0.5, 0.77, 1.3])
def test_state_transition_matrix_is_the_exponential_of_fehse_cw_equations(fraction):
    t = fraction * 2 * math.pi / N
    expected = expm(fehse_a(N) * t)
    # both are exact; 1e-9 of the largest entry (~ 1/n ~ 1e3 s) allows the exponential's round-off
    assert np.allclose(cw_stm(N, t), expected, rtol=0.0, atol=1e-9 * np.abs(expected).max())


def test_half_orbit_radial_hop_takes_fehse_two_radial_impulses_of_n_dx_over_4():
    dx = 900.0  # from 1 km behind the target to 100 m behind it, on V-bar
    dv1, dv2 = cw_two_impulse(N, [-1000.0, 0, 0], [0.0, 0, 0], [-100.0, 0, 0], math.pi / N)
    expected = N * dx / 4.0  # Fehse 2003, section 3.3: radial impulse transfer
    # the closed form is exact in CW; 1e-9 relative allows the targeting's linear solve
    assert dv1 == pytest.approx([0.0, 0.0, expected], abs=1e-9 * expected)
    assert dv2 == pytest.approx([0.0, 0.0, expected], abs=1e-9 * expected)
    assert np.linalg.norm(dv1) + np.linalg.norm(dv2) == pytest.approx(N * dx / 2.0, rel=1e-9)


def test_targeting_refuses_a_whole_orbit_transfer():
    with pytest.raises(ValueError, match="whole number of orbits"):
        cw_two_impulse(N, [-1000.0, 0, 0], [0.0, 0, 0], [-100.0, 0, 0], 2 * math.pi / N)


def test_targeted_transfer_reaches_its_point_under_the_cw_equations():
    rho0, rhodot0, rho_f = np.array([-800.0, 30.0, 50.0]), np.array([0.1, -0.02, 0.05]), np.array([-50.0, 0, 5])
    t = 0.37 * 2 * math.pi / N
    dv1, dv2 = cw_two_impulse(N, rho0, rhodot0, rho_f, t)
    a = fehse_a(N)
    sol = solve_ivp(lambda _, x: a @ x, (0.0, t), np.concatenate([rho0, rhodot0 + dv1]), rtol=1e-12, atol=1e-12)
    # the ODE integration's own tolerance (1e-12 relative of ~1 km): 1e-6 m
    assert sol.y[:3, -1] == pytest.approx(rho_f, abs=1e-6)
    assert sol.y[3:, -1] + dv2 == pytest.approx(np.zeros(3), abs=1e-9)


def two_body(t_end, *states):
    def rhs(_, x):
        out = []
        for k in range(0, len(x), 6):
            r = x[k:k + 3]
            out += [x[k + 3:k + 6], -MU * r / np.linalg.norm(r) ** 3]
        return np.concatenate(out)

    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate(states), method="DOP853", rtol=1e-12, atol=1e-9)
    return sol.y[:, -1]


def nonlinear_miss(scale):
    """Fly the CW-targeted transfer with two-body orbits; the arrival miss (m) in L."""
    v_circ = math.sqrt(MU / RADIUS)
    r_t, v_t = np.array([RADIUS, 0.0, 0.0]), np.array([0.0, v_circ * math.cos(0.9), v_circ * math.sin(0.9)])
    z = -r_t / RADIUS
    y = -np.cross(r_t, v_t) / np.linalg.norm(np.cross(r_t, v_t))
    c_il = np.column_stack([np.cross(y, z), y, z])
    rho0, rho_f = scale * np.array([-1.0, 0.1, 0.2]), scale * np.array([-0.1, 0.0, 0.0])
    t = 0.4 * 2 * math.pi / N
    dv1, _ = cw_two_impulse(N, rho0, np.zeros(3), rho_f, t)
    omega_i = c_il @ np.array([0.0, -N, 0.0])
    r_c = r_t + c_il @ rho0
    v_c = v_t + np.cross(omega_i, r_c - r_t) + c_il @ dv1  # at rest in L, then the first impulse
    end = two_body(t, r_t, v_t, r_c, v_c)
    rho, _ = hand_built_relative_state(end[:3], end[3:6], end[6:9], end[9:12])
    return float(np.linalg.norm(rho - rho_f))


def test_cw_transfer_flown_on_two_body_orbits_misses_by_the_second_order_linearisation_error():
    misses = {scale: nonlinear_miss(scale) for scale in (10.0, 100.0, 1000.0)}
    # second order: a ten times larger transfer misses by ~100 times more (80-125: the next order's share)
    for small, large in ((10.0, 100.0), (100.0, 1000.0)):
        assert 80.0 < misses[large] / misses[small] < 125.0
    # and its size is that of the neglected second-order differential gravity, ~ 3 n^2 |rho|^2 / r,
    # acting over the transfer time T: ~ (3 n^2 |rho|^2 / r) T^2 / 2 (an order of magnitude, not a bound)
    t = 0.4 * 2 * math.pi / N
    estimate = 3 * N * N * 1000.0**2 / RADIUS * t * t / 2
    assert 0.1 < misses[1000.0] / estimate < 1.0


def test_pd_closed_loop_on_the_cw_model_has_the_designed_poles():
    controller = TranslationController(mass=500.0, controller="pd", natural_frequency_hz=0.005, damping_ratio=0.8)
    closed = fehse_a(N) - fehse_b() @ controller.gain(N)
    w = 2 * math.pi * 0.005
    designed = np.roots([1.0, 2 * 0.8 * w, w * w])
    poles = np.sort_complex(np.linalg.eigvals(closed))
    expected = np.sort_complex(np.repeat(designed, 3))
    assert poles == pytest.approx(expected, abs=1e-6 * w)


def test_lqr_closed_loop_poles_are_the_stable_eigenvalues_of_the_hamiltonian():
    controller = TranslationController(mass=500.0, controller="lqr", max_position_error_m=0.5,
                                       max_velocity_error_m_s=0.01, max_acceleration_m_s2=2e-3)
    a, b = fehse_a(N), fehse_b()
    q = np.diag([1 / 0.5**2] * 3 + [1 / 0.01**2] * 3)
    r_inv = np.eye(3) * 2e-3**2
    hamiltonian = np.block([[a, -b @ r_inv @ b.T], [-q, -a.T]])
    stable = np.sort_complex([s for s in np.linalg.eigvals(hamiltonian) if s.real < 0])
    poles = np.sort_complex(np.linalg.eigvals(a - b @ controller.gain(N)))
    assert len(stable) == 6
    assert poles == pytest.approx(stable, rel=1e-6)


def fly_cw(guidance, controller, rho0, rhodot0, t_end, max_step=1.0):
    """The CW model (Fehse's equations, above) in closed loop with the guidance and controller,
    the control evaluated continuously; returns the final state and the integrated |a| per axis."""
    a = fehse_a(N)

    def rhs(t, x):
        ref = guidance.reference(t, N)
        acc = controller.acceleration_L(N, x[:3], x[3:6], ref)
        return np.concatenate([a @ x[:6] + fehse_b() @ acc, np.abs(acc)])

    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([rho0, rhodot0, np.zeros(3)]), rtol=1e-10, atol=1e-10,
                    max_step=max_step)
    return sol.y[:6, -1], sol.y[6:, -1]


@pytest.mark.parametrize("controller", ["pd", "lqr"])
def test_straight_line_vbar_approach_spends_fehse_forced_motion_delta_v(controller):
    start, end, speed = np.array([-100.0, 0, 0]), np.array([-10.0, 0, 0]), 0.2
    approach = StraightLineApproach(end, speed, acceleration_m_s2=0.005)
    approach.start(0.0, start, np.zeros(3), N)
    ctrl = TranslationController(mass=500.0, controller=controller, natural_frequency_hz=0.01)
    state, spent = fly_cw(approach, ctrl, start, np.zeros(3), approach.duration_s + 50.0)
    assert approach.complete(approach.duration_s + 50.0)
    # on its reference from the start, the loop flies the feed-forward alone: the closed forms
    assert state[:3] == pytest.approx(end, abs=1e-6)
    assert state[3:] == pytest.approx(np.zeros(3), abs=1e-8)
    # Fehse: 2 n |dx| radially; 2 v along-track to start and stop; nothing cross-track
    assert spent[2] == pytest.approx(2 * N * 90.0, rel=1e-6)
    assert spent[0] == pytest.approx(2 * speed, rel=1e-6)
    assert spent[1] == pytest.approx(0.0, abs=1e-12)


def test_straight_line_rbar_approach_feedforward_is_fehse_forced_motion():
    approach = StraightLineApproach([0.0, 0.0, 10.0], 0.1, acceleration_m_s2=0.01)
    approach.start(0.0, np.array([0.0, 0.0, 100.0]), np.zeros(3), N)
    for t in (200.0, 500.0, 800.0):  # the cruise, at -0.1 m/s along z
        ref = approach.reference(t, N)
        assert ref.rhodot_L == pytest.approx([0.0, 0.0, -0.1], abs=1e-12)
        # R-bar forced motion: ax = -2 n zd (Coriolis), az = -3 n^2 z (differential gravity)
        assert ref.accel_L == pytest.approx([-2 * N * -0.1, 0.0, -3 * N * N * ref.rho_L[2]], abs=1e-15)


def test_hold_point_off_vbar_takes_the_constant_cw_force():
    hold = HoldPoint([5.0, 2.0, -20.0])
    ref = hold.reference(0.0, N)
    # Fehse's equations at rest: 0 = ax, n^2 y = ay, -3 n^2 z = az
    assert ref.accel_L == pytest.approx([0.0, N * N * 2.0, -3 * N * N * -20.0], rel=1e-12)


def test_cw_transfer_guidance_flies_the_targeted_impulses_on_the_cw_model():
    period = 1.0
    transfer = CwTransfer([-100.0, 0, 0], 1500.0, period, max_acceleration_m_s2=0.01)
    rho0 = np.array([-1000.0, 0.0, 0.0])
    transfer.start(0.0, rho0, np.zeros(3), N)
    dv1, dv2 = cw_two_impulse(N, rho0, np.zeros(3), [-100.0, 0, 0], 1500.0)
    ctrl = TranslationController(mass=500.0)
    # the burns held over whole GNC periods, as the computer gives them
    state, spent = np.concatenate([rho0, np.zeros(3)]), 0.0
    burn = math.ceil(np.linalg.norm(dv2) / 0.01)  # s: whole periods at <= 0.01 m/s^2
    for k in range(1500 + burn):
        ref = transfer.reference(k * period, N)
        assert not ref.feedback  # the transfer coasts: the controller adds nothing
        # the reference is the trajectory the planned burns give (1e-6 m: expm round-off over 1 km)
        assert np.linalg.norm(ref.rho_L - state[:3]) < 1e-6
        acc = ctrl.acceleration_L(N, state[:3], state[3:], ref)
        spent += np.linalg.norm(acc) * period
        a = fehse_a(N)
        aug = np.zeros((9, 9))
        aug[:6, :6], aug[:6, 6:] = a, fehse_b()
        state = (expm(aug * period) @ np.concatenate([state, acc]))[:6]
    assert transfer.complete(1500.0 + burn)
    # the burns give exactly the two impulses (1e-10: the sum of 128 terms' round-off)
    assert spent == pytest.approx(np.linalg.norm(dv1) + np.linalg.norm(dv2), rel=1e-10)
    # both burns start at their impulse's instant, each lasting t_burn: to first order the transfer is
    # the impulsive one delayed by t_burn / 2, which between two points at rest in L only delays the
    # arrival; what is left (second order in t_burn) is far below a metre and a mm/s
    assert np.linalg.norm(state[:3] - [-100.0, 0, 0]) < 0.1
    assert np.linalg.norm(state[3:]) < 1e-3


def test_waypoints_are_flown_one_cw_transfer_after_the_other():
    legs = WaypointTransfers([[-500.0, 0, 0], [-100.0, 0, 0]], [1200.0, 900.0], 1.0, 0.01, hold_s=100.0)
    rho, rhodot = np.array([-1000.0, 0, 0]), np.zeros(3)
    legs.start(0.0, rho, rhodot, N)
    assert not legs.complete(1300.0)
    for t in np.arange(0.0, 1401.0, 1.0):  # the first leg (1200 s and its second burn), its 100 s hold
        legs.observe(*cw_propagate(N, 0.0, [-500.0, 0, 0], [0.0, 0, 0]))
        legs.reference(t, N)
    assert len(legs.planned_dv_L) == 2  # the second leg was targeted from the first waypoint
    assert legs.planned_dv_L[1][0] == pytest.approx(
        cw_two_impulse(N, [-500.0, 0, 0], np.zeros(3), [-100.0, 0, 0], 900.0)[0], rel=1e-12)
    assert not legs.complete(2200.0)
    assert legs.complete(2400.0)


def test_mission_manager_sequences_translational_phases_on_range_speed_and_completion():
    mission = MissionManager(["far_hold", "transfer", "approach", "final_hold"], "far_hold", [
        Event("transfer", at_s=100.0, from_mode="far_hold"),
        Event("approach", quantity="phase_complete", above=0.5, from_mode="transfer"),
        Event("final_hold", quantity="range_m", below=12.0, from_mode="approach"),
    ])
    assert not mission.update(50.0, {"range_m": 1000.0, "phase_complete": 0.0})
    assert mission.update(100.0, {"range_m": 1000.0, "phase_complete": 0.0})
    assert not mission.update(200.0, {"range_m": 500.0, "phase_complete": 0.0})
    assert mission.update(300.0, {"range_m": 100.0, "phase_complete": 1.0}) and mission.mode == "approach"
    assert mission.update(400.0, {"range_m": 11.0, "phase_complete": 0.0}) and mission.mode == "final_hold"
    with pytest.raises(ValueError, match="unknown quantity"):
        Event("approach", quantity="range_km", below=1.0)


def test_translation_gnc_turns_the_force_from_the_targets_lvlh_into_the_body_frame():
    from types import SimpleNamespace

    from ggncs_mb.avionics.translation_gnc import TranslationGnc

    gnc = TranslationGnc(TranslationController(mass=400.0, natural_frequency_hz=0.01),
                         {"hold": HoldPoint([-10.0, 0.0, 0.0]), "free": None}, period_s=1.0)
    # L = I here; B is I turned +90 deg about z, so x_L (= x_I) is -y_B
    state = SimpleNamespace(rho_L=np.array([-12.0, 0.0, 0.0]), rhodot_L=np.zeros(3), C_LI=np.eye(3),
                            omega_L=np.array([0.0, -N, 0.0]))
    c_ib = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    force_b = gnc.force(0.0, "hold", state, c_ib.T)
    w = 2 * math.pi * 0.01
    # on V-bar at rest 2 m short of the hold point: PD alone, m w^2 2 m forward along x_L (CW coupling
    # of a position error along x is zero: Fehse's equations)
    assert force_b == pytest.approx([0.0, -400.0 * w * w * 2.0, 0.0], abs=1e-12)
    assert gnc.quantities(state, 0.0) == pytest.approx(
        {"range_m": 12.0, "relative_speed_m_s": 0.0, "range_rate_m_s": 0.0, "position_error_m": 2.0,
         "velocity_error_m_s": 0.0, "phase_complete": 0.0})
    assert gnc.force(1.0, "free", state, c_ib.T) is None  # a mode without translational guidance
    assert gnc.force(2.0, "hold", None, c_ib.T) is None  # no relative estimate yet
