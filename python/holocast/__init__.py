"""holocast: full-parallax ray-casting holograms with occlusion, from Python.

The library of the holocast command line, numpy in and out; see help(holocast._holocast) and
each function's help(), which follow the CLI's --help.
"""

import os as _os

from . import _holocast
from ._holocast import (
    Scene,
    Stream,
    __version__,
    devices,
    encode,
    reconstruct,
    render,
    slm_profiles,
    tone_map,
)

__all__ = [
    "Scene",
    "Stream",
    "devices",
    "encode",
    "reconstruct",
    "render",
    "shipped_scene",
    "slm_profiles",
    "tone_map",
]


def shipped_scene(file):
    """shipped_scene(file) -> str

    The path of a scene holocast ships (pyramids.gltf, Fox.glb, CesiumMan.glb): from
    $HOLOCAST_DATA_DIR/scenes, else beside this package (share/holocast/scenes of the build tree
    or of the install prefix). Raises ValueError naming where it looked.
    """
    if "HOLOCAST_DATA_DIR" not in _os.environ:
        here = _os.path.dirname(_os.path.abspath(__file__))
        # build/python/holocast -> build/share; PREFIX/lib/pythonX.Y/dist-packages/holocast -> PREFIX/share
        for up in (2, 4):
            root = here
            for _ in range(up):
                root = _os.path.dirname(root)
            path = _os.path.join(root, "share", "holocast", "scenes", file)
            if _os.path.isfile(path):
                return path
    return _holocast.shipped_scene(file)
