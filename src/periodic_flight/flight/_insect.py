"""Insects as data: the TOML files of the tables of flight-model §7, validated.

Every quantity in a file is a table ``{ value, unit, source }``. Values are converted to SI on
loading; the documented **[choice]** entries of flight-model §7 (wing centre of mass,
pitch-axis position, planform, inertia axes and sign convention, hinge lateral offset) are named
fields like the measured data, never constants in code.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

__all__ = ["Air", "Body", "Insect", "InsectDataError", "Kinematics", "Wing", "builtin_insects",
           "load_insect"]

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


class InsectDataError(ValueError):
    """An insect data file is incomplete, uses a wrong unit or holds a non-physical value."""


@dataclass(frozen=True)
class Air:
    """Air and gravity (SI)."""

    density: float
    kinematic_viscosity: float
    gravity: float


@dataclass(frozen=True)
class Wing:
    """One wing (SI); the other is its mirror image in the body's plane of symmetry.

    Inertia about wing axes with origin at the hinge on the pitch axis: ``x_w`` spanwise outwards,
    ``y_w`` normal to the wing, ``z_w`` chordwise towards the trailing edge; ``inertia_xz`` is
    ``+∫ x_w z_w dm`` (the tensor entry is ``-inertia_xz``).
    """

    mass: float
    length: float
    mean_chord: float
    area: float
    r2_ratio: float
    inertia_x: float
    inertia_y: float
    inertia_z: float
    inertia_xz: float
    center_of_mass_span: float
    center_of_mass_chord: float
    pitch_axis: float
    planform: str
    r1_ratio: float
    inertia_axes: str = "hinge-span-normal-chord"
    product_of_inertia: str = "integral"


@dataclass(frozen=True)
class Body:
    """Wingless body and hinge geometry (SI, angles in rad)."""

    mass: float
    length: float
    hinge_distance_ratio: float
    free_body_angle: float
    pitch_inertia: float
    hinge_lateral_offset: float


@dataclass(frozen=True)
class Kinematics:
    """Wing-kinematic data (angles in rad); alpha_d, alpha_u, phi_bar are trim unknowns."""

    stroke_amplitude: float
    frequency: float
    rotation_duration: float
    stroke_plane_angle: float
    body_angle: float
    reynolds_number: float


@dataclass(frozen=True)
class Insect:
    """A validated insect: air, one wing, body, kinematics, all SI (angles in rad).

    Attributes
    ----------
    name, description : str
    air, wing, body, kinematics : Air, Wing, Body, Kinematics
    sources : Mapping[str, str]
        ``"section.field" -> source`` for every quantity of the file (read-only).
    paper_trim : Mapping[str, float]
        The paper's hover solution (rad), for comparison only; empty if the file has none.
    path : str
        File the data came from.
    """

    name: str
    description: str
    air: Air
    wing: Wing
    body: Body
    kinematics: Kinematics
    sources: Mapping[str, str] = field(repr=False, default_factory=lambda: MappingProxyType({}))
    paper_trim: Mapping[str, float] = field(repr=False,
                                            default_factory=lambda: MappingProxyType({}))
    path: str = ""

    @property
    def total_mass(self) -> float:
        """Body plus two wings (kg)."""
        return self.body.mass + 2.0 * self.wing.mass

    @property
    def hinge_position(self) -> tuple[float, float, float]:
        """Right-wing hinge in body axes from the wingless-body centre of mass (m).

        The hinge→centre-of-mass vector points ``delta = chi_0 + 90° - chi`` below the forward
        horizontal in hover (flight-model §6); the body axes have x forward, z down.
        """
        b, k = self.body, self.kinematics
        delta = b.free_body_angle + 0.5 * math.pi - k.body_angle
        l1 = b.hinge_distance_ratio * b.length
        return (-l1 * math.cos(delta), b.hinge_lateral_offset, -l1 * math.sin(delta))

    @property
    def reference_velocity(self) -> float:
        """U = 2 Φ n r₂ (m/s), the mean flapping speed at the radius of gyration."""
        k, w = self.kinematics, self.wing
        return 2.0 * k.stroke_amplitude * k.frequency * w.r2_ratio * w.length


# --- field specification -------------------------------------------------------------------------
def _positive(v):
    return None if v > 0 else "must be > 0"


def _nonnegative(v):
    return None if v >= 0 else "must be >= 0"


def _fraction_open(v):
    return None if 0 < v < 1 else "must lie in (0, 1)"


def _fraction_closed(v):
    return None if 0 <= v <= 1 else "must lie in [0, 1]"


def _any(v):
    return None


def _rotation_duration(v):
    return None if 0 < v < 0.5 else "must lie in (0, 0.5) (a fraction of the period T)"


def _amplitude(v):
    return None if 0 < v <= math.pi else "must lie in (0, 180 deg]"


def _angle(v):
    return None if abs(v) <= math.pi else "must lie in [-180, 180] deg"


_SPEC: dict[str, dict[str, tuple[str, object]]] = {
    "air": {
        "density": ("density", _positive),
        "kinematic_viscosity": ("kinematic viscosity", _positive),
        "gravity": ("acceleration", _positive),
    },
    "wing": {
        "mass": ("mass", _nonnegative),
        "length": ("length", _positive),
        "mean_chord": ("length", _positive),
        "area": ("area", _positive),
        "r2_ratio": ("dimensionless", _fraction_open),
        "inertia_x": ("inertia", _nonnegative),
        "inertia_y": ("inertia", _nonnegative),
        "inertia_z": ("inertia", _nonnegative),
        "inertia_xz": ("inertia", _any),
        "center_of_mass_span": ("dimensionless", _fraction_closed),
        "center_of_mass_chord": ("dimensionless", _any),
        "pitch_axis": ("dimensionless", _fraction_closed),
        "planform": ("text", ("beta",)),
        "r1_ratio": ("dimensionless-or-rule", ("ellington-1984",)),
        "inertia_axes": ("text", ("hinge-span-normal-chord",)),
        "product_of_inertia": ("text", ("integral",)),
    },
    "body": {
        "mass": ("mass", _positive),
        "length": ("length", _positive),
        "hinge_distance_ratio": ("dimensionless", _nonnegative),
        "free_body_angle": ("angle", _angle),
        "pitch_inertia": ("inertia", _positive),
        "hinge_lateral_offset": ("length", _nonnegative),
    },
    "kinematics": {
        "stroke_amplitude": ("angle", _amplitude),
        "frequency": ("frequency", _positive),
        "rotation_duration": ("dimensionless", _rotation_duration),
        "stroke_plane_angle": ("angle", _angle),
        "body_angle": ("angle", _angle),
        "reynolds_number": ("dimensionless", _positive),
    },
}
_OPTIONAL = {"paper_trim": {"alpha_d": "angle", "alpha_u": "angle", "phi_bar": "angle"}}


def ellington_r1(r2_ratio: float) -> float:
    """r̂₁ from r̂₂ by Ellington's (1984) correlation r̂₂ = 0.929 r̂₁^0.732."""
    return (r2_ratio / 0.929) ** (1.0 / 0.732)


def _quantity(where: str, entry, dimension: str, sources: dict) -> float | str:
    if not isinstance(entry, Mapping) or "value" not in entry:
        raise InsectDataError(f"{where}: give a table {{ value = ..., unit = \"...\", source = "
                              f"\"...\" }}, got {entry!r}")
    value, unit = entry["value"], entry.get("unit")
    sources[where] = str(entry.get("source", ""))
    if dimension in ("text", "dimensionless-or-rule") and isinstance(value, str):
        return value
    if dimension == "text":
        raise InsectDataError(f"{where}: expected a text value, got {value!r}")
    if dimension == "dimensionless-or-rule":
        dimension = "dimensionless"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InsectDataError(f"{where}: value must be a number, got {value!r}")
    accepted = UNITS[dimension]
    if unit is None:
        raise InsectDataError(f"{where}: missing unit; add unit = one of {sorted(accepted)}")
    if unit not in accepted:
        raise InsectDataError(f"{where}: unit {unit!r} is not a {dimension} unit; use one of "
                              f"{sorted(accepted)}")
    value = float(value) * accepted[unit]
    if not math.isfinite(value):
        raise InsectDataError(f"{where}: value must be finite, got {value!r}")
    return value


def _parse(raw: Mapping, path: str) -> Insect:
    sources: dict[str, str] = {}
    parsed: dict[str, dict] = {}
    for section, fields in _SPEC.items():
        table = raw.get(section)
        if not isinstance(table, Mapping):
            raise InsectDataError(f"{section}: missing section [{section}] (copy it from a "
                                  f"built-in insect, e.g. data/insects/dronefly.toml)")
        unknown = set(table) - set(fields)
        if unknown:
            raise InsectDataError(f"{section}: unknown field(s) {sorted(unknown)}; allowed: "
                                  f"{sorted(fields)}")
        out = {}
        for key, (dimension, check) in fields.items():
            where = f"{section}.{key}"
            if key not in table:
                raise InsectDataError(f"{where}: missing field; add {key} = {{ value = ..., "
                                      f"unit = \"...\", source = \"...\" }} to [{section}]")
            value = _quantity(where, table[key], dimension, sources)
            if isinstance(check, tuple):
                if isinstance(value, str) and value not in check:
                    raise InsectDataError(f"{where}: unknown value {value!r}; use one of "
                                          f"{list(check)}")
                if not isinstance(value, str) and not 0 < value < 1:
                    raise InsectDataError(f"{where}: must lie in (0, 1), got {value}")
            else:
                problem = check(value)
                if problem:
                    raise InsectDataError(f"{where}: {problem}, got {value:g} (SI)")
            out[key] = value
        parsed[section] = out
    paper = {}
    for key, entry in raw.get("paper_trim", {}).items():
        if key not in _OPTIONAL["paper_trim"]:
            raise InsectDataError(f"paper_trim.{key}: unknown field; allowed: "
                                  f"{sorted(_OPTIONAL['paper_trim'])}")
        paper[key] = _quantity(f"paper_trim.{key}", entry, "angle", sources)

    w = parsed["wing"]
    if w["r1_ratio"] == "ellington-1984":
        w["r1_ratio"] = ellington_r1(w["r2_ratio"])
    if not w["r1_ratio"] < w["r2_ratio"] < math.sqrt(w["r1_ratio"]):
        raise InsectDataError(f"wing.r1_ratio: r1/R = {w['r1_ratio']:.4g} must satisfy "
                              f"r1 < r2 < sqrt(r1) for a beta planform (r2/R = "
                              f"{w['r2_ratio']:.4g}); check wing.r2_ratio or give r1_ratio")
    if abs(w["area"] - w["length"] * w["mean_chord"]) > 0.02 * w["area"]:
        raise InsectDataError(f"wing.mean_chord: S / R = {w['area'] / w['length']:.5g} m "
                              f"differs from mean_chord = {w['mean_chord']:.5g} m by more than "
                              f"2 %; the mean chord is area / length")
    insect = Insect(name=str(raw.get("name", Path(path).stem)),
                    description=str(raw.get("description", "")),
                    air=Air(**parsed["air"]), wing=Wing(**w), body=Body(**parsed["body"]),
                    kinematics=Kinematics(**parsed["kinematics"]),
                    sources=MappingProxyType(sources), paper_trim=MappingProxyType(paper),
                    path=str(path))
    _check_consistency(insect)
    return insect


def _check_consistency(insect: Insect) -> None:
    w, k, a = insect.wing, insect.kinematics, insect.air
    # Thin plate: the inertia about the wing normal is the sum of the in-plane ones.
    if abs(w.inertia_y - (w.inertia_x + w.inertia_z)) > 0.05 * max(w.inertia_y, 1e-300):
        raise InsectDataError(
            f"wing.inertia_y: {w.inertia_y:.3g} kg m^2 differs from inertia_x + inertia_z = "
            f"{w.inertia_x + w.inertia_z:.3g} by more than 5 %; y_w must be the wing normal "
            f"(inertia_axes = 'hinge-span-normal-chord')")
    # The inertia about the wing's own centre of mass must be positive semi-definite.
    xc = w.center_of_mass_span * w.length
    zc = w.center_of_mass_chord * w.mean_chord
    jxx = w.inertia_x - w.mass * zc ** 2
    jzz = w.inertia_z - w.mass * xc ** 2
    jxz = -w.inertia_xz + w.mass * xc * zc
    tol = 1e-12 * max(w.inertia_y, 1e-300)
    if jxx < -tol or jzz < -tol or jxx * jzz - jxz ** 2 < -tol * max(w.inertia_y, 1e-300):
        raise InsectDataError(
            f"wing.center_of_mass_span: with the centre of mass at ({xc:.4g}, {zc:.4g}) m the "
            f"inertia about the wing's centre of mass is not positive (Jxx={jxx:.3g}, "
            f"Jzz={jzz:.3g}, Jxz={jxz:.3g}); move the centre of mass or check the inertias")
    re = w.mean_chord * insect.reference_velocity / a.kinematic_viscosity
    if abs(re - k.reynolds_number) > RE_TOLERANCE * k.reynolds_number:
        raise InsectDataError(
            f"kinematics.reynolds_number: Re = {k.reynolds_number:g} but c U / nu = {re:.1f} "
            f"from the other data (differs by more than {100 * RE_TOLERANCE:g} %); correct Re "
            f"or air.kinematic_viscosity, wing.mean_chord, kinematics.stroke_amplitude, "
            f"kinematics.frequency, wing.length, wing.r2_ratio")


# --- loading -------------------------------------------------------------------------------------
def _builtin_dir():
    return resources.files("periodic_flight.flight").joinpath("data", "insects")


def builtin_insects() -> tuple[str, ...]:
    """Names of the insects shipped with the package (``load_insect`` accepts them)."""
    return tuple(sorted(p.name[:-5] for p in _builtin_dir().iterdir()
                        if p.name.endswith(".toml")))


def load_insect(name_or_path: str | Path) -> Insect:
    """Load and validate an insect from a built-in name or a TOML file.

    Parameters
    ----------
    name_or_path : str or path-like
        A built-in name (``"dronefly"``, ``"hawkmoth"``, ``"hawkmoth-beta15"``, see
        :func:`builtin_insects`) or the path of a TOML file in the format of the built-ins.

    Returns
    -------
    Insect
        Frozen dataclass, all values in SI units (angles in rad).

    Raises
    ------
    InsectDataError
        For a missing section or field, a unit not of the field's dimension, a non-physical
        value (negative mass, ``rotation_duration`` outside (0, 0.5), ...), or data that
        contradict each other (``reynolds_number`` more than 2 % from ``c U / nu``, mean chord
        not area / length, inertia inconsistent with the centre of mass). The message names the
        field and the fix.
    FileNotFoundError
        If the name is neither a built-in nor an existing file.

    Notes
    -----
    Checks made: ``U = 2 Φ n r₂`` and ``|Re - c U / ν| <= 0.02 Re``; ``|S - R c| <= 0.02 S``;
    ``I_y = I_x + I_z`` within 5 % (thin plate, ``y_w`` the normal); the inertia about the wing's
    own centre of mass, ``J_c = J_h - m (|ρ_c|² 1 - ρ_c ρ_cᵀ)``, positive semi-definite.

    Examples
    --------
    >>> from periodic_flight.flight import load_insect
    >>> df = load_insect("dronefly")
    >>> round(df.reference_velocity, 3)
    3.777
    """
    candidate = Path(name_or_path)
    if isinstance(name_or_path, str) and not candidate.suffix and not candidate.exists():
        resource = _builtin_dir().joinpath(f"{name_or_path}.toml")
        if not resource.is_file():
            raise FileNotFoundError(f"no built-in insect {name_or_path!r}; built-ins are "
                                    f"{list(builtin_insects())}, or give a path to a TOML file")
        with resources.as_file(resource) as p:
            return load_insect(p)
    if not candidate.is_file():
        raise FileNotFoundError(f"insect file {str(candidate)!r} not found; built-ins are "
                                f"{list(builtin_insects())}")
    with candidate.open("rb") as fh:
        try:
            raw = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise InsectDataError(f"{candidate}: not valid TOML ({exc})") from exc
    return _parse(raw, str(candidate))
