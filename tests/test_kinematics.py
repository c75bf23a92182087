"""Kinematic frequencies against CWRU's published multipliers and the paper's Eq. 1."""

from __future__ import annotations

import math

import pytest

from simcore.bearing import load_bearing
from simcore.kinematics import characteristic_frequencies, frequency_multipliers


def _to_sig_digits(value: float, digits: int) -> float:
    return float(f"{value:.{digits - 1}e}")


def test_cwru_6205_multipliers():
    """CWRU publishes BPFI 5.4152, BPFO 3.5848, ball 4.7135 (= 2·BSF), FTF 0.39828.

    Tolerance: the issue asks for agreement to 4 significant digits (the inch dimensions are
    given to 4 digits, so more is not meaningful); FTF within 1e-4 absolute.
    """
    m = frequency_multipliers(load_bearing("cwru_6205_de"))
    assert _to_sig_digits(m.bpfi, 4) == _to_sig_digits(5.4152, 4)
    assert _to_sig_digits(m.bpfo, 4) == _to_sig_digits(3.5848, 4)
    assert abs(2 * m.bsf - 4.7135) < 0.5e-3  # half a unit in the 4th significant digit
    assert m.ftf == pytest.approx(0.39828, abs=1e-4)


def test_cwru_6203_multipliers():
    m = frequency_multipliers(load_bearing("cwru_6203_fe"))
    assert _to_sig_digits(m.bpfi, 4) == _to_sig_digits(4.9469, 4)
    assert _to_sig_digits(m.bpfo, 4) == _to_sig_digits(3.0530, 4)
    assert abs(2 * m.bsf - 3.9874) < 0.5e-3
    assert m.ftf == pytest.approx(0.3817, abs=1e-4)


def test_eq1_condition1_gives_223_hz():
    """Paper Sect. 3.1.1: Eq. 1 at 5000 rpm and 20° gives 'approximately 223 Hz' (3 digits)."""
    f = characteristic_frequencies(load_bearing("niu2017"), 5000.0)
    assert abs(f["bsf_hz"] - 223.0) < 0.5
    assert f["shaft_hz"] == pytest.approx(83.333, abs=1e-3)


def test_relations_between_frequencies():
    """BPFO + BPFI = z·f_s and BPFO = z·FTF for an inner ring turning in a fixed outer ring."""
    b = load_bearing("niu2017")
    f = characteristic_frequencies(b, 3000.0, contact_angle_deg=15.0)
    z = b.geometry.balls
    assert f["bpfo_hz"] + f["bpfi_hz"] == pytest.approx(z * f["shaft_hz"], rel=1e-14)
    assert f["bpfo_hz"] == pytest.approx(z * f["ftf_hz"], rel=1e-14)
    gamma = b.geometry.ball_diameter_m * math.cos(math.radians(15.0)) / 0.070
    assert f["ftf_hz"] == pytest.approx(0.5 * 50.0 * (1 - gamma), rel=1e-14)
