#!/usr/bin/env bash
# `eomgen simulate` of a URDF robot for 10 s, side by side in one run with
#  - Pinocchio's ABA integrated by SciPy's DOP853 at the same tolerances (whole
#    integration and per right-hand-side evaluation), and
#  - the generated Rust `rhs` per call (benches/rhs.sh's scratch crate).
#
#   cargo build --release
#   benches/simulate/run.sh [ROBOT.urdf] [RUNS]     (default tests/data/ur5_robot.urdf, 5)
#
# Needs python3 with `pin` (Pinocchio 4.1) and scipy, e.g. pip install pin scipy. Every
# eomgen run takes the machine-wide Symbolica lock (one Symbolica process per user).
set -euo pipefail
cd "$(dirname "$0")/../.."
urdf=${1:-tests/data/ur5_robot.urdf}
runs=${2:-5}
target=$(realpath -m "${CARGO_TARGET_DIR:-target}")
bin=$target/release/eomgen
out=$target/simulate_bench
lock=${EOMGEN_LOCK:-/tmp/eomgen-symbolica.lock}
mkdir -p "$out"
initial='{"shoulder_lift_joint": -1.0, "elbow_joint": 0.5}'
flock "$lock" "$bin" import urdf "$urdf" -o "$out/robot.json" 2>/dev/null
: > "$out/times"
for _ in $(seq "$runs"); do
    flock "$lock" bash -c 't0=$(date +%s.%N); "$0" simulate "$1" -o "$2" --t-end 10 --rtol 1e-8 --atol 1e-10 --initial "$3" > /dev/null 2> "$4"; t1=$(date +%s.%N); echo "$t1 - $t0" | bc' \
        "$bin" "$out/robot.json" "$out/robot.csv" "$initial" "$out/simulate.log" >> "$out/times"
done
sort -n "$out/times" | awk '{a[NR]=$1} END {printf "eomgen simulate, 10 s, whole process (derive + integrate): min %.3f s, median %.3f s (%d runs)\n", a[1], (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2), NR}'
grep -E "^(steps|integration):" "$out/simulate.log" | sed 's/^/eomgen simulate, last run: /'
python3 benches/simulate/pinocchio_dop853.py "$urdf" --t-end 10 --rtol 1e-8 --atol 1e-10 --initial "$initial" \
    --compare "$out/robot.csv" --runs 3
# The generated rhs per call (and Pinocchio's compiled aba), as benches/rhs.sh measures them.
benches/rhs.sh "$urdf" 1 | grep -E "^(eomgen rhs:|pinocchio aba|rhs qdd)"
