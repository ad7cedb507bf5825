"""Monte Carlo on a Dask cluster: the closed loop under random misfires and sensor noise, and
the distribution of the air it delivers.

    python python/examples/dask_montecarlo.py [--runs 200] [--workers 2] [--scheduler ADDRESS]
                                              [--compare-local] [--out montecarlo.png]

Each run draws a misfire probability p in [0, 0.3] (each of the first 40 sparks then misfires
with probability p) and a pump-sensor noise in [0, 6 kPa]; the sensor noise seed differs per
run. Without --scheduler a LocalCluster of --workers processes is started; with it, the study
runs on that cluster (every worker needs `pip install flpec`). --compare-local runs the same
study on local threads too and checks that both tables agree.
"""

from __future__ import annotations

import argparse
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from dask.distributed import Client, LocalCluster

import flpec

VARY = {
    "faults.misfire_sparks": "misfire:0:0.3:40",
    "sensors.pump_noise_std_pa": (0.0, 6000.0),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster processes")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler")
    parser.add_argument("--compare-local", action="store_true")
    parser.add_argument("--out", default="montecarlo.png")
    args = parser.parse_args()

    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        t0 = time.perf_counter()
        table = flpec.sweep("closed-loop", vary=VARY, design=f"mc:{args.runs}", seed=1,
                            client=client)
        dask_s = time.perf_counter() - t0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(f"Dask: {len(table)} closed-loop runs in {dask_s:.1f} s "
          f"({(table['status'] == 'ok').sum()} ok)")
    if args.compare_local:
        t0 = time.perf_counter()
        local = flpec.sweep("closed-loop", vary=VARY, design=f"mc:{args.runs}", seed=1)
        local_s = time.perf_counter() - t0
        drop = [c for c in table.columns if "wall" in c]
        same = local.drop(columns=drop).equals(table.drop(columns=drop))
        print(f"local threads: {local_s:.1f} s; Dask / local wall time {dask_s / local_s:.2f}; "
              + ("tables identical" if same else "TABLES DIFFER"))

    ok = table[table["status"] == "ok"]
    air_g = ok["air_delivered_kg"] * 1e3
    p = ok["faults.misfire_sparks.probability"]
    fig, (hist, scatter) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    hist.hist(air_g, bins=20, color="tab:blue", edgecolor="white")
    hist.axvline(air_g.median(), color="k", ls="--", lw=1, label=f"median {air_g.median():.3f} g")
    hist.set(title=f"Air delivered in 1 s, {len(ok)} runs", xlabel="air delivered [g]",
             ylabel="runs")
    hist.legend()
    points = scatter.scatter(p, air_g, c=ok["sensors.pump_noise_std_pa"] / 1e3, cmap="viridis",
                             s=14)
    fig.colorbar(points, ax=scatter, label="pump sensor noise [kPa]")
    scatter.set(title="against the misfire probability", xlabel="misfire probability",
                ylabel="air delivered [g]")
    fig.suptitle("Closed loop under random misfires and sensor noise (Monte Carlo on Dask)")
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
