#!/usr/bin/env bash
# Browser tests of `flpec report` (issue 26): Debian's chromium (apt) driven by Playwright
# (PyPI, into a temporary venv; Playwright's own browser download is not used). Writes the
# reports of shortened closed-loop and air-supply runs, an overlay, a run cut short, a small
# sweep and a fit, opens each from file:// and checks them; screenshots are kept in
# $CARGO_TARGET_DIR/report-screenshots (the CI artefact).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
if ! command -v chromium >/dev/null; then
  if [[ $(id -u) == 0 ]]; then
    apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium
  else
    echo ".ci/report.sh: chromium is not installed (apt-get install chromium, as root)" >&2
    exit 1
  fi
fi
cargo build --release -q -p flpec-cli
venv=$(mktemp -d -t flpec-report-venv.XXXXXX)
work=$(mktemp -d -t flpec-report-work.XXXXXX)
trap 'rm -rf "$venv" "$work"' EXIT
python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check playwright
"$venv/bin/python" crates/flpec-report/browser/check_reports.py \
  --flpec "$CARGO_TARGET_DIR/release/flpec" --chromium "$(command -v chromium)" \
  --work "$work/reports" --shots "$CARGO_TARGET_DIR/report-screenshots"
