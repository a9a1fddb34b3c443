"""docs/figures/sensitivity-T1.svg and docs/campaigns/sensitivity-T1.json: the
worked example of docs/campaigns.md — Sobol' indices of the turning period T1
over the ten parameters of the tan2010-exp rigid tail and body, each within
±20 % of the preset (the water's density within 1000–1025 kg/m³).

    python docs/figures/sensitivity.py      (needs fishturn[campaign] and matplotlib)

Deterministic: the Sobol' sample and the bootstrap are seeded; the SVG is
written without a date and with a fixed hash salt.
"""

import json
import pathlib

import matplotlib

matplotlib.use("svg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fishturn  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def bounds():
    rigid = next(g for g in fishturn.gaits() if g["name"] == "rigid")
    preset = rigid["presets"]["tan2010-exp"]["values"]
    out = {}
    for name, x in preset.items():
        out[name] = (1000.0, 1025.0) if name == "rho" else (0.8 * x, 1.2 * x)
    return out


def main():
    r = fishturn.sensitivity("rigid", "tan2010-exp", bounds=bounds(), output="T1", n=4096, seed=0)
    names = r["names"]
    record = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items()}
    record["bounds"] = bounds()
    (ROOT / "docs" / "campaigns").mkdir(exist_ok=True)
    (ROOT / "docs" / "campaigns" / "sensitivity-T1.json").write_text(json.dumps(record, indent=1) + "\n")
    plt.rcParams["svg.hashsalt"] = "fishturn"
    fig, ax = plt.subplots(figsize=(9, 4.8))
    x = np.arange(len(names))
    ax.bar(x - 0.2, r["S1"], 0.4, yerr=r["S1_conf"], capsize=3, label="first-order $S_1$ (alone)")
    ax.bar(x + 0.2, r["ST"], 0.4, yerr=r["ST_conf"], capsize=3, label="total $S_T$ (with its interactions)")
    what = {"b": "tail width", "c": "base offset", "Cd": "drag", "rho": "density", "S": "area", "gamma": "yaw damping",
            "f": "beat freq.", "L": "tail length", "theta_b": "bias", "theta_0": "amplitude"}
    ax.set_xticks(x, [f"{n}\n{what.get(n, '')}" for n in names], fontsize=9)
    ax.set_ylabel("share of the variance of T1")
    ax.axhline(0, color="black", linewidth=0.6)
    ax.set_title(
        "What decides the turning period T1: Sobol' indices, rigid tail, tan2010-exp ±20 %\n"
        f"(SALib, {r['n']} base samples = {r['evaluations']} steady turns; bars: 95 % bootstrap intervals)",
        fontsize=10,
    )
    ax.legend(frameon=False)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "figures" / "sensitivity-T1.svg", metadata={"Date": None})
    for n, s1, st in zip(names, r["S1"], r["ST"]):
        print(f"{n:8s} S1 = {s1:+.3f}  ST = {st:.3f}")
    print("missing:", r["missing"])


if __name__ == "__main__":
    main()
