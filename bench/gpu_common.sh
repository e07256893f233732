# Sourced by the bench/gpu_*.sh device scripts: the result folder, progress stamps, the filter
# for MJX's notice that the optional Warp backend is missing, the card's name, that name as a
# folder name (the per-card compilation cache, .carry/CARD/; bench/gpu_collect.sh sources this too),
# and the software stack that the cache's keys hold.
set -u
out=${OUT:-bench/out}
mkdir -p "$out"
stamp() { echo "== $(date +%T) $*" | tee -a "$out/steps.log"; }
quiet() { grep --line-buffered -v "import warp\|mujoco_warp"; }
card() { nvidia-smi --query-gpu=name --format=csv,noheader | head -1; }
card_slug() { tr -c 'A-Za-z0-9\n' '_' < "$1" | head -1; }  # card_slug CARD_TXT
# The software besides the card that compiled programs' cache keys hold (jax's version and the
# backend's platform version): recorded beside each call's cache, so that a cold compile on a
# machine of the same card can be told apart from one under other software (bench/RESULTS.md,
# seventy-second attempt: one whose cause was not found).
stack() {
    echo "driver $(nvidia-smi --query-gpu=driver_version --format=csv,noheader | head -1)"
    XLA_PYTHON_CLIENT_PREALLOCATE=false python3 -c 'import jax, jaxlib
print("jax", jax.__version__, "jaxlib", jaxlib.__version__)
print("platform", " ".join(jax.devices()[0].client.platform_version.split()))' 2>&1 | quiet || echo "jax: not read"
}
