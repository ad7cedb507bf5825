"""The walk-through of python/README.md as one script: run, plot with pandas, sweep, Sobol
indices, fit. It prints what the README shows and writes its figures (small PNGs) into
``--out`` (python/docs/ in the repository).

    python python/examples/walkthrough.py --out python/docs
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from scipy import optimize  # noqa: E402

import flpec  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
FIGSIZE_IN = (6.4, 3.4)
DPI = 80


def save(fig: plt.Figure, out: Path, name: str) -> None:
    fig.tight_layout()
    fig.savefig(out / name)
    plt.close(fig)
    print(f"[figure {out / name}]")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("."), help="folder for the figures")
    ap.add_argument("--quick", action="store_true", help="smaller studies (CI)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    pd.set_option("display.width", 120)
    pd.set_option("display.max_columns", None)
    pd.set_option("display.float_format", "{:.4g}".format)

    # 1. One run: the summary is a dict, its cycles a DataFrame.
    r = flpec.run("closed-loop")
    print(r)
    print(r.cycles[["t_spark_s", "injection_duration_s", "max_pp_pa", "pumped_mass_kg"]].head())

    # 2. Plot with pandas: the trace is indexed by time.
    df = r.trace.to_pandas()
    fig, ax = plt.subplots(figsize=FIGSIZE_IN, dpi=DPI)
    (df[["pc_pa", "pe_pa", "pp_pa"]].loc[0.0:0.25] / 1e5).plot(ax=ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("pressure [bar]")
    ax.set_title("closed loop: the first cycles")
    save(fig, args.out, "pressures.png")

    fig, ax = plt.subplots(figsize=FIGSIZE_IN, dpi=DPI)
    cycles = r.cycles
    (cycles["injection_duration_s"] * 1e3).plot(ax=ax, marker="o", label="injection T_d")
    ax.set_xlabel("cycle")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("injection duration [ms]")
    ax2 = ax.twinx()
    (cycles["pumped_mass_kg"] * 1e3).plot(ax=ax2, marker="s", color="C1", label="air delivered")
    ax2.set_ylabel("air delivered per cycle [g]")
    ax.set_title("the controller converging, cycle by cycle")
    fig.legend(loc="center right", bbox_to_anchor=(0.85, 0.5))
    save(fig, args.out, "cycles.png")

    # 3. A sweep: one row per run, on local threads (or Dask with client=).
    t0 = time.perf_counter()
    table = flpec.sweep("closed-loop", {"piston.mass_kg": (0.3, 1.2)},
                        design="grid:4" if args.quick else "grid:10")
    print(f"sweep: {len(table)} runs in {time.perf_counter() - t0:.1f} s")
    print(table[["piston.mass_kg", "status", "air_delivered_kg_per_s",
                 "isothermal_efficiency", "spark_rate_hz"]])
    fig, ax = plt.subplots(figsize=FIGSIZE_IN, dpi=DPI)
    ok = table[table["status"] == "ok"]
    ax.plot(ok["piston.mass_kg"], ok["air_delivered_kg_per_s"] * 1e3, "o-")
    ax.set_xlabel("piston mass (piston.mass_kg) [kg]")
    ax.set_ylabel("air delivered [g/s]")
    ax2 = ax.twinx()
    ax2.plot(ok["piston.mass_kg"], ok["isothermal_efficiency"] * 100, "s--", color="C1")
    ax2.set_ylabel("isothermal efficiency [%]", color="C1")
    ax.set_title("sweep of the piston mass")
    save(fig, args.out, "sweep.png")

    # 4. Sobol indices: which key moves the delivery, by the Saltelli scheme.
    vary = {
        "piston.mass_kg": (0.4, 0.8),
        "supply.pressure_pa": (550e3, 750e3),
        "controller.small_gain_s_per_pa": (3e-8, 9e-8),
    }
    t0 = time.perf_counter()
    saltelli = flpec.sweep("closed-loop", vary, design="sobol:80" if args.quick else "sobol:160",
                           sensitivity=True, overrides={"simulation.t_end_s": 0.5})
    indices = flpec.sobol_indices(saltelli, ["air_delivered_kg_per_s", "isothermal_efficiency"])
    print(f"Saltelli study: {len(saltelli)} runs in {time.perf_counter() - t0:.1f} s")
    print(indices)
    fig, ax = plt.subplots(figsize=FIGSIZE_IN, dpi=DPI)
    s = indices.loc["air_delivered_kg_per_s"]
    x = np.arange(len(s))
    ax.bar(x - 0.2, s["S1"], 0.4, yerr=s["S1_ci95"], label="first order S1", capsize=3)
    ax.bar(x + 0.2, s["ST"], 0.4, yerr=s["ST_ci95"], label="total ST", capsize=3)
    ax.set_xticks(x, [key.replace(".", ".\n", 1) for key in s.index])
    ax.set_ylabel("share of the variance [-]")
    ax.set_title("Sobol indices of the air delivered")
    ax.legend()
    save(fig, args.out, "sobol.png")

    # 5. A fit with scipy: the injector's Cd*a from the measured chamber pressure.
    data = pd.read_csv(REPO / "data" / "fit" / "injection.csv", comment="#")

    def residuals(log_cd_area: np.ndarray) -> np.ndarray:
        run = flpec.run("injection", {"injector.cd_area_m2": float(np.exp(log_cd_area[0]))},
                        events=False)
        model = np.interp(data["t_s"], run.trace.t_s, run.trace.pc_pa)
        return (model - data["pc_pa"].to_numpy()) / 1e3  # [kPa]

    start = flpec.scenario("injection")["injector.cd_area_m2"]
    fit = optimize.least_squares(residuals, [np.log(start)], x_scale=0.1)
    fitted = float(np.exp(fit.x[0]))
    # The standard error from the Jacobian in log(Cd a) and the residuals' spread.
    sigma = np.sqrt(np.sum(fit.fun**2) / (len(data) - 1))
    std = fitted * sigma / np.sqrt(float(fit.jac[:, 0] @ fit.jac[:, 0]))
    print(f"fit: injector.cd_area_m2 = {fitted:.4e} +- {std:.1e} m^2 (start {start:.3e}); "
          f"{fit.nfev} runs; rms residual {np.sqrt(np.mean(fit.fun**2)):.2f} kPa")
    fig, ax = plt.subplots(figsize=FIGSIZE_IN, dpi=DPI)
    ax.plot(data["t_s"] * 1e3, data["pc_pa"] / 1e5, "x", ms=3, color="0.5", label="measured")
    for cd, label in ((start, "start"), (fitted, "fitted")):
        t = flpec.run("injection", {"injector.cd_area_m2": cd}, events=False).trace
        ax.plot(t.t_s * 1e3, t.pc_pa / 1e5, label=f"{label}: Cd a = {cd:.3g} m^2")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("P_c [bar]")
    ax.set_title("fit of the injector to the chamber pressure")
    ax.legend()
    save(fig, args.out, "fit.png")


if __name__ == "__main__":
    main()
