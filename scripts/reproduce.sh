#!/usr/bin/env bash
# Reproduces the paper's §IV with fras (EXPERIMENTS.md): for each profile (configs/paper.yaml, the
# paper's strategy; configs/robust.yaml, fras's own) 100 episodes each of standard, ignore_aps and
# nolimit at N = 7, ε = 0.5 N, δ = 70% on the same seeds (1–100), Table I with `fras plan-bench` for
# both encodings, the strategies table (paper, robust, predictive and the oracle) and the figures
# (gnuplot PNGs) made from the JSON.
# Usage: bash scripts/reproduce.sh [OUT_DIR]   (default out/reproduce, one folder per profile;
# figures in docs/figures). FRAS_PROFILES="paper robust" chooses the profiles.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-out/reproduce}"
episodes="${FRAS_EPISODES:-100}"
runs="${FRAS_PLAN_RUNS:-25}"
jobs="${FRAS_JOBS:-$(nproc)}"
fras="${FRAS_BIN:-build/release/apps/fras/fras}"
mkdir -p "$out" docs/figures
[[ -x "$fras" ]] || { bash scripts/setup.sh; cmake --preset release >/dev/null; cmake --build --preset release -j "$jobs"; }

timed() {  # timed NAME COMMAND...: runs it, keeps stdout in $out/NAME.txt and the wall time in $out/NAME.time
  local name="$1"; shift
  local start end
  start=$(date +%s.%N)
  "$@" | tee "$out/$name.txt"
  end=$(date +%s.%N)
  python3 -c "print(f'{$end - $start:.1f}')" > "$out/$name.time"
  echo "== $name: $(cat "$out/$name.time") s"
}

total_start=$(date +%s)
profiles="${FRAS_PROFILES:-paper robust}"
for profile in $profiles; do
  mkdir -p "$out/$profile"
  for scenario in standard ignore_aps nolimit; do
    timed "$profile/campaign_$scenario" "$fras" campaign --config "configs/$profile.yaml" --scenario "$scenario" \
      --episodes "$episodes" --seed0 1 --jobs "$jobs" --out "$out/$profile/episodes_$scenario.jsonl" --json
  done
done
# The strategies table (EXPERIMENTS.md, first table): the paper's strategy, fras's robust one and the
# predictive one on the paper's environments (the ROI anywhere) and the robust ones (10 mm clear of
# the APs), standard scenario, and the oracle of the physical limit on the first FRAS_ORACLE_EPISODES
# seeds, under ε only (on the episode's own mesh about a minute per environment; FRAS_ORACLE_ANY_FORCE=1
# also runs every pull on to h for the limit at any force, several times that: BENCHMARKS.md).
mkdir -p "$out/strategies"
for env in 0 10; do
  for profile in paper robust predictive; do
    timed "strategies/${profile}_env$env" "$fras" campaign --config "configs/$profile.yaml" --scenario standard \
      --episodes "$episodes" --seed0 1 --jobs "$jobs" --out "$out/strategies/${profile}_env$env.jsonl" --json \
      --set roi.attachment_clearance_mm=$env
  done
  # The predictive strategy with the wider look-ahead and the most-visible choice.
  timed "strategies/predictive_most_visible_env$env" "$fras" campaign --config configs/predictive.yaml \
    --scenario standard --episodes "$episodes" --seed0 1 --jobs "$jobs" --json \
    --out "$out/strategies/predictive_most_visible_env$env.jsonl" --set roi.attachment_clearance_mm=$env \
    --set reasoner.lookahead_widen=true --set reasoner.prediction_choice=most_visible
  limit_only=(--under-limit-only)
  if [[ "${FRAS_ORACLE_ANY_FORCE:-0}" == 1 ]]; then limit_only=(); fi
  "$fras" oracle --config configs/paper.yaml --episodes "${FRAS_ORACLE_EPISODES:-5}" --seed0 1 --jobs "$jobs" --json \
    "${limit_only[@]}" --set roi.attachment_clearance_mm=$env > "$out/strategies/oracle_env$env.json"
done
python3 scripts/strategies_table.py "$out" | tee "$out/strategies/table.md"
timed plan_bench_fras "$fras" plan-bench --grid 5-10 --aps 10,30,50,70 --runs "$runs" --encoding fras --json
# The paper's encoding on its own decision problem (objective paper); a 10 x 10 plan takes seconds,
# so the default 1 s deadline would cut it.
timed plan_bench_paper "$fras" plan-bench --grid 5-10 --aps 10,30,50,70 --runs "${FRAS_PAPER_RUNS:-3}" \
  --encoding paper --set reasoner.objective=paper --set reasoner.deadline_ms=60000 --json
echo "== total: $(( $(date +%s) - total_start )) s" | tee "$out/total.time"

for profile in $profiles; do
  python3 scripts/figures/extract.py "$out/$profile"
  for plot in scripts/figures/force.gp scripts/figures/visibility.gp; do
    gnuplot -e "data='$out/$profile'; outdir='docs/figures'; profile='$profile'" "$plot"
  done
done
python3 scripts/figures/extract.py "$out"
gnuplot -e "data='$out'; outdir='docs/figures'" scripts/figures/planning.gp
echo "figures written to docs/figures"
