#!/usr/bin/env bash
# The simulator builds without a plotting library (issue 23): flpec-sim's dependency tree holds
# no plotters (the figures are flpec-plot's, above it), and the plant, integrator and
# controllers build for WebAssembly where that target is installed.
set -euo pipefail
cd "$(dirname "$0")/.."
if cargo tree -p flpec-sim -e normal,build --prefix none | grep -E '^(plotters|flpec-plot) '; then
  echo "layers: flpec-sim depends on the above (it must draw no figures)" >&2
  exit 1
fi
if rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
  cargo build -q -p flpec-model -p flpec-ode -p flpec-control --target wasm32-unknown-unknown
  wasm="model, ode and control built for wasm32-unknown-unknown"
else
  wasm="wasm32-unknown-unknown not installed, its build skipped"
fi
echo "layers: flpec-sim without plotters; $wasm"
