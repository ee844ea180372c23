"""A sweep reuses the start (static equilibrium, steady point) wherever the circuit at t = 0 is
the same: a drive that begins later does not change it, the rail pressure does; a reused start
gives the results of a fresh simulator."""

import math

import numpy as np
import pytest

import injnet
from injnet.solver.simulate import Simulator
from injnet.solver.start import StaticStart
from injnet.solver.steady import OperatingPoint
from tests.conftest import CONSTANT_FLUID, circuit

AREA, K = math.pi / 4 * 4e-3**2, 1e5  # the piston's area [m^2], the spring [N/m]

# a piston in a chamber fed from the rail (and starting at its pressure), held by a spring; a
# force that pushes it from t_start on
PUSHED = f"""
{CONSTANT_FLUID}
components:
  rail:    {{type: pressure_source, p: 10 MPa}}
  feed:    {{type: orifice, d: 0.2 mm, cd: 0.7}}
  chamber: {{type: chamber, volume: 1 cm^3, p0: "@rail.p"}}
  piston:  {{type: piston, D_p: 4 mm}}
  body:   {{type: mass, m: 5 g}}
  spring: {{type: spring, k: {K}}}
  damper: {{type: damper, c: 20 N*s/m}}
  wall:   {{type: fixed}}
  drive:  {{type: step, y0: 0, y1: 30, t_start: 0.2 ms}}
  push:   {{type: controlled_force_source}}
connections:
  - [rail.port, feed.a]
  - [feed.b, chamber.port, piston.port]
  - [piston.flange, body.flange, spring.flange_a, damper.flange_a, push.flange]
  - [spring.flange_b, damper.flange_b, wall.flange]
  - [drive.y, push.F]
"""

RUNS = [{}, {"drive.t_start": 0.35e-3}, {"rail.p": 14e6}, {"spring.k": 1.5e5},
        {"drive.t_start": 0.5e-3, "rail.p": 14e6}]


@pytest.fixture(scope="module")
def model():
    return injnet.compile_circuit(circuit(PUSHED))


@pytest.mark.parametrize("mode, solve", [("static", (StaticStart, "_settle")),
                                         ("steady", (OperatingPoint, "solve"))])
def test_a_start_is_solved_again_only_where_the_circuit_at_t0_changes(model, mode, solve,
                                                                        monkeypatch, tmp_path):
    owner, name = solve
    solves = []
    original = getattr(owner, name)

    def counted(self, *args, **kwargs):
        solves.append(1)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(owner, name, counted)
    # a cache folder of its own: no start kept on disk by an earlier run (kept_starts)
    sim = Simulator(model, injnet.RunConfig(machine_code=False, cache=tmp_path))
    counts, results = [], []
    for overrides in RUNS:
        results.append(sim.run(1e-3, 1e-4, 1e-8, overrides, initialize=mode))
        counts.append(len(solves))
    # a later drive time: the same start; the rail pressure (the start values and the forces)
    # and the spring (the forces only): a new one; the rail's again with another drive time:
    # the rail's start
    assert counts == [1, 1, 2, 3, 3]
    for overrides, res in zip(RUNS, results):
        # the start is the static balance p A = k x (the drive is off at t = 0)
        p, k = overrides.get("rail.p", 10e6), overrides.get("spring.k", K)
        assert res["body.x"][0] == pytest.approx(p * AREA / k, rel=1e-7)
        # the drive moves the mass from its start on
        t_start = overrides.get("drive.t_start", 0.2e-3)
        moved = res.time[np.argmax(np.abs(res["body.x"] - res["body.x"][0]) > 1e-9)]
        assert t_start < moved <= t_start + 1e-4
        fresh = Simulator(model, injnet.RunConfig(machine_code=False,
                                                  cache=tmp_path / "fresh")).run(
            1e-3, 1e-4, 1e-8, overrides, initialize=mode)
        for column in res.columns:
            np.testing.assert_allclose(res[column], fresh[column], rtol=1e-12, atol=1e-300,
                                       err_msg=column)
