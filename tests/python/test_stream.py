# holocast.Stream: the frames `holocast record` hashes, and nodes moved between frames.
import json
import os

import numpy as np
import pytest
from PIL import Image

import holocast
from conftest import BOX

SMALL = dict(size=(32, 24), theta_step="0.2deg", quality="balanced")
SMALL_CLI = ["--fit", "20mm", "--size", "32x24", "--theta-step", "0.2deg", "--quality", "balanced"]


@pytest.mark.parametrize("backend", ["fast-cpu", "vulkan"])
def test_stream_yields_the_frames_record_hashes(cli, tmp_path, backend):
    rec = str(tmp_path / "rec")
    cli("record", BOX, "--frames", "12", "--fps", "30", *SMALL_CLI, "--backend", backend, "--out", rec)
    log = json.load(open(os.path.join(rec, "record.json")))["frame_log"]
    scene = holocast.Scene.load(BOX, fit=0.02)
    files = str(tmp_path / "files")
    frames = []
    with holocast.Stream(scene, sinks=[f"files:{files}"], frames=12, fps=30, backend=backend,
                         **SMALL) as stream:
        for info, levels in stream:
            assert not levels.flags["WRITEABLE"] and levels.shape == (24, 32)
            frames.append((info, levels.copy()))
    assert stream.summary["frames"] == 12 and stream.backend == backend
    assert [f["xxh3"] for f, _ in frames] == [f["xxh3"] for f in log]
    assert [f["stride"] for f, _ in frames] == [f["stride"] for f in log]
    for (info, levels), entry in zip(frames, log):
        png = np.array(Image.open(os.path.join(rec, f"frame-{entry['index']:06d}.png")))
        assert np.array_equal(levels, png)
    manifest = json.load(open(os.path.join(files, "manifest.json")))
    assert [f["xxh3"] for f in manifest["frames"]] == [f["xxh3"] for f in log]


def test_a_python_loop_moves_a_node_between_frames():
    def hashes(move):
        scene = holocast.Scene.load(BOX, fit=0.02)
        out = []
        with holocast.Stream(scene, frames=6, fps=30, backend="fast-cpu", **SMALL) as stream:
            for info, _ in stream:
                if move:
                    scene.set_node_offset(0, (0.1 * (info["index"] + 1), 0, 0))
                out.append(info["xxh3"])
        return out

    still, moved = hashes(False), hashes(True)
    # What the loop body does with frame n shows from frame n+2 (n+1 was being computed).
    assert still[:2] == moved[:2]
    assert all(a != b for a, b in zip(still[2:], moved[2:]))


def test_leaving_the_with_block_stops_an_endless_stream(tmp_path):
    scene = holocast.Scene.load(BOX, fit=0.02)
    files = str(tmp_path / "files")
    with holocast.Stream(scene, sinks=[f"files:{files}"], backend="fast-cpu", **SMALL) as stream:
        for info, _ in stream:
            if info["index"] == 3:
                break
    assert stream.summary["finished"] and stream.summary["interrupted"]
    assert os.path.isfile(os.path.join(files, "manifest.json"))


def test_stream_errors():
    scene = holocast.Scene.load(BOX)
    with pytest.raises(ValueError, match=r"--sink|display|files:DIR"):
        holocast.Stream(scene, sinks=["nowhere"], frames=1)
    with pytest.raises(ValueError, match="--backend cpu: the double reference is for checks"):
        holocast.Stream(scene, backend="cpu", frames=1)
    with pytest.raises(ValueError, match="--frames"):
        holocast.Stream(scene, frames=0)
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        holocast.Stream(scene, colour="red")
