"""Atomic output: whole files or none, with the permissions of an ordinary file."""

import os
import stat

import pytest

from jsblin._io import write_atomic, write_json_atomic


def test_written_file_has_umask_permissions(tmp_path):
    """A result file has the umask's mode, exactly 0644 under umask 022, not tempfile.mkstemp's 0600
    (DESIGN.md's atomic writes)."""
    old = os.umask(0o022)
    try:
        path = write_json_atomic(tmp_path / "a.json", {"x": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_failed_writer_leaves_nothing(tmp_path):
    """A writer that raises leaves neither the target nor its temporary file: the directory is exactly
    empty (DESIGN.md: no half-written output)."""
    def broken(p):
        with open(p, "w") as fh:
            fh.write("half")
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        write_atomic(tmp_path / "b.json", broken)
    assert list(tmp_path.iterdir()) == []
