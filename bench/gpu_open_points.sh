#!/usr/bin/env bash
# The environment-alone half of issue 4's 60% comparison, as one short device call writing as it goes:
#   bench/gpu_open_points.sh            (under 8 minutes; OUT is the result folder)
# At the chapter 5 jobs' batch (3 seeds x 256 environments of centipede_20, 2,048 steps per
# update); bench/RESULTS.md has what it measured (thirty-fifth, forty-ninth, fifty-second and
# fifty-third attempts: the last with both halves on one H100). Run it on the same warm machine as
# a training call of that batch (bench/gpu_experiments.sh ch5-scaling --only ...) so that both
# halves come from one machine: training / env-only = 3 x the job's median steps_per_s over this
# MJX line.
# A fresh H100 needs about 70 s to compile the rollout (fifty-second attempt), so it has 420 s.
. "$(dirname "$0")/gpu_common.sh"
card | tee "$out/card.txt"
stamp centipede_20 env-only at 768
timeout 420 python3 bench/env_throughput.py --sets centipede_20 --batch 768 --physics fast \
    --horizon 20 --c-steps 20 --out "$out/sweep.jsonl" 2>&1 | quiet
stamp done
