#!/usr/bin/env bash
# The GPU measurement still open (bench/RESULTS.md), as one short device call writing as it goes:
#   bench/gpu_open_points.sh            (under 8 minutes; OUT is the result folder)
# Issue 4's 60% comparison at the chapter 5 jobs' batch (3 seeds x 256 environments of
# centipede_20, 2,048 steps per update since they moved to the thesis's settings), measured on an
# H200 (81%, thirty-fifth attempt) but not yet on an H100:
#   1. the environment alone at 768 environments (bench/env_throughput.py; on a fresh H200 a
#      140 s limit stopped it before its MJX line, thirty-fifth attempt);
#   2. a fresh Snowflake run with the ch5-scaling/snowflake-c20 job's flags, for as long as the
#      limit lets it, whose seeds' progress.csv files (OUT/sf768.seed_<n>.csv) give the training
#      throughput: steps_per_s is per seed, so the batch's rate is 3 x its median after compilation.
# Training / env-only is then that rate over (1)'s steps_per_s.
. "$(dirname "$0")/gpu_common.sh"
card | tee "$out/card.txt"
stamp centipede_20 env-only at 768
timeout 200 python3 bench/env_throughput.py --sets centipede_20 --batch 768 --physics fast \
    --horizon 20 --c-steps 20 --out "$out/sweep.jsonl" 2>&1 | quiet
stamp Snowflake training at 3 x 256
rm -rf /tmp/sf768  # a fresh run, not one resumed from an earlier call on a warm machine
bash "$(dirname "$0")/gpu_train.sh" sf768 240 --preset snowflake-centipede20 --morphologies centipede_20 \
    --physics fast --ppo.num_envs 256 --ppo.rollout 8 --ppo.minibatches 8 --seeds 3 \
    --total_steps 1000000 --checkpoint_every 1000
stamp done
