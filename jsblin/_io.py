"""Atomic file output: write to a temporary file beside the target, then rename.

A reader never sees a half-written file, and an interrupted run leaves none behind.
Inside :func:`all_or_nothing` the renames wait until every file of the group is written,
so a multi-format write leaves all its files or none. Every ``OSError`` of a write
becomes an :class:`~jsblin.errors.OutputError` of one line naming the path, and
:func:`check_output_dir` finds an output directory that cannot be written before the
work that would fill it.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator

from jsblin.errors import OutputError

__all__ = ["write_atomic", "write_text_atomic", "write_json_atomic", "all_or_nothing", "check_output_dir",
           "make_output_dir"]

# The (temporary, destination) pairs of the innermost all_or_nothing() group, if any.
_GROUP: ContextVar[list[tuple[str, Path]] | None] = ContextVar("jsblin_io_group", default=None)


def _cannot(path: os.PathLike | str, exc: OSError) -> OutputError:
    return OutputError(f"{os.fspath(path)}: cannot write ({exc.strerror or type(exc).__name__})")


@contextmanager
def all_or_nothing() -> Iterator[None]:
    """Group the atomic writes inside the block: each file goes to its temporary name, and
    only when the block ends without an exception are they all renamed into place; on an
    exception every temporary file is removed and no destination changes. Nested groups
    join the outer one."""
    if _GROUP.get() is not None:
        yield
        return
    pending: list[tuple[str, Path]] = []
    token = _GROUP.set(pending)
    try:
        yield
    except BaseException:
        _GROUP.reset(token)
        _discard(pending)
        raise
    _GROUP.reset(token)
    for i, (tmp, dest) in enumerate(pending):
        try:
            os.replace(tmp, dest)
        except OSError as exc:
            _discard(pending[i:])
            raise _cannot(dest, exc) from None


def _discard(pending: list[tuple[str, Path]]) -> None:
    for tmp, _ in pending:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass


def check_output_dir(path: str | os.PathLike, names: Iterable[str] = ()) -> Path:
    """Check, before the work, that ``path`` is (or can be created as) a directory jsblin can
    write ``names`` into; nothing is created.

    Raises
    ------
    OutputError
        ``path`` is a file, its nearest existing parent is not a writable directory, or one
        of ``names`` is a directory there; the message names the path and why.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputError(f"output directory {os.fspath(path)}: exists and is not a directory")
    probe = out
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise OutputError(f"output directory {os.fspath(path)}: {probe} is not a directory")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".jsblin-probe.", dir=probe)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        where = "" if probe == out else f" (in {probe})"
        raise OutputError(f"output directory {os.fspath(path)}: cannot write there{where}: "
                          f"{exc.strerror or type(exc).__name__}") from None
    for name in names:
        if (out / name).is_dir():
            raise OutputError(f"output directory {os.fspath(path)}: {out / name} is a directory, "
                              "where jsblin writes a file")
    return out


def make_output_dir(path: str | os.PathLike) -> Path:
    """``mkdir -p path``, an ``OSError`` becoming one :class:`OutputError` line naming it."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"output directory {os.fspath(path)}: cannot be created "
                          f"({exc.strerror or type(exc).__name__})") from None
    return Path(path)


def write_atomic(path: str | os.PathLike, writer: Callable[[str], None]) -> Path:
    """Call ``writer(tmp_path)`` to produce the file, then rename it onto ``path``.

    Parameters
    ----------
    path : path-like
        Destination. Its directory must exist.
    writer : callable
        Receives a temporary path in the same directory (same suffix as ``path``, so
        libraries that choose a format by suffix still work) and writes the file there.

    Returns
    -------
    pathlib.Path
        The destination path.
    """
    dest = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{dest.stem}.", suffix=dest.suffix, dir=dest.parent)
    except OSError as exc:
        raise _cannot(dest, exc) from None
    os.close(fd)
    # mkstemp makes the file private (0600); results are ordinary files, readable as the
    # user's umask allows, like any file the user writes.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    group = _GROUP.get()
    try:
        writer(tmp)
        if dest.is_dir():
            raise IsADirectoryError(21, "Is a directory")
        if group is not None:
            group.append((tmp, dest))
            return dest
        os.replace(tmp, dest)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError):
            raise _cannot(dest, exc) from None
        raise
    return dest


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""

    def _write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)

    return write_atomic(path, _write)


def write_json_atomic(path: str | os.PathLike, document: Any) -> Path:
    """Write ``document`` as indented JSON to ``path`` atomically."""
    return write_text_atomic(path, json.dumps(document, indent=2) + "\n")
