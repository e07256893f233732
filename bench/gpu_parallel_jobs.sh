#!/usr/bin/env bash
# Does running figure 5.7's small jobs at once on one GPU (experiments/run.py --parallel 3) save
# device time? The three centipede_6 jobs of `experiments/run.py --list ch5-scaling` (Snowflake,
# MLP, NerveNet; their exact train.py commands, in throwaway run folders) first all three at once,
# each process with 30% of the GPU's memory, then each alone; the rates of each job alone and
# beside the others come from their own progress lines. One device call:
#   bash bench/gpu_parallel_jobs.sh [SECONDS_TOGETHER] [SECONDS_ALONE]   (default 270 and 80)
# Together first, so that the alone runs find their programs in the compilation cache. EXTRA (train.py
# flags appended to each job's, e.g. EXTRA="--ppo.num_envs 4" for a check on a CPU) changes the jobs. Writes
# OUT/parallel.txt (each run's start-up and progress lines) and OUT/parallel.json (the summary of
# bench/parallel_jobs.py: median env steps/s per seed of each job alone and together, and the
# device time of the three jobs one after another against all at once).
. "$(dirname "$0")/gpu_common.sh"
together=${1:-270}
alone=${2:-80}
card | tee "$out/card.txt"
export JAX_COMPILATION_CACHE_DIR=/tmp/parallel-cache
rm -rf /tmp/parallel-together-* /tmp/parallel-alone-* "$out/parallel.txt"  # a warm machine keeps them
jobs=(snowflake-c6 mlp-c6 nervenet-c6)
command() {  # the job's train.py arguments, with a throwaway run folder and no checkpoints
    python3 experiments/run.py --list ch5-scaling 2>/dev/null | sed -n "s|^ch5-scaling/$1: python train.py ||p" \
        | sed -E "s|--run-dir [^ ]+|--run-dir /tmp/parallel-$2-$1|; s|--checkpoint_every [0-9]+|--checkpoint_every 1000000|"
    echo " ${EXTRA:-}"
}
run() {  # JOB MODE SECONDS: train.py for at most SECONDS, its lines stamped with the time and "MODE JOB"
    # shellcheck disable=SC2046  # the command's words, split as run.py prints them
    timeout "$3" python3 train.py $(command "$1" "$2") 2>&1 | quiet | grep --line-buffered -E "start-up|^update" \
        | python3 -u bench/parallel_jobs.py --tag "$2 $1" >> "$out/parallel.txt"
}
stamp together
for job in "${jobs[@]}"; do XLA_PYTHON_CLIENT_MEM_FRACTION=0.3 run "$job" together "$together" & done
wait
for job in "${jobs[@]}"; do
    stamp "alone $job"
    run "$job" alone "$alone"
done
stamp done
python3 bench/parallel_jobs.py "$out/parallel.txt" | tee "$out/parallel.json"
