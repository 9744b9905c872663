"""The minimal peer of docs/coupling-guide.md, in Rust, Python, C and Fortran: each couples the
bundled box through a running server and reads SPH's gauge back (half a period: the guide's
programs run; the 10 % height check is the airy peers', test_native.py and
test_python_coupling.py)."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest


@pytest.fixture(scope="session")
def peers(repo, built):
    # `built` ran cargo's test build, which builds the crates' examples.
    return {
        "rust": [str(repo / "target" / "release" / "examples" / "minimal_peer")],
        "python": [sys.executable, str(repo / "examples" / "python" / "minimal_peer.py")],
        "c": [str(built["c"] / "minimal_peer")],
        "fortran": [str(built["fortran"] / "minimal_peer")],
    }


@pytest.mark.parametrize("lang", ["rust", "python", "c", "fortran"])
def test_the_guides_minimal_peer_couples_the_box(repo, server, peers, lang):
    scene = str(repo / "examples" / "scenes" / "coupled_box.xml")
    out = subprocess.run(peers[lang] + [server.url, scene, "0.5"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    m = re.search(r"m1 height over the last period: *([0-9.]+) m", out.stdout)
    assert m, out.stdout
    # Half a period of the ramp: the wave has not reached m1 (0.99 m in) at full height yet,
    # but SPH's surface there has moved.
    assert 0.0 < float(m.group(1)) < 0.05, out.stdout
