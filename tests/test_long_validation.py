"""Long physics validations (``pytest -m slow``): not in the default suite."""

from __future__ import annotations

import math

import numpy as np
import pytest

from simcore import kernels as K
from simcore.bearing import load_bearing
from simcore.model import OperatingPoint
from simcore.simulate import simulate

pytestmark = pytest.mark.slow


def test_ball_attitude_stays_accurate_over_a_thousand_revolutions():
    """Condition 3 (α = 0, pure radial load): by symmetry each ball spins about the bearing
    axis, so its attitude is a rotation about x by ∫ω_x dt. After 5 s (about 940 revolutions of
    every ball in the inertial frame) the quaternion's angle must match the integral of the
    sampled ω_x = ψ' - spin (trapezoid at 12 kHz) to 1e-3 rad, i.e. 2e-7 of the 5900 rad
    turned; the quaternion's tilt off the x axis must stay below 1e-6 rad."""
    bearing = load_bearing("niu2017", contact_angle_deg=0.0)
    op = OperatingPoint(5000.0, 0.0, 1000.0)
    duration = 5.0
    r = simulate(bearing, op, duration_s=duration, settle_s=0.0, fs_hz=12000.0)
    assert r.status == "SUCCESS"
    t = np.append(r.time_s, r.simulated_s)
    for ball in (0, 6):
        omega_x = r.ball(ball, "orbital_speed_rad_s") - r.ball(ball, "spin_speed_rad_s")
        omega_x = np.append(omega_x, omega_x[-1])
        turned = float(np.sum(0.5 * (omega_x[1:] + omega_x[:-1]) * np.diff(t)))
        assert abs(turned) / (2 * math.pi) > 900
        o = K.S_BALLS + K.BALL_STRIDE * ball + K.B_QUAT
        q = r.final_state[o:o + 4]
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
        assert math.hypot(q[2], q[3]) < 1e-6
        angle = 2.0 * math.atan2(q[1], q[0])
        wrapped = (angle - turned + math.pi) % (2 * math.pi) - math.pi
        assert abs(wrapped) < 1e-3
