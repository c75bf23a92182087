"""The jitted ball-race contact kernel against its NumPy twin and closed-form kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

import naive
from simcore import kernels as K
from simcore.bearing import load_bearing
from simcore.hertz import compliance, load_deflection_constant
from simcore.kinematics import frequency_multipliers
from simcore.model import strip_quadrature

#: Both sides compute the same formulas in float64 in different order; forces are O(100 N).
TWIN_RTOL = 1e-10
LAW = np.array([0.08, 1.0])  # paper Eq. 18
QUAT = np.array([1.0, 0.0, 0.0, 0.0])
NO_PIT = np.zeros(K.PIT_SIZE)
NO_SPALL = np.full(K.SPALL_SIZE, -1.0)


def _setup(race: str, alpha0_deg: float = 20.0):
    b = load_bearing("niu2017")
    g = b.geometry
    d, dm, a0 = g.ball_diameter_m, g.pitch_diameter_m, math.radians(alpha0_deg)
    if race == "outer":
        f = g.outer_groove_factor
        gx, gr = -(f - 0.5) * d * math.sin(a0), dm / 2 - (f - 0.5) * d * math.cos(a0)
        eta = compliance(b.materials.ball, b.materials.outer_ring)
    else:
        f = g.inner_groove_factor
        gx, gr = (f - 0.5) * d * math.sin(a0), dm / 2 + (f - 0.5) * d * math.cos(a0)
        eta = compliance(b.materials.ball, b.materials.inner_ring)
    k = float(load_deflection_constant(b, race, a0))
    return b, d, dm, f, gx, gr, eta, k


def _random_state(rng, dm, d, alpha0):
    psi = rng.uniform(0, 2 * math.pi)
    e_r = np.array([0.0, -math.sin(psi), math.cos(psi)])
    e_t = np.cross([1.0, 0.0, 0.0], e_r)
    # Ball near its nominal place, pushed a few µm towards both races along the contact line.
    n = math.sin(alpha0) * np.array([1.0, 0.0, 0.0]) + math.cos(alpha0) * e_r
    ball = dm / 2 * e_r + rng.uniform(-4e-6, 4e-6, 3) + rng.uniform(0, 6e-6) * n
    vel = 3.8 * e_t + rng.normal(0, 0.05, 3)
    omega = np.array([-1300.0, 0.0, 0.0]) + 500.0 * e_r + rng.normal(0, 30.0, 3)
    race_pos = rng.normal(0, 2e-6, 3)
    race_vel = rng.normal(0, 0.01, 3)
    return ball, vel, omega, race_pos, race_vel


@pytest.mark.parametrize("race", ["inner", "outer"])
def test_contact_kernel_matches_numpy_twin(race):
    b, d, dm, f, gx, gr, eta, k = _setup(race)
    rng = np.random.default_rng(7 if race == "inner" else 8)
    code = K.RACE_INNER if race == "inner" else K.RACE_OUTER
    spin = 523.6 if race == "inner" else 0.0
    force, moment, diag = K.empty_contact_outputs()
    nodes, weights = strip_quadrature(15)
    compared = 0
    for _ in range(200):
        state = _random_state(rng, dm, d, math.radians(20.0))
        if race == "inner":  # push the ball the other way for the inner groove
            state = (state[0] - 1.2e-5 * np.array([math.sin(0.35), 0, 0]), *state[1:])
        damping = 0.5
        hit = K.race_contact(*state[:3], state[3], state[4], spin, gx, gr, f, d, dm, code, k,
                             damping, eta, nodes, weights, K.TRACTION_NIU2017, LAW, True, force,
                             moment, diag, QUAT, NO_PIT,
                             NO_SPALL, 0.0)
        ref = naive.race_contact(*state[:3], state[3], state[4], spin, gx, gr, f, d, dm, race,
                                 k, damping, eta, 15, 0.08, 1.0)
        assert hit == (ref is not None)
        if ref is None:
            continue
        compared += 1
        # Loads near zero come from δ = |r| - (f - ½)D, a difference of ~1e-4 m lengths: compare
        # on the scale of a typical load, not relative to a vanishing one.
        scale = max(ref["load"], 100.0)
        np.testing.assert_allclose(force, ref["force"], rtol=0, atol=TWIN_RTOL * scale)
        np.testing.assert_allclose(moment, ref["moment"], rtol=0, atol=TWIN_RTOL * scale * d)
        assert diag[0] == pytest.approx(ref["delta"], abs=1e-15)
        assert diag[1] == pytest.approx(ref["load"], abs=TWIN_RTOL * scale)
        assert diag[2] == pytest.approx(ref["alpha"], abs=TWIN_RTOL)
        assert diag[3] == pytest.approx(ref["a"], rel=1e-9)  # a ∝ Q^(1/3): a third of Q's error
        assert diag[4] == pytest.approx(ref["b"], rel=1e-9)
        assert diag[5] == pytest.approx(ref["pmax"], rel=1e-9)
        np.testing.assert_allclose(diag[12:15], ref["vx"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(diag[15:18], ref["vy"], rtol=0, atol=1e-9)
        assert diag[18] == ref["rolling_centres"]
    assert compared > 50


def test_pure_rolling_has_no_slip_at_the_contact_centre():
    """Deep-groove geometry (α = 0): a ball orbiting at FTF and spinning at Eq. 1's speed
    about an axis parallel to the bearing axis rolls without slip at both contact centres."""
    b = load_bearing("niu2017", contact_angle_deg=0.0)
    g = b.geometry
    d, dm = g.ball_diameter_m, g.pitch_diameter_m
    omega_i = 5000 * 2 * math.pi / 60
    m = frequency_multipliers(b)
    omega_m, omega_ball = m.ftf * omega_i, m.bsf * omega_i
    psi = 1.1
    e_r = np.array([0.0, -math.sin(psi), math.cos(psi)])
    e_t = np.cross([1.0, 0.0, 0.0], e_r)
    ball = dm / 2 * e_r
    vel = omega_m * dm / 2 * e_t
    # The ball spins backwards relative to the cage: ω = (ω_m - ω_R) about x... in the
    # inertial frame its spin about its own axis is -ω_R plus the orbital rate ω_m.
    omega = np.array([omega_m - omega_ball, 0.0, 0.0])
    zero = np.zeros(3)
    for race, spin, f in (("outer", 0.0, g.outer_groove_factor),
                          ("inner", omega_i, g.inner_groove_factor)):
        code = K.RACE_OUTER if race == "outer" else K.RACE_INNER
        sign = 1.0 if race == "outer" else -1.0
        gr = dm / 2 - sign * ((f - 0.5) * d + 1e-6)  # 1 µm approach
        force, moment, diag = K.empty_contact_outputs()
        nodes, weights = strip_quadrature(11)
        assert K.race_contact(ball, vel, omega, zero, zero, spin, 0.0, gr, f, d, dm, code,
                              1e9, 0.0, 4e-12, nodes, weights, K.TRACTION_NIU2017, LAW, True,
                              force, moment, diag, QUAT, NO_PIT,
                             NO_SPALL, 0.0)
        assert abs(diag[16]) < 1e-9 * omega_i * d  # v_y at Ok
        assert abs(diag[13]) < 1e-12  # no gyroscopic slip without a tilted spin axis
        # Spin-free (α = 0): the slip across the ellipse is symmetric, v_y(A1) = v_y(A2).
        assert diag[15] == pytest.approx(diag[17], rel=1e-9)


def test_traction_law_values():
    assert K.traction_ratio(0.5, K.TRACTION_NIU2017, LAW) * 0.5 == pytest.approx(0.04)
    assert K.traction_ratio(3.0, K.TRACTION_NIU2017, LAW) * 3.0 == pytest.approx(0.08)
    coul = np.array([0.1, 1e-3])
    assert K.traction_ratio(1.0, K.TRACTION_COULOMB, coul) * 1.0 == pytest.approx(0.1, rel=1e-6)


def test_quaternion_helpers():
    rng = np.random.default_rng(3)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    r = np.zeros((3, 3))
    K.quat_to_matrix(q, r)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-14)
    w = rng.normal(size=3)
    dq_i, dq_b = np.zeros(4), np.zeros(4)
    K.quat_derivative_inertial(q, *w, dq_i)
    w_body = r.T @ w
    K.quat_derivative_body(q, *w_body, dq_b)
    np.testing.assert_allclose(dq_i, dq_b, atol=1e-14)  # same motion, two frames
    # d/dt of R equals [ω]× R for the inertial-frame ω.
    h = 1e-7
    r2 = np.zeros((3, 3))
    K.quat_to_matrix(q + h * dq_i, r2)
    skew = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    np.testing.assert_allclose((r2 - r) / h, skew @ r, atol=1e-6)


def test_strip_quadrature_integrates_the_hertz_profile():
    """Σw = 1, and Σw·ξ² = ∫(1-ξ²)ξ²/∫(1-ξ²) = (4/15)/(4/3) = 1/5 exactly for n >= 3."""
    for n in (3, 5, 11):
        nodes, weights = strip_quadrature(n)
        assert weights.sum() == pytest.approx(1.0, abs=1e-15)
        assert np.sum(weights * nodes**2) == pytest.approx(0.2, abs=1e-15)
        assert np.all(np.diff(nodes) > 0)
