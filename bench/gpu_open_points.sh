#!/usr/bin/env bash
# The GPU measurements still open (bench/RESULTS.md), as one device call writing as it goes:
#   bench/gpu_open_points.sh            (under the device's per-call limit; OUT is the result folder)
# 1. the env sweep rows not yet measured on an H100 with the current step: walker++ train at
#    1,024 and 4,096 environments, centipede_20 at 1,024 and at 3,072 (the chapter 5 jobs' batch:
#    3 seeds x 1,024, the env-only rate their training throughput is compared with);
# 2. the TD3 gradient loop alone with XLA's default command buffers and with while loops and
#    conditionals captured as CUDA graphs too (bench/td3_cost.py; the loop is launch-bound).
set -u
out=${OUT:-bench/out}
mkdir -p "$out"
stamp() { echo "== $(date +%T) $*" | tee -a "$out/steps.log"; }
quiet() { grep --line-buffered -v "import warp\|mujoco_warp"; }
nvidia-smi --query-gpu=name --format=csv,noheader | tee "$out/card.txt"
stamp walker++ sweep
timeout 200 python3 bench/env_throughput.py --sets walker++ --batch 1024 4096 --physics fast \
    --horizon 50 --c-steps 500 --out "$out/sweep.jsonl" 2>&1 | quiet
stamp centipede_20 sweep
timeout 250 python3 bench/env_throughput.py --sets centipede_20 --batch 1024 3072 --physics fast \
    --horizon 20 --c-steps 300 --out "$out/sweep.jsonl" 2>&1 | quiet
stamp td3 cost
timeout 60 python3 bench/td3_cost.py --preset amorpheus-walker++ --unroll 1 2>&1 | quiet | tee "$out/td3_cost.jsonl"
XLA_FLAGS=--xla_gpu_enable_command_buffer=FUSION,CUBLAS,CUBLASLT,CUSTOM_CALL,CUDNN,WHILE,CONDITIONAL \
    timeout 70 python3 bench/td3_cost.py --preset amorpheus-walker++ --unroll 1 2>&1 | quiet | tee -a "$out/td3_cost.jsonl"
stamp done
