"""Objects built once for an immutable owner and kept while it lives (one memo mechanism).

A CasADi function derived from a model, the hover problem of a model, the interpolant of a
table: each is built on first use and stored *on the owner* (its ``__dict__``, under
:data:`ATTRIBUTE`), so that it goes when the owner goes and refers to nothing else. Owners are
frozen dataclasses compared by identity (``eq=False``): their state never changes, so a memo
never goes stale. :func:`state_without_memo` keeps the memo out of a pickled owner.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any

__all__ = ["ATTRIBUTE", "memo", "memo_store", "state_without_memo"]

#: Name of the owner's attribute that holds its memo (a dict).
ATTRIBUTE = "_memo"


def memo_store(owner) -> dict:
    """The owner's memo, ``{key: object}`` (created empty on first use)."""
    return vars(owner).setdefault(ATTRIBUTE, {})


def memo(owner, key: Hashable, build: Callable[[], Any]):
    """``build()`` for ``owner`` and ``key``: built on the first call, then the same object.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True, eq=False)
    ... class Owner:
    ...     n: int
    >>> owner = Owner(3)
    >>> memo(owner, "square", lambda: owner.n ** 2), memo(owner, "square", lambda: 0)
    (9, 9)
    """
    store = memo_store(owner)
    if key not in store:
        store[key] = build()
    return store[key]


def state_without_memo(owner) -> dict:
    """``vars(owner)`` without the memo: the state to pickle (memos rebuild on the other side)."""
    state = dict(vars(owner))
    state.pop(ATTRIBUTE, None)
    return state
