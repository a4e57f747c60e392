#!/bin/bash
# Reruns the studies of docs/studies.md and redraws docs/figures.
# usage: apps/slp-study/studies/make_figures.sh [BUILD_DIR] [RESULTS_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
build=${1:-$root/build}
results=${2:-$root/build/study-results}
S=$build/apps/slp-study/slp-study
studies=$root/apps/slp-study/studies
docs_fig=$root/docs/figures
fig=$results/figures   # scripts, data and figures; the SVGs are copied to docs/figures
mkdir -p "$results" "$fig" "$docs_fig"

# Fresh results: the studies are small (seconds); a rerun would resume.
rm -f "$results"/{lambda,map,profile}.jsonl
"$S" run "$studies/lambda-sweep.json" -o "$results/lambda.jsonl"
"$S" run "$studies/map-step-bounds.json" -o "$results/map.jsonl"
"$S" run "$studies/profile-random.json" -o "$results/profile.jsonl"

"$S" summarize "$results/lambda.jsonl" --markdown "$results/lambda.md" --csv "$results/lambda.csv"
"$S" summarize "$results/map.jsonl" --markdown "$results/map.md" --csv "$results/map.csv"
"$S" summarize "$results/profile.jsonl" --across-problems --markdown "$results/profile.md" --csv "$results/profile.csv"

"$S" plot sweep "$results/lambda.jsonl" --param lambda -o "$fig/lambda_sweep.svg" \
  --title "DAPA on the paper's example: final ET and iterations against lambda"
"$S" plot convergence "$results/lambda.jsonl" --match "|dapa|" --match "reset=true" \
  -o "$fig/lambda_convergence_reset.svg" --title "DAPA with reset: gap to the best known ET (17.968 s)"
"$S" plot convergence "$results/lambda.jsonl" --match "|dapa|" --match "reset=false" \
  -o "$fig/lambda_convergence_noreset.svg" --title "DAPA without reset: gap to the best known ET (17.968 s)"
"$S" plot sweep "$results/map.jsonl" --match "map#scale" --param "step_bounds[0]" -o "$fig/map_bounds_scale.svg" \
  --title "MAP on the paper's example, start bounds [T, tau] = [s*8, s*1]: against the T bound"
"$S" plot sweep "$results/map.jsonl" --match "map#tau" --param "step_bounds[1]" -o "$fig/map_bounds_tau.svg" \
  --title "MAP on the paper's example, start bounds [8, tau]: against the tau bound"
"$S" plot convergence "$results/map.jsonl" --match "map#scale" --match "reset=true" \
  --max-iteration 40 -o "$fig/map_convergence_reset.svg" --title "MAP with reset, bounds [s*8, s*1]: gap to the best known ET"
for metric in iterations seconds; do
  "$S" plot profile "$results/profile.jsonl" --metric $metric --success converged \
    -o "$fig/profile_${metric}_converged.svg" --title "50 random paths, 20-200 segments: $metric, success = converged"
  "$S" plot profile "$results/profile.jsonl" --metric $metric --success gap:1e-2 \
    -o "$fig/profile_${metric}_gap1e-2.svg" --title "50 random paths, 20-200 segments: $metric, success = feasible within 1 % of the best known"
done
"$S" paper -o "$results/paper" --repeat 21 --figure paper_convergence.svg
cp "$results/paper/paper_convergence.svg" "$fig/"
for f in lambda_sweep lambda_convergence_reset lambda_convergence_noreset map_bounds_scale map_bounds_tau \
         map_convergence_reset profile_iterations_converged profile_iterations_gap1e-2 profile_seconds_gap1e-2 \
         paper_convergence; do
  cp "$fig/$f.svg" "$docs_fig/"
done
