#!/usr/bin/env bash
# The manual: API docs build without warnings, every relative link and image in the README and
# docs/ resolves, and the mdBook builds (mdbook from crates.io, cached in ~/.cargo/bin).
set -euo pipefail
cd "$(dirname "$0")/.."
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps -q
python3 .ci/check-links.py
if ! command -v mdbook >/dev/null 2>&1; then
  timeout 900 cargo install mdbook --locked --version 0.5.4 -q
fi
mdbook build -d target/book >/dev/null
test -s target/book/index.html
echo "docs: rustdoc clean, links resolve, mdBook built in target/book"
