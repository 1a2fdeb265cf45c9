#!/bin/sh
# Spatial mechanisms (issue 14), side by side in one run:
# - eomgen on generators::spatial_chain(n) (relative form): derive + linearize + emit
#   Rust, the whole CLI run, wall time and peak memory (GNU time);
# - eomgen on generators::arm(7) (z y z y z y z, full inertia tensors): derive + emit Rust;
# - SymPy's KanesMethod on the same chain (benches/spatial/sympy_kane.py).
# Usage: benches/spatial/run.sh [chain sizes...]   (default: 4 6 10 20)
# Every eomgen run holds the machine-wide Symbolica lock (see PROTOCOL/README).
set -eu
cd "$(dirname "$0")/../.."
cargo build --release --quiet --bin eomgen --example generate
LOCK=${EOMGEN_LOCK:-/tmp/eomgen-symbolica.lock}
OUT=${TMPDIR:-/tmp}/eomgen-spatial-bench
mkdir -p "$OUT"
SIZES=${*:-4 6 10 20}
time_eomgen() { # model label
    flock "$LOCK" /usr/bin/time -f "%e %M" -o "$OUT/time" target/release/eomgen derive "$1" --emit rust -o "$OUT/out.rs" 2>/dev/null >/dev/null
    read -r secs kib < "$OUT/time"
    echo "$2: eomgen $secs s, $((kib / 1024)) MiB"
}
for n in $SIZES; do
    target/release/examples/generate spatial "$n" "$OUT/chain_$n.json"
    time_eomgen "$OUT/chain_$n.json" "spatial chain n = $n ($((2 * n)) DOF), derive + linearize + emit Rust"
done
target/release/examples/generate arm 7 "$OUT/arm_7.json"
time_eomgen "$OUT/arm_7.json" "arm, 7 joints, derive + emit Rust"
for n in 4 6; do
    case " $SIZES " in *" $n "*) ;; *) continue ;; esac
    secs=$(python3 benches/spatial/sympy_kane.py "$n" | cut -d' ' -f2)
    echo "spatial chain n = $n: SymPy KanesMethod $secs s"
done
