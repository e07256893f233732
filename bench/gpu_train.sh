#!/usr/bin/env bash
# One timed training run on the GPU: bench/gpu_train.sh NAME LIMIT_S train.py-flags...
# Writes OUT/NAME.log (the progress lines and the wall time), OUT/NAME.csv and OUT/NAME.png.
# The run folder stays in /tmp (checkpoints of thousands of environments are large).
. "$(dirname "$0")/gpu_common.sh"
name=$1 limit=$2
shift 2
start=$(date +%s.%N)
PYTHONUNBUFFERED=1 timeout "$limit" python train.py --run-dir "/tmp/$name" "$@" 2>&1 | quiet | tee "$out/$name.log"
end=$(date +%s.%N)
echo "wall_s $(python3 -c "print(round($end - $start, 1))") device $(card)" | tee -a "$out/$name.log"
cp "/tmp/$name/progress.csv" "$out/$name.csv" 2>/dev/null
cp "/tmp/$name/learning_curve.png" "$out/$name.png" 2>/dev/null
exit 0
