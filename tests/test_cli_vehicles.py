"""``vdyn vehicles``: list, validate and describe vehicle files, run as a real subprocess."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from conftest import vdyn_command

from vdyn_casadi.cli import main
from vdyn_casadi.vehicle import read_vehicle_file

SIX = ["e2_small_car", "e2_with_caravan", "e5_car", "e5_with_caravan", "e10_articulated_truck",
       "a_double_train"]


def vdyn(*args: str) -> subprocess.CompletedProcess:
    """Run the command as users do: ``python -m vdyn_casadi.cli`` of this interpreter (venv)."""
    return subprocess.run(vdyn_command(*args), capture_output=True, text=True, timeout=60,
                          check=False)


def _loads_in(summary: str) -> list[float]:
    return [float(x) for x in re.findall(r"F_z static = ([0-9.]+) N", summary)]


def test_list_builtin_vehicles():
    r = vdyn("vehicles")
    assert r.returncode == 0, r.stderr
    names = [line.split()[0] for line in r.stdout.splitlines()]
    assert names == SIX
    assert "Appendix E.10 articulated truck" in r.stdout and r.stderr == ""


def test_python_dash_m_package():
    r = subprocess.run([sys.executable, "-m", "vdyn_casadi", "vehicles"], capture_output=True,
                       text=True, timeout=60, check=False)
    assert r.returncode == 0 and r.stdout.split()[0] == "e2_small_car"


def test_describe_builtin_and_file(vehicle_file):
    r = vdyn("vehicles", "e10_articulated_truck")
    assert r.returncode == 0, r.stderr
    assert _loads_in(r.stdout) == [57250.0, 107280.0, 79830.0, 83560.0, 56140.0]
    assert "static hitch load 96998.4 N" in r.stdout
    path = vehicle_file("e2_with_caravan").write("mine.toml")
    r = vdyn("vehicles", path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("e2_with_caravan:") and "trailers[0] caravan" in r.stdout
    assert _loads_in(r.stdout) == [4862.8, 3279.5, 5886.0]


def test_file_colon_name(vehicle_file):
    path = vehicle_file().write("all.toml")
    r = vdyn("vehicles", f"{path}:e5_car")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("e5_car:") and "e2_small_car" not in r.stdout
    r = vdyn("vehicles", path)  # every vehicle of the file
    assert r.returncode == 0 and [ln.split(":")[0] for ln in r.stdout.splitlines()
                                  if not ln.startswith(" ")] == SIX
    r = vdyn("vehicles", f"{path}:lorry")
    assert r.returncode == 1 and "has no vehicle 'lorry'" in r.stderr and "e5_car" in r.stderr


def test_no_meta_defaults_shown(vehicle_file):
    r = vdyn("vehicles", vehicle_file("e5_car", meta=False).write())
    assert r.returncode == 0, r.stderr
    assert "g = 9.81 m/s^2, rho = 1.22 kg/m^3 (defaults: the file has no [meta] g, rho)" \
        in r.stdout


def test_set_moves_the_loads():
    r0, r1 = vdyn("vehicles", "e2_small_car"), vdyn("vehicles", "e2_small_car", "--set",
                                                     "body.mass=900", "--set", "axles[0].x=0.9")
    assert r1.returncode == 0, r1.stderr
    assert _loads_in(r0.stdout) == [4862.8, 3279.5]
    l = 0.9 + 1.29
    assert _loads_in(r1.stdout) == [round(900 * 9.81 * 1.29 / l, 1), round(900 * 9.81 * 0.9 / l, 1)]
    assert "m = 900 kg" in r1.stdout


@pytest.mark.parametrize("args, text", [
    (["--set", "body.mas=900"], "no field 'mas' in body"),
    (["--set", "body.mass=-5"], "body.mass = -5 kg must be > 0"),
    (["--set", "body.mass=heavy"], "body.mass [kg] expects a number, got 'heavy'"),
    (["--set", "body.mass"], "--set expects PATH=VALUE"),
    (["--set", "steering.caster_angle=3"], "steering.caster_angle = 3 rad"),
    (["--set", "axles[0].static_load=5000"], "axles[0].static_load cannot be set"),
])
def test_bad_set_exits_1(args, text):
    r = vdyn("vehicles", "e2_small_car", *args)
    assert r.returncode == 1 and r.stdout == ""
    assert text in r.stderr and "Traceback" not in r.stderr


def test_usage_errors_exit_1(tmp_path):
    r = vdyn("vehicles", "--set", "body.mass=900")
    assert r.returncode == 1 and "--set needs a vehicle" in r.stderr
    r = vdyn("vehicles", tmp_path / "absent.toml")
    assert r.returncode == 1 and "cannot read vehicle file" in r.stderr
    r = vdyn("vehicles", "--no-such-flag")
    assert r.returncode == 1 and "unrecognized arguments" in r.stderr


def test_bad_file_exits_1_with_the_message(bad_case, bad_cli_runs):
    """Every kind of bad input: exit 1, the library's message (naming the field) on stderr."""
    path, code, stdout, stderr = bad_cli_runs[bad_case.id]
    with pytest.raises(bad_case.exc) as info:
        read_vehicle_file(path)
    assert code == 1, stdout
    assert stdout == "" and "Traceback" not in stderr
    assert stderr.strip() == f"vdyn: error: {info.value}"
    for part in bad_case.must_contain:
        assert part in stderr


def test_main_in_process(capsys, vehicle_file):
    assert main(["vehicles", "a_double_train"]) == 0
    out = capsys.readouterr().out
    assert "trailers[2] rear semitrailer" in out and "static hitch load 66457.2 N" in out
    bad = vehicle_file("e2_small_car").set("e2_small_car.body", "mass", "0.0").write()
    assert main(["vehicles", str(bad)]) == 1
    assert "body.mass = 0 kg" in capsys.readouterr().err
