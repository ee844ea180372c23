"""A model's Functions as machine code: C from CasADi, compiled once, kept in ``cache``.

What is compiled: the scaled residual, its Jacobian (the x and z blocks that IDAS's Newton
matrix needs) and the output map (``scaled.ScaledDae.machine_code``), each in its own
translation unit so that the C compiler works on them in parallel, linked into one shared
library and loaded as CasADi externals; every integrator of the model is built from them, and
finds in the library the residual and Jacobian in the form it calls (``daeF``, ``jacF``).
The key of the library is a hash of the Functions (their serialized expression graphs), the
CasADi version, the compiler and its flags, so any change of the equations compiles anew and
nothing stale is ever loaded.

The results are the same bits as in CasADi's virtual machine: the C code does the same IEEE
operations in the same order, and fused multiply-adds, which would round differently, are
switched off (``-ffp-contract=off``).

Optimisation levels (``levels``): -O1 makes a residual markedly faster than -O0 (-O2 adds
nothing measurable), but gcc's dominator optimisations and jump threading grow superlinearly on
CasADi's long straight-line code (every input read is a branch), so they are switched off: a
long pipe's residual then compiles an order of magnitude sooner and evaluates as fast. The
Jacobian, evaluated far less often than the residual, gains as much from -O1, but gcc's time
on it still grows faster than the code, so models whose residual exceeds ``JACOBIAN_O1_MAX``
instructions keep their Jacobian at -O0; the output map, evaluated once per output point,
follows the same rule. ``benchmarks/bench_compile_scaling.py`` measures both sides.

No compiler (``CC`` names none, and there is no ``cc``, ``gcc`` or ``clang``), a failed compile,
or compilation switched off (``RunConfig.machine_code`` False: ``INJNET_COMPILE=0``, the CLI's
``--no-compile``): the model runs in CasADi's virtual machine, with one line saying so on the
configuration's logger.
"""

from __future__ import annotations

import logging
import os
import platform
import shlex
import shutil
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import casadi as ca

from . import cache
from .config import RunConfig

FORMAT = "3"  # bumped when the layout of the libraries changes (3: a digest beside each)
_O1 = ["-O1", "-fno-tree-dominator-opts", "-fno-thread-jumps"]
#: residuals up to this size have their Jacobian compiled at -O1 (the module docstring says
#: why): the four-cylinder system (20,800 instructions) compiles its Jacobian in 16 s instead
#: of 6 s, once, and evaluates it in 85 us instead of 203 us (its cycle 10 % sooner); the
#: eight-injector variant (40,500) would take 57 s instead of 14 s
JACOBIAN_O1_MAX = 25000
FLAGS = ["-fPIC", "-ffp-contract=off", "-fno-math-errno"]
#: below this many residual instructions a circuit starts in the virtual machine (its runs
#: are short there, and so is its compile), and is compiled once its runs have taken
#: ``DEFERRED_BUDGET`` seconds (a sweep, a study; ``Simulator``): a circuit run a few times
#: never waits for gcc, one run many times spends at most about twice the least it could
MIN_INSTRUCTIONS = 1000
DEFERRED_BUDGET = 0.3  # [s] of runs in the VM: about what a small circuit's compile costs
COMPILE_TIMEOUT = 1800.0  # [s]
PROGRESS_EVERY = 5.0  # [s] between the lines that say how far a compile is


class _CompileFailed(Exception):
    pass


def compiler() -> list[str] | None:
    """The C compiler command: ``CC`` (words split as a shell does), else cc, gcc or clang."""
    given = os.environ.get("CC")
    if given:
        words = shlex.split(given)
        found = shutil.which(words[0]) if words else None
        return [found, *words[1:]] if found else None
    for name in ("cc", "gcc", "clang"):
        found = shutil.which(name)
        if found:
            return [found]
    return None


def wanted(machine_code: bool | None, instructions: int) -> bool:
    """Whether to compile now: ``machine_code`` (``RunConfig.machine_code``) if it decides,
    else when the residual is large enough to pay at once (``MIN_INSTRUCTIONS``)."""
    return machine_code if machine_code is not None else instructions >= MIN_INSTRUCTIONS


def levels(residual_instructions: int) -> dict[str, list[str]]:
    """The optimisation flags of each unit for a residual of this size (module docstring)."""
    later = _O1 if residual_instructions <= JACOBIAN_O1_MAX else ["-O0"]
    return {"residual": _O1, "jacobian": later, "outputs": later}


class Library:
    """The compiled library of one model: its key in the ``cache`` and its Functions.

    ``identity`` is what the key hashes besides the CasADi version and the compiler: the
    serialized Functions (cheaper than the generated C, and as exact); ``flags`` each unit's
    optimisation flags (``levels``); ``label`` names the model on the log; ``config`` gives the
    cache folder and the logger.
    """

    def __init__(self, identity: list[str | bytes], flags: dict[str, list[str]], label: str,
                 config: RunConfig) -> None:
        self.flags, self.label, self.given = flags, label, config.cache
        self._log, self._notes = logging.getLogger(config.log), config.notes
        self.command = compiler()
        self.name: str | None = None
        self.path: Path | None = None  # the library loaded (verified), once it is
        if self.command is not None:
            stat = os.stat(self.command[0])
            self.name = cache.key(FORMAT, ca.__version__, platform.machine(),
                                  " ".join(self.command), f"{stat.st_size}:{stat.st_mtime_ns}",
                                  " ".join(FLAGS), repr(sorted(flags.items())), *identity)

    def ready(self) -> bool:
        """Whether the library is there (compiled before, by this process or another); it
        is verified when loaded."""
        return (self.name is not None
                and cache.library(cache.usable(self.given), self.name).exists())

    def _note(self, message: str, *args: object) -> None:
        if self._notes:
            self._log.info(message, *args)

    def load(self, names: dict[str, str], make: Callable[[], dict[str, list[ca.Function]]]
             ) -> dict[str, ca.Function] | None:
        """The Functions ``names`` ({"residual": "dae", ...}: unit and Function name) as
        externals from the library, compiled first from ``make()`` (the Functions of each
        unit, built only when no verified library is there: ``cache.verified``); None, with
        one line on the log, when that fails."""
        label = self.label
        if self.command is None or self.name is None:
            self._note("no C compiler found (set CC): %s runs in CasADi's virtual machine", label)
            return None
        try:
            folder = cache.usable(self.given)
            if cache.verified(folder, self.name) is None:
                with cache.building(folder, self.name, label) as work:
                    if work is not None:
                        started = time.perf_counter()
                        self._note("compiling %s to C (once; kept in %s) ...", label, folder)
                        cache.install(_build(self.command, make(), self.flags, work,
                                             lambda said: self._note("  ... %s: %s", label, said)),
                                      folder, self.name)
                        self._note("compiled %s in %.1f s", label, time.perf_counter() - started)
            self.path = cache.verified(folder, self.name)  # never load a file that was not checked
            if self.path is None:
                raise OSError("the library does not match its digest after it was built")
            return {unit: ca.external(function, str(self.path))
                    for unit, function in names.items()}
        except _CompileFailed as err:
            self._log.warning("compiling %s failed (%s): it runs in CasADi's virtual machine",
                              label, _first_line(err))
        except (OSError, RuntimeError, TimeoutError) as err:  # an unwritable cache, a bad library
            self._log.warning("the compiled %s cannot be used (%s): it runs in CasADi's virtual "
                              "machine", label, _first_line(err))
        return None


def _first_line(err: Exception) -> str:
    text = str(err).strip()
    return text.splitlines()[0] if text else type(err).__name__


def _build(command: list[str], units: dict[str, list[ca.Function]],
           flags: dict[str, list[str]], work: Path, progress: Callable[[str], None]) -> Path:
    """Generate one C file per unit, compile them side by side, link; the library's path.
    ``progress`` is told how far the compile is, every ``PROGRESS_EVERY`` seconds."""
    jobs = []
    for unit, functions in units.items():
        source = f"injnet_{unit}"  # also the prefix of the file's private helpers
        generator = ca.CodeGenerator(f"{source}.c")
        for function in functions:
            generator.add(function)
        generator.generate(str(work) + os.sep)
        jobs.append(subprocess.Popen(
            [*command, *flags[unit], *FLAGS, "-c", f"{source}.c", "-o", f"{source}.o"],
            cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))
    failures = []
    started = time.perf_counter()
    for job in jobs:
        said = None
        while said is None:  # a line of progress every PROGRESS_EVERY seconds of a long compile
            left = COMPILE_TIMEOUT - (time.perf_counter() - started)
            try:
                said, _ = job.communicate(timeout=max(min(PROGRESS_EVERY, left), 0.01))
            except subprocess.TimeoutExpired:
                if left <= PROGRESS_EVERY:
                    job.kill()
                    job.communicate()
                    said = f"no result after {COMPILE_TIMEOUT:.0f} s"
                else:
                    done = sum(j.poll() is not None for j in jobs)
                    progress(f"{done} of {len(jobs)} parts compiled, "
                             f"{time.perf_counter() - started:.0f} s")
        if job.returncode:
            failures.append(said.strip() or f"exit code {job.returncode}")
    if failures:
        raise _CompileFailed(failures[0])
    built = work / f"model{cache.SUFFIX}"
    link = subprocess.run([*command, "-shared", *[f"injnet_{u}.o" for u in units], "-o", built.name],
                          cwd=work, capture_output=True, text=True, timeout=COMPILE_TIMEOUT)
    if link.returncode:
        raise _CompileFailed((link.stderr or link.stdout).strip() or "the link failed")
    return built
