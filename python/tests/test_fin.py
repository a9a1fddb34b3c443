"""The flexible fin from Python: the same response as `fishturn fin --json`, arrays
over the beat, a frequency response, the gait `fin`, and errors as ValueError."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import fishturn

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli(*args):
    exe = os.environ.get("FISHTURN_BIN") or str(ROOT / "target" / "release" / "fishturn")
    cmd = [exe] if os.path.exists(exe) else ["cargo", "run", "--release", "--quiet", "--manifest-path", str(ROOT / "Cargo.toml"), "--"]
    return subprocess.run(cmd + list(args), capture_output=True, text=True, check=True).stdout


def test_the_response_is_the_command_lines():
    r = fishturn.fin("film", thickness=0.12e-3, f=1.5, theta_0="30deg")
    j = json.loads(cli("fin", "--set", "thickness=0.12e-3", "--set", "f=1.5", "--set", "theta_0=30deg", "--json"))
    for key in ["bias", "amplitude", "phase", "max"]:
        assert r["curvature"][key] == j["curvature"][key]
    for key in ["resonance_hz", "shaft_torque", "power", "dissipation"]:
        assert r[key] == j[key]
    assert r["tip"] == j["tip"]
    m = r["accuracy"]["time_nodes"]
    assert r["time"].shape == (m,) and r["mean_curvature"].shape == (m,)
    assert r["modes"].shape == (m, r["accuracy"]["modes"])
    # the mean curvature is the first mode; its range bounds the maximum
    assert np.array_equal(r["mean_curvature"], r["modes"][:, 0])
    assert np.max(np.abs(r["mean_curvature"])) <= r["curvature"]["max"] * (1 + 1e-12)
    # over a beat the shaft puts in what drag and damping take out
    assert abs(r["power"] - r["dissipation"]) < 1e-8 * r["power"]


def test_a_frequency_response_continues_point_to_point():
    curve = fishturn.fin("film", vary=("f", [0.5, 1.0, 2.0]))
    assert [c["params"]["f"] for c in curve] == [0.5, 1.0, 2.0]
    alone = fishturn.fin("film", f=2.0)
    assert abs(curve[-1]["curvature"]["amplitude"] - alone["curvature"]["amplitude"]) < 1e-9 * alone["curvature"]["amplitude"]


def test_bad_fins_raise_value_errors_naming_the_parameter():
    for params, name in [({"E": 0}, "`E`"), ({"thickness": -1e-4}, "`thickness`"), ({"stiffness": 1}, "stiffness")]:
        with pytest.raises(ValueError, match=name):
            fishturn.fin("film", **params)
    with pytest.raises(ValueError, match="rubber"):
        fishturn.fin("rubber")
    with pytest.raises(ValueError, match="damping"):
        fishturn.fin("film", C_D=0, f=0.9902393, theta_0="30deg")


def test_the_gait_fin_in_python_is_the_command_lines():
    report = fishturn.steady_turns("fin", "tan2010-exp", thickness=0.15e-3)
    j = json.loads(cli("roots", "--gait", "fin", "--preset", "tan2010-exp", "--set", "thickness=0.15e-3", "--json"))
    assert len(report["roots"]) == len(j["roots"])
    assert report["roots"][0]["omega1"] == j["roots"][0]["omega1"]
    with pytest.raises(ValueError, match="fin"):
        fishturn.steady_turns("fin", "tan2010-exp", C_D=0, f=0.99, theta_0="50deg")


def test_the_fin_to_cut_is_the_command_lines():
    kw = dict(free={"thickness": (0.1e-3, 0.35e-3)}, points=16, limit={"shaft_torque_max": 1e-3})
    best = fishturn.design("fin", "tan2010-exp", minimise="T1", **kw)
    j = json.loads(
        cli(
            "design", "--gait", "fin", "--preset", "tan2010-exp", "--minimise", "T1", "--free", "thickness=0.1e-3:0.35e-3",
            "--points", "16", "--limit", "shaft_torque_max=1e-3", "--json",
        )
    )
    assert best["best"]["design"]["values"] == j["report"]["best"]["design"]["values"]
    assert best["best"]["at"] == {"limit": "shaft_torque_max"}
    assert best["best"]["design"]["outputs"]["shaft_torque_max"] <= 1e-3
    wanted = fishturn.design("fin", "tan2010-exp", target={"T1": 20.0}, **kw)
    assert wanted["excluded"] and all(d["outputs"]["shaft_torque_max"] > 1e-3 for d in wanted["excluded"])
    for bad in [dict(minimise="T1", target={"T1": 20.0}), dict(minimise="speed"), dict(minimise="T1", limit={"torque": 1.0})]:
        with pytest.raises(ValueError):
            fishturn.design("fin", "tan2010-exp", free="thickness", points=16, **bad)


# simulate's and follow's fin arguments that do not go together, and what the error names
BAD_FIN_ARGUMENTS = [
    (dict(gait="rigid", anchored_fin=True), r"anchored_fin: only with gait='fin' \(this run's gait is rigid\)"),
    (dict(gait="rigid", fin_loads="lighthill"), "fin_loads: only with gait='fin'"),
    (dict(gait="fin", fin_steps=8), "fin_steps=8: expected 16 to 8192 steps per beat"),
    (dict(gait="fin", fin_steps=64, anchored_fin=True), r"fin_steps: the anchored fin .*\(drop anchored_fin\)"),
    (dict(gait="fin", fin_loads="lighthill", anchored_fin=True), "fin_loads: the anchored fin"),
    (dict(gait="fin", fin_loads="convective"), "fin_loads=\"convective\": expected one of strip, lighthill"),
]


def test_the_free_fin_simulated_from_python_is_the_command_lines():
    run = fishturn.simulate("fin", "tan2010-exp", body="planar", duration=2.0)
    j = json.loads(cli("simulate", "--gait", "fin", "--preset", "tan2010-exp", "--body", "planar", "--duration", "2", "--json"))
    assert run["summary"]["fin"]["free"] is True
    assert run["summary"]["fin"]["curvature"] == j["summary"]["fin"]["curvature"]
    assert run["summary"]["mean_omega1"] == j["summary"]["mean_omega1"]
    assert run["curvature"].shape == run["t"].shape
    anchored = fishturn.simulate("fin", "tan2010-exp", body="planar", duration=2.0, anchored_fin=True)
    assert anchored["summary"]["fin"]["free"] is False and "curvature" not in anchored
    # Lighthill's loads on the free fin, as --fin-loads lighthill
    light = fishturn.simulate("fin", "tan2010-exp", body="planar", duration=2.0, fin_loads="lighthill")
    jl = json.loads(cli("simulate", "--gait", "fin", "--preset", "tan2010-exp", "--body", "planar", "--duration", "2",
                        "--fin-loads", "lighthill", "--json"))
    assert run["summary"]["fin"]["loads"] == "strip" and light["summary"]["fin"]["loads"] == "lighthill"
    assert light["summary"]["mean_omega1"] == jl["summary"]["mean_omega1"] != run["summary"]["mean_omega1"]
    for bad, needle in BAD_FIN_ARGUMENTS:
        with pytest.raises(ValueError, match=needle):
            fishturn.simulate(preset="tan2010-exp", body="planar", duration=1.0, **bad)


def test_the_free_fin_steered_from_python_is_the_command_lines():
    run = fishturn.follow("fin", "tan2010-exp", body="planar", heading=90, duration=2.0)
    j = json.loads(
        cli("follow", "--gait", "fin", "--preset", "tan2010-exp", "--body", "planar", "--heading", "90",
            "--duration", "2", "--json")
    )
    assert j["fin"] == {"free": True, "steps_per_beat": 128, "loads": "strip"}
    assert run["summary"]["final_error"] == j["summary"]["final_error"]
    assert run["summary"]["command_range"] == j["summary"]["command_range"]
    anchored = fishturn.follow("fin", "tan2010-exp", body="planar", heading=90, duration=2.0, anchored_fin=True)
    assert anchored["summary"]["final_error"] != run["summary"]["final_error"]
    light = fishturn.follow("fin", "tan2010-exp", body="planar", heading=90, duration=2.0, fin_loads="lighthill")
    jl = json.loads(
        cli("follow", "--gait", "fin", "--preset", "tan2010-exp", "--body", "planar", "--heading", "90",
            "--duration", "2", "--fin-loads", "lighthill", "--json")
    )
    assert jl["fin"]["loads"] == "lighthill"
    assert light["summary"]["final_error"] == jl["summary"]["final_error"] != run["summary"]["final_error"]
    for bad, needle in BAD_FIN_ARGUMENTS:
        with pytest.raises(ValueError, match=needle):
            fishturn.follow(preset="tan2010-exp", body="planar", heading=90, duration=1.0, **bad)
