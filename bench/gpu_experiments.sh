#!/usr/bin/env bash
# experiments/run.py on the device, continuing from what earlier sessions brought back:
#   bench/gpu_experiments.sh ch5-scaling --only snowflake-c20 --budget-s 330
# Reads, where present, .carry/runs.tgz (run folders without checkpoints: logs and portable
# exports) and .carry/jaxcache.tgz (the compilation cache); writes OUT/runs.tgz, OUT/results.tgz
# (experiments/results) and, under 15 MB, OUT/jaxcache.tgz. Unpack here with
#   tar -xzf runs.tgz -C experiments/runs; tar -xzf results.tgz; cp jaxcache.tgz runs.tgz .carry/
set -u
out=${OUT:-bench/out}
mkdir -p "$out" experiments/runs
[ -f .carry/runs.tgz ] && tar -xzf .carry/runs.tgz -C experiments/runs
[ -f .carry/jaxcache.tgz ] && mkdir -p /tmp && tar -xzf .carry/jaxcache.tgz -C /tmp
nvidia-smi --query-gpu=name --format=csv,noheader | tee "$out/card.txt"
python3 experiments/run.py "$@" 2>&1 | grep --line-buffered -v "import warp\|mujoco_warp"
python3 experiments/run.py --pack "$out/runs.tgz"
tar -czf "$out/results.tgz" experiments/results
tar -czf "$out/jaxcache.tgz" -C /tmp jaxcache 2>/dev/null
[ "$(stat -c %s "$out/jaxcache.tgz" 2>/dev/null || echo 0)" -lt 15000000 ] || rm -f "$out/jaxcache.tgz"
tail -n 3 experiments/runs/full/*/*/progress.csv experiments/runs/full/*/*/seed_*/progress.csv 2>/dev/null
