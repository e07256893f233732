#!/usr/bin/env bash
# eval.py on the GPU, its seeds stepped together (one vmapped rollout per morphology, the default on
# a GPU) against one after another, on the finished Snowflake centipede_20 policies (figure 5.8:
# 3 seeds x 7 centipedes x EPISODES episodes, deterministic), one device call:
#   bash bench/gpu_eval_speed.sh [EPISODES]      (default 20; OUT is the result folder; SIZES=a,b
#                                                 narrows the centipedes, for a check on a CPU)
# Writes OUT/eval_speed.txt (eval.py's compile and per-rollout times and each mode's wall time) and
# each mode's eval.json. On a 2-core CPU, where a step costs its arithmetic, stepping together was
# the slower (Table 6.1 of three Amorpheus seeds: 74 s of rollouts against 60 s; bench/RESULTS.md).
. "$(dirname "$0")/gpu_common.sh"
episodes=${1:-20}
mkdir -p experiments/runs
[ -d experiments/runs/full/ch5-scaling/snowflake-c20 ] || tar -xzf experiments/resume.tgz -C experiments/runs \
    full/ch5-scaling/snowflake-c20
card | tee "$out/card.txt"
runs=$(ls -d experiments/runs/full/ch5-scaling/snowflake-c20/seed_*)
sizes=${SIZES:-centipede_6,centipede_8,centipede_10,centipede_12,centipede_14,centipede_18,centipede_20}
for mode in seeds-together no-seeds-together; do
    stamp "$mode"
    SECONDS=0
    timeout 250 python3 eval.py $runs --morphologies $sizes --episodes "$episodes" --"$mode" \
        --out "$out/$mode" 2>&1 | quiet | tee -a "$out/eval_speed.txt"
    echo "$mode: ${SECONDS} s for eval.py" | tee -a "$out/eval_speed.txt"
done
stamp done
