#!/usr/bin/env bash
# A training run longer than one device call (10 minutes), on one warm machine:
#   bench/gpu_detached.sh start NAME train.py-flags...   # starts it in its own session, returns at once
#   bench/gpu_detached.sh watch NAME SECONDS             # waits up to SECONDS (or its end), copies results
# The run lives in /tmp/NAME (checkpoints of thousands of environments stay on the machine);
# `watch` copies the log, progress.csv and the learning curve to OUT each time it returns.
# The next call must come before the machine's idle release, or the run is lost with the machine.
set -u
verb=$1 name=$2
shift 2
out=${OUT:-bench/out}
mkdir -p "$out"
dir=/tmp/$name
case $verb in
start)
    mkdir -p "$dir"
    date +%s.%N > "$dir.start"
    setsid bash -c 'PYTHONUNBUFFERED=1 python train.py --run-dir "$0" "$@" > "$0.log" 2>&1; echo $? > "$0.rc"; date +%s.%N > "$0.end"' \
        "$dir" "$@" < /dev/null > /dev/null 2>&1 &
    echo "started $name"
    ;;
watch)
    limit=$1
    t0=$(date +%s)
    while [ ! -f "$dir.end" ] && [ $(( $(date +%s) - t0 )) -lt "$limit" ]; do sleep 5; done
    grep -v "import warp\|mujoco_warp" "$dir.log" > "$out/$name.log"
    now=$(cat "$dir.end" 2>/dev/null || date +%s.%N)
    state=$([ -f "$dir.end" ] && echo "finished rc $(cat "$dir.rc")" || echo running)
    echo "$state wall_s $(python3 -c "print(round($now - $(cat "$dir.start"), 1))") device $(nvidia-smi --query-gpu=name --format=csv,noheader | head -1)" | tee -a "$out/$name.log"
    cp "$dir/progress.csv" "$out/$name.csv" 2>/dev/null
    cp "$dir/learning_curve.png" "$out/$name.png" 2>/dev/null
    tail -n 4 "$out/$name.log"
    ;;
*)
    echo "usage: $0 start|watch NAME ..." >&2
    exit 2
    ;;
esac
