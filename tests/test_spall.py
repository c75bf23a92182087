"""Race spalls cut the Hertz footprint: the carried load against a NumPy twin of the strip rule,
and the housing's response against the spall's size."""

from __future__ import annotations

import math

import numpy as np
import pytest

import naive
from simcore.bearing import load_bearing
from simcore.cwru import CWRU_FAULT_DEPTH_M, INCH_M
from simcore.defects import RaceSpall
from simcore.hertz import compliance
from simcore.kernels import layout as L
from simcore.kernels.contact import empty_contact_outputs, hertz_semi_axes, race_contact
from simcore.kernels.defects import (
    footprint_removed_share,
    spall_offset,
    spall_position,
    strip_removed_fraction,
)
from simcore.model import (
    ModelOptions,
    OperatingPoint,
    build_parameters,
    strip_moment_series,
    strip_quadrature,
)
from simcore.quasistatic import solve_quasistatic
from simcore.simulate import simulate

#: Kernel against the twin's dense integral: both converge to the exact share; 1e-5 covers the
#: twin's midpoint error at the disk's edge (3e-7 against a 4001-point grid) and the kernel's
#: piecewise 12-point Gauss rule (1.5e-6).
SHARE_ATOL = 1e-5


def test_footprint_share_matches_the_dense_integral():
    rng = np.random.default_rng(0)
    for _ in range(60):
        x1, x2 = np.sort(rng.uniform(-1.3, 1.3, 2))
        y1, y2 = np.sort(rng.uniform(-1.3, 1.3, 2))
        assert footprint_removed_share(x1, x2, y1, y2) == pytest.approx(
            naive.hertz_share_over_rectangle(x1, x2, y1, y2), abs=SHARE_ATOL)
    # Closed forms: the whole footprint, half of it, and a full-length band across the major
    # axis, whose share is the integral of the line profile (3/4)(1 - ξ²).
    assert footprint_removed_share(-2, 2, -2, 2) == pytest.approx(1.0, abs=1e-12)
    assert footprint_removed_share(0, 2, -2, 2) == pytest.approx(0.5, abs=1e-12)
    for w in (0.1, 0.3, 0.7):
        band = 0.75 * (2 * w - 2 * w**3 / 3)
        assert footprint_removed_share(-w, w, -2, 2) == pytest.approx(band, abs=1e-12)
        # a line's share of its own length: the semicircle's area fraction
        assert strip_removed_fraction(0.0, -w, w) == pytest.approx(
            (w * math.sqrt(1 - w * w) + math.asin(w)) / (math.pi / 2), abs=1e-12)


def test_the_cheap_azimuth_test_keeps_every_contact_the_exact_one_keeps():
    """spall_offset's cosine test drops a contact before the arctangent; it must never drop
    one that the exact test (|offset| <= half angle + margin) keeps, nor change the offset."""
    from simcore.model import _spall_params

    b = load_bearing("cwru_6205_de")
    spall = _spall_params(b, RaceSpall("inner", 30.0, 0.014 * INCH_M, 0.014 * INCH_M,
                                       CWRU_FAULT_DEPTH_M))
    reach = spall[L.SPALL_HALF_ANGLE] + spall[L.SPALL_MARGIN_ANGLE]
    y = np.zeros(L.state_size(b.geometry.balls, 1))
    rng = np.random.default_rng(3)
    kept = 0
    for k in range(3000):
        y[L.S_RING_ANGLE] = rng.uniform(-300.0, 300.0)  # the ring's angle grows without bound
        at = spall_position(y, spall)
        assert at[0] == pytest.approx(math.radians(30.0) + y[L.S_RING_ANGLE], abs=0.0)
        # A third of the contacts anywhere, the rest within 1e-5 of the reach's edges.
        if k % 3 == 0:
            psi = rng.uniform(-math.pi, math.pi)
        else:
            psi = at[0] + rng.choice([-1.0, 1.0]) * reach * (1.0 + rng.uniform(-1e-5, 1e-5))
        ery, erz = -math.sin(psi), math.cos(psi)
        exact = (math.atan2(-ery, erz) - at[0] + math.pi) % (2.0 * math.pi) - math.pi
        offset, reachable = spall_offset(ery, erz, spall, at)
        assert reachable == (abs(exact) <= reach)
        if reachable:
            assert offset == exact
            kept += 1
    assert 500 < kept < 2500  # both sides of the edge were sampled


def _outer_setup():
    """cwru_6205_de outer race, 0° contact: a ball on the load line at ψ = 180° (-z)."""
    b = load_bearing("cwru_6205_de")
    g = b.geometry
    qs = solve_quasistatic(b, 1797.0, 0.0, 400.0)
    p = build_parameters(b, OperatingPoint(1797.0, 0.0, 400.0), ModelOptions(), 12000.0, qs)
    return b, g, p


@pytest.mark.parametrize("size_in", [0.007, 0.014, 0.021])
def test_ball_centred_on_a_narrow_spall_carries_the_share_outside_it(size_in):
    """With the ball centred on an OR spall narrower than the footprint (CWRU's EDM sizes
    against 2a ≈ 1.2 mm at 170 N), the carried load is K·δ^1.5 times the Hertz share outside
    the spall's rectangle, within 5% (here within the twin's own accuracy), at rest."""
    b, g, p = _outer_setup()
    d, dm, f = g.ball_diameter_m, g.pitch_diameter_m, g.outer_groove_factor
    gx, gr = p[L.P_OUTER_GROOVE_CENTRE_AXIAL], p[L.P_OUTER_GROOVE_CENTRE_RADIUS]
    k = p[L.P_OUTER_STIFFNESS]
    eta = compliance(b.materials.ball, b.materials.outer_ring)
    delta = 8e-6
    # Ball centre at ψ = 180° (e_r = -z), pushed into the outer groove by δ (the outer
    # groove's curvature centre lies inside the ball's orbit).
    centre_radius = gr + (f - 0.5) * d + delta
    ball = np.array([gx, 0.0, -centre_radius])
    zero = np.zeros(3)
    size = size_in * INCH_M
    spall = RaceSpall("outer", 180.0, size, size, CWRU_FAULT_DEPTH_M)
    from simcore.model import _spall_params
    spall_record = _spall_params(b, spall)
    nodes, weights = strip_quadrature(5)
    force, moment, diag = empty_contact_outputs()
    law = np.array([0.08, 1.0])
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    no_pit = np.zeros(L.PIT_SIZE)
    hit = race_contact(ball, zero, zero, zero, zero, 0.0, gx, gr, f, d, dm, L.RACE_OUTER, k,
                       0.5, eta, nodes, weights, strip_moment_series(nodes, weights),
                       L.TRACTION_NIU2017, law, True, force, moment, diag, quat, no_pit,
                       spall_record, (math.pi, math.cos(math.pi), math.sin(math.pi)))
    assert hit
    q_intact = k * delta**1.5
    a, bb = hertz_semi_axes(q_intact, d, dm, f, 1.0, L.RACE_OUTER, eta)
    assert 2 * a > size   # narrower than the footprint
    half_x = 0.5 * size / a    # the width, an arc on the groove, in units of a
    half_y = 0.5 * size / bb   # the length along the track, in units of b
    outside = 1.0 - naive.hertz_share_over_rectangle(-half_x, half_x, -half_y, half_y)
    assert diag[L.DIAG_LOAD] == pytest.approx(q_intact * outside, rel=0.05)
    # and within the two integrals' own accuracy (SHARE_ATOL of a share of about 0.7)
    assert diag[L.DIAG_LOAD] == pytest.approx(q_intact * outside, rel=1e-4)
    assert diag[L.DIAG_SPALL_SHARE] == pytest.approx(1 - outside, abs=SHARE_ATOL)
    assert diag[L.DIAG_DEFECT_ACTIVE] == 1.0
    # The force stays on the contact normal (radial here): no tangential artefact.
    assert abs(force[1]) < 1e-12 * abs(force[2]) and abs(force[0]) < 1e-9 * abs(force[2])


@pytest.fixture(scope="module")
def spall_runs():
    bearing = load_bearing("cwru_6205_de")
    op = OperatingPoint(1797.0, 0.0, 400.0)
    options = ModelOptions(traction_saturation_speed_m_s=0.1)
    qs = solve_quasistatic(bearing, 1797.0, 0.0, 400.0)
    peaks = {}
    for race, azimuth in (("inner", 0.0), ("outer", 180.0)):
        for size_in in (0.007, 0.014, 0.021):
            size = size_in * INCH_M
            r = simulate(bearing, op, duration_s=0.2, settle_s=0.05, fs_hz=12000.0,
                         options=options, quasistatic=qs,
                         race_spall=RaceSpall(race, azimuth, size, size, CWRU_FAULT_DEPTH_M))
            peaks[race, size_in] = float(np.max(np.abs(r.channel("housing_z_accel"))))
    return peaks


@pytest.mark.parametrize("race", ["inner", "outer"])
def test_peak_acceleration_rises_with_the_spall_size(spall_runs, race):
    """At 1797 rpm and 400 N on the 6205, the housing's peak acceleration rises with CWRU's
    sizes 0.007 < 0.014 < 0.021 in (IR and OR@6): the wider spall takes more of the footprint
    away, and the ball drops deeper."""
    p = [spall_runs[race, s] for s in (0.007, 0.014, 0.021)]
    assert p[0] < p[1] < p[2], p


@pytest.mark.parametrize("race, azimuth", [("inner", 0.0), ("outer", 180.0)])
def test_the_event_log_follows_only_balls_near_the_spall_and_loses_no_event(monkeypatch, race,
                                                                            azimuth):
    """The post-step log evaluates only the balls within the spall's reach plus
    SPALL_LOG_MARGIN. It must log the same events, to the bit, as when it follows every ball
    (margin beyond π): the log does not feed back into the dynamics, so the runs are the same
    and only a ball entering the reach unseen could change an event's load dip."""
    import simcore.model as model

    bearing = load_bearing("cwru_6205_de")
    op = OperatingPoint(1797.0, 0.0, 400.0)
    options = ModelOptions(traction_saturation_speed_m_s=0.1)
    qs = solve_quasistatic(bearing, 1797.0, 0.0, 400.0)
    spall = RaceSpall(race, azimuth, 0.014 * INCH_M, 0.014 * INCH_M, CWRU_FAULT_DEPTH_M)

    def run():
        return simulate(bearing, op, duration_s=0.04, settle_s=0.0, fs_hz=12000.0,
                        options=options, quasistatic=qs, race_spall=spall)

    near = run()
    monkeypatch.setattr(model, "SPALL_LOG_MARGIN", 4.0)
    every = run()
    assert every.params[L.P_SPALL + L.SPALL_LOG_COS] == -2.0
    assert near.params[L.P_SPALL + L.SPALL_LOG_COS] > -1.0
    assert near.events.shape[0] >= 2  # strikes of different balls
    np.testing.assert_array_equal(near.events, every.events)
    np.testing.assert_array_equal(near.final_state, every.final_state)
