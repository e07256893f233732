#!/usr/bin/env bash
# What a frozen-set sweep costs on the GPU against one of its sets alone: figure 5.6's job
# (`experiments/run.py --list ch5-frozen`: Snowflake on centipede_6, 32 environments x 8 steps per
# seed and update, 80 Adam steps of 32 samples), its five frozen sets x 3 seeds in one jit (15
# lanes), against the set that freezes nothing at 3 seeds, as each set ran before. One device call:
#   bash bench/gpu_lanes.sh [UPDATES]      (default 200 updates each; OUT is the result folder)
# On a fresh H100 the set alone took 187 s for 300 updates (72 s of start-up; bench/RESULTS.md,
# fifty-seventh attempt): give a call of the default about 400 s besides the machine's start.
# Writes OUT/lanes.txt: each run's start-up line and its progress lines (env steps/s per seed).
. "$(dirname "$0")/gpu_common.sh"
updates=${1:-200}
card | tee "$out/card.txt"
sets=none,embedding+messages+updater+decoder,encoder+embedding+updater+decoder,encoder+embedding+messages+decoder
sets=$sets,encoder+embedding+messages+updater
for run in alone sweep; do
    if [ $run = alone ]; then frozen=(--policy.frozen ''); else frozen=(--policy.frozen_sweep "$sets"); fi
    stamp "$run"
    SECONDS=0
    timeout 240 python3 train.py --preset snowflake-centipede20 --morphologies centipede_6 --physics fast \
        --ppo.num_envs 32 --ppo.rollout 8 --ppo.minibatches 8 "${frozen[@]}" --seeds 3 \
        --total_steps 10000000 --checkpoint_every 100000 --max-updates "$updates" \
        --run-dir "/tmp/lanes-$run" 2>&1 | quiet | grep --line-buffered -E "start-up|^update" \
        | awk -v s="$run" '/start-up/ || $2 % 25 == 0 {print s ": " $0; fflush()}' | tee -a "$out/lanes.txt"
    echo "$run: ${SECONDS} s for train.py" | tee -a "$out/lanes.txt"
done
stamp done
