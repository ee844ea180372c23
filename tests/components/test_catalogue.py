"""Every component type: declarations consistent with its documentation, and one standard run
(well-posed, all parameters bound, solves)."""

import re

import numpy as np
import pytest

import injnet
from injnet.core.component import component_types
from injnet.core.ports import ELECTRICAL, HYDRAULIC, MAGNETIC, MECHANICAL, SIGNAL
from injnet.schematic.symbols import KINDS

#: the library's own types (a plug-in installed beside injnet brings its own examples)
TYPES = {name: cls for name, cls in component_types().items()
         if cls.__module__.startswith("injnet.components.")}

# Smallest complete parameter sets for the standard run (SI or unit strings).
EXAMPLES = {
    "chamber": {"volume": "10 mm^3"},
    "contact": {"k": 1e7, "c": 10.0},
    "damper": {"c": 10.0},
    "fixed": {},
    "flow_source": {"mdot": 1e-4},
    "force_source": {"F": 1.0},
    "laminar_leak": {"K_L": 1e-13},
    "mass": {"m": 1e-3, "x_min": -1e-3, "x_max": 1e-3},
    "orifice": {"d": "0.2 mm", "cd": 0.7},
    "piston": {"D_p": "4 mm"},
    "pipe": {"L": "1 m", "d": "5 mm", "N": 5, "p0": "100 bar"},
    "position_source": {"x": [[0, 0], ["1 ms", "0.1 mm"]]},
    "eccentric_cam": {"e": "4 mm", "omega": "1000 rpm"},
    "pressure_source": {"p": "10 MPa"},
    "pressure_sensor": {},
    "seat_valve": {"d": "1 mm", "cd": 0.7},
    "ball_poppet": {"D_b": "3 mm", "D_S": "1.5 mm", "cd": 0.7},
    "cone_poppet": {"D_seat": "2 mm", "cd_max": 0.8, "lambda_crit": 50, "A_throat": "1 mm^2"},
    "spring": {"k": 1e4},
    "rod": {"l0": "20 mm", "A": "3 mm^2"},
    "reluctance": {"R": 1e6},
    "radial_gap": {"d_e": "5.1 mm", "d_i": "5 mm", "t": "1 mm"},
    "axial_gap": {"A": "30 mm^2", "g0": "0.2 mm"},
    "magnetic_ground": {},
    "coil": {"N": 32, "R": 0.3},
    "solenoid": {"N": 32, "R": 0.3, "A1": "30 mm^2", "A2": "40 mm^2", "g10": "0.2 mm",
                 "g20": "0.2 mm", "d3_e": "5.1 mm", "d3_i": "5 mm", "d4_e": "8.1 mm",
                 "d4_i": "8 mm", "d5_e": "12.05 mm", "d5_i": "12 mm"},
    "tank": {},
    "ground": {},
    "resistor": {"R": 10.0},
    "capacitor": {"C": 1e-6},
    "voltage_source": {"V": 5.0},
    "current_source": {"I": 0.1},
    "cavitating_orifice": {"d": "0.2 mm", "l": "1 mm", "r_d": 0.1},
    "nozzle_holes": {"n": 6, "d": "0.14 mm", "xi0": "50 um", "mu_d0": 0.5, "xi_M": "0.25 mm",
                     "mu_dM": 0.7, "mu_s": [["0 mm", 0.6], ["0.3 mm", 0.8]], "tau": "0.1 ms"},
    "needle_pressure": {"d_guide": "4 mm", "d_band": "2.6 mm", "d_seat": "2.4 mm"},
    "piezo_stack": {"N": 300, "t": "80 um", "A": "49 mm^2", "d33": 6e-10, "E": "50 GPa",
                    "C": "5 uF", "c": 2000},
    "voltage_pulse": {"V_max": 10, "t_rise": 1e-5, "t_hold": 1e-5, "t_fall": 1e-5},
    "peak_and_hold": {"i_peak": 1, "t_peak": 2e-5, "i_hold": 0.5, "ET": 5e-5},
    "lever": {"ratio": -2},
    "velocity_source": {"v": 0.1},
    "constant": {"value": "140 MPa"},
    "step": {"y1": "1 A", "t_start": "50 us"},
    "ramp": {"y1": "2 A", "t_start": "10 us", "duration": "50 us"},
    "sine": {"amplitude": "1 A", "frequency": "10 kHz"},
    "time_table": {"table": [[0, "0 A"], ["50 us", "1 A"]]},
    "crank_table": {"table": [["0 degCA", 0], ["0.5 degCA", 1]], "engine_speed": "2000 rpm",
                    "period": "1 degCA"},
    "map_1d": {"table": [[0, 0], [2, 4]]},
    "map_2d": {"x1": [0, 1], "x2": [0, 1], "z": [[0, 1], [1, 2]]},
    "gain": {"K": 2},
    "sum": {"k2": -1},
    "product": {},
    "min": {},
    "max": {},
    "saturation": {"y_min": 0, "y_max": 0.5},
    "lag": {"T": "50 us"},
    "rate_limiter": {"rising": 1000},
    "pid": {"Kp": 1, "Ti": "1 ms", "Td": "10 us", "y_min": -1, "y_max": 1},
    "flow_sensor": {},
    "position_sensor": {},
    "velocity_sensor": {},
    "force_sensor": {},
    "current_sensor": {},
    "voltage_sensor": {},
    "controlled_pressure_source": {},
    "controlled_flow_source": {},
    "controlled_force_source": {},
    "controlled_current_source": {},
    "controlled_voltage_source": {},
    "spool_land": {"w": "3 mm", "c_r": "2 um", "cd": 0.7, "x_seat": "-0.1 mm", "D": "6 mm",
                   "L_fit": "5 mm"},
    "proportional_magnet": {"k_F": 50, "tau": "1 ms", "current": 1.0},
    "switching_magnet": {"F_on": 20, "tau": "1 ms", "switch": 1.0},
    "gas_spring": {"p0": "5 MPa", "V0": "10 cm^3", "A": "1 cm^2"},
    "squeeze_film": {"D": "10 mm", "h0": "0.1 mm"},
    "ball_seat_film": {"D_b": "3 mm", "D_S": "1.5 mm", "h0": "10 um"},
    "check_valve": {"p_crack": "0.5 MPa", "d_seat": "1.5 mm", "d_ball": "3 mm",
                    "k": "2 kN/m", "lift": "0.3 mm"},
    "relief_valve": {"p_crack": "12 MPa", "d_seat": "2 mm", "m": "2 g", "k": "50 kN/m",
                     "lift": "0.5 mm", "d_orifice": "0.3 mm", "d_piston": "3 mm",
                     "V_damp": "50 mm^3"},
    "pressure_control_valve": {"p_crack": "10 MPa", "d_seat": "0.8 mm", "d_ball": "1.5 mm",
                               "k": "20 kN/m", "lift": "0.1 mm", "m": "3 g", "k_F": 80,
                               "tau": "1 ms", "current": 1.0},
    "metering_valve": {"w": "4 mm", "x_open": "1 mm", "stroke": "1.2 mm", "i_start": 0.2,
                       "i_close": 1.6, "k": "10 kN/m", "m": "5 g", "tau": "2 ms",
                       "current": 0.8},
    "directional_valve": {"w": "3 mm", "stroke": "0.5 mm", "k": "10 kN/m", "F0": 5,
                          "F_on": 20, "m": "5 g", "tau": "1 ms", "switch": 1.0},
    "accumulator": {"V0": "20 cm^3", "p0": "5 MPa"},
    "radial_piston_pump": {"n": 2, "d_plunger": "6.5 mm", "stroke": "6 mm", "speed": "1000 rpm",
                           "V_dead": "60 mm^3", "p0": "10 MPa", "p_crack_in": "0.05 MPa",
                           "d_seat_in": "2 mm", "d_ball_in": "3.5 mm", "lift_in": "0.3 mm",
                           "k_in": "1 kN/m", "p_crack_out": "0.5 MPa", "d_seat_out": "1.5 mm",
                           "d_ball_out": "3 mm", "lift_out": "0.3 mm", "k_out": "2 kN/m",
                           "gap": "2 um", "L_guide": "10 mm"},
    "inline_pump": {"lobes": 2, "d_plunger": "6 mm", "stroke": "6 mm", "speed": "2000 rpm",
                    "V_dead": "60 mm^3", "p0": "10 MPa", "p_crack_in": "0.05 MPa",
                    "d_seat_in": "1.5 mm", "d_ball_in": "3 mm", "lift_in": "0.3 mm",
                    "k_in": "2 kN/m", "p_crack_out": "0.5 MPa", "d_seat_out": "1.5 mm",
                    "d_ball_out": "3 mm", "lift_out": "0.3 mm", "k_out": "2 kN/m"},
}

# The level of the constant that feeds each required signal input in the standard run, by
# the input's unit (1 where it declares none).
SIGNAL_LEVEL = {"Pa": "10 MPa", "kg/s": "1 g/s", "N": "1 N", "A": "0.1 A", "V": "1 V"}


def test_every_type_has_an_example():
    assert set(EXAMPLES) == set(TYPES)


@pytest.mark.parametrize("name", TYPES)
def test_docstring_documents_every_declaration(name):
    cls = TYPES[name]
    doc = cls.__doc__ or ""
    assert "Parameters" in doc and "Ports" in doc, name
    for part in [*cls.parameters, *cls.ports]:
        assert re.search(rf"\b{re.escape(part)}\b", doc), f"{name}: '{part}' undocumented"
    for par in cls.parameters.values():
        assert par.description and par.unit, f"{name}.{par.name}"


def harness(name: str, direct: bool) -> injnet.Circuit:
    """The component with each port tied to a chamber (hydraulic) or a mass (mechanical),
    directly, or through an orifice / spring when the component fixes its port itself; each
    electrical pin through a resistor to ground, each magnetic port through a reluctance to
    magnetic ground; each signal input from a constant (``SIGNAL_LEVEL``)."""
    c = injnet.Circuit(f"standard_{name}")
    c.add("dut", name, **EXAMPLES[name])
    for k, (port, decl) in enumerate(TYPES[name].ports.items()):
        if decl.optional:
            continue
        if decl.domain is HYDRAULIC:
            c.add(f"vol{k}", "chamber", volume="1 cm^3", p0=f"{100 + 10 * k} bar")
            if direct:
                c.connect(f"dut.{port}", f"vol{k}.port")
            else:
                c.add(f"via{k}", "orifice", d="0.1 mm", cd=0.7)
                c.connect(f"dut.{port}", f"via{k}.a")
                c.connect(f"via{k}.b", f"vol{k}.port")
        elif decl.domain is MECHANICAL:
            c.add(f"body{k}", "mass", m=1e-2, x0=1e-5 * k)
            if direct:
                c.connect(f"dut.{port}", f"body{k}.flange")
            else:
                c.add(f"via{k}", "spring", k=1e4)
                c.connect(f"dut.{port}", f"via{k}.flange_a")
                c.connect(f"via{k}.flange_b", f"body{k}.flange")
        elif decl.domain is MAGNETIC:
            c.add(f"path{k}", "reluctance", R=1e6)
            c.add(f"mgnd{k}", "magnetic_ground")
            c.connect(f"dut.{port}", f"path{k}.m_p")
            c.connect(f"path{k}.m_n", f"mgnd{k}.m")
        elif decl.domain is SIGNAL:
            c.add(f"level{k}", "constant", value=SIGNAL_LEVEL.get(decl.unit, 1.0))
            c.connect(f"level{k}.y", f"dut.{port}")
        elif decl.domain is ELECTRICAL:
            c.add(f"load{k}", "resistor", R=100.0)
            c.add(f"gnd{k}", "ground")
            c.connect(f"dut.{port}", f"load{k}.p")
            c.connect(f"load{k}.n", f"gnd{k}.pin")
    return c


@pytest.mark.parametrize("name", TYPES)
def test_standard_run(name):
    try:
        compiled = injnet.compile(harness(name, direct=True))
    except injnet.StructureError:
        compiled = injnet.compile(harness(name, direct=False))
    model = compiled.model
    assert model.p.shape[0] == len(model.p_names) == len(model.p_default)
    res = compiled.simulate(t_end=1e-4, dt=1e-5)
    for column, values in res.columns.items():
        assert np.all(np.isfinite(values)), column


@pytest.mark.parametrize("name", TYPES)
def test_a_declared_symbol_is_drawable_and_labels_its_own_parameters(name):
    symbol = TYPES[name].symbol
    if symbol is not None:
        assert symbol.kind in KINDS, f"{name}: no symbol kind '{symbol.kind}'"
        assert set(symbol.label) <= set(TYPES[name].parameters), f"{name}: {symbol.label}"
