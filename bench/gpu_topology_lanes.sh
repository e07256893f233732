#!/usr/bin/env bash
# What a topology sweep costs TD3 on the GPU against one graph alone: figure 6.1's NerveNet job
# (`experiments/run.py --list ch6-topology`: NerveNet-TD3 on walker++, 3 seeds x 4 walkers x 1,024
# environments, 1 gradient step per 16 env steps), its sweep of two graphs (6 lanes in one jit)
# against the morphology graph alone at 3 seeds. One device call:
#   bash bench/gpu_topology_lanes.sh [UPDATES]     (default 6 updates each; OUT is the result folder)
# Updates of 10 control steps, not the job's 50: the same environment and gradient steps, each
# update a fifth as long (the first collects at random, the rest learn). Writes OUT/lanes.txt:
# each run's start-up line and its progress lines (env steps/s per lane).
. "$(dirname "$0")/gpu_common.sh"
updates=${1:-6}
card | tee "$out/card.txt"
for run in alone sweep; do
    if [ $run = alone ]; then graphs=(--policy.topology morphology); else graphs=(--policy.topology_sweep morphology,star); fi
    stamp "$run"
    SECONDS=0
    timeout 260 python3 train.py --preset smp-walker++ --policy.kind nervenet --physics fast --td3.num_envs 1024 \
        --td3.updates_per_step 0.0625 --td3.steps_per_update 10 "${graphs[@]}" --seeds 3 --total_steps 10000000 \
        --checkpoint_every 100000 --max-updates "$updates" --run-dir "/tmp/topology-lanes-$run" 2>&1 | quiet \
        | grep --line-buffered -E "start-up|^update" | sed -u "s/^/$run: /" | tee -a "$out/lanes.txt"
    echo "$run: ${SECONDS} s for train.py" | tee -a "$out/lanes.txt"
done
stamp done
