#!/usr/bin/env bash
# The GPU measurements still open (bench/RESULTS.md), as one device call writing as it goes:
#   bench/gpu_open_points.sh            (under the device's per-call limit; OUT is the result folder)
# 1. walker++ train env throughput with the current step, `fast` at 16,384 envs and the
#    `original` row, next to C MuJoCo on one thread (issue 2's walker++ point, on an H100);
# 2. the policies' forward and forward + backward cost on the GPU (bench/policy_cost.py);
# 3. the TD3 gradient loop alone, at unroll 1 and 8 (bench/td3_cost.py).
# bench/gpu_train.sh or bench/gpu_detached.sh then time a training run.
set -u
out=${OUT:-bench/out}
mkdir -p "$out"
stamp() { echo "== $(date +%T) $*" | tee -a "$out/steps.log"; }
quiet() { grep --line-buffered -v "import warp\|mujoco_warp"; }
nvidia-smi --query-gpu=name --format=csv,noheader | tee "$out/card.txt"
stamp walker++ throughput
timeout 270 python3 bench/env_throughput.py --sets walker++ --batch 16384 --physics fast original \
    --horizon 50 --c-steps 500 --out "$out/walker.jsonl" 2>&1 | quiet
stamp policy cost
timeout 70 python3 bench/policy_cost.py --sets centipede_20 --kinds mlp nervenet --batch 16384 \
    2>&1 | quiet | tee "$out/policy_cost.jsonl"
stamp td3 cost
timeout 190 python3 bench/td3_cost.py --preset amorpheus-walker++ --unroll 1 8 2>&1 | quiet | tee "$out/td3_cost.jsonl"
stamp done
