"""Output folders written all at once: checked before any work, filled aside, moved into place.

:func:`check_output_folder` says, before an analysis starts, whether a folder can be written
(an existing file, a path below a file or a folder without write permission are refused with a
message that names the path). :func:`staged_folder` gives a temporary folder beside the target;
when the block ends without an exception its files are moved into the target (each by an atomic
rename), otherwise it is removed: a failed run never leaves half a result.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from ._errors import UserInputError

__all__ = ["check_output_folder", "staged_folder"]


def _existing_ancestor(path: Path) -> Path:
    for parent in (path, *path.parents):
        if parent.exists() or parent.is_symlink():
            return parent
    return Path(".")  # pragma: no cover - a relative path always has "." above it


def check_output_folder(out, *, what: str = "out") -> Path:
    """Check that ``out`` is (or can be created as) a writable folder; return it as a Path.

    Raises
    ------
    UserInputError
        ``out`` is an existing file, lies below a file, or its nearest existing folder is
        not writable; the message names ``what`` (e.g. ``--out``) and the path.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UserInputError(f"{what} {str(out)!r} is an existing file, not a folder; give a "
                         "folder (it is created if missing)")
    base = _existing_ancestor(out.absolute())
    if not base.is_dir():
        raise UserInputError(f"{what} {str(out)!r}: {str(base)!r} is a file, so no folder can be "
                         "created below it; give another folder")
    try:  # the real test (permissions, read-only or virtual file systems)
        shutil.rmtree(tempfile.mkdtemp(prefix=".write-test-", dir=base))
    except OSError as exc:
        raise UserInputError(f"{what} {str(out)!r}: cannot write in the folder {str(base)!r} "
                         f"({exc.strerror or exc}); give a folder you can write to") from exc
    return out


@contextlib.contextmanager
def staged_folder(out, *, what: str = "out"):
    """A temporary folder whose files replace those of ``out`` when the block succeeds.

    Yields
    ------
    Path
        The temporary folder (on the same file system as ``out``) to write into.
    """
    out = check_output_folder(out, what=what)
    base = _existing_ancestor(out.absolute())
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name or 'out'}.partial-", dir=base))
    try:
        yield tmp
        out.mkdir(parents=True, exist_ok=True)
        for item in sorted(tmp.iterdir()):
            os.replace(item, out / item.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
