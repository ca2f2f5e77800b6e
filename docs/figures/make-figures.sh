#!/usr/bin/env bash
# Makes the figures of docs/figures.md: the paper's Figures 4 and 5 on samples/scenes/pyramids.gltf,
# scaled so that they compute in minutes on a CPU (lavapipe): the scene fitted at 10 mm
# (--fit 10mm: front pyramid at 8.5-8.8 mm, back one at 11.1-11.5 mm, about 0.7 mm across), a
# 192x192 hologram (1.5 mm) of the HEO 1080P's pitch and wavelength, the full fan at
# Δθ = 0.038° (N = 120, the 4·D·θmax²/λ Fresnel zones at 12 mm, so no ray-sampling ghosts:
# docs/reconstruction.md), two seeds averaged.
# Usage: docs/figures/make-figures.sh [BUILD_DIR]   (default build)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
holocast="${1:-$root/build}/holocast"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
render=(--fit 10mm --size 192x192 --theta-step 0.038deg --quality full)
for seed in 1 2; do
  "$holocast" render "$root/samples/scenes/pyramids.gltf" "${render[@]}" --seed "$seed" \
    --out "$work/pyramids-$seed"
done
holograms=("$work/pyramids-1.npy" "$work/pyramids-2.npy")
# Figure 4: focused on the front pyramid, then on the back one.
"$holocast" reconstruct "${holograms[@]}" --depth 8.7mm,11.3mm --out "$work/fig4.png"
# Figure 5: views from the top, bottom, left and right of the hologram, focused between them.
"$holocast" reconstruct "${holograms[@]}" --depth 10mm --eyes paper --out "$work/fig5.png"
# A focal stack, for the accommodation cue.
"$holocast" reconstruct "${holograms[@]}" --depth 8mm,9mm,10mm,11mm,12mm --out "$work/stack.png"
cp "$work/fig4.png" "$work/fig5.png" "$work/stack.png" "$here/"
cp "$work/pyramids-1.png" "$here/kinoform.png"
echo "wrote $here/fig4.png, fig5.png, stack.png, kinoform.png"
