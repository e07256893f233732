#!/usr/bin/env bash
# Does a refill of the emptied replay buffer save a TD3 job that goes on on a fresh machine? The
# SMP walker++ job (ch6-walker/smp) went on from its lean exports of update 38 with an empty buffer
# and fresh start states, and all three seeds fell: return 904 at update 38, 118-221 over updates
# 41-48, and the deterministic return on the training walkers 1,185 at update 38 and 352 at the
# end (bench/RESULTS.md, sixty-first attempt). This goes on from the same exports to the same
# update 48 with `td3.refill_updates` REFILL (updates that collect with the restored policy and
# take no gradient step), in a throwaway copy of the run folder. One device call:
#   bash bench/gpu_td3_refill.sh PACK [REFILL]   (default 5, as bench/td3_resume_cost.py)
# PACK holds full/ch6-walker/smp as of update 38; made here, before the call, from the pack the
# checkout carried then (commit 9d43729), and carried beside .whl:
#   mkdir -p .refill /tmp/smp38 && git show 9d43729:experiments/resume.tgz \
#     | tar -xzf - -C /tmp/smp38 full/ch6-walker/smp && tar -czf .refill/smp-38.tgz -C /tmp/smp38 full
# Writes OUT/train.log (train.py's lines) and OUT/refill.tgz (the run folder without checkpoints or
# TensorBoard events: config, progress.csv and the portable exports of each seed). Here,
# eval.py's train-robots table of those policies, on the CPU:
#   tar -xzf refill.tgz -C /tmp && python eval.py /tmp/refill/seed_{0,1,2} --benchmark walker++ --split train
. "$(dirname "$0")/gpu_common.sh"
pack=$1
refill=${2:-5}
card | tee "$out/card.txt"
work=/tmp/refill-work
rm -rf "$work" /tmp/refill  # a warm machine keeps them
mkdir -p "$work"
tar -xzf "$pack" -C "$work"
run="$work/full/ch6-walker/smp"
[ -f "$run/config.json" ] || { echo "$pack holds no full/ch6-walker/smp run folder" >&2; exit 2; }
# the run's config with the refill, through amorph's own reader and writer (checked, written atomically)
python3 - "$run" "$refill" << 'EOF' || exit 2
import dataclasses, pathlib, sys
from amorph import checkpoint
run, refill = pathlib.Path(sys.argv[1]), int(sys.argv[2])
cfg = checkpoint.read_config(run)
checkpoint.write_config(run, dataclasses.replace(cfg, td3=dataclasses.replace(cfg.td3, refill_updates=refill)))
EOF
stamp "train, refill $refill"
python3 train.py --resume "$run" 2>&1 | quiet | tee "$out/train.log"
stamp done
mv "$run" /tmp/refill
tar -czf "$out/refill.tgz" -C /tmp --exclude checkpoints --exclude tensorboard --exclude learning_curve.png refill
