"""The integration engine: segments between input corners, the start modes, sensitivities
through the same pass, against analytic truths: a mass on a spring pushed by a force.

With x(0) = v(0) = 0 the step response of the mass-spring-damper is linear in the force, so
dx/dF = x / F exactly at every instant; from the static start the mass rests at x = F / k, so
dx/dk = -F / k^2 and dx/dF = 1 / k for all t."""

from __future__ import annotations

import math

import numpy as np
import pytest

import injnet
from injnet.core.errors import CircuitError
from injnet.solver.segments import Failure, piecewise, segments, with_retries
from tests.conftest import MSD, C, F, K, M, circuit


@pytest.fixture(scope="module")
def msd() -> injnet.CompiledCircuit:
    return injnet.compile(circuit(MSD), machine_code=False)


def test_sensitivities_of_the_step_response_are_x_over_f(msd):
    times = np.linspace(0.0, 1e-3, 101)
    sens = msd.sensitivities(["push.F", "spring.k"], ["body.x"])
    r = msd.simulate(times=times, rtol=1e-9, sensitivities=sens)
    omega, zeta = math.sqrt(K / M), C / (2 * math.sqrt(K * M))
    wd = omega * math.sqrt(1 - zeta**2)
    truth = F / K * (1 - np.exp(-zeta * omega * times) * (np.cos(wd * times)
                                                         + zeta / math.sqrt(1 - zeta**2)
                                                         * np.sin(wd * times)))
    assert np.array_equal(r.time, times)
    assert r["body.x"] == pytest.approx(truth, abs=1e-6 * F / K)
    assert r.sensitivities["body.x"]["push.F"] == pytest.approx(r["body.x"] / F, abs=1e-6 / K)
    # the stiffness moves the frequency: its sensitivity is not a rescaling, but vanishes at 0
    assert r.sensitivities["body.x"]["spring.k"][0] == 0.0
    assert np.max(np.abs(r.sensitivities["body.x"]["spring.k"])) > 0.1 * F / K**2


def test_sensitivities_of_the_static_start_are_those_of_f_over_k(msd):
    sens = msd.sensitivities(["spring.k", "push.F"], ["body.x"])
    r = msd.simulate(t_end="0.2 ms", dt="0.05 ms", rtol=1e-9, initialize="static",
                     sensitivities=sens)
    # at rest, to the relaxation's own tolerance (1e-8 in scaled units, over its finite time)
    assert r["body.x"] == pytest.approx(np.full(5, F / K), rel=1e-6)
    assert r.sensitivities["body.x"]["spring.k"] == pytest.approx(np.full(5, -F / K**2), rel=1e-5)
    assert r.sensitivities["body.x"]["push.F"] == pytest.approx(np.full(5, 1 / K), rel=1e-5)


def test_sensitivities_and_plain_runs_give_the_same_outputs(msd):
    """The sensitivities go through the run's own segments: the outputs are the same bits."""
    plain = msd.simulate(dt="10 us")
    with_derivatives = msd.simulate(dt="10 us", sensitivities=msd.sensitivities(["push.F"],
                                                                                ["body.v"]))
    assert all(np.array_equal(plain[n], with_derivatives[n]) for n in plain.columns)
    assert plain.stats["nsteps"] == with_derivatives.stats["nsteps"]


def test_what_sensitivities_cannot_take_is_refused(msd):
    with pytest.raises(CircuitError, match="body.mass: not a late-bound parameter"):
        msd.sensitivities(["body.mass"], ["body.x"])
    with pytest.raises(CircuitError, match="at least one parameter"):
        msd.sensitivities([], ["body.x"])
    with pytest.raises(CircuitError, match="no result column body.y"):
        msd.sensitivities(["push.F"], ["body.y"])
    other = injnet.compile(circuit(MSD), machine_code=False)
    with pytest.raises(injnet.SolverError, match="another simulator"):
        msd.simulate(sensitivities=other.sensitivities(["push.F"], ["body.x"]))


def test_an_unknown_start_mode_is_refused_by_name(msd):
    with pytest.raises(CircuitError, match="'stedy' is not a start mode.*given, static, steady"):
        msd.simulate(initialize="stedy")


def test_segments_share_the_instants_out_once_each():
    times = np.linspace(0.0, 1.0, 11)  # 0.3 lies on a corner, 0.65 between grid points
    plan = segments(times, [0.3 + 1e-12, 0.65, 2.0])
    assert [(s.t0, s.t1) for s in plan] == [(0.0, 0.3 + 1e-12), (0.3 + 1e-12, 0.65), (0.65, 1.0)]
    reported = np.concatenate([s.reported for s in plan])
    assert reported.tolist() == list(range(11))  # each once, in order
    for s in plan:
        assert s.grid[0] == s.t0 and s.grid[-1] == s.t1  # the start first, the corner last
        assert np.allclose(s.grid[s.rows], times[s.reported], atol=1e-9)
    assert plan[0].reported[-1] == 3 and plan[0].rows[-1] == len(plan[0].grid) - 1


def test_a_failed_attempt_is_tried_tighter_and_one_out_of_steps_is_not():
    tried = []

    def flaky(rtol):
        tried.append(rtol)
        if len(tried) < 3:
            raise RuntimeError("IDA_CONV_FAIL")
        return rtol

    assert with_retries(flaky, 1e-6) == (pytest.approx(1e-8), 1)
    assert tried == pytest.approx([1e-6, 1e-7, 1e-8])
    tried.clear()

    def out_of_steps(rtol):
        tried.append(rtol)
        raise RuntimeError("IDA_TOO_MUCH_WORK")

    with pytest.raises(RuntimeError, match="TOO_MUCH_WORK"):
        with_retries(out_of_steps, 1e-6)
    assert tried == [1e-6]


def _ramp(trouble: float, fresh_passes: bool, tight: float, tried: list):
    """An attempt that integrates dx/dt = 1 exactly but stops at ``trouble`` when its span
    holds it, unless its tolerance is at most ``tight`` or, with ``fresh_passes``, it starts
    less than 0.1 before it (a fresh step history passes)."""

    def attempt(grid, rtol, x0, z0):
        tried.append((float(grid[0]), float(grid[-1]), rtol))
        fresh = fresh_passes and trouble - grid[0] < 0.1
        if grid[0] < trouble < grid[-1] and rtol > tight and not fresh:
            raise Failure(RuntimeError("IDA_CONV_FAIL"), trouble, float(grid[0]), x0, z0)
        x = x0 + (grid - grid[0])[:, None]
        return x, np.zeros((len(grid), 1)), {"nsteps": 10}

    return attempt


def test_a_failed_segment_goes_on_from_its_last_instant_and_only_that_stretch_is_tightened():
    grid = np.linspace(0.0, 1.0, 11)
    x0, z0 = np.zeros(1), np.zeros(1)
    tried: list = []
    # a restart at the last instant before the failure (0.5) passes: no tighter tolerance
    x, z, counts, retries = piecewise(_ramp(0.55, True, 0.0, tried), grid, x0, z0, 1e-6)
    assert np.allclose(x[:, 0], grid, atol=1e-15) and len(z) == len(grid)
    assert retries == 1 and all(rtol == 1e-6 for *_, rtol in tried)
    assert [(a, b) for a, b, _ in tried] == [(0.0, 1.0), (0.0, 0.5), (0.5, 1.0)]
    assert counts["nsteps"] == 20  # the counters of the attempts that passed (a failed one has none)
    # the restart fails too, before its next instant: that stretch alone at 1e-7 (passes),
    # then the run's 1e-6 again
    tried.clear()
    x, *_ = piecewise(_ramp(0.55, False, 1e-7, tried), grid, x0, z0, 1e-6)
    assert np.allclose(x[:, 0], grid, atol=1e-15)
    assert tried[-2:] == [(0.5, pytest.approx(0.6), pytest.approx(1e-7)),
                          (pytest.approx(0.6), 1.0, 1e-6)]
    # nothing passes: the last failure is raised, from the stretch it was tried on
    with pytest.raises(Failure) as caught:
        piecewise(_ramp(0.55, False, 0.0, []), grid, x0, z0, 1e-6)
    assert caught.value.t0 == 0.5


def test_a_failure_for_want_of_steps_is_not_repeated():
    tried = []

    def attempt(grid, rtol, x0, z0):
        tried.append(rtol)
        raise Failure(RuntimeError("IDA_TOO_MUCH_WORK"), 0.55, float(grid[0]), x0, z0)

    with pytest.raises(Failure, match="TOO_MUCH_WORK"):
        piecewise(attempt, np.linspace(0, 1, 11), np.zeros(1), np.zeros(1), 1e-6)
    assert tried == [1e-6]
