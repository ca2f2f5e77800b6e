# The module's surface: scenes, errors with the CLI's messages, the GIL, Ctrl-C.
import os
import signal
import threading
import time

import numpy as np
import pytest

import holocast
from conftest import BOX, PYRAMIDS


def test_devices_and_profiles():
    devices = holocast.devices()
    assert devices and {"index", "name", "type", "fp64", "usable"} <= set(devices[0])
    profiles = {p["name"]: p for p in holocast.slm_profiles()}
    assert profiles["holoeye-pluto-2.1"]["pitch_m"] == pytest.approx(8e-6)


def test_scene_nodes_animations_pose_and_bounds():
    scene = holocast.Scene.load(BOX, fit=0.02)
    assert scene.fit == pytest.approx(0.02) and len(scene.nodes) >= 2
    assert scene.animations[0]["duration_s"] > 0 and scene.animations[0]["playing"]
    lo0, hi0 = scene.bounds()
    assert hi0[2] < 0 and np.all(lo0 < hi0)
    assert scene.pose(1.0) is scene and scene.time == 1.0
    _, hi1 = scene.bounds()
    assert hi1[1] > hi0[1]  # the inner box rises
    assert scene.nodes[2]["world"].shape == (4, 4) and scene.nodes[2]["world"][1, 3] > 1


def test_a_node_offset_moves_the_render_and_goes_away():
    scene = holocast.Scene.load(PYRAMIDS, fit=0.15)
    args = dict(size=(32, 18), backend="fast-cpu", full_output=True)
    _, before = holocast.render(scene, **args)
    lo, _ = scene.bounds()
    mesh = next(n["name"] for n in scene.nodes if n["mesh"] is not None)
    scene.set_node_offset(mesh, (0.002, 0, 0))
    _, moved = holocast.render(scene, **args)
    assert moved["field_hash"] != before["field_hash"]
    scene.set_node_offset(mesh, (0, 0, 0))
    _, after = holocast.render(scene, **args)
    assert after["field_hash"] == before["field_hash"]
    assert np.array_equal(scene.bounds()[0], lo)


@pytest.mark.parametrize("call, error, message", [
    (lambda s: holocast.render(s, quality="fast"), ValueError,
     "--quality: fast not in {full,balanced,interactive,preview}"),
    (lambda s: holocast.render(s, size=(0, 10)), ValueError, "--size"),
    (lambda s: holocast.render(s, theta_step="0.01"), ValueError, "--theta-step: '0.01' needs a unit"),
    (lambda s: holocast.render(s, pitch="8"), ValueError, "--pitch: '8' needs a unit"),
    (lambda s: holocast.render(s, stride=0), ValueError, "--stride: must be at least 1"),
    (lambda s: holocast.render(s, backend="gpu"), ValueError, "--backend: gpu not in"),
    (lambda s: holocast.render(s, wavelength=True), ValueError, "--wavelength: expected a length"),
    (lambda s: holocast.render(s, size=(64, 32), backend="vulkan", device="no such device"),
     ValueError, "--device: no Vulkan device matches 'no such device'"),
    (lambda s: s.set_node_offset("nobody", (1, 0, 0)), ValueError, "node 'nobody': no node of that name"),
    (lambda s: s.pose(0, animation="dance"), ValueError, "dance"),
    (lambda s: holocast.reconstruct(np.zeros((4, 4), np.complex64), -1, 8e-6, 635e-9), ValueError,
     "--depth: must be a positive length"),
])
def test_bad_arguments_raise_with_the_clis_message(call, error, message):
    scene = holocast.Scene.load(PYRAMIDS)
    with pytest.raises(error) as e:
        call(scene)
    assert message in str(e.value) and "\n" not in str(e.value)


def test_a_device_failure_is_a_runtime_error(monkeypatch):
    monkeypatch.setenv("VK_DRIVER_FILES", "/nonexistent")
    monkeypatch.setenv("VK_ICD_FILENAMES", "/nonexistent")
    with pytest.raises(RuntimeError, match="Vulkan: no usable driver"):
        holocast.devices()


def test_a_missing_or_bad_file_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="nothing.gltf"):
        holocast.Scene.load(str(tmp_path / "nothing.gltf"))
    with pytest.raises(ValueError, match="--fit: must be a positive distance"):
        holocast.Scene.load(PYRAMIDS, fit=-1.0)


def test_the_gil_is_released_during_a_render():
    scene = holocast.Scene.load(PYRAMIDS)
    done = threading.Event()
    ticks = 0

    def render():
        holocast.render(scene, size=(192, 108), backend="fast-cpu")
        done.set()

    t = threading.Thread(target=render)
    t.start()
    while not done.is_set():
        ticks += 1  # Python bytecode: runs only while the render does not hold the GIL
        time.sleep(0.001)
    t.join()
    assert ticks > 5


@pytest.mark.parametrize("backend, size", [("fast-cpu", (2048, 1080)), ("cpu", (1024, 540)),
                                           ("vulkan", (512, 270))])
def test_ctrl_c_interrupts_a_long_render(backend, size):
    if backend == "vulkan" and any(d["type"] != "cpu" for d in holocast.devices()):
        pytest.skip("sized for lavapipe (scripts/test's device): a GPU ends it before the signal")
    scene = holocast.Scene.load(PYRAMIDS)
    # Half a minute of rays on two cores, in tiles (fast-cpu), rows (cpu) or dispatches (vulkan)
    # of a fraction of a second; the SIGINT comes from a timer thread, as Ctrl-C would.
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            holocast.render(scene, size=size, quality="interactive", backend=backend, force=True)
    finally:
        timer.cancel()  # a render that ended first must not leave the signal to pytest
    elapsed = time.monotonic() - start
    assert elapsed < 5, f"the render stopped {elapsed:.1f} s after it started"
    # and the module goes on working
    assert holocast.render(scene, size=(16, 9), backend="fast-cpu").shape == (9, 16)


def test_help_reads_like_the_clis():
    doc = holocast.render.__doc__
    assert doc.startswith("render(scene, size=None")
    assert "full (stride 1) | balanced (3) | interactive (10, default) | preview (25)" in doc
    assert "Stream holograms of a scene" in holocast.Stream.__doc__
