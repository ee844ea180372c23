"""``injnet describe`` of signal blocks: each signal port's direction and unit, generic units
said in words, a block's own quantities in the unit of the port they follow."""

from injnet.cli.main import main


def test_describe_shows_signal_directions_and_units(capsys):
    assert main(["describe", "pid"]) == 0
    out = capsys.readouterr().out
    assert "setpoint       signal in [any unit]" in out
    assert "y              signal out [any unit]" in out and "result column <name>.y" in out
    assert "Kp             [any unit] proportional gain" in out
    assert "I              [unit of y] integral term" in out
    assert main(["describe", "pressure_sensor"]) == 0
    assert "p              signal out [Pa] — pressure read" in capsys.readouterr().out
    assert main(["describe", "sum"]) == 0
    assert "u3             signal in [any unit] — third input (optional: 0 when unconnected)" \
        in capsys.readouterr().out


def test_describe_a_name_that_is_a_fluid_and_a_block_shows_both(capsys):
    assert main(["describe", "constant"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("fluid constant:") and "bulk_modulus" in out
    assert "and the component type constant:" in out and "signal out" in out


def test_a_block_without_variables_of_its_own_is_not_called_an_assembly(capsys):
    assert main(["describe", "sine"]) == 0
    out = capsys.readouterr().out
    assert "frequency      [Hz] frequency" in out and "assembly" not in out
    assert main(["describe", "pressure_control_valve"]) == 0
    assert "an assembly: its parts' results" in capsys.readouterr().out
