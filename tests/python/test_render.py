# holocast.render, reconstruct and encode against the CLI's files, bit for bit.
import json

import numpy as np
import pytest
from PIL import Image

import holocast
from conftest import PYRAMIDS

SMALL = ["--size", "96x54"]
TIMES = {"seconds", "setup_seconds"}


def bits(a):
    return np.ascontiguousarray(a).view(np.uint8)


@pytest.mark.parametrize("backend", ["cpu", "fast-cpu", "vulkan"])
def test_render_is_the_clis_npy_json_and_png(cli, tmp_path, backend):
    prefix = str(tmp_path / "p")
    cli("render", PYRAMIDS, *SMALL, "--backend", backend, "--out", prefix)
    scene = holocast.Scene.load(PYRAMIDS)
    field, meta = holocast.render(scene, size=(96, 54), backend=backend, full_output=True)
    assert field.dtype == np.complex64 and field.shape == (54, 96)
    assert np.array_equal(bits(field), bits(np.load(prefix + ".npy")))
    expected = json.load(open(prefix + ".json"))
    # Timings differ, and so may the Vulkan pass's tiles (its bands adapt to the time measured).
    varying = TIMES | ({"tiles"} if backend == "vulkan" else set())
    assert {k: v for k, v in meta.items() if k not in varying} == {
        k: v for k, v in expected.items() if k not in varying}
    assert np.array_equal(holocast.encode(field), np.array(Image.open(prefix + ".png")))


def test_render_options_as_floats_and_texts_are_the_clis(cli, tmp_path):
    # SI floats reach the parser as the same doubles the CLI's texts give.
    prefix = str(tmp_path / "q")
    cli("render", PYRAMIDS, "--size", "64x40", "--pitch", "6.4um", "--wavelength", "532nm",
        "--theta-step", "0.05deg", "--stride", "3", "--offset", "1,2", "--seed", "7",
        "--source", "hit", "--ka", "0.3", "--fit", "120mm", "--backend", "fast-cpu", "--out", prefix)
    scene = holocast.Scene.load(PYRAMIDS, fit=0.12)
    field = holocast.render(scene, size=(64, 40), pitch=6.4e-6, wavelength=532e-9,
                            theta_step="0.05deg", stride=3, offset=(1, 2), seed=7,
                            source="hit", ka=0.3, backend="fast-cpu")
    assert np.array_equal(bits(field), bits(np.load(prefix + ".npy")))


def test_the_field_is_handed_over_without_a_copy():
    field = holocast.render(holocast.Scene.load(PYRAMIDS), size=(32, 18), backend="fast-cpu")
    assert not field.flags["OWNDATA"] and field.base is not None  # the capsule owns the vector
    assert field.flags["C_CONTIGUOUS"] and field.flags["WRITEABLE"]


def test_reconstruct_is_the_clis(cli, tmp_path):
    prefix = str(tmp_path / "p")
    cli("render", PYRAMIDS, *SMALL, "--backend", "fast-cpu", "--out", prefix)
    field = np.load(prefix + ".npy")
    depths = [0.125, 0.15]
    for propagation in ["cpu", "vulkan"]:
        out = str(tmp_path / f"r-{propagation}.png")
        report = json.loads(cli("reconstruct", prefix + ".npy", "--depth", "125mm,150mm",
                                "--propagation", propagation, "--pupil", "0.1mm",
                                "--out", out, "--json").stdout)
        stack = holocast.reconstruct(field, depths, 8e-6, 635e-9, pupil=1e-4,
                                     propagation=propagation, dtype=np.float64)
        assert stack.shape == (2, 54, 96) and stack.dtype == np.float64
        levels = holocast.tone_map(stack)  # one white for the set, as the CLI's
        for image, levels_k, intensity in zip(report["images"], levels, stack):
            assert np.array_equal(levels_k, np.array(Image.open(image["file"])))
            assert intensity.mean() == pytest.approx(image["mean_intensity"], rel=1e-12)
        single = holocast.reconstruct(field, 0.125, 8e-6, 635e-9, pupil=1e-4, propagation=propagation)
        assert single.dtype == np.float32 and single.shape == (54, 96)
        assert np.array_equal(single, stack[0].astype(np.float32))


def test_encode_options():
    field = holocast.render(holocast.Scene.load(PYRAMIDS), size=(32, 18), backend="fast-cpu")
    plain = holocast.encode(field)
    # gray8 with 256 levels and no carrier is spec §7's kinoform exactly.
    assert np.array_equal(holocast.encode(field, packing="gray8"), plain)
    assert holocast.encode(field, packing="rgb10").shape == (18, 32, 3)
    tilted = holocast.encode(field, blaze=(0.25, 0.0))
    assert tilted.shape == (18, 32) and not np.array_equal(tilted, plain)
    assert np.array_equal(holocast.encode(field, blaze="0.25,0"), tilted)
