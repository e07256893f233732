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
# warm call's set dropped those after every chain. Where the union would not fit a call, the
# call's own set replaces the card's.
OUT=$src . bench/gpu_common.sh  # card_slug (its result folder is the call's own)
slug=$(card_slug "$src/card.txt")
rm -f .carry/jobcache.tgz.part-*  # the layout before caches were kept per card
tracked=$(git ls-files -z | xargs -0 du -cb 2> /dev/null | tail -1 | cut -f1)
wheels=$(du -sb .whl 2> /dev/null | cut -f1 || echo 0)
limit=$((64 * 1024 * 1024))  # what one call carries
if ls "$src"/jobcache.tgz.part-* > /dev/null 2>&1; then
    merged=$(mktemp -d)
    if ls ".carry/$slug"/jobcache.tgz.part-* > /dev/null 2>&1; then
        cat ".carry/$slug"/jobcache.tgz.part-* | tar -xzf - -C "$merged"
    fi
    cat "$src"/jobcache.tgz.part-* | tar -xzf - -C "$merged"
    tar -czf "$merged.tgz" -C "$merged" jobcache
    rm -rf ".carry/$slug"
    mkdir -p ".carry/$slug"
    if [ $((tracked + wheels + $(stat -c %s "$merged.tgz"))) -le "$limit" ]; then
        split -b 15000000 "$merged.tgz" ".carry/$slug/jobcache.tgz.part-"
    else
        cp "$src"/jobcache.tgz.part-* ".carry/$slug/"
        echo "the card's carried cache and this call's would not fit a call together: kept this call's"
    fi
    # the stack of the call merged last, which the next call compares with its own
    [ -f "$src/stack.txt" ] && cp "$src/stack.txt" ".carry/$slug/stack.txt"
    echo "carried cache for $slug: $(cat ".carry/$slug"/jobcache.tgz.part-* | tar -tzf - | grep -vc '/$') entries, $(($(du -cb ".carry/$slug"/* | tail -1 | cut -f1) / 1000000)) MB"
    rm -rf "$merged" "$merged.tgz"
fi
python experiments/report.py
cache=$(du -sb .carry 2> /dev/null | cut -f1 || echo 0)
echo "a call carries $(((tracked + wheels) / 1000000)) MB with .whl, $(((tracked + wheels + cache) / 1000000)) MB with .carry too (limit $((limit / 1000000)) MB)"
# Caches that would take a call past its limit are dropped here rather than left to make the next
# call fail: other cards' first, then this card's.
for dir in .carry/*/; do
    [ -d "$dir" ] || continue
    [ $((tracked + wheels + $(du -sb .carry | cut -f1))) -le "$limit" ] && break
    [ "$dir" = ".carry/$slug/" ] && continue
    rm -rf "$dir"
    echo "dropped ${dir%/}, another card's compilation cache, to keep a call within its limit"
done
if [ -d .carry ] && [ $((tracked + wheels + $(du -sb .carry | cut -f1))) -gt "$limit" ]; then
    rm -rf .carry
    echo "the compilation cache would not fit a call beside the checkout and .whl: dropped; carry .whl alone"
fi
