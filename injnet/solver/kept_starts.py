"""Starts kept by the numbers they take: the most recent in memory, every one on disk.

A start mode's solve at t = 0 (a static relaxation, an operating point) costs a fifth of an
injector event and is the same every time the same model starts from the same numbers
(``start._FrozenInputs``): a warm process reads it instead of solving it again. A kept start
is the solve's arrays, bit for bit, in numpy's own format (read without pickle: loading one
runs no code), as ``<key>.start`` in the cache folder of the compiled libraries
(``RunConfig.cache``), written atomically with its digest beside it and read only once
verified as a library is (``cache.verified``).

The key hashes the model (its residual and output map, ``ScaledDae.identity``), the start
mode, the source files of injnet that compute it (``built.code_digest``), the CasADi and numpy
versions and the numbers the solve takes, so that no change of any of them reads a stale
start. A file that cannot be read or written is solved again or left out, said on the
configuration's logger.
"""

from __future__ import annotations

import functools
import logging
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

from . import cache
from .built import code_digest
from .recent import Recent
from .scaled import ScaledDae

FORMAT = "1"  # bumped when what is stored changes
SUFFIX = cache.START_SUFFIX


class KeptStarts:
    """The starts of one model in one mode: ``get`` and ``put`` a tuple of arrays by the
    solve's key (``_FrozenInputs.key``), the ``size`` most recent in memory; with a
    ``folder``, every one on disk too, under names hashed with what ``prefix()`` returns
    (``on_disk``)."""

    def __init__(self, size: int, folder: Path | None = None,
                 prefix: Callable[[], str] | None = None,
                 log: logging.Logger | None = None) -> None:
        self._memory: Recent[bytes, tuple[np.ndarray, ...]] = Recent(size)
        self._folder, self._prefix_of = folder, prefix
        self._log = log or logging.getLogger("injnet")

    @functools.cached_property
    def _prefix(self) -> str:
        """The start of every name, worked out when a start is first looked for on disk (a
        mode that never solves never hashes the model)."""
        return self._prefix_of() if self._prefix_of is not None else ""

    def get(self, key: bytes) -> tuple[np.ndarray, ...] | None:
        found = self._memory.get(key)
        if found is None and self._folder is not None:
            found = self._read(cache.key(self._prefix, key))
            if found is not None:
                self._memory.put(key, found)
        return found

    def put(self, key: bytes, arrays: tuple[np.ndarray, ...]) -> None:
        self._memory.put(key, arrays)
        if self._folder is not None:
            self._write(cache.key(self._prefix, key), arrays)

    def _read(self, name: str) -> tuple[np.ndarray, ...] | None:
        why = cache.problem(self._folder, name, SUFFIX)
        if why is not None:
            if why != "missing":
                self._log.warning("the kept start %s%s is not verified (%s): it is solved again",
                                  name, SUFFIX, why)
            return None
        try:
            with np.load(cache.library(self._folder, name, SUFFIX), allow_pickle=False) as file:
                return tuple(file[f"arr_{k}"] for k in range(len(file.files)))
        except (OSError, ValueError, KeyError) as err:
            self._log.warning("the kept start %s%s cannot be read (%s): it is solved again",
                              name, SUFFIX, type(err).__name__)
            return None

    def _write(self, name: str, arrays: tuple[np.ndarray, ...]) -> None:
        try:
            with cache.keep(self._folder, name, SUFFIX) as file:
                np.savez(file, *arrays)
        except OSError as err:
            self._log.warning("the start is not kept on disk (%s)", type(err).__name__)


def on_disk(dae: ScaledDae, mode: str, size: int, folder: Path, log: logging.Logger
            ) -> KeptStarts:
    """The starts of ``dae`` in ``mode``, kept in the cache ``folder`` (a usable one)."""
    return KeptStarts(size, folder, lambda: cache.key(FORMAT, mode, ca.__version__,
                                                      np.__version__, code_digest(),
                                                      *dae.identity()), log)
