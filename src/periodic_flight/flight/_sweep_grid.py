r"""The grid of a parameter sweep: which data field varies, what follows it, every point checked.

A sweep varies numeric fields of the insect data (:func:`load_insect`), named by their dotted
path (``kinematics.frequency``, ``wing.mass``, ``body.mass`` ...), on a 1D or 2D grid. A field
rarely varies alone in a physical sense; what follows each one is a named rule
(:data:`HOLDS`), said in every output (flight-model §14):

* **always**: the Reynolds number follows, ``Re = c U / ν`` with ν held (varying
  ``kinematics.reynolds_number`` itself sets ν = c U / Re instead), and the units of §5 are
  recomputed from the changed data;
* ``wing.mass``: the four wing inertias scale with it (the mass distribution kept);
  ``hold="body"`` (default) keeps the body mass, ``hold="total"`` the total mass (the body
  mass and pitch inertia then scale down);
* ``body.mass``: the body's pitch inertia scales with it;
* ``kinematics.frequency``: ``hold="weight"`` (default) scales every mass and inertia, body and
  wings, by n² so that W* = m* g* stays fixed and g* = g T / U varies as n⁻² (the clean
  frequency axis of §14); ``hold="mass"`` changes the dimensional frequency alone (W* ∝ n⁻²).

A value is written ``START:STOP:NUM`` in the SI unit of the field, angles in degrees, or with
a trailing ``x`` as a factor of the insect's own value (``wing.mass=0.25x:4x:9``). Every point
is checked like a data file (plausible ranges, relations between the fields) before any work.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .._errors import UserInputError
from ._insect import Insect
from ._insect_fields import (
    FIELDS,
    InsectDataError,
    _inside,
    _range_text,
    check_relations,
    did_you_mean,
)

__all__ = ["HOLDS", "Axis", "axis", "check_insect", "grid", "point_insect"]

#: For each path with a choice: the choices (the first is the default) and what each means.
HOLDS: Mapping[str, Mapping[str, str]] = {
    "wing.mass": {
        "body": "body mass held; the wing inertias scale with the wing mass",
        "total": "total mass held (body mass and pitch inertia scale down); the wing "
                 "inertias scale with the wing mass"},
    "body.mass": {"body": "the body's pitch inertia scales with its mass; the wings held"},
    "kinematics.frequency": {
        "weight": "weight* = m* g* held: every mass and inertia scales as n^2 (g* = gT/U "
                  "varies as n^-2; flight-model §14)",
        "mass": "masses and inertias held: weight* varies as n^-2"},
}
_ALWAYS = "Reynolds number follows (Re = c U / nu, nu held); the units of §5 follow the data"
_SECTIONS = ("air", "wing", "body", "kinematics")
_WING_INERTIAS = ("inertia_x", "inertia_y", "inertia_z", "inertia_xz")


@dataclass(frozen=True)
class Axis:
    """One swept field.

    Attributes
    ----------
    path : str
        Dotted path of the field (``"wing.mass"``).
    values : (num,) ndarray
        The values, SI (angles in rad).
    log : bool
        Geometric spacing (and a log axis in the figures).
    hold : str
        The rule of :data:`HOLDS` applied (``""`` when the path has none).
    factors : (num,) ndarray
        ``values`` over the insect's own value.
    """

    path: str
    values: np.ndarray
    log: bool
    hold: str
    factors: np.ndarray

    @property
    def held(self) -> str:
        """What was held and what followed, one line for every output."""
        rule = HOLDS.get(self.path, {}).get(self.hold, "")
        return f"{self.path}: " + "; ".join(x for x in (rule, _ALWAYS) if x)

    @property
    def unit(self) -> str:
        """The unit of :attr:`display`."""
        return "deg" if _dimension(self.path) == "angle" else _SI_UNIT[_dimension(self.path)]

    @property
    def display(self) -> np.ndarray:
        """The values in :attr:`unit` (degrees for angles)."""
        return np.degrees(self.values) if self.unit == "deg" else self.values


_SI_UNIT = {"mass": "kg", "length": "m", "area": "m^2", "inertia": "kg m^2", "frequency": "Hz",
            "acceleration": "m/s^2", "density": "kg/m^3", "kinematic viscosity": "m^2/s",
            "dimensionless": "1", "dimensionless-or-rule": "1", "angle": "rad"}


def _dimension(path: str) -> str:
    section, name = path.split(".", 1)
    return FIELDS[section][name].dimension


def _check_path(path: str, insect: Insect) -> float:
    """The insect's value of ``path``; ValueError for an unknown or non-numeric field."""
    known = [f"{s}.{k}" for s in _SECTIONS for k in FIELDS[s]]
    if path not in known:
        raise UserInputError(f"--vary {path}: unknown field{did_you_mean(path, known)} (fields: "
                         f"{', '.join(known)})")
    section, name = path.split(".", 1)
    value = getattr(getattr(insect, section), name)
    if isinstance(value, str) or _dimension(path) == "text":
        raise UserInputError(f"--vary {path}: not a numeric field (its value is {value!r})")
    return float(value)


def _number(text: str, path: str, own: float, angle: bool) -> float:
    factor = text.strip().lower().endswith("x")
    body = text.strip()[:-1] if factor else text.strip()
    try:
        x = float(body)
    except ValueError:
        raise UserInputError(f"--vary {path}: {text!r} is not a number (write START:STOP:NUM, "
                         f"e.g. {path}=0.5x:2x:5)") from None
    if not math.isfinite(x):
        raise UserInputError(f"--vary {path}: {text!r} is not a finite number")
    return x * own if factor else (math.radians(x) if angle else x)


def axis(spec, insect: Insect, *, log: bool = False, hold: str | None = None) -> Axis:
    """An :class:`Axis` from ``"PATH=START:STOP:NUM"`` or ``(path, values)`` (SI values).

    Raises
    ------
    ValueError
        An unknown path (with the closest known one), a non-numeric field, a value that is not
        a number, NUM < 1, a non-positive end of a log axis, an unknown ``hold``.
    """
    if isinstance(spec, str):
        path, sep, rng = spec.partition("=")
        path = path.strip()
        own = _check_path(path, insect)
        parts = rng.split(":")
        if not sep or len(parts) != 3:
            raise UserInputError(f"--vary {spec}: write PATH=START:STOP:NUM (e.g. "
                             "wing.mass=0.5x:2x:5)")
        angle = _dimension(path) == "angle"
        start, stop = (_number(p, path, own, angle) for p in parts[:2])
        try:
            num = int(parts[2])
        except ValueError:
            raise UserInputError(f"--vary {spec}: NUM={parts[2]!r} must be a whole number "
                             ">= 1") from None
        if num < 1:
            raise UserInputError(f"--vary {spec}: NUM={num} must be at least 1")
        if log and (start <= 0 or stop <= 0):
            raise UserInputError(f"--log {path}: a log axis needs positive ends, got {start:g} "
                             f"and {stop:g}")
        values = (np.geomspace(start, stop, num) if log and num > 1
                  else np.linspace(start, stop, num))
    else:
        path, values = spec
        own = _check_path(path, insect)
        values = np.atleast_1d(np.asarray(values, dtype=float))
        if values.ndim != 1 or values.size < 1 or not np.all(np.isfinite(values)):
            raise UserInputError(f"vary[{path!r}]: give at least one finite value (1D)")
    choices = HOLDS.get(path, {})
    if hold is None:
        hold = next(iter(choices), "")
    elif hold not in choices:
        raise UserInputError(f"--hold {path}={hold}: use one of {list(choices) or ['(none)']}")
    values = np.array(values, dtype=float)
    values.setflags(write=False)
    factors = values / own if own != 0 else np.full(values.shape, math.nan)
    factors.setflags(write=False)
    return Axis(path, values, bool(log), hold, factors)


# ---- a point's data ----------------------------------------------------------------------------
def _scaled(obj, factor: float, names):
    return dataclasses.replace(obj, **{n: factor * getattr(obj, n) for n in names})


def _set(insect: Insect, ax: Axis, value: float) -> Insect:
    section, name = ax.path.split(".", 1)
    own = getattr(getattr(insect, section), name)
    k = value / own if own else math.nan
    ins = dataclasses.replace(insect, **{section: dataclasses.replace(
        getattr(insect, section), **{name: value})})
    if ax.path == "wing.mass":
        wing = _scaled(ins.wing, k, _WING_INERTIAS) if own else ins.wing
        body = ins.body
        if ax.hold == "total":
            m_b = insect.total_mass - 2.0 * value
            if m_b <= 0:
                raise InsectDataError(f"wing.mass = {value:.4g} kg: with the total mass held "
                                      f"({insect.total_mass:.4g} kg) the body mass would be "
                                      f"{m_b:.4g} kg")
            body = _scaled(dataclasses.replace(body, mass=m_b), m_b / insect.body.mass,
                           ("pitch_inertia",))
        ins = dataclasses.replace(ins, wing=wing, body=body)
    elif ax.path == "body.mass":
        ins = dataclasses.replace(ins, body=_scaled(ins.body, k, ("pitch_inertia",)))
    elif ax.path == "kinematics.frequency" and ax.hold == "weight":
        s = k * k
        ins = dataclasses.replace(
            ins, wing=_scaled(ins.wing, s, ("mass",) + _WING_INERTIAS),
            body=_scaled(ins.body, s, ("mass", "pitch_inertia")))
    return ins


def _follow_reynolds(ins: Insect, varied: set) -> Insect:
    U, c = ins.reference_velocity, ins.wing.mean_chord
    for path, value in (("kinematics.reynolds_number", ins.kinematics.reynolds_number),
                        ("air.kinematic_viscosity", ins.air.kinematic_viscosity)):
        if not value > 0:  # the other follows from it by division
            raise InsectDataError(f"{path} = {value:g}: must be > 0")
    if "kinematics.reynolds_number" in varied:
        air = dataclasses.replace(ins.air, kinematic_viscosity=c * U / ins.kinematics.
                                  reynolds_number)
        return dataclasses.replace(ins, air=air)
    kin = dataclasses.replace(ins.kinematics,
                              reynolds_number=c * U / ins.air.kinematic_viscosity)
    return dataclasses.replace(ins, kinematics=kin)


def point_insect(insect: Insect, axes, values) -> Insect:
    """The insect at one grid point: the varied fields set, what follows them, checked."""
    ins = insect
    for ax, v in zip(axes, values):
        ins = _set(ins, ax, float(v))
    ins = _follow_reynolds(ins, {ax.path for ax in axes})
    check_insect(ins)
    return ins


def check_insect(insect: Insect) -> None:
    """The checks of :func:`load_insect` on data built in code; InsectDataError naming the field.

    Each field against its plausible range, then the relations between the fields.
    """
    parts = {}
    for section in _SECTIONS:
        values = dataclasses.asdict(getattr(insect, section))
        for name, value in values.items():
            spec = FIELDS[section].get(name)
            if spec is None or isinstance(value, str):
                continue
            if not ((spec.zero and value == 0.0) or _inside(value, spec)):
                raise InsectDataError(f"{section}.{name} = {value:.4g} (SI) is outside the "
                                      f"plausible range {_range_text(spec, 1.0, 'SI')} "
                                      f"({spec.why})")
        parts[section] = values
    check_relations(parts["air"], parts["wing"], parts["body"], parts["kinematics"], {})


def grid(insect: Insect, axes) -> tuple[tuple, np.ndarray, dict]:
    """All grid points: ``(shape, values (npts, naxes), {index: Insect})``, each point checked.

    Raises
    ------
    ValueError
        The first point whose data are not physical, naming it, the field and the reason.
    """
    axes = tuple(axes)
    if not 1 <= len(axes) <= 2:
        raise UserInputError(f"vary: give one or two fields, got {len(axes)}")
    paths = [ax.path for ax in axes]
    if len(set(paths)) != len(paths):
        raise UserInputError(f"vary: {paths} names a field twice")
    shape = tuple(ax.values.size for ax in axes)
    insects, values = {}, []
    for index in np.ndindex(*shape):
        point = tuple(float(ax.values[i]) for ax, i in zip(axes, index))
        try:
            insects[index] = point_insect(insect, axes, point)
        except InsectDataError as exc:
            at = ", ".join(f"{ax.path}={v:.4g}" for ax, v in zip(axes, point))
            raise UserInputError(f"--vary: the point {at} makes the data non-physical: {exc}; "
                             "narrow the range") from None
        values.append(point)
    return shape, np.array(values), insects
