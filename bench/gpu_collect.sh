#!/usr/bin/env bash
# Here, after a bench/gpu_experiments.sh call, with the folder its files came back to:
#   bash bench/gpu_collect.sh FOLDER
# Joins runs.tgz.part-* and checks the whole unpacks before anything is replaced, unpacks it into
# experiments/runs/ and results.tgz into experiments/results/, keeps the pack as
# experiments/resume.tgz (what the next checkout carries to a machine; less the jobs it already held
# finished: a job that finished in this call stays once, so that its final exports are committed,
# and git keeps them in that commit's resume.tgz; and less parked jobs), merges the jobs' compilation
# cache, if any came, into .carry/CARD/ (carry .carry beside .whl), regenerates docs/results.md, and
# says how much a call would carry with and without the cache (the limit is 64 MiB). Then commit
# resume.tgz, results/ and docs/.
set -euo pipefail
src=$1
cd "$(dirname "$0")/.."
ls "$src"/runs.tgz.part-* "$src/results.tgz" > /dev/null
cat "$src"/runs.tgz.part-* > /tmp/runs.tgz
tar -tzf /tmp/runs.tgz > /dev/null
tar -tzf "$src/results.tgz" > /dev/null
mkdir -p experiments/runs
tar -xzf /tmp/runs.tgz -C experiments/runs
# before results/ is unpacked: a job that finished in this call is judged by the records as they were
python experiments/run.py --carry-pack /tmp/runs.tgz experiments/resume.tgz
tar -xzf "$src/results.tgz"
# The call's cache is merged into its card's in .carry/CARD/ (its entries over the carried ones);
# other cards' stay, and a call whose cache did not come back leaves its card's as it was. A call
# sends back only the entries it read or wrote, and a warm call reads few: the 74 programs of a
# resume from a whole checkpoint, not the eager programs of the fresh state that a fresh machine's
# resume from a portable export builds (bench/RESULTS.md, seventieth attempt). Kept alone, the
# warm call's set dropped those after every chain. Where the union would not fit a call,
# bench/carry_cache.py drops the entries that came back longest ago, of whichever card.
OUT=$src . bench/gpu_common.sh  # card_slug (its result folder is the call's own)
slug=$(card_slug "$src/card.txt")
rm -f .carry/jobcache.tgz.part-*  # the layout before caches were kept per card
limit=$((64 * 1024 * 1024))  # what one call carries
# what a call carries beside .carry: the checkout (tracked files and new ones not ignored) and .whl
room() {
    local checkout wheels
    checkout=$(git ls-files -z --cached --others --exclude-standard | du -cb --files0-from=- 2> /dev/null | tail -1 | cut -f1)
    wheels=$(du -sb .whl 2> /dev/null | cut -f1 || echo 0)
    echo $((limit - checkout - wheels))
}
if ls "$src"/jobcache.tgz.part-* > /dev/null 2>&1; then
    python bench/carry_cache.py --carry .carry --room "$(room)" --card "$slug" --call "$src"
    # the stack of the call merged last, which the next call compares with its own
    [ -f "$src/stack.txt" ] && [ -d ".carry/$slug" ] && cp "$src/stack.txt" ".carry/$slug/stack.txt"
fi
python experiments/report.py
# docs/ and the figures may have grown: fit .carry again, the least recently used entries first
left=$(room)
[ -d .carry ] && python bench/carry_cache.py --carry .carry --room "$left"
echo "a call carries $(((limit - left) / 1000000)) MB with .whl, $(((limit - left + $(du -sb .carry 2> /dev/null | cut -f1 || echo 0)) / 1000000)) MB with .carry too (limit $((limit / 1000000)) MB)"
