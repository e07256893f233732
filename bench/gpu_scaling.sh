#!/usr/bin/env bash
# Issue 7's measurement on a host of several GPUs: train.py's data-parallel throughput on 1, 2,
# (4, 8) GPUs with the same per-device batch as the experiment jobs, one seed.
#   bench/gpu_scaling.sh snowflake [DEVICES...]   # Snowflake-PPO centipede_20 (default 1 2)
#   bench/gpu_scaling.sh amorpheus [DEVICES...]   # Amorpheus-TD3 walker++, updates of 60-140 s
# Writes OUT/scaling-NAME.md (the table: env steps/s, efficiency, start-up, time to 1e7 steps)
# and OUT/scaling-NAME.jsonl. One job per call: a TD3 run of 5 updates takes about 5 minutes a
# device count.
. "$(dirname "$0")/gpu_common.sh"
name=${1:?snowflake or amorpheus}
shift
devices=("$@")
[ ${#devices[@]} -eq 0 ] && devices=(1 2)
case $name in
    snowflake)
        updates=12
        flags=(--preset snowflake-centipede20 --morphologies centipede_20 --physics fast --ppo.num_envs 1024
            --ppo.rollout 32 --ppo.minibatches 128 --seeds 1 --total_steps 10000000) ;;
    amorpheus)
        updates=5
        flags=(--preset amorpheus-walker++ --physics fast --td3.num_envs 1024 --td3.updates_per_step 0.0625
            --seeds 1 --total_steps 10000000) ;;
    *) echo "unknown job '$name' (snowflake, amorpheus)" >&2; exit 2 ;;
esac
card | tee "$out/card.txt"
nvidia-smi --query-gpu=index,name --format=csv,noheader | tee "$out/gpus.txt"
python3 bench/scaling.py --devices "${devices[@]}" --updates "$updates" --out "$out/scaling-$name.jsonl" \
    -- "${flags[@]}" 2>&1 | quiet | tee "$out/scaling-$name.md"
