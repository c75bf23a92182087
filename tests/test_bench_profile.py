"""``simcore bench --profile``: the stability limits from the tableau, the Jacobian's eigen-analysis
on small linear systems with known eigenvalues, and a smoke run of one case's profile (figures,
never timing assertions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from simcore.apps import profile as prof
from simcore.apps.bench import DYNAMIC_CASES, run_dynamic_benchmark
from simcore.apps.cli import build_parser
from simcore.integrator.stability import numerical_jacobian, perturbations

RK4_A = np.array([[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]], dtype=float)
RK4_B = np.array([1, 2, 2, 1], dtype=float) / 6.0


def test_dp5_stability_polynomial_and_limits():
    """R(z) of Dormand-Prince 5(4): e^z's Taylor terms to z^5, then z^6/600; its real-axis limit
    is the known 3.3066; RK4's limits are 2.7853 (real) and 2√2 (imaginary)."""
    c = prof.stability_polynomial()
    expected = [1, 1, 1 / 2, 1 / 6, 1 / 24, 1 / 120, 1 / 600]
    np.testing.assert_allclose(c, expected, rtol=1e-12)
    assert prof.stability_limit(math.pi) == pytest.approx(3.3066, abs=5e-4)
    c4 = prof.stability_polynomial(RK4_A, RK4_B)
    np.testing.assert_allclose(c4, [1, 1, 1 / 2, 1 / 6, 1 / 24], rtol=1e-12)
    assert prof.stability_limit(math.pi, c4) == pytest.approx(2.7853, abs=5e-4)
    assert prof.stability_limit(0.5 * math.pi, c4) == pytest.approx(2.0 * math.sqrt(2.0),
                                                                    abs=1e-6)
    # DP5 on the imaginary axis: |R(iy)| <= 1 up to the first root of |R(iy)|^2 = 1.
    y = prof.stability_limit(0.5 * math.pi)
    assert abs(abs(np.polyval(c[::-1], 1j * y)) - 1.0) < 1e-9
    assert abs(np.polyval(c[::-1], 0.9 * 1j * y)) <= 1.0 < abs(np.polyval(c[::-1], 1.1j * y))
    assert prof.stability_limit(0.4 * math.pi) == 0.0  # right half-plane


def _linear_system(omega, zeta, decay):
    """A damped oscillator x'' + 2ζωx' + ω²x = 0 (states 0, 1) and a decay y' = -decay·y."""
    a = np.zeros((3, 3))
    a[0, 1] = 1.0
    a[1, 0] = -omega ** 2
    a[1, 1] = -2.0 * zeta * omega
    a[2, 2] = -decay
    blocks = [("oscillator", np.array([0, 1])), ("decay", np.array([2]))]
    return a, blocks


@pytest.mark.parametrize("decay,bound", [(1e5, "decay"), (1e3, "oscillator")])
def test_eigen_analysis_linear_system(decay, bound):
    omega, zeta = 1e4, 0.05
    a, blocks = _linear_system(omega, zeta, decay)
    y = np.array([1e-3, 0.2, 3.0])
    jac = numerical_jacobian(lambda s: a @ s, y, perturbations(y, np.ones(3)))
    np.testing.assert_allclose(jac, a, rtol=1e-7, atol=1e-6)
    res = prof.eigen_analysis(jac, np.array([1e-4, 1.0, 1.0]), blocks)
    b = res["bounding"]
    assert b["block"] == bound and b["block_share"] == pytest.approx(1.0, abs=1e-9)
    if bound == "decay":
        assert b["kind"] == "real" and b["re_per_s"] == pytest.approx(-decay, rel=1e-6)
        assert b["h_limit_s"] == pytest.approx(3.3066 / decay, rel=1e-3)
    else:
        assert b["kind"] == "oscillatory"
        assert b["frequency_hz"] == pytest.approx(omega * math.sqrt(1 - zeta ** 2)
                                                  / (2 * math.pi), rel=1e-6)
        assert b["damping_ratio"] == pytest.approx(zeta, rel=1e-6)
        r = prof.stability_limit(math.pi - math.acos(zeta))
        assert b["h_limit_s"] == pytest.approx(r / omega, rel=1e-6)
    assert res["most_negative_real"]["re_per_s"] == pytest.approx(-decay, rel=1e-6)
    assert res["largest_oscillatory"]["block"] == "oscillator"
    assert res["unstable_max_re_per_s"] == 0.0


def test_state_blocks_cover_the_state():
    from simcore.kernels import layout as L

    blocks = prof.state_blocks(9, 2)
    idx = np.sort(np.concatenate([i for _, i in blocks]))
    np.testing.assert_array_equal(idx, np.arange(L.state_size(9, 2)))
    assert prof.block_group("ball 3 rotation") == "ball rotations"


def test_bench_profile_smoke():
    """One short case: the old keys stay, the replay reproduces the run, every timing share is
    a finite number (their values are timings, figures for the bench, not assertions: a timed
    test fails on a busy machine), and the step statistics and the eigen-analysis, which do not
    depend on timing, are consistent."""
    case = [c for c in DYNAMIC_CASES if c.name.startswith("cwru_6205_de") and not c.defect][:1]
    rows = run_dynamic_benchmark(duration_s=0.002, repeat=1, cases=case, profile=True)
    (row,) = rows
    for key in ("case", "rtf", "rtf_median", "steps", "rhs_evals", "rhs_us", "share_rhs",
                "share_traction", "share_observe", "share_integrator"):
        assert key in row
    p = row["profile"]
    assert p["replay_identical"]
    rhs = p["rhs"]
    shares = [v["share"] for v in rhs["parts"].values()] + [rhs["rest_share"]]
    assert len(shares) > 2 and all(math.isfinite(s) for s in shares)
    ps = p["per_step"]
    assert ps["steps"] == row["steps"]
    # FSAL: 6 rhs calls a step for Dormand-Prince, 3 for Bogacki-Shampine, 4 for rk3x (more
    # with rejects).
    assert ps["rhs_evals_per_step"] >= {"dopri5": 6.0, "rk23": 3.0, "rk3x": 4.0}[row["method"]]
    for key in ("share_rhs", "share_arithmetic", "share_dense_observe", "share_post_step",
                "share_unattributed"):
        assert math.isfinite(ps[key])
    assert 0.0 < ps["h_min_s"] <= ps["h_median_s"] <= ps["h_max_s"]
    assert ps["h_mean_s"] == pytest.approx(row["simulated_s"] / row["steps"], rel=1e-9)
    # The run's method's real-axis stability limit: Dormand-Prince 3.3066 (Hairer & Wanner II,
    # Fig. IV.2.1), Bogacki-Shampine (every 3-stage order-3 method) 2.5127, rk3x 4.3963 (where
    # R(-x) returns to 1 with c4 = 1/42, tests/test_rk3x.py).
    assert p["method"] == row["method"]
    limits = {"dopri5": 3.3066, "rk23": 2.5127, "rk3x": 4.3963}
    assert p["real_limit"] == pytest.approx(limits[row["method"]], abs=5e-4)
    assert len(p["eigen"]) == 3
    for eig in p["eigen"]:
        b = eig["bounding"]
        assert b["h_limit_s"] > 0.0 and b["re_per_s"] <= 0.0
        assert sum(b["group_shares"].values()) == pytest.approx(1.0, abs=1e-9)
        assert eig["largest"]["abs_per_s"] >= b["abs_per_s"]
    text = prof.format_profile(row)
    assert "bounding" in text and "accepted h" in text


def test_bench_profile_flag():
    assert build_parser().parse_args(["bench", "--profile"]).profile
    assert not build_parser().parse_args(["bench"]).profile


def test_fault_line_amplitude_reads_an_amplitude_modulated_carrier():
    """The bench's fault-line reading on x = A·(1 + m·cos 2πf_m t)·cos 2πf_c t: the squared
    envelope's line at f_m is 2·m·A² (simcore.envelope.envelope_spectrum's normalisation); a
    3 kHz carrier inside the bench's band, f_m on a bin of a 1 s record at 12 kHz. Tolerance
    2%: the band-pass's ripple and edge effects on a 1 s record."""
    import types

    from simcore.apps.bench import fault_line_amplitude

    fs, fm, fc, amp, m = 12000.0, 162.0, 3000.0, 2.0, 0.3
    t = np.arange(int(fs)) / fs
    x = amp * (1.0 + m * np.cos(2 * np.pi * fm * t)) * np.cos(2 * np.pi * fc * t)
    fake = types.SimpleNamespace(channel=lambda name: x if name == "housing_z_accel" else None)
    assert fault_line_amplitude(fake, fs, fm) == pytest.approx(2 * m * amp**2, rel=0.02)
    # The search window is ±5%: a target 3% off still finds the line; one 10% off does not.
    assert fault_line_amplitude(fake, fs, 1.03 * fm) == pytest.approx(2 * m * amp**2, rel=0.02)
    assert fault_line_amplitude(fake, fs, 1.10 * fm) < 0.05 * 2 * m * amp**2


def test_bench_refuses_too_short_records_for_the_defect_cases():
    from simcore.errors import InputError

    with pytest.raises(InputError, match="duration_s"):
        run_dynamic_benchmark(duration_s=0.005, repeat=1, cases=DYNAMIC_CASES[-1:])


def test_bench_printout_names_the_cases_it_did_not_profile(capsys):
    """``simcore bench --profile`` prints the profiled rows and names the rest (the defect
    cases have no ``profile`` entry); a row without one once raised KeyError after the table."""
    from simcore.apps.cli import _print_bench

    case = [c for c in DYNAMIC_CASES if c.name.startswith("cwru_6205_de") and not c.defect][:1]
    (row,) = run_dynamic_benchmark(duration_s=0.002, repeat=1, cases=case, profile=True)
    bare = {k: v for k, v in row.items() if k != "profile"} | {"case": "a defect case"}
    _print_bench([row, bare])
    out = capsys.readouterr().out
    assert "accepted h" in out
    assert "not profiled: a defect case" in out
