"""Uncertainty from a fit, Sobol' sensitivity and Dask campaigns (issue 23):
the delta method against Monte Carlo, SALib's indices against a function with
known ones, a LocalCluster's campaigns against the serial call bit for bit, a
worker killed mid-campaign, a resumed campaign, and the refusals."""

import json
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import fishturn

ROOT = pathlib.Path(__file__).resolve().parents[2]
TURNS = str(ROOT / "docs" / "calibration" / "turns.csv")

pd = pytest.importorskip("pandas")
pytest.importorskip("dask.distributed")
pytest.importorskip("SALib")
pytest.importorskip("pyarrow")

from fishturn import campaign  # noqa: E402


def cli(*args):
    exe = os.environ.get("FISHTURN_BIN") or str(ROOT / "target" / "release" / "fishturn")
    out = subprocess.run([exe] + list(args), capture_output=True, text=True, check=True)
    return out.stdout


@pytest.fixture(scope="module")
def fit():
    return fishturn.fit(TURNS, "Cd,gamma", "rigid", "tan2010-exp")


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as c:
            yield c


def same(a, b):
    """Two frames with the same columns, index and bits in every column."""
    assert list(a.columns) == list(b.columns)
    assert np.array_equal(a.index.to_numpy(), b.index.to_numpy())
    for c in a.columns:
        x, y = a[c].to_numpy(), b[c].to_numpy()
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), c


# --- uncertainty -------------------------------------------------------------------


def test_uncertainty_equals_the_cli_and_carries_the_fit(fit, tmp_path):
    path = tmp_path / "fit.json"
    path.write_text(cli("fit", "--preset", "tan2010-exp", "--data", TURNS, "--free", "Cd,gamma", "--json"))
    mine = fishturn.steady_turns("rigid", "tan2010-exp", uncertainty=fit, theta_b="25deg")
    theirs = json.loads(cli("roots", "--preset", "tan2010-exp", "--set", "theta_b=25deg", "--uncertainty", str(path), "--json"))
    assert mine["roots"][0]["uncertainty"]["R"] == theirs["roots"][0]["uncertainty"]["R"]
    assert mine["roots"][0]["R"] == theirs["roots"][0]["R"]
    # the file works as well as the dict
    again = fishturn.steady_turns("rigid", "tan2010-exp", uncertainty=path, theta_b="25deg")
    assert again["roots"][0]["uncertainty"] == theirs["roots"][0]["uncertainty"]
    # a covariance as a numpy array is taken as its values
    edited = dict(fit, covariance=np.asarray(fit["covariance"]))
    assert fishturn.steady_turns("rigid", "tan2010-exp", uncertainty=edited, theta_b="25deg")["roots"][0]["uncertainty"] == mine["roots"][0]["uncertainty"]
    # "with what probability does this bias give |R| < 0.3 m?", as the CLI answers it
    ev = fishturn.steady_turns("rigid", "tan2010-exp", uncertainty=fit, theta_b="25deg", probability=["|R|<0.3", "T1>30"])
    cli_ev = json.loads(cli("roots", "--preset", "tan2010-exp", "--set", "theta_b=25deg", "--uncertainty", str(path),
                            "--probability", "|R|<0.3", "--probability", "T1>30", "--json"))
    assert ev["roots"][0]["uncertainty"]["probability"] == cli_ev["roots"][0]["uncertainty"]["probability"]
    with pytest.raises(ValueError, match="probability"):
        fishturn.steady_turns("rigid", "tan2010-exp", probability="|R|<0.3")
    band = mine["roots"][0]["uncertainty"]["T1"]
    assert band["lo"] < mine["roots"][0]["T1"] < band["hi"] and band["se"] > 0


@pytest.mark.parametrize("deg", [10.0, 20.0, 35.0])
def test_delta_method_agrees_with_monte_carlo_through_the_campaign(fit, deg):
    n = 10_000
    turns = fishturn.steady_turns("rigid", "tan2010-exp", uncertainty=fit, theta_b=f"{deg}deg")
    u = turns["roots"][0]["uncertainty"]
    mc = campaign.monte_carlo("rigid", "tan2010-exp", fit=fit, n=n, seed=int(deg), client="serial", theta_b=f"{deg}deg").compute()
    assert mc["in_range"].all() and mc["found"].all()
    for q in ("R", "T1"):
        sd = mc[q].std(ddof=1)
        err = sd / np.sqrt(2 * (n - 1))
        assert abs(sd - u[q]["se"]) < 3 * err, (q, sd, u[q]["se"], err)


def test_sweep_and_design_carry_bands_and_probabilities(fit):
    t = fishturn.sweep("rigid", "tan2010-exp", vary={"theta_b": np.radians([10, 20, 30])}, uncertainty=fit)
    forward = t["physical"]
    assert np.all(t["se_R"][forward] > 0) and np.all(t["R_lo"][forward] < t["R"][forward])
    d = fishturn.design("rigid", "tan2010-exp", target={"R": -0.3}, free="theta_b", uncertainty=fit, tolerance=0.003)
    p = d["uncertainty"]["designs"][0]["probability"]
    assert 0.5 < p < 1.0, p
    wider = fishturn.design("rigid", "tan2010-exp", target={"R": -0.3}, free="theta_b", uncertainty=fit, tolerance="5%")
    assert wider["uncertainty"]["designs"][0]["probability"] > p


def test_bad_calibrations_are_refused_naming_the_parameter(fit, tmp_path):
    with pytest.raises(ValueError, match="preset `tan2010-exp`"):
        fishturn.steady_turns("rigid", "tan2010-sim", uncertainty=fit)
    with pytest.raises(ValueError, match="gait `rigid`"):
        fishturn.steady_turns("curvature", "tan2010-exp", uncertainty=fit)
    with pytest.raises(ValueError, match="`Cd` is estimated"):
        fishturn.steady_turns("rigid", "tan2010-exp", uncertainty=fit, Cd=0.3)
    with pytest.raises(ValueError, match="`gamma`"):
        fishturn.sweep("rigid", "tan2010-exp", vary={"gamma": [1e-4, 2e-4]}, uncertainty=fit)
    no_cov = dict(fit, covariance=[[None, None], [None, None]])
    with pytest.raises(ValueError, match="`Cd` has no covariance entry"):
        fishturn.steady_turns("rigid", "tan2010-exp", uncertainty=no_cov)
    with pytest.raises(ValueError, match="cannot read"):
        fishturn.steady_turns("rigid", "tan2010-exp", uncertainty=tmp_path / "none.json")
    with pytest.raises(ValueError, match="preset `tan2010-exp`"):
        campaign.monte_carlo("rigid", "tan2010-sim", fit=fit, n=10, client="serial")


# --- sensitivity -------------------------------------------------------------------


def test_sobol_reproduces_the_ishigami_indices_within_their_intervals():
    a, b = 7.0, 0.1

    def ishigami(x):
        return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])

    v = a * a / 8 + b * np.pi**4 / 5 + b * b * np.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + b * np.pi**4 / 5) ** 2
    v2 = a * a / 8
    v13 = b * b * np.pi**8 * (1 / 18 - 1 / 50)
    s1 = np.array([v1, v2, 0.0]) / v
    st = np.array([v1 + v13, v2, v13]) / v
    pi = (-np.pi, np.pi)
    r = fishturn.sobol(ishigami, {"x1": pi, "x2": pi, "x3": pi}, n=4096, seed=3)
    assert r["missing"] == 0 and r["evaluations"] == 4096 * 5
    assert np.all(np.abs(r["S1"] - s1) <= r["S1_conf"]), (r["S1"], s1, r["S1_conf"])
    assert np.all(np.abs(r["ST"] - st) <= r["ST_conf"]), (r["ST"], st, r["ST_conf"])


def test_sensitivity_of_the_period_is_sensible_and_reports_missing_turns():
    bounds = {"theta_b": ("5deg", "40deg"), "f": (1.0, 3.0), "Cd": (0.1, 0.3), "gamma": (2e-4, 6e-4)}
    r = fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds, output="T1", n=1024)
    assert r["names"] == list(bounds) and r["missing"] == 0
    assert np.all(r["S1"] <= r["ST"] + r["S1_conf"] + r["ST_conf"])
    assert r["S1"].sum() <= 1 + r["S1_conf"].sum()
    # the bias and the beat decide the period; the drag hardly does
    assert r["ST"][0] > 0.2 and r["ST"][1] > 0.2 and r["ST"][2] < 0.05
    # the planar body has no forward stable turn at large biases: counted, not dropped silently
    p = fishturn.sensitivity("rigid", "tan2010-exp", body="planar", bounds={"theta_b": ("20deg", "60deg"), "f": (1, 3)}, output="T1", n=256)
    assert p["missing"] > 0 and p["dropped"] > 0 and p["used"] + p["dropped"] == 256


def test_sensitivity_of_a_simulated_summary():
    r = fishturn.sensitivity(
        "rigid", "tan2010-exp", bounds={"theta_b": ("10deg", "30deg"), "f": (1.5, 2.5)}, output="mean_omega1",
        n=64, duration=60.0, mass=0.3, inertia=1e-3,
    )
    assert r["output"] == "mean_omega1" and r["missing"] == 0
    assert np.all(r["ST"] > 0.05)


def test_sensitivity_of_the_exact_periodic_turn_is_sobol_on_its_column():
    bounds = {"theta_b": ("10deg", "30deg"), "f": (1.0, 3.0)}
    kw = dict(bounds=bounds, output="|R|", n=16, seed=2, body="planar")
    r = fishturn.sensitivity("rigid", "tan2010-exp", periodic=True, **kw)
    assert r["periodic"] is True and r["output"] == "|R|"

    def column(x):
        c = fishturn.evaluate("rigid", "tan2010-exp", samples={"theta_b": x[:, 0], "f": x[:, 1]}, body="planar", periodic=True)
        y = np.abs(c["R_periodic"])
        y[~c["periodic_found"]] = np.nan
        return y

    si = {k: (fishturn._angle(a), fishturn._angle(b)) for k, (a, b) in bounds.items()}
    direct = fishturn.sobol(column, si, n=16, seed=2)
    for key in ("S1", "ST"):
        assert r[key].tobytes() == direct[key].tobytes(), key
    # the averaged turn's indices are another computation
    averaged = fishturn.sensitivity("rigid", "tan2010-exp", **kw)
    assert averaged["periodic"] is False and averaged["ST"].tobytes() != r["ST"].tobytes()
    with pytest.raises(ValueError, match="planar"):
        fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds, n=16, periodic=True)
    with pytest.raises(ValueError, match="periodic=True"):
        fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds, n=16, periodic=True, body="planar", output="beta")


def test_sensitivity_refuses_bad_bounds_naming_the_parameter():
    with pytest.raises(ValueError, match=r"bounds\['f'\].*empty"):
        fishturn.sensitivity("rigid", "tan2010-exp", bounds={"f": (2, 2)})
    with pytest.raises(ValueError, match=r"bounds\['theta_b'\].*outside the range"):
        fishturn.sensitivity("rigid", "tan2010-exp", bounds={"theta_b": ("0deg", "90deg")})
    with pytest.raises(ValueError, match="unknown parameter `C_lat`"):
        fishturn.sensitivity("rigid", "tan2010-exp", bounds={"C_lat": (1, 2)})
    with pytest.raises(ValueError, match="power of 2"):
        fishturn.sensitivity("rigid", "tan2010-exp", bounds={"f": (1, 2)}, n=1000)
    with pytest.raises(ValueError, match="duration"):
        fishturn.sensitivity("rigid", "tan2010-exp", bounds={"f": (1, 2)}, output="settling_time")


# --- campaigns ---------------------------------------------------------------------


def test_a_local_cluster_gives_the_serial_result_bit_for_bit(client, tmp_path):
    samples = {"theta_b": np.radians(np.linspace(5, 40, 1500)), "f": np.linspace(1, 3, 1500)}
    serial = campaign.evaluate("rigid", "tan2010-exp", samples=samples, client="serial", chunk=1500).compute()
    for chunk in (100, 333):
        same(serial, campaign.evaluate("rigid", "tan2010-exp", samples=samples, client=client, chunk=chunk).compute())
    # to Parquet, and Monte Carlo with per-run seeds: any partitioning, the same runs
    on_disk = campaign.evaluate("rigid", "tan2010-exp", samples=samples, client=client, chunk=200, path=tmp_path / "e").compute()
    same(serial, on_disk)
    fit = fishturn.fit(TURNS, "Cd,gamma", "rigid", "tan2010-exp")
    a = campaign.monte_carlo("rigid", "tan2010-exp", fit=fit, n=3000, client="serial", chunk=3000).compute()
    b = campaign.monte_carlo("rigid", "tan2010-exp", fit=fit, n=3000, client=client, chunk=250, path=tmp_path / "mc").compute()
    same(a, b)
    sims = {"theta_b": np.radians(np.linspace(10, 30, 40))}
    s1 = campaign.simulate("rigid", "tan2010-exp", samples=sims, duration=40.0, mass=0.3, inertia=1e-3, client="serial").compute()
    s2 = campaign.simulate("rigid", "tan2010-exp", samples=sims, duration=40.0, mass=0.3, inertia=1e-3, client=client, chunk=7).compute()
    same(s1, s2)
    direct = fishturn.simulate_many("rigid", "tan2010-exp", samples=sims, duration=40.0, mass=0.3, inertia=1e-3)
    assert direct["mean_omega1"].tobytes() == s1["mean_omega1"].to_numpy().tobytes()


def test_a_worker_killed_mid_campaign_loses_and_duplicates_nothing(client, tmp_path):
    import signal

    sims = {"theta_b": np.radians(np.linspace(5, 40, 480))}
    kw = dict(samples=sims, duration=100.0, mass=0.3, inertia=1e-3)
    out = tmp_path / "sim"
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    killed = []

    def kill_when_started():
        deadline = time.time() + 60
        while time.time() < deadline:
            if out.exists() and any(p.name.startswith("part-") for p in out.iterdir()):
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)
                return
            time.sleep(0.005)

    t = threading.Thread(target=kill_when_started)
    t.start()
    got = campaign.simulate("rigid", "tan2010-exp", client=client, chunk=8, path=out, **kw).compute()
    t.join()
    assert killed, "the worker was not killed during the campaign"
    parts = sorted(p.name for p in out.iterdir() if p.suffix == ".parquet")
    assert len(parts) == 60 and not [p for p in out.iterdir() if ".tmp-" in p.name]
    assert np.array_equal(np.sort(got["run"].to_numpy()), np.arange(480))
    same(campaign.simulate("rigid", "tan2010-exp", client="serial", chunk=480, **kw).compute(), got)


def test_a_resumed_campaign_computes_only_the_missing_partitions(client, tmp_path):
    samples = {"theta_b": np.radians(np.linspace(5, 40, 1000))}
    out = tmp_path / "resume"
    first = campaign.evaluate("rigid", "tan2010-exp", samples=samples, client=client, chunk=100, path=out).compute()
    files = sorted(out.glob("part-*.parquet"))
    assert len(files) == 10
    stamps = {f.name: f.stat().st_mtime_ns for f in files}
    for f in (files[3], files[7]):
        f.unlink()
    time.sleep(0.01)
    again = campaign.evaluate("rigid", "tan2010-exp", samples=samples, client=client, chunk=100, path=out).compute()
    same(first, again)
    now = {f.name: f.stat().st_mtime_ns for f in sorted(out.glob("part-*.parquet"))}
    changed = sorted(k for k in now if now[k] != stamps[k])
    assert changed == [files[3].name, files[7].name]
    # another campaign in the same place is refused
    with pytest.raises(ValueError, match="holds another campaign"):
        campaign.evaluate("rigid", "tan2010-exp", samples=samples, client="serial", chunk=100, path=out, f=2.5)


def test_campaign_input_is_checked_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="row 1: `theta_b`"):
        campaign.evaluate("rigid", "tan2010-exp", samples={"theta_b": [0.1, 2.0]}, client="serial", path=tmp_path / "x")
    assert not (tmp_path / "x").exists()
    with pytest.raises(ValueError, match="chunk"):
        campaign.evaluate("rigid", "tan2010-exp", samples={"theta_b": [0.1]}, client="serial", chunk=0)
    with pytest.raises(ValueError, match="duration"):
        campaign.simulate("rigid", "tan2010-exp", samples={"theta_b": [0.1]}, duration=-1, mass=0.3, inertia=1e-3)
    with pytest.raises(ValueError, match="mass and inertia"):
        campaign.simulate("rigid", "tan2010-exp", samples={"theta_b": [0.1]}, duration=10, client="serial")


def test_the_documented_sensitivity_study_is_current():
    """docs/campaigns.md's worked example (docs/figures/sensitivity.py) as the code computes it today."""
    record = json.loads((ROOT / "docs" / "campaigns" / "sensitivity-T1.json").read_text())
    bounds = {k: tuple(v) for k, v in record["bounds"].items()}
    r = fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds, output="T1", n=record["n"], seed=0)
    for key in ("S1", "S1_conf", "ST", "ST_conf"):
        assert r[key].tolist() == record[key], key
    assert r["missing"] == record["missing"] == 0


def test_sensitivity_on_a_cluster_equals_one_process(client):
    bounds = {"theta_b": ("5deg", "40deg"), "f": (1.0, 3.0)}
    a = fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds, output="R", n=256)
    b = fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds, output="R", n=256, client=client, chunk=300)
    for key in ("S1", "S1_conf", "ST", "ST_conf"):
        assert a[key].tobytes() == b[key].tobytes(), key
    s = dict(duration=40.0, mass=0.3, inertia=1e-3)
    c = fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds, output="settling_time", n=16, **s)
    d = fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds, output="settling_time", n=16, client=client, chunk=20, **s)
    assert c["ST"].tobytes() == d["ST"].tobytes() and c["missing"] == d["missing"]


def test_the_periodic_turns_of_a_campaign_are_the_cli_s(client):
    # each row's settling turn continued to the exact periodic turn of the planar
    # body: the same as `fishturn roots --body planar --periodic`, serially and on
    # the cluster
    fs = np.array([1.0, 2.0, 3.0])
    direct = fishturn.evaluate("rigid", "tan2010-exp", samples={"f": fs}, body="planar", periodic=True)
    for k, f in enumerate(fs):
        out = json.loads(cli("roots", "--gait", "rigid", "--preset", "tan2010-exp", "--body", "planar", "--set", f"f={f}", "--periodic", "--json"))
        first = out["roots"][0]["periodic"]
        assert direct["periodic_found"][k] and first["stability"] == "stable"
        assert direct["T1_periodic"][k] == first["T1"] and direct["R_periodic"][k] == first["R"]
        assert direct["omega1_periodic"][k] == first["omega1"] and direct["v_periodic"][k] == first["v"]
    # and the averaged columns are the plain evaluate's
    plain = fishturn.evaluate("rigid", "tan2010-exp", samples={"f": fs}, body="planar")
    for key, col in plain.items():
        assert np.array_equal(col, direct[key]), key
    serial = campaign.evaluate("rigid", "tan2010-exp", samples={"f": fs}, body="planar", periodic=True, client="serial").compute()
    same(serial, campaign.evaluate("rigid", "tan2010-exp", samples={"f": fs}, body="planar", periodic=True, client=client, chunk=1).compute())
    assert np.array_equal(serial["T1_periodic"].to_numpy(), direct["T1_periodic"])
    with pytest.raises(ValueError, match="planar body only"):
        fishturn.evaluate("rigid", "tan2010-exp", samples={"f": fs}, periodic=True)
    with pytest.raises(ValueError, match="planar body only"):
        campaign.evaluate("rigid", "tan2010-exp", samples={"f": fs}, periodic=True, client="serial")
