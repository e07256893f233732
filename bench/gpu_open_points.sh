#!/usr/bin/env bash
# The GPU measurements still open (bench/RESULTS.md), as one device call writing as it goes:
#   bench/gpu_open_points.sh            (under the device's per-call limit; OUT is the result folder)
# 1. walker++ train env throughput with the current step, `fast` at 16,384 envs and the
#    `original` row, next to C MuJoCo on one thread (issue 2's walker++ point, on an H100);
# 2. the policies' forward and forward + backward cost on the GPU (bench/policy_cost.py);
# 3. Snowflake-PPO centipede_20 at 4,096 envs for a few updates (training vs env-only throughput).
set -u
out=${OUT:-bench/out}
mkdir -p "$out"
stamp() { echo "== $(date +%T) $*" | tee -a "$out/steps.log"; }
nvidia-smi --query-gpu=name --format=csv,noheader | tee "$out/card.txt"
stamp walker++ throughput
timeout 240 python3 bench/env_throughput.py --sets walker++ --batch 16384 --physics fast original \
    --horizon 50 --c-steps 500 --out "$out/walker.jsonl" 2>&1 | grep --line-buffered -v warp
stamp policy cost
timeout 90 python3 bench/policy_cost.py --sets centipede_20 --kinds mlp nervenet --batch 16384 \
    2>&1 | grep --line-buffered -v warp | tee "$out/policy_cost.jsonl"
stamp snowflake centipede_20
bench/gpu_train.sh snowflake_c20 200 --preset snowflake-centipede20 --physics fast --ppo.num_envs 4096 \
    --checkpoint_every 1000
stamp done
