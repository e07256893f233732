#!/usr/bin/env bash
# What more vmapped seeds cost on the GPU where a job's batch is small: figure 5.6's job
# (`experiments/run.py --list ch5-frozen`: Snowflake on centipede_6, 32 environments x 8 steps per
# seed and update, 80 Adam steps of 32 samples) at 3 seeds, as it runs, and at 15, as many as its
# five frozen sets x 3 seeds would be if they shared one jit. One device call:
#   bash bench/gpu_lanes.sh [UPDATES]      (default 300 updates each; OUT is the result folder)
# Writes OUT/lanes.txt: each size's start-up line and its progress lines (env steps/s per seed).
. "$(dirname "$0")/gpu_common.sh"
updates=${1:-300}
card | tee "$out/card.txt"
for seeds in 3 15; do
    stamp "seeds $seeds"
    SECONDS=0
    timeout 280 python3 train.py --preset snowflake-centipede20 --morphologies centipede_6 --physics fast \
        --ppo.num_envs 32 --ppo.rollout 8 --ppo.minibatches 8 --policy.frozen '' --seeds "$seeds" \
        --total_steps 10000000 --checkpoint_every 100000 --max-updates "$updates" \
        --run-dir "/tmp/lanes-$seeds" 2>&1 | quiet | grep --line-buffered -E "start-up|^update" \
        | awk -v s="$seeds" '/start-up/ || $2 % 25 == 0 {print "seeds " s ": " $0; fflush()}' | tee -a "$out/lanes.txt"
    echo "seeds $seeds: ${SECONDS} s for train.py" | tee -a "$out/lanes.txt"
done
stamp done
