"""Figure 8 of the paper from Python: the closed loop from rest with the pressure-based
iterative controller, drawn with matplotlib from `flpec.run`.

    python python/examples/fig8.py [--out fig8.png] [KEY=VALUE ...]

(a) P_c, (b) P_e, (c) P_p true and sensed with the reservoir pressure, (d) V_e, (e) the
combustion-valve lift, (f) the injection duration per cycle, marked by whether the cycle pumped.
Overrides are dotted keys, as the CLI's --set: `piston.mass_kg=0.6 simulation.t_end_s=2`.
"""

from __future__ import annotations

import argparse
import ast

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt
import numpy as np

import flpec


def parse_override(text: str):
    key, _, value = text.partition("=")
    try:
        return key, ast.literal_eval(value)
    except (ValueError, SyntaxError):
        return key, value  # a bare word: a string value (method=dopri5)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="fig8.png", help="PNG to write (default fig8.png)")
    parser.add_argument("overrides", nargs="*", metavar="KEY=VALUE")
    args = parser.parse_args()

    result = flpec.run("closed-loop", dict(map(parse_override, args.overrides)))
    trace, cycles = result.trace, result.summary["cycles"]
    t_ms = trace["t_s"] * 1e3
    ps_mpa = result.scenario.get("supply.pressure_pa") / 1e6

    fig, axes = plt.subplots(3, 2, figsize=(12, 10), sharex=True, constrained_layout=True)
    (a, b), (c, d), (e, f) = axes
    a.plot(t_ms, trace["pc_pa"] / 1e6, lw=0.8)
    a.set(title="(a) Combustion chamber pressure $P_c$", ylabel="MPa")
    b.plot(t_ms, trace["pe_pa"] / 1e6, lw=0.8)
    b.set(title="(b) Expansion chamber pressure $P_e$", ylabel="MPa")
    c.plot(t_ms, trace["pp_sensor_pa"] / 1e6, lw=0.5, color="0.6", label="sensed")
    c.plot(t_ms, trace["pp_pa"] / 1e6, lw=0.8, label="true")
    c.axhline(ps_mpa, color="k", ls="--", lw=0.8, label="$P_s$")
    c.set(title="(c) Pump chamber pressure $P_p$", ylabel="MPa")
    c.legend(loc="upper right", fontsize="small")
    d.plot(t_ms, trace["ve_m3"] * 1e6, lw=0.8)
    d.set(title="(d) Piston dynamics, expansion chamber volume $V_e$", ylabel="cm$^3$")
    e.plot(t_ms, trace["xv_m"] * 1e3, lw=0.8)
    e.set(title="(e) Combustion valve lift $x_v$", ylabel="mm", xlabel="time [ms]")

    sparks = np.array([cy["t_spark_s"] for cy in cycles]) * 1e3
    injection = np.array([cy["injection_duration_s"] for cy in cycles]) * 1e3
    pumped = np.array([bool(cy["pumped"]) for cy in cycles])
    f.step(sparks, injection, where="post", color="0.5", lw=0.8)
    f.scatter(sparks[pumped], injection[pumped], color="tab:blue", label="pumped", zorder=3)
    f.scatter(sparks[~pumped], injection[~pumped], color="tab:red", marker="x",
              label="not pumped", zorder=3)
    f.set(title="(f) Air/fuel injection duration per cycle", ylabel="ms", xlabel="time [ms]")
    f.legend(loc="upper right", fontsize="small")
    for ax in axes.flat:
        ax.grid(alpha=0.3)

    converged = result.summary.get("converged_injection_duration_s")
    fig.suptitle(
        f"Fig. 8, closed loop with the pressure-based iterative controller: {len(cycles)} "
        f"cycles, injection settling at {converged * 1e3:.1f} ms"
        if converged
        else "Fig. 8, closed loop with the pressure-based iterative controller"
    )
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}: {len(cycles)} cycles, "
          f"{result.summary['pumped_mass_kg'] * 1e3:.3f} g of air delivered")


if __name__ == "__main__":
    main()
