"""Starts the `surfzone serve` the tests talk to (the binary from SURFZONE_BIN, else the
workspace's target/release/surfzone), on free loopback ports, one simulation thread."""

from __future__ import annotations

import os
import pathlib
import socket
import subprocess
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

    def __init__(self, data: pathlib.Path):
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


@pytest.fixture(scope="session")
def built(repo):
    """The examples, built with make against the release libsurfzone."""
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "surfzone-c"], cwd=repo, check=True)
    for lang in ("c", "fortran"):
        out = subprocess.run(["make", "-s", "-C", str(repo / "examples" / lang)], capture_output=True, text=True)
        assert out.returncode == 0, f"make -C examples/{lang}:\n{out.stdout}\n{out.stderr}"
    return {lang: repo / "examples" / lang for lang in ("c", "fortran")}
