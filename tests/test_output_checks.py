"""Output checked before the work, every OSError one line naming the path, multi-format writes all or nothing.

Source: issue 16 item 3 (``-o`` in ``/proc/x``, a read-only directory or with
``linear_model.json`` a directory tracebacked in trim-and-linearize, sweep, response and
stability-map; ``compare -o FILE`` failed only after its 18 points; ``--format
json,npz,mat`` with one target blocked left the JSON behind). "Before the work" is checked
by stdout staying empty: every command prints its results before it writes its files.
"""

from __future__ import annotations

import os

import pytest

from jsblin._io import all_or_nothing, check_output_dir, write_text_atomic
from jsblin.errors import OutputError

_COMMANDS = {
    "trim-and-linearize": (["trim-and-linearize", "737", "--condition", "VI"], "linear_model.json"),
    "sweep": (["sweep", "737", "--conditions", "VI", "--workers", "0", "--no-figure"], "summary.csv"),
    "response": (["response", "737", "--condition", "VI", "--input", "elevator:doublet:0.5deg:2s",
                  "--duration", "5"], "response.csv"),
    "stability-map": (["stability-map", "737", "--condition", "VI", "--params", "Cnb,Clb"], "stability_map.json"),
    "validate": (["validate", "737", "--condition", "VI"], "validation.json"),
    "compare": (["compare", "737", "--reference", "boeing"], "compare_boeing.csv"),
    "report": (["report", "737", "--condition", "VI"], "report.html"),
}


def _blocked(kind: str, tmp_path, target_file: str):
    if kind == "impossible":
        return "/proc/jsblin-x/out"
    if kind == "file":
        path = tmp_path / "a-file"
        path.write_text("not a directory")
        return path
    path = tmp_path / "out"
    (path / target_file).mkdir(parents=True)
    return path


@pytest.mark.parametrize("kind", ["impossible", "file", "target-is-directory"])
@pytest.mark.parametrize("command", sorted(_COMMANDS))
def test_unwritable_output_is_refused_before_the_work(run_cli, tmp_path, command, kind):
    """Each command with -o in an impossible place, on a file, or with its result file a directory exits 2
    with one stderr line naming the path, prints no result and writes nothing (issue 16 item 3)."""
    argv, target = _COMMANDS[command]
    out = _blocked(kind, tmp_path, target)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    status, stdout, err = run_cli(argv + ["-o", out])
    assert status == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    named = str(out) if kind != "target-is-directory" else str(out / target)
    assert named in err or (kind == "impossible" and "/proc/jsblin-x" in err), err
    assert stdout == ""
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


def test_multi_format_write_is_all_or_nothing(run_cli, tmp_path, monkeypatch):
    """--format json,npz,mat with the .mat write failing (ENOSPC from scipy.io.savemat) leaves no
    linear_model.json nor .npz nor temporary file: the directory is exactly empty, exit 2, one line
    naming linear_model.mat (issue 16 item 3)."""
    import scipy.io

    def full(*_a, **_k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(scipy.io, "savemat", full)
    out = tmp_path / "out"
    status, _, err = run_cli(["trim-and-linearize", "737", "--condition", "VI", "-o", out,
                              "--format", "json,npz,mat"])
    assert status == 2 and err.strip().splitlines()[-1].endswith(
        f"{out / 'linear_model.mat'}: cannot write (No space left on device)"), err
    assert sorted(os.listdir(out)) == []


def test_all_or_nothing_renames_only_when_every_file_is_written(tmp_path):
    """Inside all_or_nothing() nothing appears until the block ends; an exception in the block
    leaves no destination and no temporary file (exact directory listings)."""
    with all_or_nothing():
        write_text_atomic(tmp_path / "a.txt", "a")
        assert [p for p in os.listdir(tmp_path) if not p.startswith(".")] == []
        write_text_atomic(tmp_path / "b.txt", "b")
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "b.txt"]
    (tmp_path / "a.txt").write_text("old")
    with pytest.raises(RuntimeError):
        with all_or_nothing():
            write_text_atomic(tmp_path / "a.txt", "new")
            raise RuntimeError("the second file failed")
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "b.txt"]
    assert (tmp_path / "a.txt").read_text() == "old"


@pytest.mark.skipif(os.getuid() == 0, reason="root writes into a read-only directory")
def test_read_only_directory_is_refused(tmp_path):
    """A directory without write permission is refused, naming it and the system's reason."""
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(OutputError, match="Permission denied"):
            check_output_dir(ro / "sub")
    finally:
        ro.chmod(0o755)


def test_unexpected_oserror_is_one_line(run_cli, tmp_path, monkeypatch):
    """An OSError that no check named (here from reading --input's CSV that vanished) is still one line
    with the path, exit status non-zero, never a traceback (issue 16 item 3: every OSError)."""
    csv = tmp_path / "signal.csv"
    status, _, err = run_cli(["response", "737", "--condition", "VI", "--input", f"elevator:csv={csv}",
                              "--duration", "5"])
    assert status in (1, 2) and err.count("\n") == 1 and str(csv) in err, err
