#!/usr/bin/env bash
# TDCP estimator variants on simulated drives and on the shared real logs, side by side, with
# the rank correlation between the simulated and the real ranking (issue 8: "sim predicts field").
#   bash tools/studies/variant_study.sh [SCENARIO_FOLDER] [OUT_DIR]
# SCENARIO_FOLDER (default scenarios/paper/gps_only) is simulated once; each variant is a
# `gvo estimate --params` file. Writes OUT_DIR/variants.md and variants.csv.
set -euo pipefail
cd "$(dirname "$0")/../.."
folder=${1:-scenarios/paper/gps_only}
out=${2:-out/variant_study}
gvo=${GVO:-build/bin/gvo}  # GVO: another binary (a copy, so that a rebuild cannot change it mid-study)
real=${GVO_REAL_DATA:-../shared/data/real}
U=$real/urbannav_hk_20190428_tst_m8t_vehicle
N=$real/matrtklib_nagoya_20240624_mosaicx5_static
command -v jq >/dev/null || { echo "variant_study: needs jq (bash tools/setup.sh installs it)" >&2; exit 2; }
[ -x "$gvo" ] || { echo "variant_study: build first (bash tools/setup.sh run)" >&2; exit 2; }
[ -d "$folder" ] || { echo "variant_study: $folder: no such scenario folder" >&2; exit 2; }
rm -rf "$out"; mkdir -p "$out/sim" "$out/params"

variants=()
for r in none; do variants+=("robust=$r|tdcp: {robust: none}"); done
for r in huber cauchy dcs; do for k in 1 2 5 10; do variants+=("$r k=$k|tdcp: {robust: $r, robust_k: $k}"); done; done
for d in 0 0.5 2; do variants+=("doppler_sigma=$d|tdcp: {doppler_sigma_mps: $d}"); done
variants+=("defaults|tdcp: {}")
variants+=("5 iterations|tdcp: {max_iterations: 5}")
variants+=("no screening|tdcp: {prescreen_sigma: 0}")
# the defaults before 2026-12-20: the UGV prior and isotropic Doppler velocity factors
variants+=("UGV prior + isotropic Doppler|tdcp: {qc: [0.5, 0.01, 0.1, 0.01, 0.01, 0.1], doppler_sigma_mps: 1.0, doppler_geometry: false}")
# the defaults of 2026-12-14 (33ce4ef), except the WNOA sign, which is fixed in the code (the
# old build itself: docs/field.md)
variants+=("old defaults|tdcp: {robust: dcs, robust_k: 2, max_iterations: 5, qc: [0.5, 0.01, 0.1, 0.01, 0.01, 1.0], doppler_sigma_mps: 1.0, doppler_geometry: false, prescreen_sigma: 0, cn0_ref_dbhz: 0, reverse_reinit_s: 0, solver: ceres}\nspp: {cn0_ref_dbhz: 0}")

# the simulated drives, once
for s in "$folder"/*.yaml; do
  n=$(basename "$s" .yaml)
  $gvo simulate "$s" --out "$out/sim/$n" >/dev/null
done

# mean 50 m drift (metres) of one estimate folder against a truth, and a static log's largest
# displacement from its first epoch (jq reads metrics.json)
drift50() {
  $gvo evaluate --estimate "$1" --truth "$2" --out "$1.eval" --quiet >/dev/null 2>&1 || { echo nan; return; }
  jq -r '[.methods[0].drift.per_length[] | select(.length_m == 50) | .mean_m][0] // "nan"' "$1.eval/metrics.json"
}
static_max() {
  $gvo evaluate --estimate "$1" --truth "$2" --out "$1.eval" --quiet >/dev/null 2>&1 || { echo nan; return; }
  jq -r '.methods[0].static.displacement_from_first_epoch_m.max // "nan"' "$1.eval/metrics.json"
}

echo "variant,sim_50m_m,urbannav_50m_m,nagoya_max_m" > "$out/variants.csv"
i=0
for v in "${variants[@]}"; do
  name=${v%%|*}; yaml=${v#*|}; i=$((i + 1))
  p="$out/params/v$i.yaml"; printf '%b\n' "$yaml" > "$p"
  sum=0; cnt=0
  for d in "$out"/sim/*/; do
    e="$out/v$i.sim.$(basename "$d")"
    $gvo estimate --dataset "$d" --method tdcp --params "$p" --out "$e" --quiet >/dev/null 2>&1 || continue
    x=$(drift50 "$e" "$d"); [ "$x" = nan ] && continue
    sum=$(awk -v a="$sum" -v b="$x" 'BEGIN{print a + b}'); cnt=$((cnt + 1))
  done
  sim=$(awk -v a="$sum" -v n="$cnt" 'BEGIN{if (n) printf "%.4f", a / n; else print "nan"}')
  urb=nan; nag=nan
  if [ -f "$U/COM3_190428_124409.obs" ]; then
    $gvo estimate --obs "$U/COM3_190428_124409.obs" --nav "$U/hksc1180.19n,$U/hksc1180.19b" --method tdcp \
      --params "$p" --out "$out/v$i.urbannav" --quiet >/dev/null 2>&1 && urb=$(drift50 "$out/v$i.urbannav" "$U/groundTruth_TST.csv")
  fi
  if [ -f "$N/rover.obs" ]; then
    $gvo estimate --obs "$N/rover.obs" --nav "$N/base.nav" --method tdcp --params "$p" --out "$out/v$i.nagoya" \
      --quiet >/dev/null 2>&1 && nag=$(static_max "$out/v$i.nagoya" "$N/rover_position.txt")
  fi
  echo "$name,$sim,$urb,$nag" >> "$out/variants.csv"
  [ -t 2 ] && [ -z "${CI:-}" ] && printf '\rvariant_study: %d/%d %s          ' "$i" "${#variants[@]}" "$name" >&2
done
[ -t 2 ] && [ -z "${CI:-}" ] && echo >&2

# ranks (average ranks for ties) and Spearman's rho between the simulated and the UrbanNav column
awk -F, -v folder="$folder" "$(cat tools/studies/rank_correlation.awk)"'
NR > 1 {n++; name[n] = $1; a[n] = $2; b[n] = $3; c[n] = $4}
END {
  rank(a, ra, n); rank(b, rb, n)
  rho = spearman(ra, rb, n)
  print "# TDCP variants: simulation against the real logs\n"
  print "Simulated: `" folder "` (mean 50 m drift over its drives). Real: UrbanNav M8T drive (GPS + BeiDou, mean 50 m drift, 3-D) and the Nagoya static rover (largest displacement from the first epoch). Ranks: 1 = best.\n"
  print "| variant | sim 50 m (m) | rank | UrbanNav 50 m (m) | rank | Nagoya max (m) |"
  print "|---|---|---|---|---|---|"
  for (i = 1; i <= n; i++) printf "| %s | %.3f | %g | %.2f | %g | %.4f |\n", name[i], a[i], ra[i], b[i], rb[i], c[i]
  printf "\nSpearman rank correlation, simulation against UrbanNav: %.2f over %d variants.\n", rho, n
}' "$out/variants.csv" > "$out/variants.md"
cat "$out/variants.md"
