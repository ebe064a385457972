#!/usr/bin/env bash
# Bit-identity check of the shipped cases, run coarse: prints one SHA-256 line
# per output file (the time series and every frame: the state every 0.05 s;
# the checkpoint holds wall-clock times and the output path, so it is left out) for A1, A2, the
# single and the three-size dam break. Run it with two builds and compare:
#   validation/bitcheck.sh target/release/mrmps > after.txt
# Arguments after the binary go to every run (e.g. --set solver.ppe_tolerance=1e-8).
# The hashes of the code before the library-first restructure (commit 9b57237)
# are in validation/bitcheck_9b57237.txt (docs/PERFORMANCE.md, "Bit identity");
# those since the kept AMG hierarchy (commit 5bd6a50, `solver.ppe_amg_reuse`
# = 6, which changes the round-off) in validation/bitcheck_5bd6a50.txt; those
# of the defaults of 2026-12-17 (shifting on, `gamma_near_surface = 0`) in
# validation/bitcheck_19d2f52.txt. The code since then still gives the
# 5bd6a50 hashes with `--set solver.shifting.enabled=false --set
# solver.gamma_near_surface=0.01` on every run. Since the PPE tolerance became
# 1e-6 (issue 15) the defaults give validation/bitcheck_tol6.txt, and
# `--set solver.ppe_tolerance=1e-8` gives the 19d2f52 hashes again. Since the
# particles are reordered every 100 steps (`solver.reorder_every`, issue 15)
# and the frames carry an `id` array, the defaults give
# validation/bitcheck_reorder.txt (the same on 1 and 2 threads), and with
# `--set solver.reorder_every=0` the time series hash as in bitcheck_tol6.txt.
# Since the coarser particles have a free-surface band (`solver.surface_band`
# = 0.03, issue 14) the defaults give validation/bitcheck_band.txt (only the
# three-size run's last two frames differ), and `--set solver.surface_band=0`
# gives bitcheck_reorder.txt again. Since the PPE's mat-vec sums each row in
# four partial sums (pressure/csr.rs, issue 15, 2026-12-18) the round-off
# changes again and the defaults give validation/bitcheck_rowsum4.txt (the same
# on 1 and 2 threads); the code just before it (commit 7f91663) still gives
# bitcheck_band.txt. Since the dummy particles get no neighbour list of their
# own (issue 15, 2026-12-18, late: no operator reads their rows) their
# number density in the frames is 0 after the first step, so the frames hash
# as in validation/bitcheck_dummyrows.txt, while the time series and every
# other array of the frames are those of bitcheck_rowsum4.txt bit for bit.
# Since γ = 0.005 is the default (issue 14, 2026-12-18, late) the defaults
# give validation/bitcheck_gamma005.txt, and `--set solver.gamma=0.01` gives
# bitcheck_dummyrows.txt again. Since the AMG smoother's Jacobi weight is
# 0.95 instead of 0.67 (pressure/amg.rs, issue 15, 2026-12-18, night: fewer
# PPE iterations, the same tolerance) the defaults give
# validation/bitcheck_jacobi095.txt (the same on 1 and 2 threads); the code
# before it (commit 94affd3) gives bitcheck_gamma005.txt. The file holds the
# hashes since the dummies get no list of their own in frame 0 either, so
# their number density is the empty sum (−0.0) there as in every later frame
# (the same session): commit d75716d differs from it in the four
# frame_00000 lines only. Since the source's divergence sums within 2.6 L in
# every row and only dry wall particles can be free surface (issue 14,
# 2026-12-23: `solver.re_divergence_factor` unset = 2.6,
# `re_divergence_scope = "everywhere"`, `wall_surface = "dry"`) the defaults
# give validation/bitcheck_dry26.txt (the same on 1 and 2 threads), and
# `--set solver.wall_surface='"test"' --set solver.re_divergence_factor=2.1`
# gives bitcheck_jacobi095.txt again. Since the source's divergence reads the
# wall particles as free-slip (`solver.wall_slip = "free_slip"`, issue 14,
# 2026-12-23, night) the defaults give validation/bitcheck_freeslip.txt (the
# same on 1 and 2 threads), and `--set solver.wall_slip='"no_slip"'` gives
# bitcheck_dry26.txt again.
set -euo pipefail
bin=${1:-target/release/mrmps}
shift || true
extra=("$@")
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() { # name case end extra...
  local name=$1 case=$2 end=$3; shift 3
  "$bin" run "$root/cases/$case" --out "$work/$name" --end-time "$end" --quiet \
    --set time.frame_interval=0.05 "$@" ${extra[@]+"${extra[@]}"} >/dev/null
  (cd "$work/$name" && sha256sum timeseries.csv frames/*.vtu | sed "s|^|$name |")
}
run a1 hydrostatic_a1.toml 0.2 --spacing-scale 4
run a2 hydrostatic_a2.toml 0.2 --spacing-scale 2
run dam_single dam_break_single.toml 0.3 --spacing-scale 4
run dam_multi dam_break_multi.toml 0.2 --spacing-scale 2
