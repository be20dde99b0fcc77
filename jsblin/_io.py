"""Atomic file output: write to a temporary file beside the target, then rename.

A reader never sees a half-written file, and an interrupted run leaves none behind.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable

__all__ = ["write_atomic", "write_text_atomic", "write_json_atomic"]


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
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.stem}.", suffix=dest.suffix, dir=dest.parent)
    os.close(fd)
    # mkstemp makes the file private (0600); results are ordinary files, readable as the
    # user's umask allows, like any file the user writes.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        writer(tmp)
        os.replace(tmp, dest)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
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
