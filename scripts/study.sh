#!/usr/bin/env bash
# The modelling study of EXPERIMENTS.md ("What the paper leaves open"): each row changes the
# paper profile (configs/paper.yaml) in one modelling choice the paper does not state and runs the
# three §IV-A scenarios on the calibration seeds (1001 onwards, never the report seeds 1–100);
# then the mesh-convergence check (the tool force 15 mm up next to an AP, four meshes, five AP places) and the
# table. Rows marked "stvk" start from the paper profile with St Venant–Kirchhoff, the material
# the paper names, so that every other choice is seen on the material it states.
# Usage: bash scripts/study.sh [OUT_DIR] [ROW...]   (default out/study, every row; with the AP-spring
# rows it also draws docs/figures/ap_stiffness_tradeoff.png)
# FRAS_STUDY_EPISODES (default 50) episodes per scenario, FRAS_JOBS threads.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-out/study}"
shift $(( $# > 0 ? 1 : 0 ))
episodes="${FRAS_STUDY_EPISODES:-50}"
jobs="${FRAS_JOBS:-$(nproc)}"
fras="${FRAS_BIN:-build/release/apps/fras/fras}"
[[ -x "$fras" ]] || { echo "study.sh: $fras not built (cmake --build --preset release)" >&2; exit 2; }
mkdir -p "$out"

# name | overrides of configs/paper.yaml (space-separated key=value)
rows=(
  "paper|"
  "stvk|tissue.material=stvk"
  "stvk_ap_spring_300|tissue.material=stvk attachments.model=spring attachments.spring_stiffness_n_m=300"
  "stvk_ap_spring_100|tissue.material=stvk attachments.model=spring attachments.spring_stiffness_n_m=100"
  "stvk_ap_spring_50|tissue.material=stvk attachments.model=spring attachments.spring_stiffness_n_m=50"
  "stvk_ap_spring_30|tissue.material=stvk attachments.model=spring attachments.spring_stiffness_n_m=30"
  "stvk_ap_through|tissue.material=stvk attachments.model=through"
  "stvk_f_0.45|tissue.material=stvk attachments.fraction=0.45"
  "stvk_grasp_spring_300|tissue.material=stvk grasp.model=spring grasp.spring_stiffness_n_m=300"
  "stvk_max_node|tissue.material=stvk force.measure=max_node"
  "stvk_stop_at_exposure|tissue.material=stvk motion.stop_at_exposure=true"
  "stvk_roi_clearance_10|tissue.material=stvk roi.attachment_clearance_mm=10"
  "stvk_no_move_guard|tissue.material=stvk force.guard_move=false"
)
wanted=("$@")
for row in "${rows[@]}"; do
  name="${row%%|*}"
  overrides=()
  for kv in ${row#*|}; do overrides+=(--set "$kv"); done
  if (( ${#wanted[@]} )) && [[ ! " ${wanted[*]} " == *" $name "* ]]; then continue; fi
  for scenario in standard ignore_aps nolimit; do
    "$fras" campaign --config configs/paper.yaml "${overrides[@]}" --scenario "$scenario" --episodes "$episodes" \
      --seed0 1001 --jobs "$jobs" --json --out "$out/$name-$scenario.jsonl" | tail -n1 >"$out/$name-$scenario.json"
    echo "== $name $scenario"
  done
done

# Mesh convergence: the tool force 15 mm up, grasping 15–17 mm from an AP disc's centre, with the
# disc at five places relative to the mesh's nodes (on one offset alone the disc's discretisation
# decides the answer).
if (( ! ${#wanted[@]} )) || [[ " ${wanted[*]} " == *" mesh "* ]]; then
  for ap in 0,-15 2,-15 0,-17 -3,-14 1.5,-16; do
    for element_mm in 5 4 3.33 2.5; do
      "$fras" sim --config configs/paper.yaml --grasp 0,0 --lift 15 --ap "$ap" --set tissue.element_mm=$element_mm \
        --set solver.threads=1 --json | tail -n1 >"$out/mesh-$element_mm-ap$ap.json"
      echo "== mesh $element_mm mm, AP at $ap"
    done
  done
fi
python3 scripts/figures/study.py "$out"
# The AP-stiffness trade-off figure, once the spring rows have run.
if [[ -s "$out/ap_stiffness.dat" ]]; then
  gnuplot -e "data='$out'; outdir='docs/figures'" scripts/figures/tradeoff.gp
  echo "figure written to docs/figures/ap_stiffness_tradeoff.png"
fi
