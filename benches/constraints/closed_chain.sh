#!/usr/bin/env bash
# Closed spatial chains (generators::closed_spatial_chain: n rods with Cardan joints, the
# tip pinned, three coincide rows) derived on named intermediates, linearized about the
# V-shaped reference and emitted as Rust: whole CLI, release, wall time and peak memory.
# Usage: benches/constraints/closed_chain.sh [N...]   (default 4 10 20)
# Symbolica allows one process per user: runs take the lock $EOMGEN_LOCK.
set -euo pipefail
cd "$(dirname "$0")/../.."
lock="${EOMGEN_LOCK:-/tmp/eomgen-symbolica.lock}"
cargo build --release --quiet --bin eomgen --example generate
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for n in "${@:-4 10 20}"; do
  for k in $n; do
    ./target/release/examples/generate closed "$k" "$tmp/closed$k.json"
    for run in 1 2 3; do
      /usr/bin/time -f "closed chain n=$k (2n = $((2 * k)) coordinates, 3 rows): %e s, %M KiB" \
        flock "$lock" ./target/release/eomgen derive "$tmp/closed$k.json" --emit rust -o "$tmp/closed$k.rs" \
        2>&1 >/dev/null | grep '^closed chain'
    done
    echo "  Rust: $(wc -c <"$tmp/closed$k.rs") bytes"
  done
done
