"""Write a study into a staging directory next to its destination, then move it in.

A failed or interrupted run leaves the destination as it was: nothing is written
there until every file exists, and the reports are moved last.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from flexarm.exceptions import ParameterError

__all__ = ["staged_directory"]

#: Files moved last, so that a report never points at files that are not there yet.
_LAST = ("report.md", "report.html")


def _check_destination(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise ParameterError(
            f"`out` must be a directory (or not exist yet); {out} is a file"
        )
    if out.is_dir() and not os.access(out, os.W_OK | os.X_OK):
        raise ParameterError(f"`out` must be a writable directory; {out} is not")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ParameterError(
                    f"`out` must be a writable directory; {out} lies below the file "
                    f"{parent}"
                )
            if not os.access(parent, os.W_OK | os.X_OK) and not out.exists():
                raise ParameterError(
                    f"`out` must be a writable directory; {parent} is not writable"
                )
            break


@contextlib.contextmanager
def staged_directory(out: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield an empty staging directory; on success its contents appear in ``out``.

    The staging directory is a hidden sibling of ``out`` (same file system, so the
    final moves are renames). If ``out`` does not exist it is renamed into place in
    one step; otherwise each file is replaced, the reports (``report.md``,
    ``report.html``) last. On any exception the staging directory is removed and
    ``out`` is left untouched.

    Raises
    ------
    ParameterError
        If ``out`` is a file, or it or its parent cannot be created or written.
    """
    dest = Path(out).expanduser().absolute()
    _check_destination(dest)
    try:
        dest.parent.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{dest.name}.partial-", dir=dest.parent))
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise ParameterError(
            f"`out` must be a writable directory; cannot write next to {dest}: {reason}"
        ) from err
    try:
        yield stage
        _commit(stage, dest)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _commit(stage: Path, dest: Path) -> None:
    try:
        if not dest.exists():
            try:
                os.rename(stage, dest)
                return
            except OSError:
                if not dest.is_dir():
                    raise
        _merge(stage, dest)
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise ParameterError(
            f"`out` must be a writable directory; cannot write into {dest}: {reason}"
        ) from err


def _merge(src: Path, dest: Path) -> None:
    dest.mkdir(exist_ok=True)
    entries = sorted(src.iterdir(), key=lambda p: (p.name in _LAST, p.name))
    for entry in entries:
        target = dest / entry.name
        if entry.is_dir():
            if target.is_dir():
                _merge(entry, target)
                continue
            if target.exists():
                target.unlink()
        elif target.is_dir():
            shutil.rmtree(target)
        os.replace(entry, target)
