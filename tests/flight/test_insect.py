"""Insect data files: values of the tables of flight-model §7 in SI, and the error paths."""

import dataclasses
import math
import re
from pathlib import Path

import pytest

from periodic_flight.flight import InsectDataError, builtin_insects, load_insect

ROOT = Path(__file__).resolve().parents[2]
DEG = math.pi / 180

# The tables of flight-model §7, typed in the tables' own units (mg, mm, mm^2, deg).
TABLES = {
    "dronefly": dict(wing=(0.56, 11.2, 2.98, 33.34, 0.55, 5.23e-13, 1.25e-11, 1.20e-11, 8.04e-13),
                     body=(87.76, 14.11, 0.13, 52, 1.18e-9),
                     kin=(107.1, 164, 0.3, 0, 42, 782)),
    "hawkmoth": dict(wing=(46.82, 48.5, 18.37, 890.9, 0.51, 1.59e-9, 1.94e-8, 1.78e-8, 3.86e-10),
                     body=(1485, 42.49, 0.26, 82.9, 1.42e-7),
                     kin=(114.4, 26.1, 0.3, 0, 54.8, 3315)),
    "hawkmoth-beta15": dict(wing=(46.82, 48.5, 18.37, 890.9, 0.51, 1.59e-9, 1.94e-8, 1.78e-8,
                                  3.86e-10),
                            body=(1485, 42.49, 0.26, 82.9, 1.42e-7),
                            kin=(114.4, 26.1, 0.3, 15, 39.8, 3315)),
}


def test_builtins_listed():
    assert builtin_insects() == ("dronefly", "hawkmoth", "hawkmoth-beta15")


@pytest.mark.parametrize("name", sorted(TABLES))
def test_tables_in_si(name):
    ins = load_insect(name)
    w, b, k = ins.wing, ins.body, ins.kinematics
    tw, tb, tk = TABLES[name]["wing"], TABLES[name]["body"], TABLES[name]["kin"]
    got_w = (w.mass, w.length, w.mean_chord, w.area, w.r2_ratio, w.inertia_x, w.inertia_y,
             w.inertia_z, w.inertia_xz)
    want_w = (tw[0] * 1e-6, tw[1] * 1e-3, tw[2] * 1e-3, tw[3] * 1e-6) + tw[4:]
    assert got_w == pytest.approx(want_w, rel=1e-12)
    got_b = (b.mass, b.length, b.hinge_distance_ratio, b.free_body_angle, b.pitch_inertia)
    want_b = (tb[0] * 1e-6, tb[1] * 1e-3, tb[2], tb[3] * DEG, tb[4])
    assert got_b == pytest.approx(want_b, rel=1e-9)
    got_k = (k.stroke_amplitude, k.frequency, k.rotation_duration, k.stroke_plane_angle,
             k.body_angle, k.reynolds_number)
    want_k = (tk[0] * DEG, tk[1], tk[2], tk[3] * DEG, tk[4] * DEG, tk[5])
    assert got_k == pytest.approx(want_k, rel=1e-9, abs=1e-12)
    # Documented choices as named fields.
    assert w.pitch_axis == 0.25 and w.center_of_mass_span == 0.38
    assert w.center_of_mass_chord == 0.0 and b.hinge_lateral_offset == 0.0
    assert w.planform == "beta" and w.product_of_inertia == "integral"
    assert w.r2_ratio == pytest.approx(0.929 * w.r1_ratio ** 0.732, rel=1e-12)
    # Every quantity carries a source.
    assert len(ins.sources) >= 31 and all(ins.sources.values())  # 3 + 16 + 6 + 6 fields


def test_frozen():
    ins = load_insect("dronefly")
    with pytest.raises(dataclasses.FrozenInstanceError):
        ins.wing.mass = 1.0


def test_hinge_geometry_section6():
    # Hinge -> centre of mass points (chi0 + 90 - chi) below the forward horizontal: DF 100 deg,
    # 0.32 mm behind the hinge; HM 118.1 deg (printed 118), 5.2 mm.
    for name, angle, back in (("dronefly", 100.0, 0.32e-3), ("hawkmoth", 118.1, 5.2e-3)):
        ins = load_insect(name)
        x, _, z = ins.hinge_position
        assert math.degrees(math.atan2(-z, -x)) == pytest.approx(angle, abs=1e-9)
        assert x == pytest.approx(back, rel=0.01)


def test_documented_location_and_path():
    for name in builtin_insects():
        by_path = load_insect(ROOT / "data" / "insects" / f"{name}.toml")
        assert by_path.wing == load_insect(name).wing


def _text(name="dronefly"):
    return (ROOT / "src/periodic_flight/flight/data/insects" / f"{name}.toml").read_text()


def _load_text(tmp_path, text):
    path = tmp_path / "insect.toml"
    path.write_text(text)
    return load_insect(path)


def test_other_units_accepted(tmp_path):
    text = _text().replace('value = 0.56e-6, unit = "kg"', 'value = 0.56, unit = "mg"')
    text = text.replace('value = 1.8692476289, unit = "rad"', 'value = 107.1, unit = "deg"')
    ins = _load_text(tmp_path, text)
    ref = load_insect("dronefly")
    assert ins.wing.mass == pytest.approx(ref.wing.mass, rel=1e-12)
    assert ins.kinematics.stroke_amplitude == pytest.approx(ref.kinematics.stroke_amplitude)


@pytest.mark.parametrize("old, new, field", [
    ('mass = { value = 87.76e-6, unit = "kg"', 'mass = { value = -87.76e-6, unit = "kg"',
     "body.mass"),
    ('value = 0.56e-6, unit = "kg"', 'value = 0.56e-6, unit = "mm"', "wing.mass"),
    ('value = 0.56e-6, unit = "kg"', 'value = 0.56e-6', "wing.mass"),
    ('rotation_duration = { value = 0.3,', 'rotation_duration = { value = 0.5,',
     "kinematics.rotation_duration"),
    ('rotation_duration = { value = 0.3,', 'rotation_duration = { value = 0.0,',
     "kinematics.rotation_duration"),
    ('reynolds_number = { value = 782,', 'reynolds_number = { value = 800,',
     "kinematics.reynolds_number"),
    ('frequency = { value = 164,', 'frequency = { value = 180,', "kinematics.reynolds_number"),
    ('pitch_axis = { value = 0.25,', 'pitch_axis = { value = 1.25,', "wing.pitch_axis"),
    ('center_of_mass_span = { value = 0.38,', 'center_of_mass_span = { value = 0.5,',
     "wing.center_of_mass_span"),
    ('mean_chord = { value = 2.98e-3,', 'mean_chord = { value = 3.5e-3,', "wing.mean_chord"),
    ('planform = { value = "beta"', 'planform = { value = "elliptic"', "wing.planform"),
])
def test_errors_name_the_field(tmp_path, old, new, field):
    text = _text()
    assert old in text
    with pytest.raises(InsectDataError, match=re.escape(field)):
        _load_text(tmp_path, text.replace(old, new, 1))


def test_reynolds_within_two_percent_accepted(tmp_path):
    # c U / nu = 781.6: 1.5 % off passes, 2.5 % off fails.
    ok = _text().replace('reynolds_number = { value = 782,', 'reynolds_number = { value = 793,')
    assert _load_text(tmp_path, ok).kinematics.reynolds_number == 793
    bad = _text().replace('reynolds_number = { value = 782,', 'reynolds_number = { value = 802,')
    with pytest.raises(InsectDataError, match="reynolds_number"):
        _load_text(tmp_path, bad)


def test_missing_field_and_section(tmp_path):
    text = _text()
    lines = [ln for ln in text.splitlines() if not ln.startswith("inertia_xz")]
    with pytest.raises(InsectDataError, match=r"wing\.inertia_xz: missing field"):
        _load_text(tmp_path, "\n".join(lines))
    head = text.split("[kinematics]")[0]
    with pytest.raises(InsectDataError, match=r"\[kinematics\]"):
        _load_text(tmp_path, head)


def test_unknown_builtin():
    with pytest.raises(FileNotFoundError, match="dronefly"):
        load_insect("housefly")
