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


# ---- issue #15: plausibility ranges, unknown keys, schema, malformed values -----------------
def _set(text, section, key, value, unit=None):
    """The file with ``[section] key``'s value (and unit) replaced; the source is kept."""
    head, sep, rest = text.partition(f"[{section}]\n")
    assert sep, section
    body, nxt, tail = rest.partition("\n[")
    pattern = rf"^{key} = \{{ value = [^,]+(, unit = \"[^\"]*\")?"
    new = f"{key} = {{ value = {value}" + (f', unit = "{unit}"' if unit else r"\1")
    body, count = re.subn(pattern, lambda m: new.replace(r"\1", m.group(1) or ""), body,
                          count=1, flags=re.M)
    assert count == 1, (section, key)
    return head + sep + body + nxt + tail


@pytest.mark.parametrize("section, key, value, unit, match", [
    # a value in kg labelled mg: 10^6 off, the range given in the file's unit
    ("body", "mass", "87.76e-6", "mg", r"body\.mass = 8\.776e-05 mg is outside the plausible "
     r"range \[0\.0001, 2e\+06\] mg"),
    ("wing", "mass", "0.56e-6", "mg", r"wing\.mass = 5\.6e-07 mg is outside .* 0 or \[1e-06, "
     r"1e\+06\] mg"),
    ("body", "hinge_distance_ratio", "50", None, r"body\.hinge_distance_ratio = 50 is outside "
     r"the plausible range \[0, 1\]"),
    ("kinematics", "frequency", "0.006098", None, r"kinematics\.frequency = 0\.006098 Hz .*"
     r"\[0\.5, 2000\] Hz"),                              # the period written as a frequency
    ("kinematics", "stroke_amplitude", "1.8692476289", "deg", r"stroke_amplitude = 1\.86925 "
     r"deg .*\[10, 180\] deg"),                           # rad labelled deg
    ("air", "density", "0.00125", None, r"air\.density = 0\.00125 kg/m\^3"),  # g/cm^3
    ("kinematics", "reynolds_number", "0.5", None, r"reynolds_number = 0\.5 is outside"),
])
def test_implausible_value_named_with_its_range(tmp_path, section, key, value, unit, match):
    with pytest.raises(InsectDataError, match=match):
        _load_text(tmp_path, _set(_text(), section, key, value, unit))


@pytest.mark.parametrize("edits, match", [
    # every mass in kg labelled mg: each field in range, their ratio to the geometry not
    ([("body", "mass", "87.76", "g"), ("wing", "mass", "0.56", "g")],
     r"body\.mass: the weight coefficient .* = 1467 is outside the plausible range \[0\.05, "
     r"20\] .*body\.mass = 87\.76 g, wing\.mass = 0\.56 g"),
    ([("wing", "mass", "0.56", "g")], r"wing\.mass: the mass of one wing / the body's = 6\.381 "
     r".*wing\.mass = 0\.56 g, body\.mass = 8\.776e-05 kg"),
    ([("body", "pitch_inertia", "1.18e-9", "g cm^2")], r"body\.pitch_inertia: I_y,b / "
     r"\(m_b l_b\^2\) = 6\.754e-09 is outside the plausible range \[0\.003, 0\.5\]"),
    ([("wing", "inertia_xz", "8.04e-12", None)], r"wing\.inertia_xz: \|I_xz\| = 8\.04e-12 "
     r"kg m\^2 exceeds sqrt\(I_x I_z\)"),
    ([("wing", "mean_chord", "0.5", "mm"), ("wing", "area", "5.6", "mm^2")],
     r"wing\.length: the aspect ratio R / c = 22\.4 is outside the plausible range \[1, 20\]"),
    ([("wing", "mass", "0", None)], r"wing\.inertia_y: a massless wing"),
])
def test_implausible_relation_named(tmp_path, edits, match):
    text = _text()
    for edit in edits:
        text = _set(text, *edit)
    with pytest.raises(InsectDataError, match=match):
        _load_text(tmp_path, text)


@pytest.mark.parametrize("old, new, match", [
    ("schema = 1\n", "schema = 1\nshcema = 1\n", r"shcema: unknown top-level key; did you mean "
     r"'schema'\?"),
    ('unit = "kg", source = "table 1, DF: m_wg', 'units = "kg", unit = "kg", source = "table 1, '
     'DF: m_wg', r"wing\.mass\.units: unknown key of a quantity; did you mean 'unit'\?"),
    ("[body]\nmass =", "[body]\nmas = { value = 1, unit = \"kg\" }\nmass =",
     r"body\.mas: unknown field of \[body\]; did you mean 'mass'\?"),
    ("[paper_trim]\n", "[paper_trim]\nphi = { value = 0.1, unit = \"rad\" }\n",
     r"paper_trim\.phi: unknown field of \[paper_trim\]; did you mean 'phi_bar'\?"),
    ("schema = 1\n", "schema = 2\n", r"schema: the file is written in format version 2, this "
     r"periodic_flight reads version 1; update periodic_flight"),
    ("schema = 1\n", "", r"schema: missing; add 'schema = 1'"),
    ("schema = 1\n", 'schema = "1"\n', r"schema: expected the integer 1"),
    ("schema = 1\n", "schema = 0\n", r"schema: unknown format version 0"),
    ('unit = "kg", source = "table 1, DF: m_wg', 'unit = ["kg"], source = "table 1, DF: m_wg',
     r"wing\.mass: unit \['kg'\] is not a mass unit"),
    ("value = 87.76e-6, unit", "value = " + "9" * 400 + ", unit",
     r"body\.mass: value must be a finite number, got 9999999999\.\.\.\(400 digits\) kg"),
    ("value = 87.76e-6, unit", "value = inf, unit", r"body\.mass: value must be a finite"),
    ("schema = 1\n", "schema = 1\npaper_trim = 5\n", r"paper_trim: expected a section "
     r"\[paper_trim\] of quantities, got 5"),
    ('name = "dronefly"', "name = 5", r"name: expected a text"),
    ("[air]\n", "air = 3\n[air_]\n", r"air_: unknown top-level key"),
    ('planform = { value = "beta"', 'planform = { unit = "1", value = "beta"',
     r"wing\.planform\.unit: a text value takes no unit"),
    ('source = "table 2, DF: m_bd', 'source = 5, note = "table 2, DF: m_bd',
     r"body\.mass\.note: unknown key"),
])
def test_malformed_file_named(tmp_path, old, new, match):
    text = _text()
    assert old in text
    text = text.replace(old, new, 1)
    if new.startswith("schema = 1\npaper_trim"):
        text = text.split("[paper_trim]")[0]
    with pytest.raises(InsectDataError, match=match):
        _load_text(tmp_path, text)


def test_non_utf8_file_named(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(_text().replace("Eristalis", "Eristalis \xe9").encode("latin-1"))
    with pytest.raises(InsectDataError, match=r"latin1\.toml: not UTF-8 text \(byte 0xe9 on "
                       r"line 1\)"):
        load_insect(path)
    path.write_text("schema = 1\n[air\n")
    with pytest.raises(InsectDataError, match=r"latin1\.toml: not valid TOML"):
        load_insect(path)


def _plate(*, name, body_mass, body_length, wing_mass, R, c, n, amplitude_deg, nu=1.5e-5,
           rho=1.25):
    """A consistent file of a flat rectangular wing (hinge at the root, pitch axis at c/4)."""
    text = _text()
    r2 = 1 / math.sqrt(3)
    ix = wing_mass * c * c * (0.75 ** 3 + 0.25 ** 3) / 3  # ∫z² dm from the pitch axis
    iz = wing_mass * R * R / 3
    ixz = wing_mass * (R / 2) * (0.25 * c)
    U = 2 * math.radians(amplitude_deg) * n * r2 * R
    for section, key, value, unit in [
            ("air", "density", rho, None), ("air", "kinematic_viscosity", nu, None),
            ("wing", "mass", wing_mass, "kg"), ("wing", "length", R, "m"),
            ("wing", "mean_chord", c, "m"), ("wing", "area", R * c, "m^2"),
            ("wing", "r2_ratio", r2, None), ("wing", "inertia_x", ix, None),
            ("wing", "inertia_y", ix + iz, None), ("wing", "inertia_z", iz, None),
            ("wing", "inertia_xz", ixz, None), ("wing", "center_of_mass_span", 0.5, None),
            ("wing", "center_of_mass_chord", 0.25, None),
            ("body", "mass", body_mass, "kg"), ("body", "length", body_length, "m"),
            ("body", "pitch_inertia", body_mass * body_length ** 2 / 12, None),
            ("kinematics", "frequency", n, None),
            ("kinematics", "stroke_amplitude", amplitude_deg, "deg"),
            ("kinematics", "reynolds_number", c * U / nu, None)]:
        text = _set(text, section, key, repr(float(value)), unit)
    return text.replace('name = "dronefly"', f'name = "{name}"')


#: Beyond the built-ins: the smallest flying insects, a flapping microrobot, a large
#: ornithopter with a 1 Hz wingbeat (values rounded from published descriptions).
PLAUSIBLE = [
    dict(name="featherwing-beetle", body_mass=2.4e-9, body_length=4e-4, wing_mass=1e-11,
         R=5e-4, c=1.2e-4, n=300.0, amplitude_deg=170.0),
    dict(name="microrobot", body_mass=80e-6, body_length=15e-3, wing_mass=0.5e-6, R=15e-3,
         c=4e-3, n=120.0, amplitude_deg=110.0),
    dict(name="ornithopter", body_mass=0.45, body_length=1.07, wing_mass=0.05, R=1.0, c=0.25,
         n=1.0, amplitude_deg=90.0),
]


@pytest.mark.parametrize("values", PLAUSIBLE, ids=[v["name"] for v in PLAUSIBLE])
def test_small_insects_and_robots_load(tmp_path, values):
    ins = _load_text(tmp_path, _plate(**values))
    assert ins.name == values["name"]
    assert ins.body.mass == values["body_mass"] and ins.wing.length == values["R"]
    assert ins.kinematics.frequency == values["n"]
