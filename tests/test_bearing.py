"""Bearing definitions: presets load, and every kind of bad file is rejected naming the key."""

from __future__ import annotations

import math
import tomllib

import pytest

from simcore.bearing import PRESET_DIR, load_bearing, preset_names
from simcore.errors import InputError


def test_presets_exist_and_load():
    assert {"niu2017", "cwru_6205_de", "cwru_6203_fe"} <= set(preset_names())
    b = load_bearing("niu2017")
    g = b.geometry
    assert (g.balls, g.ball_diameter_m, g.pitch_diameter_m) == (14, 0.0127, 0.070)
    assert (g.inner_groove_factor, g.outer_groove_factor, g.contact_angle_deg) == (0.515, 0.52, 20)
    assert b.materials.cage.elastic_modulus_pa == 1.1e10
    assert b.cage.guided_on == "outer" and b.cage.pocket_clearance_m == 1.0e-4
    h = b.housing
    assert (h.mass_kg, h.stiffness_n_m, h.damping_n_s_m) == (5, 1.5e7, 1.8e3)


@pytest.mark.parametrize("name,balls,d_in,dm_in", [("cwru_6205_de", 9, 0.3126, 1.537),
                                                   ("cwru_6203_fe", 8, 0.2656, 1.122)])
def test_cwru_presets_match_published_geometry(name, balls, d_in, dm_in):
    g = load_bearing(name).geometry
    assert g.balls == balls
    assert g.ball_diameter_m == pytest.approx(d_in * 0.0254, rel=1e-5)
    assert g.pitch_diameter_m == pytest.approx(dm_in * 0.0254, rel=1e-5)
    assert g.contact_angle_deg == 0.0


def test_load_by_path_and_contact_angle_override(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_bytes((PRESET_DIR / "niu2017.toml").read_bytes())
    b = load_bearing(str(path), contact_angle_deg=0.0)
    assert b.geometry.contact_angle_deg == 0.0
    assert b.geometry.contact_angle_rad == 0.0
    assert load_bearing(path).geometry.contact_angle_deg == 20.0


def test_ball_mass_and_inertia():
    b = load_bearing("niu2017")
    m = 7750.0 * math.pi * 0.0127**3 / 6
    assert b.ball_mass_kg == pytest.approx(m, rel=1e-14)
    assert b.ball_inertia_kg_m2 == pytest.approx(0.4 * m * 0.00635**2, rel=1e-14)


def _write(tmp_path, edit) -> str:
    """Write the niu2017 preset with one edit applied to its TOML text."""
    text = (PRESET_DIR / "niu2017.toml").read_text()
    text = edit(text)
    tomllib.loads(text)  # the edit must stay valid TOML unless the test says otherwise
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return str(path)


BAD_EDITS = [
    ("unknown key", lambda t: t.replace("balls = 14", "balls = 14\nrollers = 3"),
     "geometry.rollers"),
    ("unknown table", lambda t: t + "\n[lubricant]\nviscosity = 1.0\n", "lubricant"),
    ("wrong type", lambda t: t.replace("balls = 14", 'balls = "fourteen"'), "geometry.balls"),
    ("float ball count", lambda t: t.replace("balls = 14", "balls = 14.5"), "geometry.balls"),
    ("zero balls", lambda t: t.replace("balls = 14", "balls = 0"), "geometry.balls"),
    ("ball >= pitch", lambda t: t.replace("ball_diameter_m = 0.0127", "ball_diameter_m = 0.08"),
     "geometry.ball_diameter_m"),
    ("balls overlap", lambda t: t.replace("balls = 14", "balls = 40"), "geometry.balls"),
    ("groove factor <= 0.5", lambda t: t.replace("inner_groove_factor = 0.515",
                                                 "inner_groove_factor = 0.5"),
     "geometry.inner_groove_factor"),
    ("negative size", lambda t: t.replace("pitch_diameter_m = 0.070", "pitch_diameter_m = -0.07"),
     "geometry.pitch_diameter_m"),
    ("negative clearance", lambda t: t.replace("radial_clearance_m = 0.0",
                                               "radial_clearance_m = -1e-6"),
     "geometry.radial_clearance_m"),
    ("poisson out of range", lambda t: t.replace("poisson_ratio = 0.45", "poisson_ratio = 0.7"),
     "material.cage.poisson_ratio"),
    ("missing material", lambda t: t.replace("[material.inner_ring]", "[material.spacer]"),
     "material.spacer"),
    ("bad guide", lambda t: t.replace('guided_on = "outer"', 'guided_on = "shaft"'),
     "cage.guided_on"),
    ("missing key", lambda t: t.replace("mass_kg = 5.0\n", ""), "housing.mass_kg"),
    ("boolean number", lambda t: t.replace("mass_kg = 5.0", "mass_kg = true"), "housing.mass_kg"),
]


@pytest.mark.parametrize("label,edit,key", BAD_EDITS, ids=[e[0] for e in BAD_EDITS])
def test_bad_files_name_the_key(tmp_path, label, edit, key):
    path = _write(tmp_path, edit)
    with pytest.raises(InputError) as info:
        load_bearing(path)
    assert key in str(info.value)
    assert "\n" not in str(info.value)


def test_unknown_preset_and_bad_toml(tmp_path):
    with pytest.raises(InputError, match="unknown preset 'nope'.*niu2017"):
        load_bearing("nope")
    bad = tmp_path / "broken.toml"
    bad.write_text("name = 'x'\n[geometry\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_bearing(str(bad))
    with pytest.raises(InputError, match="contact-angle-deg"):
        load_bearing("niu2017", contact_angle_deg=75.0)
