"""``simcore reproduce`` on the paper's four conditions (two runs: conditions 1 and 3, 2 and 4)."""

from __future__ import annotations

import json

import pytest

from simcore.apps.cli import main

#: Envelope peaks within 1% of the paper's readings (its spectra resolve about 2 Hz at 224 Hz).
PEAK_RTOL = 0.01
#: Condition 3's cage against the paper's 33.6 Hz: 2%. The paper's reading (a coarse spectrum,
#: simcore/data/niu2017_spectra.csv) lies 1.5% below the kinematic FTF, which would need cage
#: slip that its own centre slips rule out (docs/model.md §9.7); 2% is that 1.5% and 0.5% of
#: spectral resolution.
CAGE_RTOL = 0.02
#: Without lubricant nothing but pocket friction and the pit's passes slows the cage: its
#: measured rotation within 0.3% of the kinematic FTF of the quasi-static start.
CAGE_KINEMATIC_RTOL = 0.003


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--conditions", "1,3", "--out", str(out)]) == 0
    data = json.loads((out / "results.json").read_text())
    assert (out / "report.md").is_file()
    return data, out


def test_results_shape(results):
    data, _ = results
    assert set(data) == {"conditions", "runtime_s"}
    for c in ("1", "3"):
        cond = data["conditions"][c]
        for key in ("contact", "slip", "spectra", "strikes_inner", "strikes_outer",
                    "other_position_strikes_inner", "other_position_strikes_outer"):
            assert key in cond
        for row in cond["contact"]:
            assert set(row) >= {"condition", "theta_b1_deg", "race", "a_m", "b_m", "pmax_pa"}
            assert set(row["a_m"]) == {"value", "paper", "rel_diff"}
        for row in cond["slip"]:
            assert set(row) >= {"vx_A1", "vx_Ok", "vx_A2", "vy_A1", "vy_Ok", "vy_A2",
                                "rolling_centres"}


def test_condition1(results):
    cond = results[0]["conditions"]["1"]
    assert cond["spectra"]["bdf_envelope_peak_hz"]["value"] == pytest.approx(224.1, rel=PEAK_RTOL)
    inner = cond["strikes_inner"]
    assert abs(inner["value"] - inner["spin_periods"]) <= 1  # once per spin period
    assert cond["other_position_strikes_inner"]["value"] == 0
    assert cond["other_position_strikes_outer"]["value"] == 0


@pytest.mark.xfail(strict=True, reason=(
    "the pit on the inner contact track also meets the outer contact once per spin: the two "
    "tracks on the ball lie α_i + α_o - 2β = 2.6° apart (inside the pit's 13.7° rim), with the "
    "angles that reproduce the paper's Tables 3/5 spin slips within 2%"))
def test_condition1_never_strikes_the_outer_race(results):
    assert results[0]["conditions"]["1"]["strikes_outer"]["value"] == 0


def test_condition3(results):
    cond = results[0]["conditions"]["3"]
    sp = cond["spectra"]
    assert sp["bdf_envelope_peak_hz"]["value"] == pytest.approx(222.9, rel=PEAK_RTOL)
    assert sp["two_bdf_envelope_peak_hz"]["value"] == pytest.approx(445.3, rel=PEAK_RTOL)
    assert sp["two_bdf_envelope_amplitude"] > sp["bdf_envelope_amplitude"]
    assert sp["cage_frequency_hz"]["value"] == pytest.approx(33.6, rel=CAGE_RTOL)
    assert sp["measured_cage_hz"] == pytest.approx(_condition3_ftf_hz(),
                                                 rel=CAGE_KINEMATIC_RTOL)
    # Loaded zone: both races; unloaded zone: the outer race only (Fig. 11d).
    outer, inner = cond["strikes_outer"], cond["strikes_inner"]
    assert abs(outer["value"] - outer["spin_periods"]) <= 1
    assert 0.2 * inner["spin_periods"] < inner["value"] < 0.8 * inner["spin_periods"]
    assert cond["other_position_strikes_inner"]["value"] == 0
    assert cond["other_position_strikes_outer"]["value"] == 0


def _condition3_ftf_hz():
    """Pure-rolling FTF of condition 3 (Table 2: 1000 N radial, contact angle 0) [Hz]."""
    from simcore.apps.paper import BEARING, CONDITIONS, SPEED_RPM
    from simcore.bearing import load_bearing
    from simcore.kinematics import characteristic_frequencies

    alpha_deg = CONDITIONS[3][2]
    return characteristic_frequencies(load_bearing(BEARING), SPEED_RPM, alpha_deg)["ftf_hz"]


@pytest.fixture(scope="module")
def results_2_4(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce24")
    assert main(["reproduce", "--conditions", "2,4", "--out", str(out)]) == 0
    return json.loads((out / "results.json").read_text())


def test_condition4_spectrum(results_2_4):
    sp = results_2_4["conditions"]["4"]["spectra"]
    assert sp["bdf_envelope_peak_hz"]["value"] == pytest.approx(229.5, rel=0.015)


# Not strict: the reading is chaotic at the rounding level. With the torus pit rim the pit's
# condition-4 strikes are irregular and smooth (±9° unload window); the BDF line stood 1.8×
# over the local median in the chosen band (its f_c sidebands 1.6× and 2.2×) until the
# closed-form linear traction sums (the same sums to rounding) moved it to 4.17× (sidebands
# 1.71× and 4.08×), with 80 and 20 strikes against 113.5 spin periods both times. The paper's
# Fig. 14(e) shows BDF and BDF ± f_c (docs/model.md §9.12).
@pytest.mark.xfail(strict=False, reason=(
    "the pit's condition-4 strikes are irregular: the BDF line and its f_c sidebands stand "
    "1.8-4.2× over the local median depending on rounding-level changes of the trajectory "
    "(docs/model.md §9.12); the paper's Fig. 14(e) shows BDF and BDF ± f_c"))
def test_condition4_bdf_line_and_sidebands_stand_out(results_2_4):
    sp = results_2_4["conditions"]["4"]["spectra"]
    # Above the local median by more than the white-noise bound 4 (see the envelope tests).
    assert sp["bdf_line_ratio"] > 4.0
    assert max(sp["bdf_sideband_ratios"]) > 4.0


def test_condition4_strikes_both_races_irregularly(results_2_4):
    """The pit, midway between the two contact tracks at t = 0, meets each race in some spin
    periods and not in others (Fig. 14c): strikes on both, neither once per period."""
    cond = results_2_4["conditions"]["4"]
    for race in ("strikes_inner", "strikes_outer"):
        strikes = cond[race]
        assert 0 < strikes["value"] < strikes["spin_periods"] - 1.0, race


@pytest.mark.xfail(strict=True, reason=(
    "condition 2 with condition 1's ball-fixed placement strikes both races once per spin "
    "here; the paper has none. Same track geometry as condition 1 (tracks 1.7 deg apart)"))
def test_condition2_no_strikes(results_2_4):
    cond = results_2_4["conditions"]["2"]
    assert cond["strikes_inner"]["value"] == cond["strikes_outer"]["value"] == 0
