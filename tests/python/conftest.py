# The module and the CLI of one build: HOLOCAST_BUILD_DIR (scripts/test sets it), else build/.
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("HOLOCAST_BUILD_DIR", os.path.join(ROOT, "build"))
sys.path.insert(0, os.path.join(BUILD, "python"))

PYRAMIDS = os.path.join(ROOT, "samples", "scenes", "pyramids.gltf")
SAMPLES = os.path.join(ROOT, "tests", "data", "gltf-samples")
BOX = os.path.join(SAMPLES, "BoxAnimated", "BoxAnimated.gltf")


@pytest.fixture(scope="session")
def cli():
    """Runs the holocast executable of the same build; returns its stdout, fails on an error."""
    exe = os.path.join(BUILD, "holocast")

    def run(*args, check=True):
        r = subprocess.run([exe, *args], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"holocast {' '.join(args)}: status {r.returncode}: {r.stderr}")
        return r

    return run
