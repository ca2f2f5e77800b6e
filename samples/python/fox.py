#!/usr/bin/env python3
"""The Fox from Python: its hologram, what a camera focused at two depths sees, and 30 frames of
its walk streamed to a files sink while the loop moves it forward.

    PYTHONPATH=build/python /usr/bin/python3 samples/python/fox.py [FIGURES_DIR [FRAMES_DIR]]

writes FIGURES_DIR/fox-reconstruction.png (default docs/figures) and FRAMES_DIR/frame-*.png with
manifest.json (default out/fox-walk). About a minute on two CPU cores (fast-cpu).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import numpy as np

import holocast

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
figures = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "docs", "figures")
frames = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "out", "fox-walk")
os.makedirs(figures, exist_ok=True)

# The fox 15 cm in front of the hologram. --fit scales it into the fan, which sees it from the
# front; the loop turns it a quarter turn (its side toward the hologram) and halves it, about
# its middle, so that all of it fits a 11 x 6 mm hologram.
fox = holocast.Scene.load(holocast.shipped_scene("Fox.glb"), fit=0.15)


def middle(scene, node):
    """The middle of the scene's fitted box in the node's world units, and metres per unit."""
    lo, hi = scene.bounds()
    scene.set_node_offset(node, np.diag([0.5, 0.5, 0.5, 1.0]))
    lo_half, hi_half = scene.bounds()
    scene.set_node_offset(node, (1, 0, 0))
    unit = scene.bounds()[0][0] - lo[0]
    scene.set_node_offset(node, (0, 0, 0))
    return ((lo_half + hi_half) - (lo + hi)) / 2 / (-0.5 * unit), unit


def translation(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m


mid, unit = middle(fox, "root")
quarter = np.array([[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]], float)  # 90 deg about y
side = translation(mid) @ quarter @ np.diag([0.5, 0.5, 0.5, 1.0]) @ translation(-mid)
fox.set_node_offset("root", side)
pitch, wavelength = 8e-6, 635e-9
field, meta = holocast.render(fox, size=(1400, 800), pitch=pitch, wavelength=wavelength,
                              quality="interactive", backend="fast-cpu", full_output=True)
print(f"hologram {meta['width']}x{meta['height']}: {meta['rays_cast']:.3g} rays in {meta['seconds']:.1f} s")

# Focused on the fox, and 1 cm in front of it, through the whole aperture.
depths = [0.150, 0.140]
images = holocast.reconstruct(field, depths, pitch, wavelength, propagation="cpu")
extent = [x * 1e3 for x in (-field.shape[1] * pitch / 2, field.shape[1] * pitch / 2,
                            -field.shape[0] * pitch / 2, field.shape[0] * pitch / 2)]
fig, axes = plt.subplots(2, 1, figsize=(6.4, 7.6))
for ax, depth, image in zip(axes, depths, holocast.tone_map(images)):
    ax.imshow(image, cmap="gray", extent=extent)
    ax.set_title(f"focused at {depth * 1e3:.0f} mm")
    ax.set_ylabel("y (mm)")
axes[1].set_xlabel("x (mm)")
fig.suptitle("Fox.glb, fit 150 mm: reconstructions of its hologram")
fig.tight_layout()
fig.savefig(os.path.join(figures, "fox-reconstruction.png"), dpi=100)

# Its walk, 30 frames at 30 fps into a files sink, a small preview hologram; the Python loop
# moves the fox forward (+x, now) by half a scene unit a frame while the animation plays.
fox.pose(0, animation="Walk", loop=True)
with holocast.Stream(fox, sinks=[f"files:{frames}"], frames=30, fps=30, size=(280, 160),
                     quality="preview", backend="fast-cpu") as stream:
    for info, levels in stream:  # levels: what an SLM would show (slmsuite's set_phase, say)
        fox.set_node_offset("root", translation((0.5 * (info["index"] + 1), 0, 0)) @ side)
print(f"streamed {stream.summary['frames']} frames to {frames} in {stream.summary['seconds']:.1f} s")
