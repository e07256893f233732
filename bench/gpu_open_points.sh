#!/usr/bin/env bash
# The GPU measurement still open (bench/RESULTS.md), as one short device call writing as it goes:
#   bench/gpu_open_points.sh            (under 8 minutes; OUT is the result folder)
# Issue 4's 60% comparison at the chapter 5 jobs' batch (3 seeds x 256 environments of
# centipede_20, 2,048 steps per update), measured on an H200 (81%, thirty-fifth attempt). On an
# H100 its training half is measured (the ch5-scaling/snowflake-c20 job's own updates, 1,990 env
# steps/s per seed, forty-eighth attempt); what is left is the environment alone at the job's 768
# environments (bench/env_throughput.py). On a fresh H100 a 200 s limit stopped it while its
# rollout compiled (forty-eighth attempt), so it now has 420 s. Chain the job's call after it on the
# same warm machine (bench/gpu_experiments.sh ch5-scaling --only snowflake-c20) so that both halves
# come from one machine: training / env-only = 3 x the job's median steps_per_s over this MJX line.
. "$(dirname "$0")/gpu_common.sh"
card | tee "$out/card.txt"
stamp centipede_20 env-only at 768
timeout 420 python3 bench/env_throughput.py --sets centipede_20 --batch 768 --physics fast \
    --horizon 20 --c-steps 20 --out "$out/sweep.jsonl" 2>&1 | quiet
stamp done
