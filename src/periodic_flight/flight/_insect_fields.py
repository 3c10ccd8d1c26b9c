"""The fields of an insect data file: dimension, accepted units, plausible range; the checks.

One :class:`Field` per quantity of the file format (schema 1) says its dimension and the range
of values accepted (SI), and why; :func:`read_quantity` turns a file's ``{ value, unit,
source }`` table into an SI value or raises :class:`InsectDataError` naming the field, the
range in the unit the file used, and the fix. :func:`check_relations` then checks the
quantities against each other (ratios that catch a unit slip of one field). The table of
ranges, with the reasons, is in the module docstring of ``periodic_flight.flight._insect``.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from .._errors import UserInputError

__all__ = ["FIELDS", "InsectDataError", "PAPER_TRIM", "RE_TOLERANCE", "SCHEMA", "TOP_LEVEL",
           "UNITS", "check_relations", "did_you_mean", "read_quantity"]

#: The version of the file format this loader reads (the file's ``schema = ...``).
SCHEMA = 1

#: Accepted units per dimension, as factors to SI.
UNITS: Mapping[str, Mapping[str, float]] = MappingProxyType({
    "mass": {"kg": 1.0, "g": 1e-3, "mg": 1e-6},
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "area": {"m^2": 1.0, "cm^2": 1e-4, "mm^2": 1e-6},
    "inertia": {"kg m^2": 1.0, "kg*m^2": 1.0, "g cm^2": 1e-7, "g mm^2": 1e-9},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "frequency": {"Hz": 1.0, "1/s": 1.0},
    "density": {"kg/m^3": 1.0},
    "kinematic viscosity": {"m^2/s": 1.0},
    "acceleration": {"m/s^2": 1.0},
    "dimensionless": {"1": 1.0},
})

#: Reynolds-number consistency demanded between the file's Re and c U / nu.
RE_TOLERANCE = 0.02

#: Keys allowed at the top of a file, and inside a quantity's table.
TOP_LEVEL = ("schema", "name", "description", "source", "air", "wing", "body", "kinematics",
             "paper_trim")
_QUANTITY_KEYS = ("value", "unit", "source")

_DEG = math.pi / 180.0


class InsectDataError(UserInputError):
    """An insect data file is incomplete, uses a wrong unit or holds an implausible value."""


@dataclass(frozen=True)
class Field:
    """One quantity of the file format (internal).

    ``low``/``high``: plausible range in SI (``None``: unbounded); ``open_low``/``open_high``
    exclude the bound itself; ``zero`` also admits exactly 0 (a massless wing). ``choices``:
    accepted text values (``dimension`` "text", or a rule name for "dimensionless-or-rule").
    """

    dimension: str
    low: float | None = None
    high: float | None = None
    why: str = ""
    open_low: bool = False
    open_high: bool = False
    zero: bool = False
    choices: tuple = ()


_F = Field
FIELDS: Mapping[str, Mapping[str, Field]] = MappingProxyType({
    "air": {
        "density": _F("density", 0.01, 10.0, "Mars surface air (0.015) to 8 times sea level"),
        "kinematic_viscosity": _F("kinematic viscosity", 1e-6, 1e-2,
                                  "water (1e-6) to thin Mars air (about 1e-3)"),
        "gravity": _F("acceleration", 0.1, 30.0, "small moons to 3 g"),
    },
    "wing": {
        "mass": _F("mass", 1e-12, 1.0, "a 1 µg insect's wing to a large ornithopter's; 0 for "
                   "a massless wing", zero=True),
        "length": _F("length", 1e-4, 2.0, "0.1 mm (the smallest insects) to 2 m (large "
                     "ornithopters)"),
        "mean_chord": _F("length", 1e-5, 1.0, "bristled wings of 0.1 mm insects to 1 m"),
        "area": _F("area", 1e-9, 2.0, "within the ranges of length and chord"),
        "r2_ratio": _F("dimensionless", 0.3, 0.8, "insects 0.45-0.65, rectangular 0.58, "
                       "triangular 0.41-0.71"),
        "inertia_x": _F("inertia", 0.0, 10.0, "non-negative; see the ratio checks"),
        "inertia_y": _F("inertia", 0.0, 10.0, "non-negative; see the ratio checks"),
        "inertia_z": _F("inertia", 0.0, 10.0, "non-negative; see the ratio checks"),
        "inertia_xz": _F("inertia", -10.0, 10.0, "|I_xz| <= sqrt(I_x I_z), checked below"),
        "center_of_mass_span": _F("dimensionless", 0.1, 0.9, "insects 0.3-0.45 R"),
        "center_of_mass_chord": _F("dimensionless", -1.0, 1.0, "within a chord of the pitch "
                                   "axis"),
        "pitch_axis": _F("dimensionless", 0.0, 1.0, "on the chord"),
        "planform": _F("text", choices=("beta",)),
        "r1_ratio": _F("dimensionless-or-rule", 0.2, 0.8, "insects 0.4-0.55",
                       choices=("ellington-1984",)),
        "inertia_axes": _F("text", choices=("hinge-span-normal-chord",)),
        "product_of_inertia": _F("text", choices=("integral",)),
    },
    "body": {
        "mass": _F("mass", 1e-10, 2.0, "0.1 µg (below the smallest flying insects, about 1 "
                   "µg) to 2 kg (large ornithopters)"),
        "length": _F("length", 1e-4, 2.0, "0.1 mm to 2 m"),
        "hinge_distance_ratio": _F("dimensionless", 0.0, 1.0, "the hinge is on the body: at "
                                   "most one body length from its centre of mass"),
        "free_body_angle": _F("angle", -180 * _DEG, 180 * _DEG, "any direction"),
        "pitch_inertia": _F("inertia", 0.0, 10.0, "positive; see the ratio checks",
                            open_low=True),
        "hinge_lateral_offset": _F("length", 0.0, 1.0, "at most the wing length, checked "
                                   "below"),
    },
    "kinematics": {
        "stroke_amplitude": _F("angle", 10 * _DEG, 180 * _DEG, "hovering insects and robots "
                               "60-180 deg; below 10 deg is a value in rad written as deg"),
        "frequency": _F("frequency", 0.5, 2000.0, "1-2 Hz large ornithopters, 10-30 Hz "
                        "robots and hawkmoths, up to about 1000 Hz midges"),
        "rotation_duration": _F("dimensionless", 0.0, 0.5, "a fraction of the period; each "
                                "of the two rotations takes less than a half-stroke",
                                open_low=True, open_high=True),
        "stroke_plane_angle": _F("angle", -90 * _DEG, 90 * _DEG, "horizontal (0) to vertical"),
        "body_angle": _F("angle", -90 * _DEG, 180 * _DEG, "head down to tail down"),
        "reynolds_number": _F("dimensionless", 1.0, 1e6, "about 10 for the smallest insects "
                              "to 1e5 for large ornithopters"),
    },
})
PAPER_TRIM = MappingProxyType({
    key: _F("angle", -180 * _DEG, 180 * _DEG, "for comparison only")
    for key in ("alpha_d", "alpha_u", "phi_bar")})


def did_you_mean(key, allowed) -> str:
    """``"; did you mean 'x'?"`` for the closest allowed key, or ``""``."""
    close = difflib.get_close_matches(str(key), [str(a) for a in allowed], n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def check_keys(where: str, table: Mapping, allowed, what: str) -> None:
    """Refuse keys of ``table`` not in ``allowed``, with the closest allowed one."""
    for key in table:
        if key not in allowed:
            raise InsectDataError(f"{where}{key}: unknown {what}{did_you_mean(key, allowed)} "
                                  f"(allowed: {sorted(allowed)})")


def _range_text(spec: Field, factor: float, unit: str) -> str:
    lo = "-inf" if spec.low is None else f"{spec.low / factor:.4g}"
    hi = "inf" if spec.high is None else f"{spec.high / factor:.4g}"
    left = "(" if spec.open_low else "["
    right = ")" if spec.open_high else "]"
    shown = "" if unit == "1" else f" {unit}"
    zero = "0 or " if spec.zero else ""
    return f"{zero}{left}{lo}, {hi}{right}{shown}"


def read_quantity(where: str, entry, spec: Field, sources: dict, given: dict):
    """SI value (or text) of one ``{ value, unit, source }`` table, checked against ``spec``.

    ``given[where]`` receives ``(value as written, unit)`` for later messages.
    """
    if not isinstance(entry, Mapping) or "value" not in entry:
        raise InsectDataError(f"{where}: give a table {{ value = ..., unit = \"...\", source = "
                              f"\"...\" }}, got {entry!r}")
    check_keys(f"{where}.", entry, _QUANTITY_KEYS, "key of a quantity")
    value, unit, source = entry["value"], entry.get("unit"), entry.get("source", "")
    if not isinstance(source, str):
        raise InsectDataError(f"{where}.source: expected a text, got {source!r}")
    sources[where] = source
    text_ok = spec.dimension in ("text", "dimensionless-or-rule")
    if isinstance(value, str) and text_ok:
        if value not in spec.choices:
            raise InsectDataError(f"{where}: unknown value {value!r}; use one of "
                                  f"{list(spec.choices)}")
        if unit is not None and spec.dimension == "text":
            raise InsectDataError(f"{where}.unit: a text value takes no unit; remove it")
        return value
    if spec.dimension == "text":
        raise InsectDataError(f"{where}: expected a text value (one of {list(spec.choices)}), "
                              f"got {value!r}")
    dimension = "dimensionless" if spec.dimension == "dimensionless-or-rule" else spec.dimension
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InsectDataError(f"{where}: value must be a number, got {value!r}")
    accepted = UNITS[dimension]
    if unit is None:
        raise InsectDataError(f"{where}: missing unit; add unit = one of {sorted(accepted)}")
    if not isinstance(unit, str) or unit not in accepted:
        raise InsectDataError(f"{where}: unit {unit!r} is not a {dimension} unit; use one of "
                              f"{sorted(accepted)}")
    factor = accepted[unit]
    try:
        si = float(value) * factor
    except OverflowError:
        si = math.inf
    if not math.isfinite(si):
        raise InsectDataError(f"{where}: value must be a finite number, got "
                              f"{_short(value)} {unit}")
    given[where] = (value, unit)
    if not (spec.zero and si == 0.0) and not _inside(si, spec):
        shown = "" if unit == "1" else f" {unit}"
        raise InsectDataError(
            f"{where} = {_short(value)}{shown} is outside the plausible range "
            f"{_range_text(spec, factor, unit)} ({spec.why}); check the value and its unit")
    return si


def _short(value) -> str:
    text = f"{value:g}" if isinstance(value, float) else str(value)
    return text if len(text) <= 24 else f"{text[:10]}...({len(text)} digits)"


def _inside(x: float, spec: Field) -> bool:
    if spec.low is not None and (x < spec.low or (spec.open_low and x == spec.low)):
        return False
    return not (spec.high is not None and (x > spec.high or (spec.open_high and x == spec.high)))


def _as_given(given: dict, where: str, si: float) -> str:
    """``si`` in the unit the file used for ``where`` (text for a message)."""
    value, unit = given.get(where, (si, ""))
    factor = next((f for units in UNITS.values() for u, f in units.items() if u == unit), 1.0)
    shown = "" if unit in ("", "1") else f" {unit}"
    return f"{si / factor:.4g}{shown}"


# ---- relations between the fields --------------------------------------------------------------
def _ratio(name: str, value: float, low: float, high: float, fields, given, values,
           why: str) -> None:
    if low <= value <= high:
        return
    shown = ", ".join(f"{w} = {_as_given(given, w, values[w])}" for w in fields)
    raise InsectDataError(
        f"{fields[0]}: {name} = {value:.4g} is outside the plausible range [{low:g}, {high:g}] "
        f"({why}; from {shown}); check these values and their units")


def check_relations(air: dict, wing: dict, body: dict, kin: dict, given: dict) -> None:
    """Check the quantities against each other; InsectDataError naming the fields."""
    v = {f"air.{k}": x for k, x in air.items()}
    v.update({f"wing.{k}": x for k, x in wing.items()})
    v.update({f"body.{k}": x for k, x in body.items()})
    v.update({f"kinematics.{k}": x for k, x in kin.items()})
    m_w, m_b, R, c = wing["mass"], body["mass"], wing["length"], wing["mean_chord"]
    r1, r2 = wing["r1_ratio"], wing["r2_ratio"]
    if not r1 < r2 < math.sqrt(r1):
        raise InsectDataError(f"wing.r1_ratio: r1/R = {r1:.4g} must satisfy r1 < r2 < sqrt(r1) "
                              f"for a beta planform (r2/R = {r2:.4g}); check wing.r2_ratio or "
                              f"give r1_ratio")
    if abs(wing["area"] - R * c) > 0.02 * wing["area"]:
        raise InsectDataError(f"wing.mean_chord: S / R = {wing['area'] / R:.5g} m differs from "
                              f"mean_chord = {c:.5g} m by more than 2 %; the mean chord is "
                              f"area / length")
    _ratio("the aspect ratio R / c", R / c, 1.0, 20.0, ("wing.length", "wing.mean_chord"),
           given, v, "insect wings 2-6, long robot and bird wings up to about 10")
    U = 2.0 * kin["stroke_amplitude"] * kin["frequency"] * wing["r2_ratio"] * R
    weight = (m_b + 2.0 * m_w) * air["gravity"] / (air["density"] * U * U * wing["area"])
    _ratio("the weight coefficient m g / (½ ρ U² 2S)", weight, 0.05, 20.0,
           ("body.mass", "wing.mass", "wing.area", "kinematics.frequency",
            "kinematics.stroke_amplitude", "air.density"), given, v,
           "the cycle-mean vertical force coefficient hover needs: 1.47 dronefly, 2.09 "
           "hawkmoth, 0.5-3 for insects and robots")
    if m_w > 0:
        _ratio("the mass of one wing / the body's", m_w / m_b, 1e-4, 0.5,
               ("wing.mass", "body.mass"), given, v, "insects 0.1-10 %, robots and birds up "
               "to about 20 %")
    ix, iy, iz, ixz = (wing[k] for k in ("inertia_x", "inertia_y", "inertia_z", "inertia_xz"))
    if m_w == 0 and max(ix, iy, iz, abs(ixz)) > 0:
        raise InsectDataError("wing.inertia_y: a massless wing (wing.mass = 0) has no inertia; "
                              "give the wing's mass or zero inertias")
    if m_w > 0:
        # I_z = ∫(x² + y²) dm about the hinge ≤ m R² (all the mass at the tip); I_x = ∫ z² dm
        # (chordwise arm from the pitch axis) well below m (2c)².
        _ratio("I_z / (m R^2)", iz / (m_w * R * R), 0.0, 1.05, ("wing.inertia_z", "wing.mass",
               "wing.length"), given, v, "at most 1, all the mass at the tip; insects 0.15-0.2")
        _ratio("I_x / (m c^2)", ix / (m_w * c * c), 0.0, 4.0, ("wing.inertia_x", "wing.mass",
               "wing.mean_chord"), given, v, "insects about 0.1")
    if ixz * ixz > ix * iz * (1.0 + 1e-9):  # Cauchy-Schwarz: (∫xz dm)² ≤ ∫x² dm ∫z² dm
        raise InsectDataError(
            f"wing.inertia_xz: |I_xz| = {abs(ixz):.3g} kg m^2 exceeds sqrt(I_x I_z) = "
            f"{math.sqrt(ix * iz):.3g} kg m^2, impossible for any mass distribution; check "
            f"inertia_xz, inertia_x, inertia_z and their units")
    # Thin plate: the inertia about the wing normal is the sum of the in-plane ones.
    if abs(iy - (ix + iz)) > 0.05 * max(iy, 1e-300):
        raise InsectDataError(
            f"wing.inertia_y: {iy:.3g} kg m^2 differs from inertia_x + inertia_z = "
            f"{ix + iz:.3g} by more than 5 %; y_w must be the wing normal "
            f"(inertia_axes = 'hinge-span-normal-chord')")
    _check_centre_of_mass(wing)
    l_b = body["length"]
    _ratio("I_y,b / (m_b l_b^2)", body["pitch_inertia"] / (m_b * l_b * l_b), 0.003, 0.5,
           ("body.pitch_inertia", "body.mass", "body.length"), given, v,
           "a slender rod 0.083, insects 0.05-0.07, at most 0.25 with the mass within l_b")
    _ratio("hinge_lateral_offset / wing length", body["hinge_lateral_offset"] / R, 0.0, 1.0,
           ("body.hinge_lateral_offset", "wing.length"), given, v, "zero unless given")
    re = c * U / air["kinematic_viscosity"]
    re_file = kin["reynolds_number"]
    if abs(re - re_file) > RE_TOLERANCE * re_file:
        raise InsectDataError(
            f"kinematics.reynolds_number: Re = {re_file:g} but c U / nu = {re:.1f} "
            f"from the other data (differs by more than {100 * RE_TOLERANCE:g} %); correct Re "
            f"or air.kinematic_viscosity, wing.mean_chord, kinematics.stroke_amplitude, "
            f"kinematics.frequency, wing.length, wing.r2_ratio")


def _check_centre_of_mass(w: dict) -> None:
    """The inertia about the wing's own centre of mass must be positive semi-definite."""
    xc = w["center_of_mass_span"] * w["length"]
    zc = w["center_of_mass_chord"] * w["mean_chord"]
    m = w["mass"]
    jxx = w["inertia_x"] - m * zc ** 2
    jzz = w["inertia_z"] - m * xc ** 2
    jxz = -w["inertia_xz"] + m * xc * zc
    tol = 1e-12 * max(w["inertia_y"], 1e-300)
    if jxx < -tol or jzz < -tol or jxx * jzz - jxz ** 2 < -tol * max(w["inertia_y"], 1e-300):
        raise InsectDataError(
            f"wing.center_of_mass_span: with the centre of mass at ({xc:.4g}, {zc:.4g}) m the "
            f"inertia about the wing's centre of mass is not positive (Jxx={jxx:.3g}, "
            f"Jzz={jzz:.3g}, Jxz={jxz:.3g}); move the centre of mass or check the inertias")
