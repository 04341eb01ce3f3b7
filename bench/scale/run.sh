#!/usr/bin/env bash
# Generator scale: bench/scale/run.sh [SPEC...]
# For each spec (default: planar2_rigid, ur5_standard, panda, the 12-DoF dual_ur5 tree of
# bench/scale/dual_ur5, and on a floating base solo12, tiago and talos) reports the generation time and peak memory of `dynreg generate`
# (/usr/bin/time -v), the generated lines, and the release compile time of the generated file
# alone (a one-file crate whose dependencies are built beforehand). Writes bench/out/scale.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$(pwd)
SPECS=("$@")
[ ${#SPECS[@]} -gt 0 ] || SPECS=(bench/specs/planar2_rigid/robot.toml robots/ur5_standard/robot.toml
  robots/panda/robot.toml bench/scale/dual_ur5/robot.toml robots/solo12_floating/robot.toml
  robots/tiago_floating/robot.toml robots/talos_floating/robot.toml)
OUT=$ROOT/bench/out/scale
mkdir -p "$OUT"
export RUSTFLAGS="${RUSTFLAGS:-} -C target-cpu=native"

echo "== building the generator (release)"
cargo build -q --release -p dynreg-codegen --bin dynreg
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
DYNREG=$TARGET/release/dynreg

# A binary crate outside the workspace that holds one generated model and calls every function of
# it (the generated functions are #[inline], so a library alone would not compile them); its
# dependencies (the runtime) are built once, so each timed build compiles the generated file only.
CRATE=$OUT/crate
mkdir -p "$CRATE/src"
cat > "$CRATE/Cargo.toml" <<EOF
[package]
name = "dynreg-scale-model"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
dynreg = { path = "$ROOT/runtime" }
nalgebra = { version = "0.35", default-features = false, features = ["libm"] }

[profile.release]
debug = false

[workspace]
EOF
cp "$ROOT/Cargo.lock" "$CRATE/Cargo.lock" 2>/dev/null || true
rm -f "$CRATE/src/lib.rs"
echo "fn main() {}" > "$CRATE/src/main.rs"
CRATE_TARGET=$OUT/target
cargo build -q --release --manifest-path "$CRATE/Cargo.toml" --target-dir "$CRATE_TARGET"

ROWS=()
for spec in "${SPECS[@]}"; do
  name=$(basename "$(dirname "$spec")")
  gen=$OUT/$name.rs
  log=$OUT/$name.time
  /usr/bin/time -v "$DYNREG" generate "$spec" -o "$gen" 2> "$log"
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, t, ":"); print t[n - 1] * 60 + t[n]}' "$log")
  rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$log")
  lines=$(wc -l < "$gen")
  # Header line "// N = 6 joints, P = 60 parameters, ..." or, for a floating base,
  # "// floating base: N = 12 joints, NQ = 19 (...), NV = 18 (...), P = 130 parameters, ...".
  dof=$(sed -nE 's|^// (floating base: )?N = ([0-9]+) joints.*|\2|p' "$gen" | head -1)
  params=$(sed -nE 's|^// (floating base: )?N = [0-9]+ joints.* P = ([0-9]+) parameters.*|\2|p' "$gen" | head -1)
  ty=$(sed -nE 's/^pub struct ([A-Za-z0-9_]+);/\1/p' "$gen" | head -1)
  template=main.rs.in
  if grep -q '^// floating base:' "$gen"; then
    template=main_floating.rs.in
    dof="6 + $dof"
  fi
  sed -e "s|@MODEL@|$gen|" -e "s|@TYPE@|$ty|" "$ROOT/bench/scale/$template" > "$CRATE/src/main.rs"
  t0=$(date +%s.%N)
  cargo build -q --release --manifest-path "$CRATE/Cargo.toml" --target-dir "$CRATE_TARGET"
  t1=$(date +%s.%N)
  compile=$(echo "$t1 - $t0" | bc)
  ROWS+=("| $name | $dof | $params | $wall | $((rss_kb / 1024)) | $lines | $(printf '%.1f' "$compile") |")
  echo "${ROWS[-1]}"
done

{
  echo "| robot | DoF | P | generation (s) | peak memory (MiB) | generated lines | release compile (s) |"
  echo "|---|---|---|---|---|---|---|"
  printf '%s\n' "${ROWS[@]}"
} | tee "$OUT/../scale.md"
