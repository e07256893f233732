#!/usr/bin/env bash
# One timed training run on the GPU: bench/gpu_train.sh NAME LIMIT_S train.py-flags...
# Writes OUT/NAME.log (the progress lines and the wall time), OUT/NAME.csv and OUT/NAME.png; for a
# run of several seeds (train.py's RUN/seed_<n>/), OUT/NAME.seed_<n>.csv instead of OUT/NAME.csv.
# The run folder stays in /tmp (checkpoints of thousands of environments are large).
. "$(dirname "$0")/gpu_common.sh"
name=$1 limit=$2
shift 2
start=$(date +%s.%N)
PYTHONUNBUFFERED=1 timeout "$limit" python3 train.py --run-dir "/tmp/$name" "$@" 2>&1 | quiet | tee "$out/$name.log"
end=$(date +%s.%N)
echo "wall_s $(python3 -c "print(round($end - $start, 1))") device $(card)" | tee -a "$out/$name.log"
cp "/tmp/$name/progress.csv" "$out/$name.csv" 2>/dev/null
for f in "/tmp/$name"/seed_*/progress.csv; do
    [ -f "$f" ] && cp "$f" "$out/$name.$(basename "$(dirname "$f")").csv"
done
cp "/tmp/$name/learning_curve.png" "$out/$name.png" 2>/dev/null
exit 0
