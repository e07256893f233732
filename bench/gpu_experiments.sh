#!/usr/bin/env bash
# experiments/run.py on the device, continuing from what earlier sessions brought back:
#   bench/gpu_experiments.sh ch5-scaling --only snowflake-c20 --budget-s 330
# Reads, where present, experiments/resume.tgz (committed: the partial jobs' run folders without
# checkpoints, i.e. logs, job records and portable exports, large TD3 ones lean) and
# .carry/CARD/jobcache.tgz.part-* (the jobs' compilation cache for this card, carried where the
# working tree leaves room: a call carries 64 MiB in all, the wheels 16 MB of it). The jobs compile
# into a cache of their own, /tmp/jobcache, apart from the benches' programs: the Snowflake job's reset and update
# are 7 MB packed, where the whole cache after a bench call was 14 MB, too much to carry. With it a
# fresh machine of the same card skips the job's cold compile (299 s of start-up on an H200,
# forty-ninth attempt; keys hold the card, so another card's cache is only a miss). Writes
# OUT/runs.tgz.part-* (15 MB each: a file that comes back holds at most 16 MiB), OUT/results.tgz
# (the files of experiments/results that this call wrote: on a warm machine the others are this
# checkout's copies, older than what an earlier call of a chain brought back, and would overwrite
# it when the calls are collected in order) and, where the whole still fits what comes back
# (8 files, 64 MiB), the cache in 15 MB parts. Then, here,
# `bash bench/gpu_collect.sh FOLDER` unpacks them and keeps the pack as experiments/resume.tgz;
# commit it with experiments/results/ and docs/, so that a later session (whose checkout holds no
# ignored files) continues the jobs. Calls chained on one warm machine (the device keeps ignored
# files between calls) continue a job from its whole checkpoint, a TD3 job's replay buffer
# included; a fresh machine continues from the portable exports.
# --list only prints the jobs' commands: nothing to unpack, run or pack (and no card to ask for)
case " $* " in *" --list "*) exec python3 experiments/run.py "$@" ;; esac
. "$(dirname "$0")/gpu_common.sh"
mkdir -p experiments/runs
# --keep-newer-files: on a machine still warm from an earlier call, what that call wrote (logs, and
# the checkpoints a TD3 job needs to continue with its replay buffer) is newer and stays.
[ -f experiments/resume.tgz ] && tar --keep-newer-files -xzf experiments/resume.tgz -C experiments/runs 2>/dev/null
export JAX_COMPILATION_CACHE_DIR=/tmp/jobcache
card | tee "$out/card.txt"
# The jobs' compilation cache is kept per card (.carry/CARD/): its keys hold the card, so another
# card's programs are only misses.
carried=.carry/$(card_slug "$out/card.txt")
# The stack this call's programs compile under, beside the one the carried cache was last merged
# from (.carry/CARD/stack.txt, bench/gpu_collect.sh): where they differ, expect a cold compile.
# (read once a machine: a warm one keeps /tmp between calls, and jax's start on the GPU is seconds)
[ -s /tmp/stack.txt ] || stack > /tmp/stack.txt
tee "$out/stack.txt" < /tmp/stack.txt
if [ -f "$carried/stack.txt" ] && ! cmp -s "$carried/stack.txt" "$out/stack.txt"; then
    echo "the carried cache was last merged from another stack ($(tr '\n' ' ' < "$carried/stack.txt")): expect its programs to be compiled anew"
fi
ls "$carried"/jobcache.tgz.part-* > /dev/null 2>&1 && cat "$carried"/jobcache.tgz.part-* | tar --keep-newer-files -xzf - -C /tmp 2>/dev/null
# Every entry's access time set back to its modification time, so that its first read in this call
# marks it (relatime updates an access time that is not later than the change time, which touch
# sets to now): what goes back is what this call's jobs read or wrote, not every program that every
# job ever compiled on this card, which would soon outgrow what a call can carry.
[ -d /tmp/jobcache ] && find /tmp/jobcache -type f -printf '%T@ %p\n' | while read -r t f; do touch -a -d "@$t" "$f"; done
started=$(mktemp)  # what experiments/run.py writes (and, for the cache, reads) after this is this call's
python3 experiments/run.py "$@" 2>&1 | quiet
python3 experiments/run.py --pack /tmp/runs.tgz
split -b 15000000 /tmp/runs.tgz "$out/runs.tgz.part-"
find experiments/results -type f -newer "$started" | tar -czf "$out/results.tgz" -T -
rm -f /tmp/jobcache.tgz
if [ -d /tmp/jobcache ]; then
    # the carried entries that this call read; none of them (a filesystem that keeps no access
    # times, say) and the whole cache goes back, as it came
    read_n=$(find /tmp/jobcache -type f ! -newer "$started" -anewer "$started" | wc -l)
    if [ "$read_n" -gt 0 ] || ! ls "$carried"/jobcache.tgz.part-* > /dev/null 2>&1; then
        (cd /tmp && find jobcache -type f \( -newer "$started" -o -anewer "$started" \) | tar -czf /tmp/jobcache.tgz -T -)
    else
        tar -czf /tmp/jobcache.tgz -C /tmp jobcache
    fi
fi
used=$(du -cb "$out" | tail -1 | cut -f1)
cache=$(stat -c %s /tmp/jobcache.tgz 2>/dev/null || echo 0)
files=$(($(ls "$out" | wc -l) + (cache + 14999999) / 15000000))
if [ "$cache" -gt 0 ] && [ $((used + cache)) -lt 60000000 ] && [ "$files" -le 8 ]; then
    split -b 15000000 /tmp/jobcache.tgz "$out/jobcache.tgz.part-"
elif [ "$cache" -gt 0 ]; then
    echo "compilation cache ($((cache / 1000000)) MB) left behind: it would not fit what comes back"
fi
tail -n 3 experiments/runs/full/*/*/seed_*/progress.csv 2>/dev/null || true
