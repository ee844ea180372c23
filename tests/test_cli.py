"""The command line, as a new user runs it."""

import csv
import subprocess
import sys

import pytest

from injnet.cli.main import main
from injnet.core.component import component_types
from tests.conftest import MODELS


def test_simulate_writes_csv_and_plot(tmp_path, capsys):
    out, fig = tmp_path / "r.csv", tmp_path / "r.png"
    code = main(["simulate", str(MODELS / "control_volume.yaml"), "--out", str(out),
                 "--plot", str(fig), "--set", "rail.p=120MPa", "--t-end", "1 ms"])
    assert code == 0
    with open(out) as handle:
        rows = list(csv.reader(handle))
    header = rows[0]
    assert header[0] == "time" and {"cv.p", "z.mdot", "z.q", "z.dp", "a.mdot"} <= set(header)
    assert float(rows[-1][0]) == pytest.approx(1e-3)
    assert float(rows[1][header.index("cv.p")]) == pytest.approx(140e6)  # p0 of the file
    assert fig.stat().st_size > 10_000 and fig.read_bytes()[:4] == b"\x89PNG"
    assert "simulated" in capsys.readouterr().out


def test_check_reports_equations_and_variables(capsys):
    assert main(["check", str(MODELS / "check_valve.yaml")]) == 0
    text = capsys.readouterr().out
    assert "differential variables" in text and "algebraic" in text and "problems found: none" in text


def test_list_components_prints_the_whole_catalogue(capsys):
    assert main(["list-components"]) == 0
    text = capsys.readouterr().out
    for name in component_types():
        assert name in text
    assert "iso4113" in text and "constant" in text


def test_describe_prints_parameters_with_units_and_defaults(capsys):
    assert main(["describe", "orifice"]) == 0
    text = capsys.readouterr().out
    assert "[m] hole diameter" in text and "default 1" in text and "mdot" in text
    assert main(["describe", "iso4113"]) == 0
    assert "[K] fluid temperature" in capsys.readouterr().out


def test_describe_unknown_type_suggests(capsys):
    assert main(["describe", "chambre"]) == 1
    assert "did you mean: chamber" in capsys.readouterr().err


@pytest.mark.parametrize("command", [[], ["simulate"], ["check"], ["list-components"],
                                     ["describe"], ["sweep"], ["nozzle-study"], ["draw"],
                                     ["linearize"]])
def test_every_command_has_help(command):
    proc = subprocess.run([sys.executable, "-m", "injnet.cli.main", *command, "--help"],
                          capture_output=True, text=True)
    assert proc.returncode == 0 and "usage: injnet" in proc.stdout
