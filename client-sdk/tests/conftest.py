"""Starts the `surfzone serve` the tests talk to (the binary from SURFZONE_BIN, else the
workspace's target/release/surfzone), on free loopback ports, one simulation thread."""

from __future__ import annotations

import os
import pathlib
import socket
import subprocess
import sys
import time

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def surfzone_bin() -> str:
    exe = os.environ.get("SURFZONE_BIN") or str(REPO / "target" / "release" / "surfzone")
    if not os.path.exists(exe):
        pytest.fail(
            f"no surfzone binary at {exe}: build it (cargo build --release -p surfzone-server) "
            "or set SURFZONE_BIN"
        )
    return exe


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """A `surfzone serve` child process."""

    def __init__(self, data: pathlib.Path, extra: list[str] | None = None):
        self.port = free_port()
        self.zenoh_port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.zenoh = f"tcp/127.0.0.1:{self.zenoh_port}"
        self.log = open(data.parent / f"{data.name}.log", "w")
        self.proc = subprocess.Popen(
            [
                surfzone_bin(), "serve",
                "--grpc", f"127.0.0.1:{self.port}",
                "--zenoh-listen", self.zenoh,
                "--data", str(data),
                "--threads", "1",
                *(extra or []),
            ],
            stdout=self.log,
            stderr=subprocess.STDOUT,
        )
        deadline = time.monotonic() + 30.0
        while True:
            if self.proc.poll() is not None:
                raise RuntimeError(f"surfzone serve exited with {self.proc.returncode}: see {self.log.name}")
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=1.0):
                    break
            except OSError:
                if time.monotonic() > deadline:
                    self.stop()
                    raise RuntimeError("surfzone serve did not listen within 30 s")
                time.sleep(0.1)

    def kill(self) -> None:
        self.proc.kill()
        self.proc.wait(timeout=10)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.kill()
        self.log.close()


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("server") / "data")
    yield s
    s.stop()


@pytest.fixture
def own_server(tmp_path):
    """A server of the test's own (for tests that kill it)."""
    s = Server(tmp_path / "data")
    yield s
    s.stop()


@pytest.fixture(scope="session")
def coupled_box() -> str:
    return (REPO / "examples" / "scenes" / "coupled_box.xml").read_text()


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    return REPO


def cargo_built(repo) -> None:
    """The workspace's binaries, libraries and examples, with the targets `cargo test --workspace
    --release` builds (so the same features resolve and next to nothing is rebuilt after it), a
    build on a fresh checkout. `cargo build`, not `cargo test --no-run`: only a build puts
    libsurfzone.so/.a in target/release, where the Makefiles link."""
    subprocess.run(
        ["cargo", "build", "--workspace", "--release", "--lib", "--bins", "--tests", "--examples", "--quiet"],
        cwd=repo,
        check=True,
    )


@pytest.fixture(scope="session")
def built(repo):
    """The C and Fortran examples, built with make against the release libsurfzone."""
    cargo_built(repo)
    for lang in ("c", "fortran"):
        out = subprocess.run(["make", "-s", "-C", str(repo / "examples" / lang)], capture_output=True, text=True)
        assert out.returncode == 0, f"make -C examples/{lang}:\n{out.stdout}\n{out.stderr}"
    return {lang: repo / "examples" / lang for lang in ("c", "fortran")}


@pytest.fixture(scope="session")
def airy_runs(repo, server, built):
    """The Airy example peers of every language driving the bundled box for 3 periods (the
    1-period ramp, then 2), all at once against the session's server (one SPH thread each):
    language/transport -> their JSON summaries."""
    scene = str(repo / "examples" / "scenes" / "coupled_box.xml")
    common = ["--server", server.url, "--scene", scene, "--periods", "3"]
    python = [sys.executable, str(repo / "examples" / "python" / "airy_peer.py")]
    commands = {
        "python-grpc": python + common,
        "python-zenoh": python + common + ["--zenoh", server.zenoh],
        "c": [str(built["c"] / "airy_peer")] + common,
        "fortran": [str(built["fortran"] / "airy_peer")] + common,
    }
    procs = {k: subprocess.Popen(c, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for k, c in commands.items()}
    results = {}
    for k, proc in procs.items():
        out, err = proc.communicate(timeout=600)
        results[k] = (proc.returncode, out, err)
    return results
