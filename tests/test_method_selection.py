"""The explicit pairs' stable steps over a spectrum, and ``simulate(method="auto")``.

Closed forms: Bogacki-Shampine's real-axis limit is the real root of 1 - x + x²/2 - x³/6 = -1
(2.5127, every 3-stage order-3 method), rk3x's the root of x³ - 7x² + 21x - 42 = 0 (4.3963,
tests/test_rk3x.py), RK4's imaginary-axis limit 2√2 (Hairer & Wanner II, Sect. IV.2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from simcore.bearing import load_bearing
from simcore.integrator.explicit import EXPLICIT_TABLEAUS
from simcore.integrator.stability import (
    SWITCH_MARGIN,
    bounding_eigenvalues,
    choose_explicit_method,
    stability_limit,
    stability_polynomial,
    step_limit,
)
from simcore.model import ModelOptions, OperatingPoint
from simcore.simulate import event_columns, simulate

RK4_A = np.array([[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]], dtype=float)
RK4_B = np.array([1, 2, 2, 1], dtype=float) / 6.0
#: RK4 written as an FSAL pair's rows (its 4 stages and a last row of its weights): RK4's
#: stability polynomial, counted as 4 calls a step.
RK4_A_FSAL = np.zeros((5, 5))
RK4_A_FSAL[:4, :4] = RK4_A
RK4_A_FSAL[4, :4] = RK4_B


def _poly(name):
    a = EXPLICIT_TABLEAUS[name].a
    return stability_polynomial(a, a[-1])


def _real_root(coefficients):
    roots = np.roots(coefficients)
    return float(roots[np.abs(roots.imag) < 1e-9].real.max())


def test_step_limit_on_one_eigenvalue_is_the_closed_form_limit_over_its_magnitude():
    """A real eigenvalue: the real-axis limit / |λ| (relative 1e-6: the bisection's 1e-9 and
    the closed form's root to machine precision); an imaginary one with RK4: 2√2/|λ|."""
    lam = -3.0e5
    rk23 = _real_root([-1.0 / 6.0, 0.5, -1.0, 2.0])  # 1 - x + x²/2 - x³/6 = -1
    rk3x = _real_root([1.0, -7.0, 21.0, -42.0])
    assert step_limit(np.array([lam]), _poly("rk23")) == pytest.approx(rk23 / 3e5, rel=1e-6)
    assert step_limit(np.array([lam]), _poly("rk3x")) == pytest.approx(rk3x / 3e5, rel=1e-6)
    rk4 = stability_polynomial(RK4_A, RK4_B)
    assert step_limit(np.array([2.0e5j, -2.0e5j]), rk4) == pytest.approx(
        2.0 * math.sqrt(2.0) / 2e5, rel=1e-6)


def _ray_limit_reference(angle_rad, coefficients, r_max=10.0):
    """A ray's stability limit h·|λ| the slow way, independent of step_limit: |R| - 1 on a
    uniform grid of 20000 points over (0, r_max], then Brent's root in the first interval where
    it turns positive."""
    from scipy.optimize import brentq

    c = np.asarray(coefficients)[::-1]
    e = complex(math.cos(angle_rad), math.sin(angle_rad))
    grid = np.linspace(0.0, r_max, 20001)[1:]
    out = np.nonzero(np.abs(np.polyval(c, grid * e)) - 1.0 > 1e-12)[0]
    if not out.size:
        return r_max
    k = out[0]
    return float(brentq(lambda r: abs(np.polyval(c, r * e)) - 1.0, grid[k - 1], grid[k],
                        xtol=1e-12))


def test_step_limit_of_a_spectrum_is_the_smallest_ray_limit():
    """Over several eigenvalues the limit is the smallest of each one's ray limit (each from a
    slow reference scan and root; relative 1e-6), and stability_limit is that ray limit."""
    rng = np.random.default_rng(7)
    angles = rng.uniform(0.55 * math.pi, math.pi, 12)
    mags = 10.0 ** rng.uniform(4.0, 6.0, 12)
    lam = mags * np.exp(1j * angles)
    for name in ("rk23", "rk3x", "dopri5"):
        c = _poly(name)
        rays = [_ray_limit_reference(th, c) for th in angles]
        expected = min(r / m for r, m in zip(rays, mags, strict=True))
        assert step_limit(lam, c) == pytest.approx(expected, rel=1e-6), name
        for th, r in zip(angles, rays, strict=True):
            assert stability_limit(th, c) == pytest.approx(r, rel=1e-6), (name, th)


def test_bounding_eigenvalues_leave_out_growth_and_small_ones():
    lam = np.array([-1e5, 2e4, -10.0, 1e5j, -3e4 + 1e5j])
    np.testing.assert_array_equal(bounding_eigenvalues(lam), np.array([-1e5, -3e4 + 1e5j]))


def test_choice_takes_the_largest_step_per_call_with_a_margin_for_the_default():
    """On the real axis rk3x reaches 4.3963/4 = 1.10 per call, rk23 2.5127/3 = 0.84,
    Dormand-Prince 3.3066/6 = 0.55: rk3x is chosen even with rk23 as the default. On the
    imaginary axis RK4 (2√2/4 per call) against rk23 (√3/3): 1.22 times further, beyond the
    10% margin, so RK4 is chosen; on a contact mode's ray rk3x is within the margin of rk23
    and the default stays."""
    lam = np.array([-4e5])
    three = {k: EXPLICIT_TABLEAUS[k] for k in ("dopri5", "rk23", "rk3x")}
    name, per_call = choose_explicit_method(lam, three, default="rk23")
    assert name == "rk3x"
    assert per_call["rk3x"] / per_call["rk23"] == pytest.approx(
        (_real_root([1.0, -7.0, 21.0, -42.0]) / 4) / (_real_root([-1 / 6, 0.5, -1.0, 2.0]) / 3),
        rel=1e-6)
    # With rk3x5 (R = 1 + z + z²/2 + z³/6 + 3/100·z⁴ + 1/512·z⁵, 5 calls): its real limit is
    # the first x > 0 where R(-x) = ±1 (R(-x) = -1 at 7.862; its turning values lie inside).
    name, per_call = choose_explicit_method(lam, EXPLICIT_TABLEAUS, default="rk3x")
    poly = np.array([-1 / 512, 3 / 100, -1 / 6, 0.5, -1.0, 1.0])  # R(-x), highest power first
    crossings = np.concatenate([np.roots(poly + [0, 0, 0, 0, 0, 1]),
                                np.roots(poly - [0, 0, 0, 0, 0, 1])])
    real = crossings[(np.abs(crossings.imag) < 1e-9) & (crossings.real > 1e-6)].real
    assert name == "rk3x5"
    assert per_call["rk3x5"] * 4e5 * 5 == pytest.approx(real.min(), rel=1e-6)
    candidates = {"rk23": EXPLICIT_TABLEAUS["rk23"], "rk4": (RK4_A_FSAL,)}
    # (Re λ = -1 /s: a mode just inside the left half-plane, as bounding_eigenvalues wants)
    name, per_call = choose_explicit_method(np.array([-1.0 + 1e5j, -1.0 - 1e5j]), candidates,
                                            "rk23")
    assert name == "rk4"
    # rel 1e-4: the rays lie 1e-5 rad off the imaginary axis, which moves the two limits
    # (measured: the ratio 3.3e-5 from the axis' closed forms).
    assert per_call["rk4"] / per_call["rk23"] == pytest.approx(
        (2.0 * math.sqrt(2.0) / 4) / (math.sqrt(3.0) / 3), rel=1e-4)
    # rk3x on the contact modes' rays is within a few % of rk23 per call: the default stays.
    ray = 2.8e5 * np.exp(1j * math.radians(100.0))
    name, per_call = choose_explicit_method(np.array([ray, ray.conjugate()]),
                                            EXPLICIT_TABLEAUS, "rk23")
    assert per_call["rk3x"] < SWITCH_MARGIN * per_call["rk23"]
    assert name == "rk23"
    with pytest.raises(KeyError, match="rk45"):
        choose_explicit_method(lam, EXPLICIT_TABLEAUS, "rk45")


def test_auto_picks_the_pair_that_takes_fewer_calls():
    """``simulate(method="auto")`` on the 6205 with the CWRU presets' traction law (u_sat =
    0.1 m/s). At 400 N the contact modes bind and rk3x runs: its predicted stable step (per
    call times 4 calls) is the mean step taken within 15% (measured 5.6%: the controller works
    just below the limit). At 700 N the traction's real eigenvalue, which grows with the load,
    binds rk3x, and rk3x5 runs: it takes at least 10% fewer rhs calls than rk3x over the same
    0.02 s (measured 18%; 25% over whole 1.05 s cwru_like_12k records near 700 N), and its
    mean step stays below its predicted limit (measured 16% below; over whole records it rejects
    about 1.3% of its steps there)."""
    bearing = load_bearing("cwru_6205_de")
    options = ModelOptions(traction_saturation_speed_m_s=0.1)

    def run(load, method):
        return simulate(bearing, OperatingPoint(1797.0, 0.0, load), duration_s=0.02,
                        settle_s=0.0, fs_hz=12000.0, channels=("housing_z_accel",),
                        options=options, method=method)

    light = run(400.0, "auto")
    assert light.method == light.method_choice.method == "rk3x"
    predicted = light.method_choice.step_per_call_s["rk3x"] * 4
    assert light.simulated_s / light.steps == pytest.approx(predicted, rel=0.15)
    heavy = run(700.0, "auto")
    assert heavy.method == "rk3x5"
    assert heavy.rhs_evals < 0.90 * run(700.0, "rk3x").rhs_evals
    assert heavy.simulated_s / heavy.steps < 1.05 * heavy.method_choice.step_per_call_s["rk3x5"] * 5
    plain = simulate(bearing, OperatingPoint(1797.0, 0.0, 400.0), duration_s=0.002,
                     settle_s=0.0, fs_hz=12000.0, channels=("housing_z_accel",))
    assert plain.method_choice is None and plain.method == "rk3x"


def test_the_choice_is_made_on_the_healthy_bearing():
    """A spall under a ball at the start changes the start state's spectrum, not the step
    between defect events: the choice is the healthy bearing's, the same figures with and
    without a 3 mm OR spall at 200°, where a ball sits at the start (with the spall in the
    Jacobian rk3x5's step per call moves from 2.432e-6 to 2.435e-6 s: measured), and the
    defect itself is untouched (the run still strikes it)."""
    from simcore.cwru import CWRU_FAULT_DEPTH_M
    from simcore.defects import RaceSpall

    bearing = load_bearing("cwru_6205_de")
    options = ModelOptions(traction_saturation_speed_m_s=0.1)
    spall = RaceSpall("outer", 200.0, 3e-3, 3e-3, CWRU_FAULT_DEPTH_M)
    runs = [simulate(bearing, OperatingPoint(1797.0, 0.0, 600.0), duration_s=0.03,
                     settle_s=0.0, fs_hz=12000.0, channels=("housing_z_accel",),
                     options=options, method="auto", race_spall=s) for s in (None, spall)]
    assert runs[0].method_choice.step_per_call_s == runs[1].method_choice.step_per_call_s
    np.testing.assert_array_equal(runs[0].method_choice.eigenvalues,
                                  runs[1].method_choice.eigenvalues)
    struck = event_columns(runs[1])["struck"]
    assert int(np.sum(struck)) >= 2  # BPFO 107 Hz: 3 passes in 0.03 s


def test_a_jacobian_that_is_not_finite_keeps_the_default():
    """Where the right-hand side is not finite near the start (here a ball mass of 0, so every
    ball acceleration is inf or NaN) there is no spectrum: the default pair is kept, with no
    figures, instead of an error from the eigenvalue solver."""
    from simcore.kernels import layout as L
    from simcore.method_selection import select_method
    from simcore.model import build_parameters, initial_state, solve_start, state_tolerances

    bearing = load_bearing("cwru_6205_de")
    op = OperatingPoint(1797.0, 0.0, 400.0)
    qs = solve_start(bearing, op, ModelOptions())
    params = build_parameters(bearing, op, ModelOptions(), 12000.0, qs, duration_s=0.01)
    y0 = initial_state(bearing, op, params, qs)
    atol = state_tolerances(bearing, 100.0)
    assert select_method(params, y0, atol, 1e-4, "rk3x").method in EXPLICIT_TABLEAUS
    params[L.P_BALL_MASS] = 0.0
    choice = select_method(params, y0, atol, 1e-4, "rk3x")
    assert choice.method == "rk3x" and choice.step_per_call_s == {}
    assert choice.eigenvalues.size == 0
