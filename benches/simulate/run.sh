#!/usr/bin/env bash
# `eomgen simulate` of a URDF robot for 10 s, side by side in one run with
#  - Pinocchio's ABA integrated by SciPy's DOP853 at the same tolerances (whole
#    integration and per right-hand-side evaluation), and
#  - the generated Rust `rhs` per call (benches/rhs.sh's scratch crate);
# each eomgen simulate with native code (the default) and with the interpreter
# (EOMGEN_EVALUATOR=interpreter), alternating, and the bicycle's simulate the same way.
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
# One simulate run: whole-process wall time to $out/times.$3, the integrator's lines to
# $out/simulate.$3.log, the per-rhs cost to $out/rhs.$3 (EOMGEN_EVALUATOR=$3).
simulate() { # model csv backend initial
    flock "$lock" env EOMGEN_EVALUATOR="$3" bash -c 't0=$(date +%s.%N); "$0" simulate "$1" -o "$2" --t-end 10 --rtol 1e-8 --atol 1e-10 --initial "$3" > /dev/null 2> "$4"; t1=$(date +%s.%N); echo "$t1 - $t0" | bc' \
        "$bin" "$1" "$2" "$4" "$out/simulate.$3.log" >> "$out/times.$3"
    sed -nE 's/^integration: .* ([0-9.]+) µs per rhs evaluation.*/\1/p' "$out/simulate.$3.log" >> "$out/rhs.$3"
}
stats() { # file label unit
    sort -n "$1" | awk -v l="$2" -v u="$3" '{a[NR]=$1} END {printf "%s: min %.3f %s, median %.3f %s (%d runs)\n", l, a[1], u, (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2), u, NR}'
}
# Native code (the default: interpreted for the first evaluations, translated after)
# and the interpreter, alternating, in one run.
bench() { # model initial name
    rm -f "$out"/times.* "$out"/rhs.*
    for _ in $(seq "$runs"); do
        for backend in auto interpreter; do
            simulate "$1" "$out/$3.$backend.csv" "$backend" "$2"
        done
    done
    for backend in auto interpreter; do
        stats "$out/times.$backend" "$3 simulate 10 s ($backend), whole process (derive + integrate)" s
        stats "$out/rhs.$backend" "$3 simulate ($backend), per rhs evaluation" µs
        grep -E "^(steps|integration):" "$out/simulate.$backend.log" | sed "s/^/$3 ($backend), last run: /"
    done
    cmp -s "$out/$3.auto.csv" "$out/$3.interpreter.csv" && echo "$3: the two CSVs are byte-identical" \
        || echo "$3: THE CSVs DIFFER"
}
bench "$out/robot.json" "$initial" robot
cp "$out/robot.auto.csv" "$out/robot.csv"
# The Whipple bicycle (constrained: the reduced equations, Φ, Ψ and the forces) at 5 m/s
# with a roll-rate disturbance.
bench examples/constrained/bicycle.json '{"thR_dot": -16.666666666666668, "phi_dot": 0.5}' bicycle
python3 benches/simulate/pinocchio_dop853.py "$urdf" --t-end 10 --rtol 1e-8 --atol 1e-10 --initial "$initial" \
    --compare "$out/robot.csv" --runs 3
# The generated rhs per call (and Pinocchio's compiled aba), as benches/rhs.sh measures them.
benches/rhs.sh "$urdf" 1 | grep -E "^(eomgen rhs:|pinocchio aba|rhs qdd)"
