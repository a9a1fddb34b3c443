"""The Python package against the command line: the same library, the same f64s."""

import _thread
import json
import math
import os
import pathlib
import signal
import subprocess
import threading

import numpy as np
import pytest

import fishturn

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli(*args):
    """Run the fishturn binary (FISHTURN_BIN, or the repository's release build)."""
    exe = os.environ.get("FISHTURN_BIN") or str(ROOT / "target" / "release" / "fishturn")
    if not os.path.exists(exe):
        cmd = ["cargo", "run", "--release", "--quiet", "--manifest-path", str(ROOT / "Cargo.toml"), "--"]
    else:
        cmd = [exe]
    out = subprocess.run(cmd + list(args), capture_output=True, text=True, check=True)
    return out.stdout


GAITS = [g["name"] for g in fishturn.gaits()]


def test_gaits_list_parameters_and_presets():
    gs = {g["name"]: g for g in fishturn.gaits()}
    assert {"rigid", "curvature", "wave", "carangiform"} <= set(gs)
    rigid = gs["rigid"]
    names = [p["name"] for p in rigid["parameters"]]
    assert "theta_b" in names and "f" in names
    theta = next(p for p in rigid["parameters"] if p["name"] == "theta_b")
    assert theta["unit"] == "rad" and theta["min"] < 0 < theta["max"]
    assert rigid["presets"]["tan2010-exp"]["values"]["f"] == 2.0


@pytest.mark.parametrize("gait", GAITS)
def test_coefficients_and_roots_equal_the_cli(gait):
    for preset in ["tan2010-sim", "tan2010-exp"]:
        c = json.loads(cli("coeffs", "--gait", gait, "--preset", preset, "--json"))
        a, A = fishturn.coefficients(gait, preset)
        assert a.dtype == np.float64 and a.shape == (6,)
        assert a.tolist() == c["a"] and A.tolist() == c["A"]
        r = json.loads(cli("roots", "--gait", gait, "--preset", preset, "--json"))
        assert fishturn.steady_turns(gait, preset) == r


def test_parameters_by_keyword_with_units():
    a1, _ = fishturn.coefficients("rigid", "tan2010-sim", theta_b="30deg")
    a2, _ = fishturn.coefficients("rigid", "tan2010-sim", theta_b=math.radians(30))
    c = json.loads(cli("coeffs", "--set", "theta_b=30deg", "--json"))
    assert a1.tolist() == a2.tolist() == c["a"]
    t = fishturn.steady_turns("rigid", "tan2010-exp", theta_b="30deg", f=2)
    assert t == json.loads(cli("roots", "--preset", "tan2010-exp", "--set", "theta_b=30deg", "--set", "f=2", "--json"))


@pytest.mark.parametrize("gait", GAITS)
def test_sweep_equals_the_cli(gait):
    g = next(x for x in fishturn.gaits() if x["name"] == gait)
    par = next(p for p in g["parameters"] if p["name"].endswith("_b"))
    bias = par["name"]
    lo, hi = (0.0, 0.6) if par["unit"] == "rad" else (0.0, 10.0)
    values = np.linspace(lo, hi, 7)
    out = fishturn.sweep(gait, "tan2010-exp", vary={bias: values})
    text = cli("sweep", "--gait", gait, "--preset", "tan2010-exp", "--vary", f"{bias}={lo}:{hi}:{(hi - lo) / 6!r}", "--format", "jsonl")
    rows = [json.loads(l) for l in text.splitlines()]
    n = len(out["omega1"])
    assert n == len(rows)
    for k, arr in out.items():
        assert len(arr) == n, k
    for i, r in enumerate(rows):
        assert out[bias][i] == r[bias]
        assert out["branch"][i] == r["branch"]
        for k in ["omega1", "v", "residual", "beat_ratio"]:
            assert out[k][i] == r[k], (k, i)
        for k in ["R", "T1"]:
            if r[k] is None:
                assert math.isnan(out[k][i])
            else:
                assert out[k][i] == r[k]
        for k in ["physical", "certified", "valid"]:
            assert bool(out[k][i]) == r[k]
        for k in ["direction", "stability"]:
            assert out[k][i] == r[k]
        assert out["event"][i] == (r["event"] or "")


def test_a_large_sweep_returns_arrays_of_the_right_length_and_dtype():
    x = np.linspace(0.0, 0.7, 100_000)
    out = fishturn.sweep("rigid", "tan2010-sim", vary={"theta_b": x})
    n = len(out["omega1"])
    assert n >= 200_000  # two roots per point at least
    assert out["theta_b"].dtype == np.float64 and out["branch"].dtype == np.int64
    assert out["physical"].dtype == np.bool_ and out["stability"].dtype.kind == "U"
    assert all(len(v) == n for v in out.values())
    # a grid of two parameters, values in any order
    grid = fishturn.sweep("rigid", "tan2010-sim", vary={"theta_b": [0.3, 0.1, 0.2], "f": [2.0, 1.0]})
    assert set(grid["f"]) == {1.0, 2.0} and len(grid["f"]) == len(grid["theta_b"])


def test_a_sweep_can_be_interrupted():
    # Python's own Ctrl-C handler, as in an interactive session: a process started in
    # the background by a non-interactive shell inherits SIGINT ignored, and then
    # interrupt_main() does nothing
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    x = np.linspace(0.0, 0.7, 3_000_000)
    timer = threading.Timer(0.2, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            fishturn.sweep("rigid", "tan2010-sim", vary={"theta_b": x})
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: fishturn.coefficients("eel"), ["eel", "rigid"]),
        (lambda: fishturn.coefficients("rigid", "nope"), ["nope", "tan2010-sim"]),
        (lambda: fishturn.coefficients(thetab=0.3), ["thetab", "theta_b"]),
        (lambda: fishturn.coefficients(theta_b="90deg"), ["theta_b", "outside its range"]),
        (lambda: fishturn.coefficients(theta_b=float("nan")), ["theta_b"]),
        (lambda: fishturn.coefficients(theta_b="abc"), ["theta_b", "not a number"]),
        (lambda: fishturn.coefficients(theta_b=[1, 2]), ["theta_b"]),
        (lambda: fishturn.sweep(vary={}), ["vary"]),
        (lambda: fishturn.sweep(vary={"theta_b": [0.1, 5.0]}), ["theta_b", "outside its range"]),
        (lambda: fishturn.sweep(vary={"nope": [0.1]}), ["nope"]),
        (lambda: fishturn.simulate(mass=0, inertia=1e-3), ["mass"]),
        (lambda: fishturn.simulate(mass=0.3, inertia=1e-3, initial=9), ["root=9"]),
        (lambda: fishturn.simulate(mass=0.3, inertia=1e-3, drag="cubic"), ["drag"]),
        (lambda: fishturn.simulate(mass=0.3, inertia=1e-3, sideslip={"S_lat": 0.01}), ["sideslip", "C_lat"]),
        (lambda: fishturn.simulate(mass=0.3, inertia=1e-3, sideslip={"S_lat": 0.01, "C_lat": -1}), ["C_lat"]),
        (lambda: fishturn.simulate(mass=0.3, inertia=1e-3, initial={"u": 0.1}), ["u", "sideslip"]),
        (lambda: fishturn.fit("/nonexistent.csv", "Cd"), ["nonexistent", "cannot read"]),
        (lambda: fishturn.fit("/nonexistent.csv", "Cdx"), ["Cdx"]),
    ],
)
def test_bad_input_raises_value_error_naming_it(call, words):
    with pytest.raises(ValueError) as e:
        call()
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_simulate_equals_the_cli():
    s = fishturn.simulate("rigid", "tan2010-sim", mass=0.3, inertia=1e-3, initial=0, duration=30.0)
    c = json.loads(cli("simulate", "--mass", "0.3", "--inertia", "1e-3", "--initial", "root=0", "--duration", "30", "--json"))
    assert s["summary"] == c["summary"]
    assert len(s["t"]) == 241 and s["t"][0] == 0.0 and s["x"].dtype == np.float64
    r = fishturn.simulate(mass=0.3, inertia=1e-3, initial={"v": 0.05}, duration=20.0)
    assert r["v"][0] == 0.05
    assert "u" not in r and r["summary"]["sideslip"] is None


def test_simulate_with_sideslip_equals_the_cli():
    s = fishturn.simulate(
        mass=0.3, inertia=1e-3, initial={"v": 0.07, "u": -0.01}, duration=20.0, sideslip={"S_lat": 0.01, "C_lat": 1}
    )
    c = json.loads(
        cli(
            "simulate", "--mass", "0.3", "--inertia", "1e-3", "--initial", "v=0.07,u=-0.01", "--duration", "20",
            "--sideslip", "S_lat=0.01,C_lat=1", "--json",
        )
    )
    assert s["summary"] == c["summary"]
    assert s["u"][0] == -0.01 and s["u"].dtype == np.float64 and len(s["u"]) == len(s["t"])
    assert s["summary"]["sideslip"]["C_lat"] == 1.0


def test_simulate_with_a_schedule_equals_the_cli(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("t,theta_b\n0,0.2\n12.5,-0.1\n")
    columns = {"t": [0.0, 12.5], "theta_b": [0.2, -0.1]}
    c = json.loads(
        cli("simulate", "--mass", "0.3", "--inertia", "1e-3", "--duration", "30", "--schedule", str(path), "--json")
    )
    for schedule in (path, str(path), columns):
        s = fishturn.simulate(mass=0.3, inertia=1e-3, duration=30.0, schedule=schedule)
        assert s["summary"] == c["summary"]
        # the change asked at 12.5 s takes effect at the 13th beat boundary (f = 1 Hz)
        assert [seg["start"] for seg in s["segments"]] == [0.0, 13.0]
        assert s["theta_b"].dtype == np.float64 and len(s["theta_b"]) == len(s["t"])
        assert np.all(s["theta_b"][s["t"] < 13.0] == 0.2) and np.all(s["theta_b"][s["t"] >= 13.0] == -0.1)
    with pytest.raises(ValueError) as e:
        fishturn.simulate(mass=0.3, inertia=1e-3, duration=30.0, schedule={"t": [0.0, 5.0, 4.0], "theta_b": [0.1] * 3})
    assert "does not come after" in str(e.value) and "column 1 (t)" in str(e.value)
    with pytest.raises(ValueError) as e:
        fishturn.simulate(mass=0.3, inertia=1e-3, duration=30.0, schedule={"t": [0.0], "thetab": [0.1]})
    assert "thetab" in str(e.value) and "not a parameter" in str(e.value)


def test_fit_equals_the_cli():
    data = ROOT / "docs" / "calibration" / "turns.csv"
    p = fishturn.fit(data, "Cd,gamma", "rigid", "tan2010-exp")
    c = json.loads(cli("fit", "--preset", "tan2010-exp", "--data", str(data), "--free", "Cd,gamma", "--json"))
    provenance = ("gait", "body", "preset", "body_preset")
    assert {k: v for k, v in p.items() if k not in provenance} == c["fit"]
    # the model and preset it was fitted on, recorded as the CLI records them (for uncertainty=)
    assert {k: p[k] for k in provenance} == {k: c[k] for k in provenance}


def _turns_columns():
    """docs/calibration/turns.csv as a dict of columns, read with the csv module."""
    import csv

    path = ROOT / "docs" / "calibration" / "turns.csv"
    lines = [l for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    rows = list(csv.reader(lines))
    return {name: [r[k] for r in rows[1:]] for k, name in enumerate(rows[0])}


def _without_lines(report):
    """A fit report with its rows' `line` (file line, or row number of columns) dropped."""
    return dict(report, rows=[{k: v for k, v in r.items() if k != "line"} for r in report["rows"]])


def test_fit_on_columns_equals_the_fit_on_the_file():
    path = ROOT / "docs" / "calibration" / "turns.csv"
    on_file = fishturn.fit(path, "Cd,gamma", "rigid", "tan2010-exp")
    cols = _turns_columns()
    p = fishturn.fit(cols, "Cd,gamma", "rigid", "tan2010-exp")
    assert [r["line"] for r in p["rows"]] == list(range(1, len(cols["f"]) + 1))
    assert _without_lines(p) == _without_lines(on_file)
    on_file = _without_lines(on_file)
    # numbers as numpy arrays (angles converted to radians as floats): the same f64s
    as_numbers = {k: (np.array([float(x) for x in v]) if k != "theta_b" else v) for k, v in cols.items()}
    assert _without_lines(fishturn.fit(as_numbers, "Cd,gamma", "rigid", "tan2010-exp")) == on_file
    rad = [math.radians(float(x.removesuffix("deg"))) for x in cols["theta_b"]]
    with_rad = dict(as_numbers, theta_b=np.array(rad))
    p = fishturn.fit(with_rad, "Cd,gamma", "rigid", "tan2010-exp")
    for a, b in zip(p["estimates"], on_file["estimates"]):
        assert a["value"] == pytest.approx(b["value"], rel=1e-9)
    # a DataFrame is read through `columns` and `frame[name]` (pandas and polars alike;
    # neither is a test dependency, so a minimal frame of numpy columns stands in)
    class Frame:
        def __init__(self, d):
            self._d = d
            self.columns = list(d)

        def __getitem__(self, name):
            return np.asarray(self._d[name], dtype=object if name == "theta_b" else float)

    assert _without_lines(fishturn.fit(Frame(cols), "Cd,gamma", "rigid", "tan2010-exp")) == on_file
    # an optional field left empty by None / NaN is the same as an empty CSV field
    t1_only = {k: v for k, v in as_numbers.items() if k not in ("R", "sigma_R")}
    blank = dict(t1_only, R=[None] * len(cols["f"]), sigma_R=np.full(len(cols["f"]), np.nan))
    assert fishturn.fit(blank, "Cd,gamma", "rigid", "tan2010-exp") == fishturn.fit(
        t1_only, "Cd,gamma", "rigid", "tan2010-exp"
    )


def test_fit_on_columns_refuses_bad_tables_naming_row_and_column():
    cols = _turns_columns()
    cases = [
        (dict(cols, f=cols["f"][:-1]), ["column", "(f)", "one length"]),
        (dict(cols, f=["1.5"] + ["x"] * (len(cols["f"]) - 1)), ["data:2", "(f)"]),
        (dict(cols, f=[True] * len(cols["f"])), ["column", "(f)", "True"]),
        (dict(cols, f="1.5"), ["column", "(f)", "sequence"]),
        ({}, ["no columns"]),
        ([1, 2, 3], ["dict of columns"]),
    ]
    for data, words in cases:
        with pytest.raises(ValueError) as e:
            fishturn.fit(data, "Cd", "rigid", "tan2010-exp")
        for w in words:
            assert w in str(e.value), (w, str(e.value))


def test_help_tells_how_to_use_sweep():
    doc = fishturn.sweep.__doc__
    assert "vary" in doc and "pandas.DataFrame" in doc


def test_track_equals_the_cli():
    import csv

    path = ROOT / "docs" / "calibration" / "run.csv"
    rows = [r for r in csv.reader(l for l in open(path) if not l.startswith("#"))][1:]
    t, x, y = (np.array([float(r[k]) for r in rows]) for k in range(3))
    p = fishturn.track(t, x, y, skip=60.0)
    c = json.loads(cli("track", "--data", str(path), "--skip", "60", "--json"))["tracks"][0]
    c.pop("file")
    assert p == c
    with pytest.raises(ValueError, match="does not increase"):
        fishturn.track([0, 1, 1], [0, 1, 2], [0, 1, 0])
    with pytest.raises(ValueError, match="loss"):
        fishturn.track(t, x, y, loss="l2")


def test_design_equals_the_cli():
    p = fishturn.design("rigid", "tan2010-exp", target={"R": -0.3}, free="theta_b")
    c = json.loads(cli("design", "--preset", "tan2010-exp", "--target", "R=-0.3", "--free", "theta_b", "--json"))
    assert p == c["report"]
    q = fishturn.design("rigid", "tan2010-exp", target={"R": -0.3}, free={"theta_b": (0.1, 0.6), "f": (1.0, 3.0)}, points=64)
    assert q["curves"]
    with pytest.raises(ValueError, match="unknown quantity"):
        fishturn.design(target={"X": 1.0}, free="theta_b")


@pytest.mark.parametrize("gait", GAITS)
def test_planar_steady_turns_equal_the_cli(gait):
    for preset in ["tan2010-sim", "tan2010-exp"]:
        r = json.loads(cli("roots", "--gait", gait, "--preset", preset, "--body", "planar", "--json"))
        t = fishturn.steady_turns(gait, preset, body="planar")
        assert t == r
        for root in t["roots"]:
            assert {"u", "beta", "speed", "eigenvalues"} <= set(root)
            assert root["speed"] == pytest.approx(math.hypot(root["u"], root["v"]), rel=1e-15)


def test_planar_body_parameters_and_presets():
    names = {b["name"] for b in fishturn.bodies()}
    assert names == {"tan2010-exp", "tan2010-sim"}
    b = next(b for b in fishturn.bodies() if b["name"] == "tan2010-sim")
    assert set(b["values"]) == {"M", "J", "m_x", "m_z", "J_a", "S_lat", "C_lat", "C_L", "C_M"}
    assert set(b["sources"]) == set(b["values"]) and "spheroid" in b["shape"]
    # a body parameter by keyword, the same as --set
    t = fishturn.steady_turns("rigid", "tan2010-sim", body="planar", theta_b="20deg", C_lat=3.0)
    c = json.loads(cli("roots", "--body", "planar", "--set", "theta_b=20deg", "--set", "C_lat=3", "--json"))
    assert t == c
    # the body of another preset under the gait's preset
    t = fishturn.steady_turns("rigid", "tan2010-sim", body="planar", body_preset="tan2010-exp")
    c = json.loads(cli("roots", "--body", "planar", "--body-preset", "tan2010-exp", "--json"))
    assert t == c
    # with a bias the fish drifts: u is not zero on the forward turn
    fwd = [r for r in fishturn.steady_turns(theta_b="20deg", body="planar")["roots"] if r["physical"]]
    assert fwd and all(abs(r["u"]) > 1e-4 for r in fwd)


def test_planar_sweep_equals_the_cli():
    values = np.linspace(0.0, 0.5, 6)
    out = fishturn.sweep("rigid", "tan2010-sim", vary={"theta_b": values}, body="planar")
    text = cli("sweep", "--vary", "theta_b=0:0.5:0.1", "--body", "planar", "--format", "jsonl")
    rows = [json.loads(l) for l in text.splitlines()]
    assert len(rows) == len(out["omega1"])
    for i, r in enumerate(rows):
        for k in ["omega1", "v", "u", "beta", "speed"]:
            assert out[k][i] == r[k], (k, i)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: fishturn.steady_turns(body="round"), ["body", "paper", "planar"]),
        (lambda: fishturn.steady_turns(body="planar", M=-1.0), ["M"]),
        (lambda: fishturn.steady_turns(body="planar", C_lat=float("inf")), ["C_lat"]),
        (lambda: fishturn.steady_turns(body="planar", body_preset="nope"), ["nope", "tan2010-sim"]),
        (lambda: fishturn.steady_turns(body_preset="tan2010-sim"), ["body_preset", "planar"]),
        (lambda: fishturn.steady_turns(C_lat=1.0), ["C_lat"]),
        (lambda: fishturn.simulate(body="planar", mass=0.3), ["mass", "planar"]),
    ],
)
def test_bad_planar_input_raises_value_error_naming_it(call, words):
    with pytest.raises(ValueError) as e:
        call()
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_track_reports_the_drift_angle_from_a_heading():
    t = np.linspace(0.0, 60.0, 240)
    a = 0.3 - 0.1 * t  # clockwise
    x, y = 0.5 * np.cos(a), 0.5 * np.sin(a)
    velocity = a - math.pi / 2
    beta = -0.2  # heading turned clockwise from the velocity ... toward the centre of a clockwise turn
    p = fishturn.track(t, x, y, heading=velocity + beta, heading_zero="x")
    assert p["drift"]["mean"] == pytest.approx(beta, abs=1e-9)
    assert p["drift"]["into_turn"] is True
    q = fishturn.track(t, x, y, heading=velocity + beta - math.pi / 2)
    assert q["drift"]["mean"] == pytest.approx(beta, abs=1e-9)
    assert "drift" not in fishturn.track(t, x, y)
    with pytest.raises(ValueError, match="heading_zero"):
        fishturn.track(t, x, y, heading=velocity, heading_zero="z")


def test_the_readme_python_example_prints_what_the_readme_shows(capsys):
    import re

    text = (ROOT / "README.md").read_text()
    m = re.search(r"```python\n(.*?)```\n\nprints[^\n]*\n\n```text\n(.*?)```", text, re.S)
    assert m, "the README's Python example and its output block"
    code, expected = m.group(1), m.group(2)
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out == expected


def test_follow_matches_the_command_line_and_refuses_bad_input(tmp_path):
    run = fishturn.follow("rigid", "tan2010-exp", mass=0.3, inertia=1e-3, heading=90, duration=40)
    s = run["summary"]
    assert s["settling_beats"] <= 20 and s["overshoot"] < 0.1
    assert run["controller"]["designed"]
    assert set(run) >= {"t", "x", "z", "heading", "theta_b", "reference", "beats", "summary"}
    assert abs(run["heading"][-1] - np.pi / 2) < np.radians(2)
    # the same run as the command line
    out = json.loads(
        cli("follow", "--preset", "tan2010-exp", "--mass", "0.3", "--inertia", "1e-3", "--heading", "90",
            "--duration", "40", "--json")
    )
    assert out["summary"]["settling_time"] == s["settling_time"]
    assert out["summary"]["overshoot"] == s["overshoot"]
    # waypoints from an array and from a file give the same run
    square = np.array([[0, 2], [-2, 2], [-2, 0], [0, 0]], dtype=float)
    a = fishturn.follow("rigid", "tan2010-exp", mass=0.3, inertia=1e-3, waypoints=square)
    f = tmp_path / "sq.csv"
    f.write_text("x,z\n0,2\n-2,2\n-2,0\n0,0\n")
    b = fishturn.follow("rigid", "tan2010-exp", mass=0.3, inertia=1e-3, waypoints=f)
    assert np.array_equal(a["x"], b["x"]) and all(w["reached"] is not None for w in a["summary"]["waypoints"])
    # the speed held by the frequency: the same as the command line
    held = fishturn.follow("rigid", "tan2010-exp", mass=0.3, inertia=1e-3, heading=90, duration=40, speed=0.08)
    out = json.loads(
        cli("follow", "--preset", "tan2010-exp", "--mass", "0.3", "--inertia", "1e-3", "--heading", "90",
            "--duration", "40", "--speed", "0.08", "--json")
    )
    assert out["summary"]["mean_speed"] == held["summary"]["mean_speed"]
    assert abs(held["summary"]["speed_error"]) < 0.01 and np.all(held["f"] <= 4.0)
    for kwargs, needle in [
        ({"heading": 90, "speed": -1.0}, "speed"),
        ({"heading": float("nan")}, "heading"),
        ({"heading": 90, "circle": 0.5}, "exactly one task"),
        ({"waypoints": [[0, 2], [0, 2.1]]}, "waypoint 1"),
        ({"heading": 90, "limits": ("-90deg", "10deg")}, "lower limit"),
        ({"heading": 90, "gains": {"kq": 1}}, "kq"),
        ({"heading": 90, "actuate": "theta_x"}, "theta_x"),
    ]:
        with pytest.raises(ValueError, match=needle):
            fishturn.follow("rigid", "tan2010-exp", mass=0.3, inertia=1e-3, **kwargs)


def test_the_core_package_needs_numpy_only():
    """Without the campaign extras (dask, pandas, SALib, pyarrow) everything but
    fishturn.sensitivity and fishturn.campaign works."""
    import sys

    code = (
        "import sys\n"
        "for m in ('dask', 'distributed', 'pandas', 'SALib', 'pyarrow'): sys.modules[m] = None\n"
        "import fishturn\n"
        "assert fishturn.steady_turns('rigid', 'tan2010-exp')['roots']\n"
        "assert fishturn.evaluate('rigid', 'tan2010-exp', samples={'f': [1.0, 2.0]})['found'].all()\n"
        "try:\n"
        "    fishturn.sobol(lambda x: x[:, 0], {'a': (0, 1)}, n=8)\n"
        "except ImportError as e:\n"
        "    assert 'fishturn[campaign]' in str(e)\n"
        "else:\n"
        "    raise AssertionError('sobol ran without SALib')\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_periodic_turns_equal_the_cli():
    c = json.loads(cli("roots", "--periodic", "--mass", "0.3", "--inertia", "1e-3", "--json"))
    p = fishturn.steady_turns("rigid", "tan2010-sim", periodic=True, mass=0.3, inertia=1e-3)
    assert p == c
    first = p["roots"][0]["periodic"]
    assert first["stability"] == "stable" and len(first["multipliers"]) == 2
    # the time-domain turn of a 0.3 kg robot is ~9 % slower than the averaged one
    assert first["omega1"] == pytest.approx(0.9072 * p["roots"][0]["omega1"], rel=1e-3)
    planar = fishturn.steady_turns("rigid", "tan2010-exp", body="planar", periodic=True)
    assert planar == json.loads(cli("roots", "--preset", "tan2010-exp", "--body", "planar", "--periodic", "--json"))
    assert all("u" in r["periodic"] for r in planar["roots"] if r["periodic"] is not None)


def test_a_periodic_sweep_equals_the_cli():
    t = fishturn.sweep(
        "rigid", "tan2010-sim", vary={"theta_b": np.radians([10.0, 20.0, 30.0])}, periodic=True, mass=0.3, inertia=1e-3
    )
    lines = cli("sweep", "--vary", "theta_b=10deg:30deg:10deg", "--periodic", "--mass", "0.3", "--inertia", "1e-3")
    rows = [line.split(",") for line in lines.strip().splitlines()]
    header, rows = rows[0], rows[1:]
    k = header.index("periodic_omega1")
    assert [float(r[k]) for r in rows] == list(t["periodic_omega1"])
    assert [r[header.index("periodic_stability")] for r in rows] == list(t["periodic_stability"])
    assert t["periodic_reason"].dtype.kind == "U"


def test_periodic_design_and_fit_equal_the_cli():
    p = fishturn.design(
        "rigid", "tan2010-exp", target={"R": -0.3}, free={"theta_b": (0.2, 0.7)}, points=64, periodic=True, mass=0.3,
        inertia=1e-3,
    )
    c = json.loads(cli("design", "--preset", "tan2010-exp", "--target", "R=-0.3", "--free", "theta_b=0.2:0.7",
                       "--points", "64", "--periodic", "--mass", "0.3", "--inertia", "1e-3", "--json"))
    assert p == c["report"] and p["designs"]
    assert all(d["periodic"]["R"] == pytest.approx(-0.3, rel=1e-9) for d in p["designs"])
    data = str(ROOT / "docs" / "calibration" / "few-turns.csv")
    f = fishturn.fit(data, "Cd", "rigid", "tan2010-exp", starts=2, periodic=True, mass=0.3, inertia=1e-3)
    g = json.loads(cli("fit", "--preset", "tan2010-exp", "--data", data, "--free", "Cd", "--starts", "2", "--periodic",
                       "--mass", "0.3", "--inertia", "1e-3", "--json"))
    assert f["estimates"] == g["fit"]["estimates"]
    assert all(r["periodic"] is not None for r in f["rows"])


@pytest.mark.parametrize(
    "call,words",
    [
        (lambda: fishturn.steady_turns(periodic=True), ["mass", "inertia"]),
        (lambda: fishturn.steady_turns(mass=0.3, inertia=1e-3), ["periodic=True"]),
        (lambda: fishturn.steady_turns(periodic=True, mass=-1.0, inertia=1e-3), ["mass", "positive"]),
        (lambda: fishturn.steady_turns(body="planar", periodic=True, mass=0.3, inertia=1e-3), ["planar", "M"]),
        (lambda: fishturn.steady_turns(periodic=True, mass=0.3, inertia=1e-3, periodic_accuracy=1e-20), ["accuracy"]),
        (lambda: fishturn.steady_turns(periodic=True, mass=0.3, inertia=1e-3, drag="cubic"), ["drag"]),
    ],
)
def test_bad_periodic_input_raises_value_error_naming_it(call, words):
    with pytest.raises(ValueError) as e:
        call()
    for w in words:
        assert w in str(e.value), (w, str(e.value))
