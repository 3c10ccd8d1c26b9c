"""A symbolic base model corrected by a periodic table (the model the defect correction trims)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..aero import AeroModel, Tabulated, WingMotion

__all__ = ["CorrectedAero"]


@dataclass(frozen=True, eq=False)
class CorrectedAero(AeroModel):
    r"""A symbolic base model plus a periodic correction table: ``L = L_base + ΔL(t)`` (SI).

    Parameters
    ----------
    base : AeroModel
        Symbolic model (its loads, derivatives and added mass are kept).
    correction : Tabulated
        ΔL(t) + D(t)(x − x_ref(t)): zero derivatives D in the defect correction's iterations
        (the correction does not depend on the state); the numeric model's minus the base
        model's in its Newton steps.

    Notes
    -----
    ``L(t, x, ẋ) = L_base(t, x, ẋ) + ΔL(t)`` (D = 0); along the orbit x_k on which ΔL = L_numeric −
    L_base was sampled, L equals the numeric loads at the samples (the model that the defect
    correction re-trims).
    """

    base: AeroModel
    correction: Tabulated

    name = "corrected"
    description = "a symbolic base model plus a tabulated periodic correction"
    symbolic = True

    def __post_init__(self):
        if not self.base.symbolic:
            raise ValueError(f"base={self.base!r} has no symbolic path; use a symbolic model "
                             "(e.g. QuasiSteady()) as the base of the correction")

    def loads(self, wing: WingMotion, t, x, xdot=None):
        """``L_base(t, x, ẋ) + ΔL(t)``, a (3, 1) CasADi expression (SI)."""
        return self.base.loads(wing, t, x, xdot) + self.correction.loads(wing, t, x)

    def __repr__(self) -> str:
        return f"CorrectedAero({self.base!r} + table of {self.correction.phase.size} samples)"

    @classmethod
    def from_samples(cls, base: AeroModel, phase, correction, period: float,
                     interpolation: str = "linear", *, orbit=None,
                     derivatives=None) -> CorrectedAero:
        """Build from ΔL samples (n, 3) (SI) at ``phase`` (n,) in [0, 1).

        ``orbit`` (n, 3) and ``derivatives`` (n, 3, 3) (SI, default zeros) make the correction
        depend on the state, ``ΔL(t) + D(t)(x - x_ref(t))`` (:class:`Tabulated`).
        """
        phase = np.asarray(phase, dtype=float)
        n = phase.size
        table = Tabulated(phase=phase, orbit_loads=np.asarray(correction, dtype=float),
                          orbit=np.zeros((n, 3)) if orbit is None else orbit,
                          derivatives=np.zeros((n, 3, 3)) if derivatives is None
                          else derivatives,
                          period=float(period), interpolation=interpolation)
        return cls(base, table)
