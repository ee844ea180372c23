"""Starts kept on disk (``injnet.solver.kept_starts``): a second process (here a second
simulator on the same cache folder) reads the start the first one solved instead of solving it,
and runs to the same bits; other numbers at t = 0 are another start; a damaged file is solved
again and said; ``injnet cache --clear`` removes them.

And what a warm process of the CLI imports: with its model and start kept, neither the
compiler nor the graph and sparse-matrix libraries it builds with."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys

import pytest

import injnet
from injnet.solver import cache
from injnet.solver.simulate import Simulator
from injnet.solver.start import StaticStart
from injnet.solver.steady import OperatingPoint
from tests.conftest import ROOT, circuit
from tests.solver.test_codegen import same
from tests.solver.test_start_reuse import AREA, PUSHED, K

SOLVES = {"static": (StaticStart, "_settle"), "steady": (OperatingPoint, "solve")}


@pytest.fixture(scope="module")
def model():
    return injnet.compile_circuit(circuit(PUSHED))


def _run(model, folder, mode, **overrides) -> injnet.Results:
    """A run of a new simulator (what a new process has) on the cache ``folder``."""
    sim = Simulator(model, injnet.RunConfig(machine_code=False, cache=folder))
    return sim.run(1e-3, 1e-4, 1e-8, overrides, initialize=mode)


def _unsolvable(monkeypatch, mode: str) -> None:
    def refused(*args, **kwargs):
        raise AssertionError("the kept start was solved again")

    monkeypatch.setattr(*SOLVES[mode], refused)


@pytest.mark.parametrize("mode", SOLVES)
def test_a_new_simulator_reads_the_kept_start_and_gets_the_same_bits(model, tmp_path, mode,
                                                                      monkeypatch):
    first = _run(model, tmp_path, mode)
    assert len(cache.entries(tmp_path, cache.START_SUFFIX)) == 1
    # the start is the static balance p A = k x, solved once
    assert first["body.x"][0] == pytest.approx(10e6 * AREA / K, rel=1e-7)
    with monkeypatch.context() as patched:
        _unsolvable(patched, mode)
        again = _run(model, tmp_path, mode)
        assert same(first, again)
        later = _run(model, tmp_path, mode, **{"drive.t_start": 0.4e-3})  # the same t = 0
        with pytest.raises(AssertionError, match="solved again"):
            _run(model, tmp_path, mode, **{"rail.p": 14e6})  # other forces at t = 0
    higher = _run(model, tmp_path, mode, **{"rail.p": 14e6})
    assert higher["body.x"][0] == pytest.approx(14e6 * AREA / K, rel=1e-7)
    assert len(cache.entries(tmp_path, cache.START_SUFFIX)) == 2
    assert not same(first, later)  # the drive starts later: the same start, another run
    assert later["body.x"][0] == first["body.x"][0]


def test_a_damaged_start_is_solved_again_and_said(model, tmp_path, caplog):
    first = _run(model, tmp_path, "static")
    (path,) = cache.entries(tmp_path, cache.START_SUFFIX)
    path.write_bytes(path.read_bytes()[:-8] + bytes(8))  # the end of the file lost
    with caplog.at_level(logging.WARNING, logger="injnet"):
        again = _run(model, tmp_path, "static")
    assert same(first, again)
    assert "the kept start" in caplog.text and "damaged" in caplog.text
    name = path.name[: -len(cache.START_SUFFIX)]
    assert cache.verified(tmp_path, name, cache.START_SUFFIX) == path  # kept again


def test_clearing_the_cache_removes_the_kept_starts(model, tmp_path):
    _run(model, tmp_path, "steady")
    assert cache.entries(tmp_path, cache.START_SUFFIX)
    cache.clear(tmp_path)
    assert not list(tmp_path.iterdir())


COMPILE_TIME = {"injnet.compiler.dae", "networkx", "scipy.sparse"}


def test_a_warm_cli_run_imports_nothing_it_only_builds_with(tmp_path):
    """The second run of the same model finds its built model and its start on disk: it
    imports neither the compiler nor networkx nor scipy.sparse (a third of the start-up)."""
    report = ("import runpy, sys, json; sys.argv = ['injnet', *sys.argv[1:]]; code = None\n"
              "try:\n    runpy.run_module('injnet.cli.main', run_name='__main__')\n"
              "except SystemExit as done:\n    code = done.code\n"
              f"print(json.dumps([code, sorted(set(sys.modules) & set({sorted(COMPILE_TIME)!r}))]))")
    env = {**os.environ, "INJNET_CACHE": str(tmp_path), "INJNET_COMPILE": "0",
           "PYTHONPATH": str(ROOT)}
    argv = [sys.executable, "-c", report, "simulate", "solenoid_injector", "--t-end", "0.1 ms"]
    runs = [subprocess.run(argv, capture_output=True, text=True, env=env, cwd=tmp_path,
                           timeout=300) for _ in range(2)]
    (code_cold, cold), (code_warm, warm) = (json.loads(r.stdout.splitlines()[-1]) for r in runs)
    assert code_cold == code_warm == 0, runs[1].stderr
    assert set(cold) == COMPILE_TIME  # the first run builds: it needs them all
    assert warm == [], f"a warm run imported {warm}"
    cold_lines, warm_lines = (r.stdout.splitlines()[1:-1] for r in runs)  # after the timing
    assert cold_lines == warm_lines and cold_lines
