#!/usr/bin/env bash
# A model to a clippy-clean Rust module, and its generated rhs per call, side by side with
# Pinocchio's ABA for a URDF robot, in one run on one machine.
#
#   export CARGO_TARGET_DIR=/work/target   # the shared target directory (default: target)
#   flock /tmp/eomgen-release.lock cargo build --release
#   flock /tmp/eomgen-release.lock benches/rhs.sh [MODEL] [RUNS] [--floating-base]
#       MODEL: ROBOT.urdf (default tests/data/ur5_robot.urdf) or an eomgen/1 model (.json);
#       RUNS default 10; --floating-base: the URDF's root floats (import --floating-base,
#       Pinocchio's free flyer; e.g. benches/rhs.sh tests/data/quadruped.urdf 10 --floating-base)
#
# 1. Times the release binary, RUNS times each (min and median, wall clock): `eomgen
#    import urdf` (URDF only) and `eomgen derive --emit rust`. Every eomgen run takes the
#    machine-wide Symbolica lock; the time is measured inside it.
# 2. Checks the module in a scratch crate under $CARGO_TARGET_DIR/rhs_bench: clippy
#    -D warnings and rustfmt --check.
# 3. Builds benches/rhs/bench.rs (release, baseline x86-64 like the Pinocchio wheel) and
#    runs it: time per rhs call.
# 4. URDF only: Pinocchio from PyPI (`pin`, in the venv $PINOCCHIO_VENV, default
#    $CARGO_TARGET_DIR/pinocchio-venv, created on first use): benches/rhs/pinocchio_aba.cpp
#    built -O3 against the wheel's headers and libraries (the wheel's compiled aba), then
#    the Python binding's timeit (benches/pinocchio_urdf.py --time). Pinocchio's q̈ at the
#    timed state is compared with the rhs's.
set -euo pipefail
cd "$(dirname "$0")/.."
model=${1:-tests/data/ur5_robot.urdf}
runs=${2:-10}
floating=${3:-}
target=$(realpath -m "${CARGO_TARGET_DIR:-target}")
bin=$target/release/eomgen
# The scratch crate and its builds live inside the one target directory.
out=$target/rhs_bench
lock=${EOMGEN_LOCK:-/tmp/eomgen-symbolica.lock}
mkdir -p "$out/src"
stats() { sort -n | awk '{a[NR]=$1} END {printf "min %.3f s, median %.3f s (%d runs)", a[1], (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2), NR}'; }
case "$model" in
*.urdf)
    json="$out/model.json"
    : > "$out/import.times"
    for _ in $(seq "$runs"); do
        flock "$lock" bash -c 't0=$(date +%s.%N); "$0" import urdf "$1" -o "$2" $3 2>/dev/null; t1=$(date +%s.%N); echo "$t1 - $t0" | bc' \
            "$bin" "$model" "$json" "$floating" >> "$out/import.times"
    done
    echo "import urdf: $(stats < "$out/import.times")"
    ;;
*) json="$model" ;;
esac
: > "$out/derive.times"
for _ in $(seq "$runs"); do
    flock "$lock" bash -c 't0=$(date +%s.%N); "$0" derive "$1" --emit rust -o "$2" >/dev/null 2>&1; t1=$(date +%s.%N); echo "$t1 - $t0" | bc' \
        "$bin" "$json" "$out/module.rs" >> "$out/derive.times"
done
echo "derive --emit rust: $(stats < "$out/derive.times")"
if [ -f "$out/import.times" ] && [ "$json" = "$out/model.json" ]; then
    paste "$out/import.times" "$out/derive.times" | awk '{print $1 + $2}' > "$out/total.times"
    echo "URDF to Rust module: $(stats < "$out/total.times")"
fi
cat > "$out/Cargo.toml" <<TOML
[package]
name = "rhs_bench"
version = "0.0.0"
edition = "2021"
publish = false
[workspace]
[dependencies]
nalgebra = "0.33"
[profile.release]
codegen-units = 1
TOML
echo "# defaults" > "$out/rustfmt.toml"
cp benches/rhs/bench.rs "$out/src/main.rs"
export RHS_MODULE="$out/module.rs"
(cd "$out" && CARGO_TARGET_DIR="$out/target-clippy" cargo clippy --release --offline --quiet -- -D warnings && echo "clippy -D warnings: clean")
rustfmt --edition 2021 --check "$out/module.rs" && echo "rustfmt --check: clean"
(cd "$out" && CARGO_TARGET_DIR="$out/target" cargo run --release --offline --quiet) | tee "$out/rhs.txt"
case "$model" in *.urdf) ;; *) exit 0 ;; esac

venv=${PINOCCHIO_VENV:-$target/pinocchio-venv}
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet pin numpy cmeel-eigen cmeel-urdfdom-headers
fi
py="$venv/bin/python"
prefix=$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"] + "/cmeel.prefix")')
# The wheel's own build: baseline x86-64 (no -march=native: with AVX-512 the layout of
# Eigen's members differs from the wheel's libraries and Model's destructor crashes).
flags=(-O3 -DNDEBUG -std=c++17 -I"$prefix/include" -I"$prefix/include/eigen3"
    -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom"
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3
    -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0
    -L"$prefix/lib" -Wl,-rpath,"$prefix/lib")
libs=(-lpinocchio_parsers -lpinocchio_default -lurdfdom_model)
src=benches/rhs/pinocchio_aba.cpp
for variant in wheel; do
    exe="$out/pinocchio_aba_$variant"
    if [ ! -x "$exe" ] || [ "$src" -nt "$exe" ]; then
        extra=(-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION "-DPINOCCHIO_ABA_BUILD=\"the wheel's compiled aba\"")
        echo "building $exe (minutes: Pinocchio's templates)"
        g++ "${flags[@]}" "${extra[@]}" "$src" -o "$exe" "${libs[@]}" 2> "$exe.log" || { cat "$exe.log"; exit 1; }
    fi
    "$exe" "$model" ${floating:+--floating} | tee "$out/aba_$variant.txt"
done
"$py" - "$out" <<'PY'
import sys
out = sys.argv[1]
def row(path, key):
    for line in open(path):
        if line.startswith(key):
            return [float(x) for x in line.split(":", 1)[1].split()]
ours = row(f"{out}/rhs.txt", "eomgen rhs qdd")
for v in ("wheel",):
    theirs = row(f"{out}/aba_{v}.txt", "pinocchio aba ddq")
    d = max(abs(a - b) / max(1.0, abs(b)) for a, b in zip(ours, theirs))
    print(f"rhs qdd against Pinocchio's aba ({v}): largest difference {d:.1e} (per entry, relative above 1)")
PY
[ -n "$floating" ] || "$py" benches/pinocchio_urdf.py "$model" --time --states 1
