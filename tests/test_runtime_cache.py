"""The verified runtime cache: tampered, truncated or planted entries, permissions, killed builds.

Source: issue 16 items 1-2 (a ``<input port="5137"/>`` inserted in the cached 737.xml made
JSBSim listen on 0.0.0.0:5137; a changed Ixx silently changed the roll mode; a truncated
XML or manifest failed every later run; a killed build left its temporary directory;
the cache root followed the umask). The reference for "the same A" is a linearization
from a clean cache in a fresh session (DESIGN.md: bit-for-bit needs the same evaluation
sequence from a fresh session).
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from jsblin.aircraft import build_runtime, named_condition, resolve_config
from jsblin.errors import CacheError
from jsblin.runtime_cache import MANIFEST


@pytest.fixture
def cache(tmp_path, monkeypatch):
    path = tmp_path / "cache"
    monkeypatch.setenv("JSBLIN_CACHE", str(path))
    return path


def _runtime(condition="VI"):
    config, root = resolve_config("737")
    return build_runtime(config, root, named_condition(config, condition), "off")


def _top_xml(rt) -> Path:
    return Path(rt.root) / "aircraft" / rt.model / f"{rt.model}.xml"


def _listening_ports() -> set[int]:
    """TCP ports this process listens on: its socket inodes (/proc/self/fd) looked up in
    /proc/net/tcp{,6} in state 0A (LISTEN)."""
    inodes = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:
                ports.add(int(f[1].rsplit(":", 1)[1], 16))
    return ports


def _linearized_a(condition="VI") -> np.ndarray:
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("737")
    session = Session(config, root, named_condition(config, condition), "off")
    return np.array(linearize(session, trim(session)).A)


def test_tampered_entry_is_rebuilt_opens_no_socket_and_gives_the_same_a(cache, capfd):
    """A socket and a changed Ixx planted in the cached 737.xml (issue 16 item 1): the next session
    says so in one line, rebuilds the entry, listens on no port and linearizes to the clean
    cache's A exactly (np.array_equal, fresh sessions)."""
    clean_a = _linearized_a()
    rt = _runtime()
    xml = _top_xml(rt)
    text = xml.read_text()
    assert "<ixx" in text and 'port="5137"' not in text
    head, tail = text.split("<ixx", 1)
    attrs, rest = tail.split(">", 1)
    tampered = head + "<ixx" + attrs + "> 1.0 <" + rest.split("<", 1)[1]
    tampered = tampered.replace("</fdm_config>", '<input port="5137"/>\n</fdm_config>')
    assert tampered != text
    xml.write_text(tampered)
    capfd.readouterr()
    again_a = _linearized_a()
    err = capfd.readouterr().err
    lines = [ln for ln in err.splitlines() if "runtime cache" in ln]
    assert len(lines) == 1 and "changed since it was built" in lines[0] and "rebuilding" in lines[0], err
    assert xml.read_text() == text
    assert 5137 not in _listening_ports()
    assert np.array_equal(clean_a, again_a)


def test_planted_socket_with_a_matching_manifest_is_still_refused(cache, capfd):
    """Even when the manifest's hash is updated to match (a same-user edit), the load-time check
    finds the top-level <input> and rebuilds the entry without it (issue 16 item 1: stripped
    again at load whatever the cache holds)."""
    import hashlib

    rt = _runtime()
    xml = _top_xml(rt)
    xml.write_text(xml.read_text().replace("</fdm_config>", '<input port="5137"/>\n</fdm_config>'))
    manifest = Path(rt.root) / MANIFEST
    doc = json.loads(manifest.read_text())
    rel = xml.relative_to(rt.root).as_posix()
    doc["files"][rel] = "sha256:" + hashlib.sha256(xml.read_bytes()).hexdigest()
    manifest.write_text(json.dumps(doc))
    capfd.readouterr()
    rt2 = _runtime()
    assert "top-level <input>" in capfd.readouterr().err
    assert 'port="5137"' not in _top_xml(rt2).read_text()


@pytest.mark.parametrize("damage", ["truncate-xml", "truncate-manifest", "delete-xml", "add-file", "relink"])
def test_broken_entry_is_rebuilt_and_the_run_succeeds(cache, damage, run_cli):
    """Truncated, missing, added or re-linked files and a truncated manifest (issue 16 item 2):
    `jsblin trim` exits 0 with one stderr line naming the entry, and the entry is whole again
    (its XML byte-identical to the clean build)."""
    rt = _runtime()
    xml = _top_xml(rt)
    clean = xml.read_bytes()
    if damage == "truncate-xml":
        xml.write_bytes(clean[: len(clean) // 2])
    elif damage == "truncate-manifest":
        m = Path(rt.root) / MANIFEST
        m.write_text(m.read_text()[:40])
    elif damage == "delete-xml":
        xml.unlink()
    elif damage == "add-file":
        (xml.parent / "planted.xml").write_text("<system/>")
    else:
        link = next(p for p in xml.parent.iterdir() if p.is_symlink())
        link.unlink()
        link.symlink_to("/etc")
    status, out, err = run_cli(["trim", "737", "--condition", "VI"])
    assert status == 0, err
    lines = [ln for ln in err.splitlines() if "runtime cache" in ln]
    assert len(lines) == 1 and str(rt.root) in lines[0], err
    assert xml.read_bytes() == clean
    assert not (xml.parent / "planted.xml").exists()


def test_cache_directories_are_created_0700_under_any_umask(cache):
    """Under umask 000 the cache root, runtime/ and the entry are created 0700 and the entry's files 0600
    (issue 16 item 1: the root followed the umask, 0777)."""
    old = os.umask(0)
    try:
        rt = _runtime()
    finally:
        os.umask(old)
    for path in (cache, cache / "runtime", Path(rt.root)):
        assert stat.S_IMODE(os.stat(path).st_mode) == 0o700, path
    assert stat.S_IMODE(os.stat(_top_xml(rt)).st_mode) == 0o600
    assert stat.S_IMODE(os.stat(Path(rt.root) / MANIFEST).st_mode) == 0o600


@pytest.mark.parametrize("where", ["root", "entry"])
def test_writable_by_others_is_refused_in_one_line(cache, where, run_cli):
    """A world-writable cache root or entry is refused with its path and why, exit 1, no traceback
    (issue 16 item 1: another user could plant the entry)."""
    rt = _runtime()
    target = cache if where == "root" else Path(rt.root)
    os.chmod(target, 0o777)
    status, out, err = run_cli(["trim", "737", "--condition", "VI"])
    assert status == 1
    assert err.count("\n") == 1 and str(target) in err and "writable by group and others" in err, err
    with pytest.raises(CacheError):
        _runtime()


@pytest.mark.skipif(os.getuid() != 0, reason="needs root to give a file to another user")
def test_entry_owned_by_another_user_is_refused(cache):
    """An entry (or a file in it) owned by another uid is refused, naming the owner (issue 16 item 1)."""
    rt = _runtime()
    os.chown(_top_xml(rt), 4321, 4321)
    with pytest.raises(CacheError, match="owned by uid 4321"):
        _runtime()


_KILLED_BUILD = """
import sys, time
import jsblin.runtime_cache as rc
from jsblin.aircraft import build_runtime, named_condition, resolve_config

real = rc.tempfile.mkdtemp

def stuck(*a, **k):
    path = real(*a, **k)
    print(path, flush=True)
    time.sleep(120)  # killed here, inside the build

rc.tempfile.mkdtemp = stuck
config, root = resolve_config("737")
build_runtime(config, root, named_condition(config, "IV"), "on")
"""


def test_killed_build_leaves_no_temporary_entry(cache):
    """A real build killed with SIGKILL inside its temporary directory (issue 16 item 2) leaves that
    directory; the next build removes it and keeps a live process's temporary entry, and the cache then
    holds exactly the entries built."""
    rt = _runtime()  # makes the cache
    runtime = cache / "runtime"
    child = subprocess.Popen([sys.executable, "-c", _KILLED_BUILD], stdout=subprocess.PIPE, text=True,
                             env={**os.environ, "JSBLIN_CACHE": str(cache)})
    try:
        dead_dir = Path(child.stdout.readline().strip())
        assert dead_dir.parent == runtime and dead_dir.is_dir(), dead_dir
    finally:
        child.kill()
        child.wait()
        child.stdout.close()
    live_dir = runtime / f".{'0' * 24}.{os.getpid()}.live"
    live_dir.mkdir()
    rt_iv = _runtime("IV")
    assert not dead_dir.exists() and live_dir.is_dir()
    assert sorted(p.name for p in runtime.iterdir() if not p.name.startswith(".")) == sorted(
        {Path(rt.root).name, Path(rt_iv.root).name})
