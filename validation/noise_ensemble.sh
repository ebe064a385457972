#!/usr/bin/env bash
# Pressure-noise ensemble (issue 14): the dam break is chaotic after the impact,
# so one run of a variant tells little (at H/d 30 six runs of the same case
# that differ only in round-off spread by ±0.05 ρgH in the raw P1 scatter and
# ±0.06-0.17 in the smoothed impact peak; docs/VALIDATION.md). This runs N
# members of one variant, each with the Courant number moved by k·1e-5 (a
# round-off-sized change of every step), two at a time on one thread each, and
# prints the mean ± standard deviation of the pressure-noise figures of
# `mrmps validate` over the members.
# Usage: validation/noise_ensemble.sh NAME SCALE END N [--set key=value ...]
#   e.g. validation/noise_ensemble.sh shifting 4 1.45 6 --set solver.shifting.enabled=true
# Runs go to ${OUT:-runs/noise_ensemble}/NAME_eK; the sensor P1f (the fluid at
# the P1 face) is added to every run. COURANT=0.3 moves the members' base
# Courant number (default: the case's 0.2). CASE= another dam-break case file
# (e.g. cases/dam_break_multi.toml; default cases/dam_break_single.toml),
# BIN= a built mrmps to use instead of building target/release/mrmps, JOBS=
# how many members run at once (default 2), FIRST= the first member to run
# (default 0: members FIRST..N-1 run, all N are summarised, so an ensemble can
# be grown).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 4 ] || { sed -n 2,20p "$0"; exit 2; }
name=$1; scale=$2; end=$3; n=$4; shift 4
OUT=${OUT:-runs/noise_ensemble}
mkdir -p "$OUT"
CASE=${CASE:-cases/dam_break_single.toml}
JOBS=${JOBS:-2}
if [ -z "${BIN:-}" ]; then
  cargo build --release -q -p mrmps-cli
  BIN=target/release/mrmps
fi
member() {
  local k=$1; shift
  local c
  c=$(python3 -c "print(${COURANT:-0.2} + $k * 1e-5)")
  if ! RAYON_NUM_THREADS=1 "$BIN" run "$CASE" --spacing-scale "$scale" \
      --end-time "$end" --quiet --out "$OUT/${name}_e$k" "$@" --set "time.courant=$c" \
      --set 'probes[5]={kind="wall_fluid_pressure", name="P1f", x=3.22, y=0.16, size=0.09}' \
      >/dev/null 2>"$OUT/${name}_e$k.err"; then
    echo "member $k failed: $(tail -1 "$OUT/${name}_e$k.err")"
  fi
  "$BIN" validate "$OUT/${name}_e$k" >/dev/null 2>&1 || true
}
for ((k = ${FIRST:-0}; k < n; k++)); do
  member "$k" "$@" &
  if (( (k - ${FIRST:-0}) % JOBS == JOBS - 1 )); then wait; fi
done
wait
python3 validation/noise_ensemble.py "$OUT" "$name" "$n" "$*"
