#!/usr/bin/env bash
# The controller on the Cortex-M board models (firmware/README.md): installs Debian's Rust
# toolchain with its library source, lld, binutils and QEMU when missing; builds the firmware
# for the Cortex-M4F (mps2-an386) and the Cortex-M7 (mps2-an500); checks on both that its
# command streams equal the host's byte for byte (flpec run --record-samples, flpec replay) on
# a recorded closed-loop stream, a recorded air-supply stream and a fault stream made from
# each; proves on the disassembly that the sample step has no panic path; and checks that bad
# input and an image run on the wrong CPU fail with a message instead of hanging.
set -euo pipefail
cd "$(dirname "$0")/.."
need=()
[[ -x /usr/bin/cargo && -x /usr/bin/rustc && -d /usr/lib/rustlib/src/rust/library/core ]] \
  || need+=(rustc-web cargo-web rust-web-src)
command -v ld.lld >/dev/null || need+=(lld)
command -v arm-none-eabi-objdump >/dev/null || need+=(binutils-arm-none-eabi)
command -v qemu-system-arm >/dev/null || need+=(qemu-system-arm)
if [[ ${#need[@]} -gt 0 ]]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
flpec=$CARGO_TARGET_DIR/release/flpec
[[ -x $flpec ]] || cargo build --release -q -p flpec-cli
work=$(mktemp -d -t flpec-ci-firmware.XXXXXX)
trap 'rm -rf "$work"' EXIT
passed=0; failed=0
pass() { echo "ok: $*"; passed=$((passed + 1)); }
fail() { echo "FAILED: $*"; failed=$((failed + 1)); }

"$flpec" run closed-loop --record-samples --no-plots --quiet --out "$work/closed-loop" \
  --set simulation.t_end_s=1.0 >/dev/null
"$flpec" run air-supply --record-samples --no-plots --quiet --out "$work/air-supply" \
  --set simulation.t_end_s=0.6 >/dev/null
firmware/fault-stream "$work/closed-loop/samples.csv" --seed 1 >"$work/closed-loop-faults.csv"
firmware/fault-stream "$work/air-supply/samples.csv" --seed 2 >"$work/air-supply-faults.csv"
"$flpec" replay "$work/closed-loop-faults.csv" --controller iterative >"$work/closed-loop-faults.host.csv"
"$flpec" replay "$work/air-supply-faults.csv" --controller on-demand >"$work/air-supply-faults.host.csv"

for cpu in m4 m7; do
  for spec in closed-loop:iterative air-supply:on-demand; do
    IFS=: read -r sc ctl <<<"$spec"
    for stream in "$sc/samples.csv:$sc/commands.csv" "$sc-faults.csv:$sc-faults.host.csv"; do
      IFS=: read -r in want <<<"$stream"
      got=$work/got.csv
      start=$SECONDS
      if firmware/run "$work/$in" --cpu $cpu --controller $ctl >"$got" 2>"$work/err"; then
        if cmp -s "$got" "$work/$want"; then
          pass "$cpu $ctl on $in ($(( $(wc -l <"$got") - 1 )) samples, $((SECONDS - start)) s): equal to the host"
        else
          fail "$cpu $ctl on $in: differs from the host ($(cmp "$got" "$work/$want" | head -n1))"
        fi
      else
        fail "$cpu $ctl on $in: $(tail -n1 "$work/err")"
      fi
    done
  done
done

# A setting by name reaches the image as it reaches the host; a refused one says why.
set=(--set controller.small_gain_s_per_pa=4e-8 --set controller.supply_pressure_source=sensor)
"$flpec" replay "$work/closed-loop/samples.csv" --controller iterative "${set[@]}" >"$work/set.host.csv"
if firmware/run "$work/closed-loop/samples.csv" --cpu m7 "${set[@]}" 2>"$work/err" | cmp -s - "$work/set.host.csv"; then
  pass "m7 iterative with two --set: equal to flpec replay with them"
else
  fail "m7 iterative with two --set differs from flpec replay: $(tail -n1 "$work/err")"
fi
if firmware/run "$work/closed-loop/samples.csv" --set controller.small_gain_s_per_pa=1 >/dev/null 2>"$work/err"; then
  fail "an out-of-range setting was accepted"
elif grep -q "small_gain_s_per_pa = 1 is out of range: allowed \[0, 1e-5\] s/Pa" "$work/err"; then
  pass "an out-of-range setting is refused with its allowed range"
else
  fail "an out-of-range setting's message: $(head -n1 "$work/err")"
fi

if firmware/check-no-panic firmware/target/images/flpec-firmware-m{4,7}.elf; then
  pass "no panic path in the sample step of either image (both controllers)"
else
  fail "firmware/check-no-panic"
fi

printf 't_s,pc_pa,pe_pa,pp_pa,ps_pa\n0,1e5,1e5,1e5,\n0.0001,1e5,x,1e5,\n' >"$work/bad.csv"
if firmware/run "$work/bad.csv" >/dev/null 2>"$work/err"; then
  fail "a malformed stream was accepted"
elif grep -q "bad.csv:3: pe_pa = 'x' is not a number" "$work/err"; then
  pass "a malformed stream is refused with file, line and field"
else
  fail "a malformed stream's message: $(tail -n1 "$work/err")"
fi
if timeout 60 qemu-system-arm -M mps2-an386 -display none -monitor none -serial none \
    -semihosting-config "enable=on,target=native,arg=fw,arg=$work/closed-loop/samples.csv,arg=$work/x.csv,arg=iterative" \
    -kernel firmware/target/images/flpec-firmware-m7.elf </dev/null 2>"$work/err"; then
  fail "the M7 image ran on the M4 (it uses double-precision instructions the M4 lacks)"
elif grep -q "hard fault" "$work/err"; then
  pass "the M7 image on the M4 board stops at once with a hard-fault message"
else
  fail "the M7 image on the M4: $(tail -n1 "$work/err")"
fi

echo "firmware: $passed passed, $failed failed"
[[ $failed == 0 ]]
