#!/usr/bin/env bash
# The bench table of docs/HIL.md (not part of CI: it takes a minute and a quiet machine):
# 10 s of the closed loop served in real time at 10, 2 and 1 kHz, with and without
# SCHED_FIFO on both sides, then lockstep throughput; one line of the summary's hil block each.
# .ci/hil-bench.sh [SECONDS]   (run from the repository's root; builds flpec in release)
set -euo pipefail
cd "$(dirname "$0")/.."
t_end=${1:-10}
cargo build --release -q -p flpec-cli
flpec=${CARGO_TARGET_DIR:-$PWD/target}/release/flpec
work=$(mktemp -d -t flpec-hil-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT
row() { # MODE RATE FIFO(0/1)
  local mode=$1 rate=$2 fifo=$3 port=$((30000 + RANDOM % 20000)) bw=1000 rt=()
  (( rate < 4000 )) && bw=400   # below the Nyquist frequency of the slower rates
  (( fifo )) && rt=(--fifo-priority 50 --mlock)
  local sets=(--set simulation.t_end_s="$t_end" --set sensors.sample_rate_hz="$rate"
              --set sensors.noise_bandwidth_hz="$bw")
  local extra=(); [[ $mode == realtime ]] && extra=("${rt[@]}")
  timeout $((t_end * 3 + 60)) "$flpec" serve closed-loop --bind 127.0.0.1:$port --"$mode" \
    "${extra[@]}" "${sets[@]}" --out "$work/served" --no-plots --quiet &
  local sp=$!
  sleep 0.3
  timeout $((t_end * 3 + 60)) "$flpec" control closed-loop --plant 127.0.0.1:$port \
    "${extra[@]}" "${sets[@]}" --quiet 2>/dev/null || true
  wait $sp || true
  python3 - "$work/served/summary.json" "$mode" "$rate" "$fifo" <<'PY'
import json, sys
h = json.load(open(sys.argv[1]))["hil"]
f = lambda k: "-" if h.get(k) is None else f"{h[k]:.0f}"
print(f"| {sys.argv[2]} | {int(sys.argv[3])/1000:g} kHz | {'yes' if sys.argv[4]=='1' else 'no'} "
      f"| {h['samples_sent']} | {h['late']} | {h['missing']} | {h['deadline_misses']} "
      f"| {f('plant_cpu_p50_us')} / {f('plant_cpu_p999_us')} / {f('plant_cpu_max_us')} "
      f"| {f('plant_wall_p999_us')} / {f('plant_wall_max_us')} "
      f"| {f('send_lateness_p50_us')} / {f('send_lateness_p999_us')} / {f('send_lateness_max_us')} "
      f"| {f('round_trip_p50_us')} / {f('round_trip_p99_us')} / {f('round_trip_max_us')} "
      f"| {h['samples_per_s']:.0f} |")
PY
}
echo "| mode | rate | SCHED_FIFO | samples | late | missing | deadline misses | plant cpu p50 / p99.9 / max [us] | plant wall p99.9 / max [us] | send lateness p50 / p99.9 / max [us] | round trip p50 / p99 / max [us] | samples/s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for rate in 10000 2000 1000; do
  for fifo in 0 1; do row realtime $rate $fifo; done
done
row lockstep 10000 0
