"""The result columns of runs of any length come from one output map, built once per
simulator and evaluated chunk by chunk: the same numbers as the outputs evaluated instant by
instant."""

import casadi as ca
import numpy as np
import pytest

import injnet
from injnet.solver import simulate
from injnet.solver.simulate import Simulator
from tests.conftest import circuit
from tests.solver.test_steady import COIL as DC_COIL

# a coil switched onto a supply through a resistor (ramped up to 12 V in 0.2 ms, held, down):
# a state, algebraic unknowns and input pieces (segments)
COIL = DC_COIL.replace("V: 12}", "V: [[0, 0], [0.2 ms, 12], [0.6 ms, 12], [0.7 ms, 0]]}")
CHUNK = 8


def _rl_current(t, R=6.0, L=100**2 / 1e6, ramp=0.2e-3, V=12.0):
    """The current of an RL circuit at t after a supply ramp 0 -> V over ``ramp``."""
    tau, rate = L / R, V / ramp
    at_ramp_end = rate / R * (ramp - tau * (1 - np.exp(-ramp / tau)))
    return V / R + (at_ramp_end - V / R) * np.exp(-(t - ramp) / tau)


def test_runs_of_three_lengths_use_one_map_and_match_the_outputs_instant_by_instant(monkeypatch):
    monkeypatch.setattr(simulate, "OUTPUT_CHUNK", CHUNK)
    built = []
    original = ca.Function.map

    def counted(self, *args):
        built.append(args)
        return original(self, *args)

    monkeypatch.setattr(ca.Function, "map", counted)
    sim = Simulator(injnet.compile_circuit(circuit(COIL)), injnet.RunConfig(machine_code=False))
    seen = []
    real_columns = sim._columns

    def columns(T, X, Z, parameters, t_segs):
        seen.append((T, X, Z, parameters, t_segs))
        return real_columns(T, X, Z, parameters, t_segs)

    monkeypatch.setattr(sim, "_columns", columns)
    # fewer instants than a chunk, a whole number of chunks, and chunks with a padded last one
    for n in (5, 2 * CHUNK, 3 * CHUNK + 5):
        res = sim.run(1e-3, 1e-3 / (n - 1), 1e-8)
        assert len(res.time) == n
        T, X, Z, parameters, t_segs = seen[-1]
        assert X.shape[1] == 1 and Z.shape[1] > 0 and len(set(t_segs)) > 1
        for k in range(n):
            expected = np.array(sim._outputs(T[k], X[k], Z[k], parameters, t_segs[k])).ravel()
            got = np.array([res[name][k] for name in sim.model.y_names])
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-300)
        # and the instants are in their places: an RL circuit (L = N^2 / R_m, R = R_s + R),
        # its current after the ramp of the supply to 12 V at 0.2 ms rises to 12 V / R
        on = (res.time > 0.2e-3) & (res.time <= 0.6e-3)
        assert res["L1.i"][on] == pytest.approx(_rl_current(res.time[on]), rel=1e-6)
    assert len(built) == 1 and built[0][2] == CHUNK
