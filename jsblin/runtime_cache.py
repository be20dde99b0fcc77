"""The verified cache of runtime copies: entries jsblin built, checked at every load.

A runtime copy (:func:`jsblin.aircraft.build_runtime`) is a directory
``cache_dir()/runtime/<key>`` keyed by the content of what it was built from. The cache
trusts nothing it finds there:

- Every entry has a manifest (``jsblin-runtime.json``) that records the spec it was built
  for and, for every file, directory and link it holds, its SHA-256, ``"dir"`` or its
  link target. :func:`load_entry` checks all of it, and that the model's top file has no
  top-level ``<input>`` or ``<output>`` (a socket JSBSim would open), before it hands the
  entry out. An entry that fails (a file changed, missing or added, an unreadable
  manifest, a planted socket) is rebuilt from the source, with one line on stderr.
- The cache root, ``runtime/`` and every entry must belong to the user and be writable
  by nobody else; jsblin creates its directories 0700 and refuses (one line: where and
  why) a directory another user could have planted files in.
- An entry is built in a temporary directory ``.<key>.<pid>.<random>`` and renamed into
  place, so a reader never sees half an entry; a temporary directory whose process is
  gone (a killed build) is removed by the next build or load.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from jsblin.errors import CacheError

__all__ = ["CACHE_ENV", "MANIFEST", "CacheEntry", "cache_dir", "load_entry", "store_entry", "check_entry"]

CACHE_ENV = "JSBLIN_CACHE"
MANIFEST = "jsblin-runtime.json"
_STALE_AGE_S = 24 * 3600.0  # a temporary entry this old is dead even if its pid was reused


@dataclass(frozen=True)
class CacheEntry:
    """One verified runtime copy.

    Attributes
    ----------
    root : pathlib.Path
        The entry's directory (a JSBSim root).
    patch : dict
        What the build changed (JSON-ready), as its manifest records it.
    """

    root: Path
    patch: dict


def cache_dir() -> Path:
    """Where runtime copies are kept: ``$JSBLIN_CACHE``, else ``$XDG_CACHE_HOME/jsblin`` or
    ``~/.cache/jsblin``."""
    base = os.environ.get(CACHE_ENV)
    if base:
        return Path(base).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "jsblin"


def _refuse(path: Path, why: str) -> CacheError:
    return CacheError(f"runtime cache {path}: {why}; jsblin uses only a cache directory the user owns "
                      f"and nobody else can write (fix it with chmod go-w, or set {CACHE_ENV})")


def _check_owned(path: Path, st: os.stat_result) -> None:
    if st.st_uid != os.getuid():
        raise _refuse(path, f"owned by uid {st.st_uid}, not by this user (uid {os.getuid()})")
    if not stat.S_ISLNK(st.st_mode) and st.st_mode & 0o022:
        raise _refuse(path, f"writable by {'group and others' if st.st_mode & 0o022 == 0o022 else 'group' if st.st_mode & 0o020 else 'others'} "
                            f"(mode {stat.S_IMODE(st.st_mode):04o})")


def _private_dir(path: Path, *, follow: bool) -> Path:
    """Create ``path`` (and missing parents) 0700, then check it is the user's alone."""
    missing = []
    p = path
    while not os.path.lexists(p):
        missing.append(p)
        if p.parent == p:
            break
        p = p.parent
    for p in reversed(missing):
        try:
            os.mkdir(p, 0o700)
        except FileExistsError:
            continue  # another process made it
        except OSError as exc:
            raise CacheError(f"runtime cache {p}: cannot be created ({exc.strerror})") from None
        os.chmod(p, 0o700)  # the umask may have taken bits off, never put them on: be exact
    try:
        st = os.stat(path) if follow else os.lstat(path)
    except OSError as exc:
        raise CacheError(f"runtime cache {path}: {exc.strerror}") from None
    if not stat.S_ISDIR(st.st_mode):
        raise _refuse(path, "not a directory")
    _check_owned(path, st)
    return path


def _runtime_dir() -> Path:
    root = _private_dir(cache_dir(), follow=True)  # the root itself may be a link the user made
    return _private_dir(root / "runtime", follow=False)


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 16), b""):
            h.update(block)
    return h.hexdigest()


def _inventory(entry: Path) -> dict[str, str]:
    """Every item under ``entry`` except the manifest: ``"dir"``, ``"link:TARGET"`` or
    ``"sha256:HEX"``, by path relative to ``entry`` (links are not followed)."""
    items: dict[str, str] = {}
    for dirpath, dirnames, filenames in os.walk(entry, followlinks=False):
        base = Path(dirpath)
        for name in dirnames + filenames:
            path = base / name
            rel = path.relative_to(entry).as_posix()
            if rel == MANIFEST:
                continue
            st = os.lstat(path)
            _check_owned(path, st)
            if stat.S_ISLNK(st.st_mode):
                items[rel] = "link:" + os.readlink(path)
            elif stat.S_ISDIR(st.st_mode):
                items[rel] = "dir"
            elif stat.S_ISREG(st.st_mode):
                items[rel] = "sha256:" + _sha256(path)
            else:
                items[rel] = "other"
    return items


def _sockets(xml_path: Path) -> list[str]:
    top = ET.parse(xml_path).getroot()
    return [f"<{e.tag}>" for tag in ("input", "output") for e in top.findall(tag)]


def check_entry(entry: Path, spec: dict, top_xml: str) -> tuple[dict | None, str]:
    """``(patch, "")`` when ``entry`` is whole and what ``spec`` asks for, else ``(None, why)``.

    Raises :class:`~jsblin.errors.CacheError` when an item belongs to another user or is
    writable by others (a rebuild cannot make such an entry trustworthy).
    """
    st = os.lstat(entry)
    if not stat.S_ISDIR(st.st_mode):
        return None, "not a directory"
    _check_owned(entry, st)
    try:
        doc = json.loads((entry / MANIFEST).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None, "no manifest"
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return None, f"unreadable manifest ({type(exc).__name__})"
    if not (isinstance(doc, dict) and isinstance(doc.get("files"), dict) and isinstance(doc.get("patch"), dict)):
        return None, "manifest without files or patch"
    if doc.get("spec") != spec:
        return None, "manifest for another build"
    try:
        found = _inventory(entry)
    except CacheError:
        raise
    except OSError as exc:
        return None, f"unreadable ({exc.strerror})"
    recorded = doc["files"]
    for rel in sorted(set(recorded) | set(found)):
        if rel not in found:
            return None, f"{rel} missing"
        if rel not in recorded:
            return None, f"{rel} not built by jsblin"
        if found[rel] != recorded[rel]:
            return None, f"{rel} changed since it was built"
    try:
        planted = _sockets(entry / top_xml)
    except (OSError, ET.ParseError) as exc:
        return None, f"{top_xml} unreadable ({exc})"
    if planted:
        return None, f"{top_xml} has top-level {', '.join(planted)}"
    return doc["patch"], ""


def load_entry(key: str, spec: dict, top_xml: str) -> CacheEntry | None:
    """The verified entry ``key`` built for ``spec``, or None when it must be (re)built.

    ``top_xml`` is the model's top file relative to the entry (``aircraft/737/737.xml``).
    An entry that exists but fails :func:`check_entry` is reported on stderr in one line
    and left for :func:`store_entry` to replace.
    """
    runtime = _runtime_dir()
    _clean_stale(runtime)
    entry = runtime / key
    if not os.path.lexists(entry):
        return None
    patch, why = check_entry(entry, spec, top_xml)
    if patch is None:
        print(f"jsblin: runtime cache entry {entry} failed its check ({why}); rebuilding it", file=sys.stderr)
        return None
    return CacheEntry(entry, patch)


def store_entry(key: str, spec: dict, top_xml: str, fill: Callable[[Path], dict]) -> CacheEntry:
    """Build entry ``key``: ``fill(tmp)`` writes the copy into a fresh directory and returns the
    patch; the manifest is recorded and the directory renamed into place (replacing an entry
    that fails its check; keeping one another process put there first)."""
    runtime = _runtime_dir()
    _clean_stale(runtime)
    dest = runtime / key
    tmp = Path(tempfile.mkdtemp(prefix=f".{key}.{os.getpid()}.", dir=runtime))
    try:
        patch = fill(tmp)
        _make_private(tmp)
        doc = {"spec": spec, "patch": patch, "files": _inventory(tmp)}
        (tmp / MANIFEST).write_text(json.dumps(doc, indent=1), encoding="utf-8")
        os.chmod(tmp / MANIFEST, 0o600)
        for _ in range(3):
            try:
                os.rename(tmp, dest)
                return CacheEntry(dest, patch)
            except OSError:
                if not os.path.lexists(dest):
                    raise
            # Something is there: another process's identical copy, or the bad entry.
            done, _why = check_entry(dest, spec, top_xml)
            if done is not None:
                shutil.rmtree(tmp, ignore_errors=True)
                return CacheEntry(dest, done)
            trash = Path(tempfile.mkdtemp(prefix=f".{key}.{os.getpid()}.", dir=runtime))
            try:
                os.rename(dest, trash / "bad")
            except FileNotFoundError:
                pass  # another process moved it first
            shutil.rmtree(trash, ignore_errors=True)
        raise CacheError(f"runtime cache {dest}: could not be replaced (other processes keep writing it)")
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _make_private(tmp: Path) -> None:
    """Directories 0700 and files 0600 whatever the umask was when ``fill`` wrote them."""
    for dirpath, dirnames, filenames in os.walk(tmp, followlinks=False):
        for name in dirnames + filenames:
            path = os.path.join(dirpath, name)
            st = os.lstat(path)
            if not stat.S_ISLNK(st.st_mode):
                os.chmod(path, 0o700 if stat.S_ISDIR(st.st_mode) else 0o600)


def _clean_stale(runtime: Path) -> None:
    """Remove temporary entries (``.<key>.<pid>.*``) whose building process is gone."""
    now = time.time()
    try:
        names = os.listdir(runtime)
    except OSError:
        return
    for name in names:
        if not name.startswith("."):
            continue
        parts = name.split(".")
        pid = int(parts[2]) if len(parts) >= 4 and parts[2].isdigit() else None
        path = runtime / name
        try:
            old = now - os.lstat(path).st_mtime > _STALE_AGE_S
        except OSError:
            continue
        if old or pid is None or not _alive(pid):
            shutil.rmtree(path, ignore_errors=True)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
