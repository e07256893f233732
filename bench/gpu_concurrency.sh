#!/usr/bin/env bash
# Does a second job on the same GPU add throughput? (experiments/run.py --parallel 2)
#   bench/gpu_concurrency.sh [walker] [td3]   (both by default: one device call, about 8 minutes;
#                                              td3 alone about 5; OUT is the result folder)
# walker++'s step is latency-bound (71 ms per control step at 1,024 environments, 104 ms at
# 16,384) and the TD3 gradient loop launch-bound, so two processes may fill each other's gaps.
# Each measurement runs alone (filling the compilation cache), then as two processes started
# together (each preallocating 45% of the GPU's memory); their long timed sections overlap, and
# the sum of the pair's rates against the lone rate is the gain.
. "$(dirname "$0")/gpu_common.sh"
card | tee "$out/card.txt"
walker() {
    timeout 150 python3 bench/env_throughput.py --sets walker++ --batch 4096 --physics fast \
        --horizon 300 --c-steps 10 --out "$out/$1.jsonl" 2>&1 | quiet
}
td3() { timeout 170 python3 bench/td3_cost.py --preset amorpheus-walker++ --unroll 1 --repeats 40 2>&1 | quiet > "$out/$1.jsonl"; }
parts=("$@")
[ ${#parts[@]} -eq 0 ] && parts=(walker td3)
for part in "${parts[@]}"; do
    case $part in walker | td3) ;; *) echo "unknown part '$part' (walker, td3)" >&2; exit 2 ;; esac
done
for part in "${parts[@]}"; do
    stamp "$part" alone
    "$part" "${part}_alone"
    stamp "$part" pair
    for i in 1 2; do XLA_PYTHON_CLIENT_MEM_FRACTION=0.45 "$part" "${part}_pair_$i" & done
    wait
done
stamp done
grep -h "steps_per_s\|ms_per" "$out"/*.jsonl
