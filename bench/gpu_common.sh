# Sourced by the bench/gpu_*.sh device scripts: the result folder, progress stamps, the filter
# for MJX's notice that the optional Warp backend is missing, the card's name, and that name as a
# folder name (the per-card compilation cache, .carry/CARD/; bench/gpu_collect.sh sources this too).
set -u
out=${OUT:-bench/out}
mkdir -p "$out"
stamp() { echo "== $(date +%T) $*" | tee -a "$out/steps.log"; }
quiet() { grep --line-buffered -v "import warp\|mujoco_warp"; }
card() { nvidia-smi --query-gpu=name --format=csv,noheader | head -1; }
card_slug() { tr -c 'A-Za-z0-9\n' '_' < "$1" | head -1; }  # card_slug CARD_TXT
