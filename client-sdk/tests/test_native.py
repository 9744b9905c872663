"""The C and Fortran SDKs against a running `surfzone serve`: each language's example peer
couples the bundled box and SPH's middle gauge carries its wave; each language's error program
sees a missing server, a NaN, a wrong array size and a server vanishing mid-run as error codes
with the server's message, within the call's timeout."""

from __future__ import annotations

import json
import socket
import subprocess

import pytest

H = 0.05
LANGUAGES = ["c", "fortran"]


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_example_peer_drives_the_box_and_sph_carries_its_wave(airy_runs, lang):
    code, out, err = airy_runs[lang]
    assert code == 0, err
    s = json.loads(out)
    # 3 periods of 1.3 s in windows of 0.05 s: the 1-period ramp, then 2 of the full wave.
    assert s["windows"] == 78 and s["sph_steps"] > 0, s
    h = s["sph_height_last_period_m"]["m1"]
    # The bound: the middle gauge within 10 % of the peer's height.
    assert abs(h - H) / H < 0.10, s


def absent_url() -> str:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return f"http://127.0.0.1:{sock.getsockname()[1]}"


@pytest.mark.parametrize("lang", LANGUAGES)
def test_errors_are_codes_with_the_servers_message_within_the_timeout(built, repo, own_server, lang):
    proc = subprocess.Popen(
        [str(built[lang] / "errors"), "--server", own_server.url, "--absent", absent_url(),
         "--scene", str(repo / "examples" / "scenes" / "coupled_box.xml")],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    lines = []
    for line in proc.stdout:
        lines.append(line.rstrip())
        if line.strip() == "READY":
            break
    assert lines and lines[-1] == "READY", (lines, proc.stderr.read())
    own_server.kill()
    proc.stdin.write("go\n")
    proc.stdin.flush()
    rest, err = proc.communicate(timeout=60)
    lines += rest.splitlines()
    report = "\n".join(lines) + "\n" + err
    assert proc.returncode == 0, report
    for case in ["absent server", "NaN in a sample", "wrong array size", "vanished server"]:
        assert any(line.startswith(f"ok {case}:") for line in lines), report
    assert any("0 failed" in line for line in lines), report
