"""`emuscl riemann DECK.toml [--json] [--plot FILE.png --time T]`."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from emuscl.cli import main

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
DESIGN_KEYS = ["p_star", "u_star", "u_star_left", "u_star_right", "rho_star_left",
               "rho_star_right", "vacuum", "waves"]
KINDS = {"shock", "rarefaction", "elastic_shock", "plastic_shock", "elastoplastic_shock",
         "elastic_rarefaction", "plastic_rarefaction"}


def run_module(*args):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "emuscl", *args], capture_output=True,
                          text=True, cwd=ROOT, env=env, timeout=300)


def _check_waves(waves):
    assert isinstance(waves, list) and waves
    for w in waves:
        assert w["side"] in ("left", "right")
        assert w["kind"] in KINDS
        if "speed" in w:
            assert set(w) == {"side", "kind", "speed"}
            speeds = [w["speed"]]
        else:
            assert set(w) == {"side", "kind", "speed_head", "speed_tail"}
            speeds = [w["speed_head"], w["speed_tail"]]
        for s in speeds:
            assert isinstance(s, float)
            assert (s < 0) if w["side"] == "left" else (s > 0)


def test_json_problem_II_subprocess():
    proc = run_module("riemann", str(EXAMPLES / "riemann_II.toml"), "--json")
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stdout.splitlines() if line.strip()]
    assert len(lines) == 1  # one JSON object
    data = json.loads(lines[0])
    assert list(data) == DESIGN_KEYS
    assert data["vacuum"] is False
    assert data["u_star"] == data["u_star_left"] == data["u_star_right"]
    assert 5.0e9 < data["p_star"] < 6.5e9
    _check_waves(data["waves"])
    assert [(w["side"], w["kind"]) for w in data["waves"]] == [
        ("left", "elastic_shock"), ("left", "plastic_shock"), ("right", "shock")]
    assert data["rho_star_right"] > 1361.9  # the water is shocked further


def test_json_problem_I_vacuum(capsys):
    assert main(["riemann", str(EXAMPLES / "riemann_I.toml"), "--json"]) == 0
    out, err = capsys.readouterr()
    data = json.loads(out)
    assert list(data) == DESIGN_KEYS
    assert data["vacuum"] is True and data["u_star"] is None and data["p_star"] == 0.0
    assert data["u_star_left"] < data["u_star_right"]
    assert [w["kind"] for w in data["waves"]] == ["elastic_rarefaction", "plastic_rarefaction",
                                                  "elastic_shock"]
    _check_waves(data["waves"])
    assert "yield line" in err  # the deck's warning about the rounded density


def test_json_problem_III(capsys):
    assert main(["riemann", str(EXAMPLES / "riemann_III.toml"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [(w["side"], w["kind"]) for w in data["waves"]] == [
        ("left", "elastic_shock"), ("right", "shock")]


def test_human_summary(capsys):
    assert main(["riemann", str(EXAMPLES / "riemann_II.toml")]) == 0
    out = capsys.readouterr().out
    for text in ("P*", "u*", "rho*_left", "rho*_right", "elastic_shock", "plastic_shock",
                 "steel | water"):
        assert text in out


def test_plot(tmp_path, capsys):
    png = tmp_path / "r1.png"
    assert main(["riemann", str(EXAMPLES / "riemann_I.toml"), "--plot", str(png),
                 "--time", "2e-4"]) == 0
    assert png.stat().st_size > 1000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _deck(tmp_path, text, name="deck.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


GOOD_LAYERS = """
[[layers]]
material = "air"
x = [-1.0, 0.0]
cells = 10
state = { rho = 1.0, u = 0.0, p = 1.0e5 }

[[layers]]
material = "air"
x = [0.0, 1.0]
cells = 10
state = { rho = 0.125, u = 0.0, p = 1.0e4 }
"""

BAD_DECKS = {
    "unknown_material": "[run]\nt_end = 1e-3\n" + GOOD_LAYERS.replace('"air"', '"unobtainium"', 1),
    "unknown_key": "[run]\nt_end = 1e-3\ncolour = 'red'\n" + GOOD_LAYERS,
    "three_layers": "[run]\nt_end = 1e-3\n" + GOOD_LAYERS + """
[[layers]]
material = "air"
x = [1.0, 2.0]
cells = 10
state = { rho = 1.0, u = 0.0, p = 1.0e5 }
""",
    "beyond_yield": """[run]
t_end = 1e-3
[[layers]]
material = "steel"
x = [-1.0, 0.0]
cells = 10
state = { rho = 9000.0, u = 0.0, p = 1.0e5 }
[[layers]]
material = "air"
x = [0.0, 1.0]
cells = 10
state = { rho = 1.0, u = 0.0, p = 1.0e5 }
""",
    "not_toml": "[run\nt_end = ",
}


@pytest.mark.parametrize("name", sorted(BAD_DECKS))
def test_bad_deck_exits_2_with_one_line(tmp_path, capsys, name):
    path = _deck(tmp_path, BAD_DECKS[name])
    code = main(["riemann", str(path), "--json"])
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err


def test_bad_input_subprocess(tmp_path):
    missing = run_module("riemann", str(tmp_path / "nope.toml"), "--json")
    assert missing.returncode == 2
    assert len(missing.stderr.strip().splitlines()) == 1
    assert "nope.toml" in missing.stderr
    bad_time = run_module("riemann", str(EXAMPLES / "riemann_II.toml"), "--plot",
                          str(tmp_path / "x.png"), "--time", "-1")
    assert bad_time.returncode == 2
    assert len(bad_time.stderr.strip().splitlines()) == 1
    assert "Traceback" not in bad_time.stderr


def test_time_without_plot_is_an_error(capsys):
    code = main(["riemann", str(EXAMPLES / "riemann_II.toml"), "--time", "1e-4"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1

