#!/usr/bin/env bash
# HIL (docs/HIL.md): what the cargo tests do not cover. The Python client printed in the
# chapter, extracted from it, closes the loop against `flpec serve` in lockstep and in real
# time (1 kHz, 0.3 s), over loopback; the summary's hil block must show it answered every
# sample and nothing was dropped.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
cargo build --release -q -p flpec-cli
flpec=$CARGO_TARGET_DIR/release/flpec
work=$(mktemp -d -t flpec-hil.XXXXXX)
trap 'rm -rf "$work"' EXIT
awk '/<!-- python-client/{f=1; next} f && /^```python/{g=1; next} g && /^```/{exit} g' \
  docs/HIL.md >"$work/client.py"
[[ $(wc -l <"$work/client.py") -ge 20 ]] || { echo "no Python client in docs/HIL.md"; exit 1; }
for mode in lockstep realtime; do
  port=$((30000 + RANDOM % 20000))
  sets=(--set simulation.t_end_s=0.3)
  [[ $mode == realtime ]] && sets+=(--set sensors.sample_rate_hz=1000 --set sensors.noise_bandwidth_hz=400)
  timeout 60 "$flpec" serve closed-loop --bind 127.0.0.1:$port --$mode "${sets[@]}" \
    --out "$work/$mode" --no-plots --quiet --hello-timeout-s 20 &
  sp=$!
  timeout 60 python3 "$work/client.py" 127.0.0.1:$port
  wait $sp
  python3 - "$work/$mode/summary.json" "$mode" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); h = s["hil"]
assert s["complete"] and h["mode"] == sys.argv[2], (s["complete"], h)
n = h["samples_sent"]
assert n == (3000 if sys.argv[2] == "lockstep" else 300), h
assert h["dropped_malformed"] == h["out_of_order"] == h["dropped_unsent_seq"] == 0, h
# Lockstep: every command applied; real time: all but the last's answer, which comes after.
assert h["commands_received"] >= (n if sys.argv[2] == "lockstep" else n - 2), h
assert len(s.get("cycles") or []) >= 2, "the schedule sparked fewer than twice"
print(f"{sys.argv[2]}: the Python client of docs/HIL.md answered {h['commands_received']} of {n} samples, {len(s['cycles'])} cycles")
PY
done
