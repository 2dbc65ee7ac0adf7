"""scripts/passivity as a subprocess: JSON line, null when passive, clean errors."""
import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
LOPES = ["--K", "155", "--JA", "0.13", "--Pi", "5", "--Ii", "1.67", "--Po", "0.8", "--Io", "0.27"]
KEYS = {"stable", "passive", "min_real_part", "violation_frequency_rad_s", "rules_2_11",
        "stiffness_bound_nm_rad"}


def _run(args):
    env = dict(os.environ, REHAB_PYTHON=sys.executable)
    return subprocess.run([str(ROOT / "scripts" / "passivity"), *args], env=env,
                          capture_output=True, text=True, timeout=120)


def test_cli_force_loop_passive_json():
    res = _run(LOPES)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()
    assert len(lines) == 1
    out = json.loads(lines[0])
    assert KEYS <= out.keys()
    assert out["loop"] == "force" and out["stable"] and out["passive"]
    assert out["violation_frequency_rad_s"] is None
    assert out["rules_2_11"]["all_hold"] is True
    assert out["stiffness_bound_nm_rad"] == pytest.approx(out["stiffness_bound_2_21_nm_rad"],
                                                          rel=1e-9)


def test_cli_force_loop_with_encoder_delay_not_passive():
    out = json.loads(_run(LOPES + ["--Td", "0.005"]).stdout)
    assert out["passive"] is False and out["stable"] is True
    assert 1.6e3 < out["violation_frequency_rad_s"] < 3e3
    assert out["min_real_part"] < 0 and out["violation_intervals_rad_s"][0][1] is None


def test_cli_impedance_loop():
    noint = ["--K", "155", "--JA", "0.13", "--Pi", "5", "--Po", "0.8"]
    a = json.loads(_run(noint + ["--P", "190"]).stdout)
    b = json.loads(_run(noint + ["--P", "200", "--Je", "0.3", "--v", "0"]).stdout)
    assert a["loop"] == "impedance" and a["passive"] and a["violation_frequency_rad_s"] is None
    assert not b["passive"] and b["violation_frequency_rad_s"] > 0
    assert a["stiffness_bound_nm_rad"] == pytest.approx(193.75, rel=1e-9)


@pytest.mark.parametrize("args,needle", [
    (["--K", "155", "--JA", "0.13", "--bogus", "1"], "unrecognized arguments"),
    (["--K", "155", "--JA", "abc"], "--JA"),
    (["--K", "nan", "--JA", "0.13"], "finite"),
    (["--K", "155", "--JA", "0.13", "--Pi", "inf"], "finite"),
    (["--K", "155", "--JA", "0.13", "--Po", "-0.8"], ">= 0"),
    (["--JA", "0.13"], "--K"),
    (["--K", "155", "--JA", "0.13", "--P"], "expected one argument"),
])
def test_cli_bad_input_one_line_error(args, needle):
    res = _run(args)
    assert res.returncode != 0
    assert res.stdout == ""
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("passivity: error:") and needle in err[0]
    assert "Traceback" not in res.stderr


def test_cli_main_in_process(capsys):
    from rehab_control.cli.passivity import main
    assert main(LOPES + ["--P", "0.5"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["passive"] is True and out["loop"] == "impedance"
    assert main(["--K", "-1"]) == 2
