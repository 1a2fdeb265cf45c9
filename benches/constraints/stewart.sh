#!/usr/bin/env bash
# The Gough-Stewart platform (generators::stewart: base, six legs with a universal joint
# and a prismatic actuator each, top plate; 24 coordinates, 18 `coincide` rows, 6
# independent) derived on named intermediates, linearized about the home pose and
# emitted as Rust (issue 24, item 1: goal < 5 s): whole CLI, release, wall time and peak
# memory, three runs; then the stages of one run (the CLI's progress lines).
# Usage: benches/constraints/stewart.sh
# Symbolica allows one process per user: runs take the lock $EOMGEN_LOCK.
set -euo pipefail
cd "$(dirname "$0")/../.."
lock="${EOMGEN_LOCK:-/tmp/eomgen-symbolica.lock}"
cargo build --release --quiet --bin eomgen --example generate
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./target/release/examples/generate stewart 1 "$tmp/stewart.json"
for run in 1 2 3; do
  /usr/bin/time -f "stewart (24 coordinates, 18 rows): %e s, %M KiB" \
    flock "$lock" ./target/release/eomgen derive "$tmp/stewart.json" --emit rust -o "$tmp/stewart.rs" \
    2>&1 >/dev/null | grep '^stewart'
done
echo "  Rust: $(wc -c <"$tmp/stewart.rs") bytes"
flock "$lock" ./target/release/eomgen derive "$tmp/stewart.json" --emit rust -o "$tmp/stewart.rs" 2>&1 >/dev/null |
  grep '^\[' || true
