"""The campaign layer's speed target (issue 23): 10^4 `simulate` runs of 100 s on
two local Dask workers within 1.25x of half the serial time.

    python python/benchmarks/campaign_speed.py [--runs 10000]

Serial: the same partitions in this process, one thread (`client="serial"`,
`threads=1`). Dask: `LocalCluster(n_workers=2, threads_per_worker=1,
processes=True)`, started before the clock. Prints both times, the ratio to
half the serial time, and whether the results are identical. A one-off
measurement each time; the figures in docs/campaigns.md say when and where.
"""

import argparse
import time

import numpy as np

from fishturn import campaign


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--chunk", type=int, default=250)
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    samples = {
        "theta_b": np.radians(rng.uniform(5, 40, a.runs)),
        "f": rng.uniform(1.0, 3.0, a.runs),
        "Cd": rng.uniform(0.1, 0.3, a.runs),
    }
    kw = dict(samples=samples, duration=100.0, mass=0.3, inertia=1e-3, chunk=a.chunk)
    t = time.perf_counter()
    serial = campaign.simulate("rigid", "tan2010-exp", client="serial", threads=1, **kw).compute()
    t_serial = time.perf_counter() - t
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as c:
        campaign.simulate("rigid", "tan2010-exp", samples={"theta_b": [0.3, 0.3]}, duration=1.0, mass=0.3, inertia=1e-3, client=c).compute()
        t = time.perf_counter()
        dist = campaign.simulate("rigid", "tan2010-exp", client=c, **kw).compute()
        t_dask = time.perf_counter() - t
    same = all(serial[k].to_numpy().tobytes() == dist[k].to_numpy().tobytes() for k in serial.columns)
    print(f"{a.runs} runs of 100 s: serial {t_serial:.2f} s, two workers {t_dask:.2f} s")
    print(f"two workers / (serial / 2) = {t_dask / (t_serial / 2):.3f} (target <= 1.25); identical: {same}")


if __name__ == "__main__":
    main()
