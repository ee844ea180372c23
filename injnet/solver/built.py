"""Built models kept on disk, by the structure of their circuit: a warm process loads the DAE
(and the scaled DAE made from it) instead of building the symbolic model again.

Building a model (``compile_circuit``: components' equations, index reduction, the flat DAE,
then its scaled form) takes seconds for an injector and half a minute for a four-cylinder
system; loading it takes a fraction of that. What a model is made of besides the numbers bound
late is the circuit's ``structure()`` (the key ``CompiledCircuits`` already keeps compiled
circuits by in a process) and the code that builds it: the key of a kept model hashes the
structure, every source file of injnet (compiler, components, the fluid laws), the source
files of the plug-in classes the circuit uses, and the CasADi and Python versions, so a
change of any of them builds anew and nothing stale is loaded.

A loaded model takes the numbers of the circuit it is loaded for (``p_default``, the run
settings): it is then the model ``compile_circuit`` would build, symbol for symbol (the
expressions are CasADi's own serialization, kept in one stream so that shared symbols stay
shared). Only models whose build took longer than ``KEEP_AFTER`` are stored (a small
circuit builds faster than it loads); a file that cannot be read or written is built or left
out, said on the configuration's logger. The files are ``<key>.model`` in the cache folder of
the compiled libraries (``RunConfig.cache``), written atomically with their digest beside
them, and read with pickle only once verified as a library is (``cache.verified``: a regular
file of the user's, in a folder only the user can write, matching its digest): unpickling runs
code, so a file this user's processes did not write is never read.
"""

from __future__ import annotations

import functools
import logging
import pickle
import sys
import time
from pathlib import Path

import casadi as ca

from ..compiler.model import Model
from ..core.circuit import Circuit
from . import cache
from .config import RunConfig
from .scaled import ScaledDae

FORMAT = "2"  # bumped when what is stored changes (2: Model in compiler.model)
#: [s] a model whose build (DAE and scaled DAE) took less than this is not stored
KEEP_AFTER = 0.5


def model(circuit: Circuit, config: RunConfig) -> Model:
    """The model of ``circuit``: loaded from the cache folder when it was built before (by any
    process), else built (and stored when that took long), with its scaled DAE made."""
    log = logging.getLogger(config.log)
    folder, name = cache.usable(config.cache), key(circuit)
    path = cache.library(folder, name, cache.MODEL_SUFFIX)
    why = cache.problem(folder, name, cache.MODEL_SUFFIX)  # its digest read once
    if why is None:
        try:
            with path.open("rb") as file, ca.global_unpickle_context():
                found = pickle.load(file)
            return _rebased(found, circuit)
        except Exception as err:  # noqa: BLE001  (a file of an older CasADi: build anew)
            log.warning("the kept model %s cannot be read (%s): it is built anew",
                        path.name, type(err).__name__)
    elif why != "missing":
        log.warning("the kept model %s is not verified (%s): it is built anew", path.name, why)
    # the compiler (with its graph and sparse-matrix libraries) is imported only to build:
    # a process that loads its model never needs it
    from ..compiler.dae import compile_circuit

    began = time.perf_counter()
    built = compile_circuit(circuit)
    ScaledDae(built).identity()  # made once per model and kept with it (the library's key)
    if time.perf_counter() - began >= KEEP_AFTER:
        _store(built, folder, name, log)
    return built


def key(circuit: Circuit) -> str:
    """The key of ``circuit``'s model: its structure and the code that builds it."""
    return cache.key(FORMAT, ca.__version__, sys.version, code_digest(), *_plugin_code(circuit),
                     repr(circuit.structure()))


def _rebased(found: Model, circuit: Circuit) -> Model:
    """The kept model with the numbers of ``circuit`` (same structure, other values)."""
    values = {k: v for k, v in circuit.late_bound_values().items() if k in found.p_names}
    found.p_default = found.parameter_values(values)
    found.settings = dict(circuit.settings)
    return found


def _store(built: Model, folder: Path, name: str, log: logging.Logger) -> None:
    try:
        with cache.keep(folder, name, cache.MODEL_SUFFIX) as file, ca.global_pickle_context():
            pickle.dump(built, file, protocol=pickle.HIGHEST_PROTOCOL)
    except (OSError, RuntimeError, pickle.PicklingError) as err:
        log.warning("the model %s is not kept (%s)", built.name, type(err).__name__)


@functools.cache
def code_digest() -> str:
    """A digest of every source file of injnet (with its component library)."""
    roots = [Path(__file__).resolve().parents[1]]  # the injnet package, found without importing it
    roots += [Path(p) for p in getattr(sys.modules.get("injnet.components"), "__path__", [])]
    files = sorted({f.resolve() for root in roots for f in root.rglob("*.py")})
    return cache.key(*(f.read_bytes() for f in files))


def _plugin_code(circuit: Circuit) -> list[bytes]:
    """The source files of the circuit's component and fluid classes outside injnet."""
    classes = {type(c) for c in circuit.components.values()} | {type(circuit.fluid)}
    files = {getattr(sys.modules.get(k.__module__), "__file__", None)
             for cls in classes for k in cls.__mro__ if not k.__module__.startswith("injnet")}
    return [Path(f).read_bytes() for f in sorted(f for f in files if f and Path(f).is_file())]
