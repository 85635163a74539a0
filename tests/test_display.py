"""What a person sees, under a virtual display (Xvfb): sumo-gui running an episode with the
robots coloured by phase, and netedit open on a built floor. Skipped, with the reason,
where xvfb-run (Debian's xvfb) or xwd (x11-apps) is not installed; `make test` installs
them where it can."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

REPO = Path(__file__).resolve().parents[1]
XVFB = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24"]
needs_xvfb = pytest.mark.skipif(shutil.which("xvfb-run") is None,
                                reason="xvfb-run is not installed (apt-get install xvfb)")


@needs_xvfb
def test_sumo_gui_shows_the_floor_and_robots_coloured_by_phase(tmp_path):
    shot = tmp_path / "gui.png"
    proc = subprocess.run([*XVFB, sys.executable, "-m", "agents.gui", "--layout", "tiny", "--robots", "4",
                           "--screenshot", str(shot), "--screenshot-at", "20"],
                          cwd=REPO, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    pixels = np.asarray(Image.open(shot).convert("RGB")).reshape(-1, 3)
    colours = {tuple(p) for p in pixels[:: 7]}
    assert len(colours) > 10                       # not a blank window
    to_pickup = np.array([31, 119, 180])           # sumo_env.render's tab:blue, robots heading to K
    assert (np.abs(pixels.astype(int) - to_pickup).sum(axis=1) < 30).sum() > 20


def xwd_pixels(data: bytes) -> np.ndarray:
    """The pixels of an X window dump (xwd, 32 bits a pixel) as an (n, 4) uint8 array."""
    header = np.frombuffer(data[:100], dtype=">u4")
    size, width, height, bytes_per_line, ncolors = header[0], header[4], header[5], header[12], header[19]
    body = np.frombuffer(data[size + 12 * ncolors:], dtype=np.uint8)
    return body[: height * bytes_per_line].reshape(height, bytes_per_line)[:, : width * 4].reshape(-1, 4)


@needs_xvfb
@pytest.mark.skipif(shutil.which("xwd") is None, reason="xwd is not installed (apt-get install x11-apps)")
def test_netedit_opens_on_a_built_floor(tmp_path):
    dump = tmp_path / "screen.xwd"
    script = (f"{sys.executable} -m networks.edit tiny & pid=$!; sleep 10; "
              f"xwd -root -silent > {dump}; kill $pid; wait $pid 2>/dev/null; exit 0")
    proc = subprocess.run([*XVFB, "sh", "-c", script], cwd=REPO, capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONUNBUFFERED": "1"})
    assert dump.exists() and dump.stat().st_size > 1000, proc.stderr
    pixels = xwd_pixels(dump.read_bytes())
    assert len({tuple(p) for p in pixels[:: 11]}) > 10   # a window with the floor, not a blank screen
