#!/usr/bin/env bash
# The per-job overhead of each runner (issue 24, docs/scale_out.md "Scale"): N jobs of empty work
# (a scenario that fails at once: the process, the build hash, the scenario, result.json) and N
# real ones (a 5 m kinematic drive with SPP), through the pool, GNU parallel and, where
# SLURM_CONF names a running Slurm (bash tools/batch/slurm_local.sh start), a Slurm array of one
# task per job and one of 2 tasks (--array-tasks 2).
#   bash tools/studies/runner_overhead.sh [OUT_DIR] [N]      (defaults out/runner_overhead, 64)
# Writes OUT_DIR/overhead.md: the wall time of each `gvo sweep ... -j 2` divided by N.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-out/runner_overhead}
n=${2:-64}
gvo=$(realpath "${GVO:-build/bin/gvo}")
[ -x "$gvo" ] || { echo "runner_overhead: build first (bash tools/setup.sh run)" >&2; exit 2; }
mkdir -p "$out"
out=$(realpath "$out")
cat > "$out/empty.yaml" <<'YAML'
name: empty
path: {waypoints: [[0, 0], [400, 0]]}
YAML
cat > "$out/real.yaml" <<'YAML'
name: real
vehicle: {dynamics: kinematic}
path: {waypoints: [[0, 0], [5, 0]], speed_mps: 2.0, start_wait_s: 1}
gnss: {constellations: [gps]}
evaluation: {segment_lengths_m: [2]}
estimators: [spp]
YAML
runs=("pool|--runner pool" "parallel|--runner parallel")
[ -n "${SLURM_CONF:-}" ] && runs+=("slurm, a task a job|--runner slurm" "slurm, --array-tasks 2|--runner slurm --array-tasks 2")
{
  echo "# Per-job overhead of the runners: $n jobs, -j 2, wall time / $n (s)"
  echo
  echo "| runner | empty work | real (5 m drive, SPP) |"
  echo "|---|---|---|"
} > "$out/overhead.md"
for r in "${runs[@]}"; do
  label=${r%%|*}
  args=${r#*|}
  row="| $label |"
  for kind in empty real; do
    printf 'scenarios: [%s.yaml]\nseeds: %s\n' "$kind" "$n" > "$out/sweep_$kind.yaml"
    dir="$out/sweeps/${kind}_$(echo "$label" | tr -c 'a-z0-9\n' '_')"
    rm -rf "$dir"
    start=$(date +%s.%N)
    # the empty jobs fail by design (exit 1): only the time counts
    "$gvo" sweep "$out/sweep_$kind.yaml" --out "$dir" -j 2 $args --quiet > /dev/null 2>&1 || true
    end=$(date +%s.%N)
    row="$row $(echo "scale=3; ($end - $start) / $n" | bc) |"
  done
  echo "$row" >> "$out/overhead.md"
  echo "runner_overhead: $row" >&2
done
cat "$out/overhead.md"
