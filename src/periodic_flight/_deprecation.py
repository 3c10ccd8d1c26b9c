"""A yes/no answer that became a method: the former property's uses keep working, and warn.

``result.is_stable`` was a property on some results and a method on others. It is a method
everywhere now; where it was a property, the attribute is a :class:`CallableFlag`:
``result.is_stable()`` gives the bool, while using the attribute itself as the bool (``if
result.is_stable:``, ``not result.is_stable``, ``result.is_stable == True``) still gives the
answer with a :class:`DeprecationWarning` — never the silent truth of a bound method.
"""

from __future__ import annotations

import warnings

__all__ = ["CallableFlag"]


class CallableFlag:
    """``flag()`` is the answer; ``bool(flag)`` and ``flag == value`` warn, then answer.

    Parameters
    ----------
    value : bool
    name : str
        The qualified name of the method, for the warning (``"StabilityAnalysis.is_stable"``).
    """

    __slots__ = ("_name", "_value")

    def __init__(self, value: bool, name: str):
        self._value = bool(value)
        self._name = name

    def __call__(self) -> bool:
        """The answer."""
        return self._value

    def _warn(self) -> None:
        warnings.warn(f"{self._name} is a method now: call {self._name.rsplit('.', 1)[-1]}() "
                      "(the attribute used as a bool is deprecated and will be removed in the "
                      "next release)", DeprecationWarning, stacklevel=3)

    def __bool__(self) -> bool:
        self._warn()
        return self._value

    def __eq__(self, other):
        self._warn()
        return self._value == other

    def __hash__(self):
        return hash(self._value)

    def __repr__(self) -> str:
        return f"<method {self._name} (returns {self._value})>"
