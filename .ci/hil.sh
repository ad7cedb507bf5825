#!/usr/bin/env bash
# HIL (docs/HIL.md): what the cargo tests do not cover. The Python client printed in the
# chapter, extracted from it, closes the loop against `flpec serve` in lockstep and in real
# time (1 kHz, 0.3 s), over loopback; the summary's hil block must show it answered every
# sample and nothing was dropped. Then the C example (examples/c/replay.c --udp) with the
# iterative controller of the C library closes the closed loop in lockstep: the served trace
# is `flpec run closed-loop`'s, byte for byte.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
command -v cc >/dev/null 2>&1 || apt-get install -y -q gcc libc6-dev >/dev/null
cargo build --release -q -p flpec-cli -p flpec-control-c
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
if sys.argv[2] == "lockstep":  # every command applied, the schedule's sparks all fired
    assert h["commands_received"] == h["commands_applied"] == n, h
    assert len(s.get("cycles") or []) >= 2, "the schedule sparked fewer than twice"
else:  # on a loaded machine commands come late (counted), and a newer may replace one
    assert n // 2 <= h["commands_received"] <= n - 1 and h["late"] <= h["commands_received"], h
print(f"{sys.argv[2]}: the Python client of docs/HIL.md answered {h['commands_received']} of {n} samples, {len(s['cycles'])} cycles")
PY
done

cc -std=c11 -O2 -Wall -Wextra -Werror -Icrates/flpec-control-c/include examples/c/replay.c \
  "$CARGO_TARGET_DIR/release/libflpec_control_c.a" -lpthread -ldl -lm -o "$work/replay"
port=$((30000 + RANDOM % 20000))
sets=(--set simulation.t_end_s=0.3)
timeout 60 "$flpec" serve closed-loop --bind 127.0.0.1:$port --lockstep "${sets[@]}" \
  --out "$work/c" --no-plots --quiet --hello-timeout-s 20 &
sp=$!
timeout 60 "$work/replay" --udp 127.0.0.1:$port --controller iterative
wait $sp
"$flpec" run closed-loop "${sets[@]}" --out "$work/run" --no-plots --quiet
cmp "$work/c/trace.csv" "$work/run/trace.csv"
echo "lockstep: the C controller of examples/c/replay.c --udp gives flpec run's trace"
