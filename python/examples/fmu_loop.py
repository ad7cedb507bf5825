"""The plant-only FMU under fmpy, closed sample by sample by a controller written in Python.

    python fmu_loop.py [--fmu plant.fmu] [--stop 1.0]

Builds the FMU with `flpec fmu closed-loop --plant-only` if the file named by --fmu does not
exist (the `flpec` binary: $FLPEC_CLI, else target/release/flpec, else on PATH). The FMU's
inputs are `injector_open`, `exhaust_open` and `spark` (Booleans, held until changed; a
spark's rising edge ignites); its outputs are the trace's columns (`pp_sensor_pa` is what a
real controller reads) plus `pumped_mass_kg` and `fuel_energy_j`.

The controller here is deliberately simple: a fixed cycle counted in sensor samples (the
first charge with the exhaust closed, then injector and exhaust together), the timing the
scenario's own iterative controller settles near. Replace `FixedCycle.on_sample` by yours.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

REPO = Path(__file__).resolve().parents[2]


class FixedCycle:
    """Inject for `inject` samples (the exhaust open too after the first cycle), one spark
    sample, then `wait` samples with everything closed (the stroke); repeat."""

    def __init__(self, first_inject=400, inject=360, wait=100):
        self.first_inject, self.inject, self.wait = first_inject, inject, wait
        self.k, self.cycle, self.sparks = 0, 0, 0

    def on_sample(self, t_s: float, pp_sensor_pa: float) -> tuple[bool, bool, bool]:
        """Sample time [s], sensed pump pressure [Pa] -> (injector_open, exhaust_open, spark)."""
        inject = self.first_inject if self.cycle == 0 else self.inject
        k, self.k = self.k, self.k + 1
        if k < inject:
            return True, self.cycle > 0, False
        if k == inject:
            self.sparks += 1
            return False, False, True
        if k >= inject + self.wait:
            self.k, self.cycle = 0, self.cycle + 1
        return False, False, False


def flpec_cli() -> str:
    for c in (os.environ.get("FLPEC_CLI"), REPO / "target" / "release" / "flpec", shutil.which("flpec")):
        if c and os.access(c, os.X_OK):
            return str(c)
    raise SystemExit("no flpec binary: build it with `cargo build --release` or set FLPEC_CLI")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", type=Path, default=Path("flpec-plant.fmu"))
    ap.add_argument("--stop", type=float, default=1.0, help="simulated time [s]")
    args = ap.parse_args()
    if not args.fmu.exists():
        subprocess.run(
            [flpec_cli(), "fmu", "closed-loop", "--plant-only", "--out", str(args.fmu)], check=True
        )
    md = read_model_description(str(args.fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    dt = 1.0 / next(float(v.start) for v in md.modelVariables if v.name == "sensors.sample_rate_hz")
    inputs = [vr["injector_open"], vr["exhaust_open"], vr["spark"]]
    watched = ["pp_sensor_pa", "pc_pa", "pumped_mass_kg", "fuel_energy_j"]
    with tempfile.TemporaryDirectory() as unzipped:
        fmu = FMU2Slave(
            guid=md.guid, unzipDirectory=extract(str(args.fmu), unzipped),
            modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant",
        )
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0, stopTime=args.stop)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        controller = FixedCycle()
        n = int(round(args.stop / dt))
        peak_pc_pa = 0.0
        for k in range(n + 1):
            t = k * dt
            if k > 0:
                fmu.doStep(currentCommunicationPoint=(k - 1) * dt, communicationStepSize=dt)
            pp_sensor, pc, pumped, fuel = fmu.getReal([vr[w] for w in watched])
            peak_pc_pa = max(peak_pc_pa, pc)
            fmu.setBoolean(inputs, list(controller.on_sample(t, pp_sensor)))
        fmu.terminate()
        fmu.freeInstance()
    print(
        f"{args.stop:g} s in {n} samples of {dt * 1e3:g} ms: {controller.sparks} sparks over "
        f"{controller.cycle} completed cycles; peak chamber pressure {peak_pc_pa / 1e5:.1f} bar; "
        f"pumped {pumped * 1e3:.2f} g; fuel energy {fuel:.0f} J"
    )


if __name__ == "__main__":
    main()
