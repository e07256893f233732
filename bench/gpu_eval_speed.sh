#!/usr/bin/env bash
# eval.py on the GPU, its seeds stepped together (one vmapped rollout per morphology, the default on
# a GPU) against one after another, one device call: Table 6.1 of the Amorpheus walker++ job's
# policies as experiments/resume.tgz holds them (3 seeds x the 2 walker++ test robots x EPISODES
# episodes of up to 1,000 control steps, deterministic):
#   bash bench/gpu_eval_speed.sh [EPISODES]      (default 100, eval.py's; OUT is the result folder)
# Writes OUT/eval_speed.txt (eval.py's compile and per-rollout times and each mode's wall time) and
# each mode's eval.json. On a 2-core CPU stepping together was the slower (the same table: 122 s
# against 97 s; bench/RESULTS.md).
. "$(dirname "$0")/gpu_common.sh"
episodes=${1:-100}
job=experiments/runs/full/ch6-walker/amorpheus
mkdir -p experiments/runs
[ -d $job ] || tar -xzf experiments/resume.tgz -C experiments/runs full/ch6-walker/amorpheus
card | tee "$out/card.txt"
runs=$(ls -d $job/seed_*)
for mode in seeds-together no-seeds-together; do
    stamp "$mode"
    SECONDS=0
    timeout 250 python3 eval.py $runs --benchmark walker++ --split test --episodes "$episodes" --"$mode" \
        --out "$out/$mode" 2>&1 | quiet | tee -a "$out/eval_speed.txt"
    echo "$mode: ${SECONDS} s for eval.py" | tee -a "$out/eval_speed.txt"
done
stamp done
