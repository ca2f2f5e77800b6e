#!/usr/bin/env python3
"""The binding's overhead: holocast.render against `holocast render` on the same scene.

    PYTHONPATH=build/python /usr/bin/python3 samples/python/overhead.py [BUILD_DIR] [REPEATS]

Alternates the two, REPEATS times each (default 5), on pyramids.gltf at 480x270, interactive,
fast-cpu, and prints the medians of: the wall time of the whole CLI process (import, render,
the three files) and of Scene.load + render in this interpreter, and of the render alone as
both report it (PREFIX.json's and the metadata's setup_seconds + seconds).
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build")
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
sys.path.insert(0, os.path.join(build, "python"))
import holocast  # noqa: E402

scene_path = os.path.join(root, "samples", "scenes", "pyramids.gltf")
args = dict(size=(480, 270), quality="interactive", backend="fast-cpu")
cli_wall, cli_render, py_wall, py_render = [], [], [], []
with tempfile.TemporaryDirectory() as tmp:
    prefix = os.path.join(tmp, "p")
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([os.path.join(build, "holocast"), "render", scene_path, "--size", "480x270",
                        "--quality", "interactive", "--backend", "fast-cpu", "--out", prefix],
                       check=True, capture_output=True)
        cli_wall.append(time.perf_counter() - start)
        j = json.load(open(prefix + ".json"))
        cli_render.append(j["setup_seconds"] + j["seconds"])

        start = time.perf_counter()
        field, meta = holocast.render(holocast.Scene.load(scene_path), full_output=True, **args)
        py_wall.append(time.perf_counter() - start)
        py_render.append(meta["setup_seconds"] + meta["seconds"])
        assert meta["field_hash"] == j["field_hash"]

m = statistics.median
print(f"{repeats} runs each, medians: CLI process {m(cli_wall):.3f} s, Python load+render {m(py_wall):.3f} s "
      f"({100 * (m(py_wall) / m(cli_wall) - 1):+.1f} %); render as reported: CLI {m(cli_render):.3f} s, "
      f"Python {m(py_render):.3f} s ({100 * (m(py_render) / m(cli_render) - 1):+.1f} %)")
