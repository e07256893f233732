#!/usr/bin/env bash
# The GPU measurements still open (bench/RESULTS.md), as one device call writing as it goes:
#   bench/gpu_open_points.sh            (under the device's per-call limit; OUT is the result folder)
# 1. centipede_20 env-only at 3,072 environments (the chapter 5 jobs' batch: 3 seeds x 1,024, the
#    env-only rate their training throughput is compared with; the rest of the H100 sweep is
#    recorded in bench/RESULTS.md);
# 2. the TD3 gradient loop alone with XLA's default command buffers and with while loops and
#    conditionals captured as CUDA graphs too (bench/td3_cost.py; the loop is launch-bound).
#    60 s each did not cover its compilation on a cold machine (seventh session).
. "$(dirname "$0")/gpu_common.sh"
card | tee "$out/card.txt"
stamp centipede_20 at 3072
timeout 200 python3 bench/env_throughput.py --sets centipede_20 --batch 3072 --physics fast \
    --horizon 20 --c-steps 300 --out "$out/sweep.jsonl" 2>&1 | quiet
stamp td3 cost
timeout 170 python3 bench/td3_cost.py --preset amorpheus-walker++ --unroll 1 2>&1 | quiet | tee "$out/td3_cost.jsonl"
XLA_FLAGS=--xla_gpu_enable_command_buffer=FUSION,CUBLAS,CUBLASLT,CUSTOM_CALL,CUDNN,WHILE,CONDITIONAL \
    timeout 170 python3 bench/td3_cost.py --preset amorpheus-walker++ --unroll 1 2>&1 | quiet | tee -a "$out/td3_cost.jsonl"
stamp done
