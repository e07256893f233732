# Sourced by the bench/gpu_*.sh device scripts: the result folder, progress stamps, the filter
# for MJX's notice that the optional Warp backend is missing, and the card's name.
set -u
out=${OUT:-bench/out}
mkdir -p "$out"
stamp() { echo "== $(date +%T) $*" | tee -a "$out/steps.log"; }
quiet() { grep --line-buffered -v "import warp\|mujoco_warp"; }
card() { nvidia-smi --query-gpu=name --format=csv,noheader | head -1; }
