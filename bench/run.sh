#!/usr/bin/env bash
# The benchmark: bench/run.sh [ROBOT...]   (default: planar2 ur5 panda). See bench/README.md.
#   BENCH_RUNS=3      whole-harness repetitions; the table shows medians over them
#   BENCH_REPS=301    repetitions inside one C++ run (median taken)
#   BENCH_REP_MS=0.1  length of one repetition; short, so that few are preempted on a shared machine
#   BENCH_SKIP_RUST=1 only the Pinocchio and SymPy-C columns
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
ROBOTS=("$@")
[ ${#ROBOTS[@]} -gt 0 ] || ROBOTS=(planar2 ur5 panda)
RUNS=${BENCH_RUNS:-3}
export BENCH_REPS=${BENCH_REPS:-301} BENCH_REP_MS=${BENCH_REP_MS:-0.1}
PY=${PYTHON:-python3}
OUT=bench/out
mkdir -p "$OUT"

# Pinocchio, Eigen and Boost headers and libraries ship inside the pip wheels (cmeel prefix).
PREFIX=$("$PY" -c 'import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix")')
CFLAGS=(-O3 -march=native -DNDEBUG)
# Pinocchio's algorithms are compiled here from its headers (no PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION),
# so they get the same -O3 -march=native as the other columns.
CXXFLAGS=("${CFLAGS[@]}" -std=c++17 -Wno-deprecated-declarations -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
  -I"$PREFIX/include" -I"$PREFIX/include/eigen3")

newer() { [ ! -e "$1" ] || [ -n "$(find "${@:2}" -newer "$1" 2>/dev/null | head -1)" ]; }

echo "== states and Pinocchio models"
"$PY" bench/states.py "${ROBOTS[@]}"
echo "== SymPy derivation"
"$PY" bench/sympy/derive.py "${ROBOTS[@]}"

echo "== C/C++ build"
OBJS=()
for r in "${ROBOTS[@]}"; do
  if newer "$OUT/sympy_$r.o" "$OUT/sympy_$r.c"; then gcc "${CFLAGS[@]}" -c "$OUT/sympy_$r.c" -o "$OUT/sympy_$r.o"; fi
  OBJS+=("$OUT/sympy_$r.o")
done
gcc "${CFLAGS[@]}" -c "$OUT/sympy_registry.c" -o "$OUT/sympy_registry.o"
if newer "$OUT/bench.o" bench/pinocchio/bench.cpp; then
  echo "compiling bench/pinocchio/bench.cpp (several minutes: all of Pinocchio's templates)"
  g++ "${CXXFLAGS[@]}" -c bench/pinocchio/bench.cpp -o "$OUT/bench.o"
fi
g++ "$OUT/bench.o" "${OBJS[@]}" "$OUT/sympy_registry.o" -o "$OUT/bench" \
  -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lboost_serialization

if [ -z "${BENCH_SKIP_RUST:-}" ]; then
  echo "== dynreg build"
  export RUSTFLAGS="${RUSTFLAGS:-} -C target-cpu=native"
  export CRITERION_HOME="$ROOT/$OUT/criterion"
  RUST_OK=1
  cargo bench -p dynreg-bench --benches --no-run || RUST_OK=
fi

rm -f "$OUT"/cpp.*.txt "$OUT"/dynreg.*.txt "$OUT"/dynreg.log.*
FILTER=$(IFS='|'; echo "^(${ROBOTS[*]})/")
for run in $(seq 1 "$RUNS"); do
  echo "== run $run/$RUNS: Pinocchio and SymPy-C"
  "$OUT/bench" "$ROOT" "${ROBOTS[@]}" > "$OUT/cpp.$run.txt"
  if [ -n "${RUST_OK:-}" ]; then
    echo "== run $run/$RUNS: dynreg"
    cargo bench -q -p dynreg-bench --bench dynamics -- "$FILTER" > "$OUT/dynreg.log.$run" 2>&1 || echo "cargo bench failed, see $OUT/dynreg.log.$run"
    if [[ " ${ROBOTS[*]} " == *" panda "* ]]; then
      cargo bench -q -p dynreg-bench --bench controller >> "$OUT/dynreg.log.$run" 2>&1 || echo "controller bench failed, see $OUT/dynreg.log.$run"
      cargo bench -q -p dynreg-bench --bench ident >> "$OUT/dynreg.log.$run" 2>&1 || echo "ident bench failed, see $OUT/dynreg.log.$run"
    fi
    "$PY" bench/table.py collect "$run"
  fi
done

echo
"$PY" bench/table.py print "${ROBOTS[@]}" | tee "$OUT/table.txt"
