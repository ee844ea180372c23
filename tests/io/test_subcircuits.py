"""Subcircuits: files that expose ports and take parameters, nested to any depth, flattened
into one circuit whose names are paths. The shipped injector, composed of parts, must be the
flat injector it was built from (same equations up to names)."""

import textwrap

import numpy as np
import pytest

import injnet
from injnet.cli.main import main
from injnet.core.errors import CircuitError
from tests.conftest import CONSTANT_FLUID, MODELS, ROOT

ORIFICE_PART = f"""
circuit: feed
{CONSTANT_FLUID}
parameters: {{d: 0.25 mm, p_start: 1 bar}}
ports: {{inlet: z.a, volume: cv.port}}
components:
  z:  {{type: orifice, d: "@d", cd: 0.7}}
  cv: {{type: chamber, volume: 20 mm^3, p0: "@p_start"}}
connections:
  - [z.b, cv.port]
"""

TWO_LEVELS = f"""
circuit: twin
{CONSTANT_FLUID}
parameters: {{d_both: 0.3 mm}}
ports: {{inlet: left.inlet}}
components:
  left:  {{type: subcircuit, file: feed.yaml, d: "@d_both"}}
  right: {{type: subcircuit, file: feed.yaml, d: "@d_both", p_start: 2 bar}}
connections:
  - [left.inlet, right.inlet]
"""

TOP = f"""
circuit: top
{CONSTANT_FLUID}
components:
  rail: {{type: pressure_source, p: 100 MPa}}
  twin: {{type: subcircuit, file: parts/twin.yaml}}
connections:
  - [rail.port, twin.inlet]
simulation: {{t_end: 0.2 ms}}
"""


@pytest.fixture
def tree(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "feed.yaml").write_text(ORIFICE_PART)
    (tmp_path / "parts" / "twin.yaml").write_text(TWO_LEVELS)
    (tmp_path / "top.yaml").write_text(TOP)
    return tmp_path


def test_nested_subcircuits_flatten_to_paths_with_late_bound_parameters(tree):
    circuit = injnet.load_circuit(tree / "top.yaml")
    assert {"twin.left.z", "twin.left.cv", "twin.right.z", "twin.right.cv"} <= set(circuit.components)
    assert circuit.components["twin.right.z"].values["d"] == pytest.approx(0.3e-3)
    compiled = injnet.compile(circuit)
    # one symbol for the diameter of both orifices, bound late
    assert "twin.d_both" in compiled.model.p_names and "twin.left.z.d" not in compiled.model.p_names
    slow = compiled.simulate()
    fast = compiled.simulate(overrides={"twin.d_both": "0.4 mm"})
    assert fast["twin.left.cv.p"][10] > 1.5 * slow["twin.left.cv.p"][10]  # area (4/3)^2
    # the two instances differ only in their start pressure, which vanishes from the result
    assert slow["twin.right.cv.p"][0] == pytest.approx(2e5)
    assert np.allclose(slow["twin.left.z.mdot"][-10:], slow["twin.right.z.mdot"][-10:], rtol=1e-3)
    flow = 0.7 * np.pi / 4 * 0.3e-3**2 * np.sqrt(2 * 830 * np.exp((100e6 - 1e5) / 1.5e9) * 100e6)
    assert slow["twin.left.z.mdot"][0] == pytest.approx(flow, rel=1e-3)  # D4 at the start


def test_overrides_and_sweep_keys_are_dotted_paths(tree):
    circuit = injnet.load_circuit(tree / "top.yaml")
    res = injnet.simulate(circuit, overrides={"twin.right.z.d": "0.1 mm", "twin.left.p_start": "5 bar"})
    assert res["twin.left.cv.p"][0] == pytest.approx(5e5)
    assert res["twin.right.z.mdot"][0] < res["twin.left.z.mdot"][0]
    with pytest.raises(CircuitError, match=r"subcircuit 'twin' has no parameter 'd_bot'.*d_both"):
        injnet.simulate(circuit, overrides={"twin.d_bot": 1e-4})
    # a parameter of a part inside: suggested by its path in the subcircuit, not its bare name
    with pytest.raises(CircuitError, match=r"has no parameter 'p_strat' \(did you mean: "
                                           r"left\.p_start"):
        injnet.simulate(circuit, overrides={"twin.p_strat": 5e5})


def test_an_include_cycle_is_named(tmp_path):
    (tmp_path / "a.yaml").write_text("components:\n  b: {type: subcircuit, file: b.yaml}\nconnections: []\n")
    (tmp_path / "b.yaml").write_text("components:\n  a: {type: subcircuit, file: a.yaml}\nconnections: []\n")
    with pytest.raises(CircuitError, match=r"include cycle: a.yaml -> b.yaml -> a.yaml"):
        injnet.load_circuit(tmp_path / "a.yaml")


def test_an_error_inside_a_subcircuit_names_both_places(tree, capsys):
    bad = ORIFICE_PART.replace('cd: 0.7', 'cd: 1.7')
    (tree / "parts" / "feed.yaml").write_text(bad)
    assert main(["check", str(tree / "top.yaml")]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    # the including files with their lines, then the subcircuit file and line of the value
    assert "top.yaml:6: in subcircuit 'twin'" in err and "twin.yaml:7" in err
    assert "feed.yaml:7" in err and "cd" in err and "out of range" in err


def test_references_are_resolved_before_the_components_check_them():
    """A piston rod following a larger piston's diameter is refused when the file is read
    (it compiled and ran with a negative area before)."""
    with pytest.raises(CircuitError, match="rod diameter D_r must be smaller"):
        injnet.load_circuit(_write_tmp("""
        components:
          big:   {type: piston, D_p: 10 mm}
          small: {type: piston, D_p: 4 mm, D_r: "@big.D_p"}
          m:     {type: mass, m: 1 g}
          cv:    {type: chamber, volume: 1 mm^3}
        connections:
          - [big.flange, small.flange, m.flange]
          - [big.port, small.port, cv.port]
        """))


def _write_tmp(text):
    import tempfile

    handle = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    handle.write(textwrap.dedent(text))
    handle.close()
    return handle.name


def test_check_and_describe_show_the_hierarchy(capsys):
    assert main(["check", str(MODELS / "solenoid_injector.yaml")]) == 0
    text = capsys.readouterr().out
    assert "subcircuits:" in text and "inj: solenoid_injector_assembly" in text
    assert "    nozzle: nozzle" in text and "ports gallery, needle, cylinder" in text
    assert main(["describe", "parts/nozzle.yaml"]) == 0
    text = capsys.readouterr().out
    assert "d_hole" in text and "[mm]" in text and "needle" in text and "mechanical" in text


# --- the shipped injector, composed of parts, against the flat file it was built from ------
def _flat_name(column: str) -> str:
    """'inj.nozzle.holes.mdot' -> 'holes.mdot'; 'node[inj.nozzle.seat.b].p' -> 'node[seat.b].p'."""
    if column.startswith("node["):
        inner, _, rest = column[5:].partition("]")
        comp, _, port = inner.rpartition(".")
        return f"node[{comp.rpartition('.')[2]}.{port}]{rest}"
    comp, _, var = column.rpartition(".")
    if "[" in var and "." in comp:  # 'inj.duct.p[3]'
        return f"{comp.rpartition('.')[2]}.{var}"
    return f"{comp.rpartition('.')[2]}.{var}" if "." in comp else column


@pytest.fixture(scope="module")
def both_injectors():
    composed = injnet.load_circuit(MODELS / "solenoid_injector.yaml")
    flat = injnet.load_circuit(ROOT / "tests" / "fixtures" / "solenoid_injector_flat.yaml")
    return composed, flat


def test_the_composed_injector_compiles_to_the_flat_equations(both_injectors):
    composed, flat = (injnet.compile_circuit(c) for c in both_injectors)
    assert [_flat_name(n) for n in composed.x_names] == flat.x_names
    assert sorted(_flat_name(n) for n in composed.z_names) == sorted(flat.z_names)
    assert composed.alg.shape == flat.alg.shape and composed.ode.shape == flat.ode.shape


def test_the_composed_injector_gives_the_flat_results(both_injectors):
    composed, flat = (injnet.simulate(c, t_end=2.0e-3) for c in both_injectors)
    shared = 0
    for column, values in composed.columns.items():
        name = _flat_name(column)
        if name in flat.columns:
            reference = flat.columns[name]
            scale = max(np.max(np.abs(reference)), 1e-300)
            assert np.max(np.abs(values - reference)) <= 1e-9 * scale, column
            shared += 1
    assert shared > 200
