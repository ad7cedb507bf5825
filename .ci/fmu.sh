#!/usr/bin/env bash
# FMU export (issue 22): fmpy from PyPI into the venv .ci/run made (or a fresh one), then the
# FMU tests (python/tests/test_fmu.py: validation of the FMI 2.0 and 3.0 FMUs, the closed
# loop against `flpec run`, start values, the plant only driven by a run's commands, bad
# input, the load input against a constant load, FMU state get/set bit for bit) and the
# plant-only example closed by a Python controller.
# Usage: .ci/fmu.sh [VENV]; needs the release `flpec` built (FLPEC_CLI or target/release).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
venv=${1:-}
if [[ -z $venv ]]; then
  venv=$(mktemp -d -t flpec-fmu-venv.XXXXXX)
  trap 'rm -rf "$venv"' EXIT
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check pytest numpy
fi
"$venv/bin/pip" install -q --disable-pip-version-check fmpy
cargo build --release -q -p flpec-cli   # the CLI (it builds the library it packs: target/fmu-lib)
export FLPEC_CLI=${FLPEC_CLI:-$CARGO_TARGET_DIR/release/flpec}
"$venv/bin/python" -m pytest -q python/tests/test_fmu.py
work=$(mktemp -d -t flpec-fmu-example.XXXXXX)
"$venv/bin/python" python/examples/fmu_loop.py --fmu "$work/plant.fmu" --stop 0.3
rm -rf "$work"
