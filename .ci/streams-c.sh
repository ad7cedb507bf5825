#!/usr/bin/env bash
# The C interface (issue 21): the committed header is what cbindgen generates from
# crates/flpec-control-c, and examples/c/replay.c, compiled with the system C compiler against
# that header and the static library, prints what `flpec replay` prints (and so the run's own
# commands.csv) on the recorded closed-loop and air-supply streams; and no entry point of the
# library reaches a panic.
set -euo pipefail
cd "$(dirname "$0")/.."
need=()
command -v cbindgen >/dev/null 2>&1 || need+=(cbindgen)
command -v cc >/dev/null 2>&1 || need+=(gcc libc6-dev)
command -v objdump >/dev/null 2>&1 || need+=(binutils)
if [[ ${#need[@]} -gt 0 ]]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq   # a fresh machine may have no package lists yet
  apt-get install -y -q "${need[@]}" >/dev/null
fi
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
tmp=$(mktemp -d -t flpec-streams-c.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

(cd crates/flpec-control-c &&
  cbindgen -q --config cbindgen.toml --crate flpec-control-c --output "$tmp/flpec_control.h")
if ! diff -u crates/flpec-control-c/include/flpec_control.h "$tmp/flpec_control.h"; then
  echo "streams-c: include/flpec_control.h is not what cbindgen generates; regenerate it with:"
  echo "  (cd crates/flpec-control-c && cbindgen --config cbindgen.toml --crate flpec-control-c --output include/flpec_control.h)"
  exit 1
fi

cargo build --release -q -p flpec-cli -p flpec-control-c
flpec=$CARGO_TARGET_DIR/release/flpec
cc -std=c11 -O2 -Wall -Wextra -Werror -Icrates/flpec-control-c/include examples/c/replay.c \
  "$CARGO_TARGET_DIR/release/libflpec_control_c.a" -lpthread -ldl -lm -o "$tmp/replay"
# No panic path from any entry point, on the disassembly of the library as linked (the call
# graph of every relocation and branch; .ci/no-panic-path.py).
objdump -dr --no-show-raw-insn "$CARGO_TARGET_DIR/release/libflpec_control_c.a" >"$tmp/lib.dis" 2>/dev/null
python3 .ci/no-panic-path.py "$tmp/lib.dis" flpec_controller_size flpec_controller_align \
  flpec_controller_init flpec_controller_set flpec_controller_on_sample flpec_status_message
for spec in closed-loop:iterative:1.0 air-supply:on-demand:2.0; do
  IFS=: read -r scenario controller t_end <<<"$spec"
  "$flpec" run "$scenario" --record-samples --no-plots --quiet --out "$tmp/$scenario" \
    --set simulation.t_end_s="$t_end"
  "$flpec" replay "$tmp/$scenario/samples.csv" --controller "$controller" >"$tmp/$scenario.rust.csv"
  "$tmp/replay" "$tmp/$scenario/samples.csv" --controller "$controller" >"$tmp/$scenario.c.csv"
  cmp "$tmp/$scenario.rust.csv" "$tmp/$scenario/commands.csv"
  cmp "$tmp/$scenario.c.csv" "$tmp/$scenario.rust.csv"
  # With a setting changed, through both setters: still equal, and the setting mattered.
  set_key=controller.initial_injection_s=0.03
  "$flpec" replay "$tmp/$scenario/samples.csv" --controller "$controller" --set $set_key >"$tmp/$scenario.rust-set.csv"
  "$tmp/replay" "$tmp/$scenario/samples.csv" --controller "$controller" --set $set_key >"$tmp/$scenario.c-set.csv"
  cmp "$tmp/$scenario.c-set.csv" "$tmp/$scenario.rust-set.csv"
  if cmp -s "$tmp/$scenario.rust-set.csv" "$tmp/$scenario.rust.csv"; then
    echo "streams-c: $scenario: --set $set_key changed no command"
    exit 1
  fi
  echo "streams-c: $scenario ($controller, $(($(wc -l <"$tmp/$scenario/samples.csv") - 1)) samples): C = flpec replay = the run"
done
# A synthetic stream (noise, dropouts, NaN, clock jumps, every power of two as a time stamp):
# the C example still equals flpec replay, number format included.
python3 examples/c/synthetic_stream.py 1 >"$tmp/synthetic.csv"
for controller in iterative on-demand; do
  "$flpec" replay "$tmp/synthetic.csv" --controller "$controller" >"$tmp/synthetic.rust.csv"
  "$tmp/replay" "$tmp/synthetic.csv" --controller "$controller" >"$tmp/synthetic.c.csv"
  cmp "$tmp/synthetic.c.csv" "$tmp/synthetic.rust.csv"
done
echo "streams-c: synthetic stream ($(($(wc -l <"$tmp/synthetic.csv") - 1)) samples): C = flpec replay"
echo "streams-c: header matches cbindgen; no panic path; examples/c/replay.c = flpec replay"
