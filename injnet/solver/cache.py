"""The on-disk cache of compiled model libraries, shared by every process of the user.

A library is stored as ``<key>.so`` (``.dll`` on Windows) in the cache folder (``RunConfig.cache``:
the user's cache folder, or ``INJNET_CACHE``). The key is a hash of everything the machine code
depends on (``key``). Processes that need the same library at the same time (sweep workers)
build it once: the first takes a lock for that key, builds in a private folder and renames the
finished library into place (an atomic step: a reader never sees half a file); the others wait
for the lock and find it there.

A library is machine code that runs in the process that loads it, so nothing is loaded
unverified (``verified``), the way ssh treats its keys:

- the folder must belong to the user (or root) and be writable by no one else (group-writable
  only when the group is the user's private group); otherwise it is not used, said in one
  line, and the libraries are compiled into a private folder of the process (``usable``);
- each library must be a regular file of the user's, writable by no one else, and match the
  SHA-256 digest that the process that built it wrote beside it (``<key>.sha256``): a library
  cut short by a full disk, changed by a stray write, or put there by hand is not loaded; it
  is removed and built again (``building``).

A kept model (``<key>.model``, ``built``) is read with pickle, which runs code as loading a
library does, so it is verified the same way (its digest ``<key>.model.sha256``) before it is
read.
"""

from __future__ import annotations

import atexit
import hashlib
import logging
import os
import shutil
import stat
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import BinaryIO

import filelock

SUFFIX = ".dll" if sys.platform == "win32" else ".so"
DIGEST = ".sha256"
#: the built models and the starts kept beside the libraries (``built``, ``kept_starts``), and
#: their files being written
MODEL_SUFFIX, START_SUFFIX, PARTIAL_SUFFIX = ".model", ".start", ".part"
LOCK_TIMEOUT = 1800.0  # [s] longest wait for another process's compile of the same library

log = logging.getLogger("injnet")
#: the private folder used instead of each refused cache folder, by that folder (this process)
_PRIVATE: dict[str, Path] = {}


def key(*parts: str | bytes) -> str:
    """A hex digest of ``parts`` (each length-prefixed, so no two sequences collide)."""
    digest = hashlib.sha256()
    for part in parts:
        data = part.encode() if isinstance(part, str) else part
        digest.update(len(data).to_bytes(8, "little"))
        digest.update(data)
    return digest.hexdigest()[:32]


def untrusted(info: os.stat_result) -> str | None:
    """Why a file or folder with this ``lstat``/``stat`` may hold code that another user
    wrote ("owned by user 1001", "writable by others"), or None when only the user (or root)
    can have written it. Windows: None (no POSIX modes)."""
    if not hasattr(os, "geteuid"):
        return None
    me = os.geteuid()
    if info.st_uid not in (me, 0):
        return f"owned by user {info.st_uid}"
    if info.st_mode & stat.S_IWOTH:
        return f"writable by others (mode {stat.S_IMODE(info.st_mode):o})"
    if info.st_mode & stat.S_IWGRP and not _private_group(info.st_gid, me):
        return f"writable by its group (mode {stat.S_IMODE(info.st_mode):o})"
    return None


def _private_group(gid: int, uid: int) -> bool:
    """Whether ``gid`` is the user's own group (named as the user, no other member): what a
    umask of 002 with user private groups makes every folder writable by."""
    try:
        import grp
        import pwd

        user, group = pwd.getpwuid(uid), grp.getgrgid(gid)
    except (ImportError, KeyError):
        return False
    return group.gr_name == user.pw_name and all(m == user.pw_name for m in group.gr_mem)


def usable(given: Path) -> Path:
    """The folder libraries are kept in: the cache folder ``given`` (made, private, when
    missing) if it is safe, else a private folder of this process, said once on the log."""
    if str(given) in _PRIVATE:
        return _PRIVATE[str(given)]
    try:
        given.parent.mkdir(parents=True, exist_ok=True)
        with suppress(FileExistsError):
            given.mkdir(mode=0o700)
        info = os.stat(given)
        why = "not a folder" if not stat.S_ISDIR(info.st_mode) else untrusted(info)
    except OSError as err:
        why = f"cannot be made ({err.strerror or err})"
    if why is None:
        return given
    private = Path(tempfile.mkdtemp(prefix="injnet-cache-"))
    atexit.register(shutil.rmtree, private, ignore_errors=True)
    _PRIVATE[str(given)] = private
    log.warning("the compiled-code cache %s is %s: not used; models are compiled into the "
                "private folder %s for this run (make the cache the user's own: chmod go-w, or "
                "set INJNET_CACHE to another folder)", given, why, private)
    return private


def library(folder: Path, name: str, suffix: str = SUFFIX) -> Path:
    """The path of the library with key ``name`` in the usable ``folder`` (or with ``suffix``
    MODEL_SUFFIX, of the kept model; it may not exist yet)."""
    return folder / f"{name}{suffix}"


def _digest_of(path: Path) -> Path:
    """``<key>.sha256`` beside a library, ``<key>.model.sha256`` beside a kept model."""
    if path.name.endswith(SUFFIX):
        return path.with_name(path.name[: -len(SUFFIX)] + DIGEST)
    return path.with_name(path.name + DIGEST)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def problem(folder: Path, name: str, suffix: str = SUFFIX) -> str | None:
    """Why the library ``name`` (or with ``suffix`` MODEL_SUFFIX, the kept model) may not be
    loaded ("missing" when it is not there), or None."""
    path = library(folder, name, suffix)
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return "missing"
    except OSError as err:
        return f"cannot be read ({err.strerror or err})"
    if not stat.S_ISREG(info.st_mode):
        return "not a regular file"
    why = untrusted(info)
    if why:
        return why
    try:
        written = _digest_of(path)
        if not stat.S_ISREG(os.lstat(written).st_mode) or untrusted(os.lstat(written)):
            return "its digest is not a regular file of the user's"
        expected = written.read_text(encoding="ascii", errors="replace").split()
        if not expected:
            return "its digest file is empty"
        if expected[0] != _sha256(path):
            return "damaged: its contents do not match the digest written when it was built"
    except FileNotFoundError:
        return "without the digest written when it was built"
    except OSError as err:
        return f"cannot be read ({err.strerror or err})"
    return None


def verified(folder: Path, name: str, suffix: str = SUFFIX) -> Path | None:
    """The library with key ``name`` in ``folder`` (or with ``suffix`` MODEL_SUFFIX, the kept
    model) if it may be loaded (module docstring), else None."""
    return library(folder, name, suffix) if problem(folder, name, suffix) is None else None


@contextmanager
def building(folder: Path, name: str, label: str = "the model") -> Iterator[Path | None]:
    """Hold the lock of library ``name``; yields a private folder to build in, or None when
    a verified library is there (another process built it while this one waited). A library
    that fails its checks is removed first, said in one line naming ``label``."""
    with filelock.FileLock(str(folder / f"{name}.lock"), timeout=LOCK_TIMEOUT):
        why = problem(folder, name)
        if why is None:
            yield None
            return
        if why != "missing":
            log.warning("the compiled %s in the cache is %s: not loaded, compiled again", label,
                        why)
            for path in (library(folder, name), _digest_of(library(folder, name))):
                with suppress(FileNotFoundError):
                    path.unlink()
        work = Path(tempfile.mkdtemp(prefix=f"{name}.", suffix=".build", dir=folder))
        try:
            yield work
        finally:
            shutil.rmtree(work, ignore_errors=True)


def install(built: Path, folder: Path, name: str, suffix: str = SUFFIX) -> Path:
    """Move a finished library (or kept model) into place under its key, atomically, its
    digest written beside it first (a reader that finds the file finds its digest)."""
    target = library(folder, name, suffix)
    os.chmod(built, 0o700)
    digest = built.with_name(built.name + ".digest" + PARTIAL_SUFFIX)
    digest.write_text(f"{_sha256(built)}  {target.name}\n", encoding="ascii")
    os.chmod(digest, 0o600)
    os.replace(digest, _digest_of(target))
    os.replace(built, target)
    return target


@contextmanager
def keep(folder: Path, name: str, suffix: str) -> Iterator[BinaryIO]:
    """A file to write what is kept under key ``name`` with ``suffix`` (a built model, a start)
    into: written under a temporary name in ``folder`` and put in place with its digest
    (``install``) once the block ends without an error."""
    handle, temporary = tempfile.mkstemp(prefix=name, suffix=PARTIAL_SUFFIX, dir=folder)
    with os.fdopen(handle, "wb") as file:
        yield file
    install(Path(temporary), folder, name, suffix)


def entries(folder: Path, suffix: str = SUFFIX) -> list[Path]:
    """The libraries (or with ``suffix`` MODEL_SUFFIX, the kept models) in the cache
    ``folder``."""
    return sorted(folder.glob(f"*{suffix}")) if folder.is_dir() else []


def clear(folder: Path) -> tuple[int, int]:
    """Remove every library, kept model and start, digest, lock and unfinished build; returns
    (libraries, bytes) removed (the bytes of the models and starts included).

    A process that has a library loaded keeps using it (the file is unlinked, not changed).
    """
    count = size = 0
    if not folder.is_dir():
        return 0, 0
    for path in folder.iterdir():
        if path.suffix in (SUFFIX, MODEL_SUFFIX, START_SUFFIX):
            count += path.suffix == SUFFIX
            size += path.lstat().st_size
        if path.is_dir() and not path.is_symlink() and path.suffix == ".build":
            shutil.rmtree(path, ignore_errors=True)
        elif path.suffix in (SUFFIX, MODEL_SUFFIX, START_SUFFIX, DIGEST, PARTIAL_SUFFIX,
                             ".lock"):
            path.unlink(missing_ok=True)
    return count, size
