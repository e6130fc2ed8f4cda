"""Fixtures: real `skillbus` processes (the Rust binary) on a namespace of the test's own, meshed
with the test's Python sessions through a well-known port of the test run's own."""

import itertools
import os
import socket
import subprocess
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_counter = itertools.count()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session", autouse=True)
def well_known():
    """Every process of the run meets on this port instead of 7447."""
    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    os.environ["SKILLBUS_WELL_KNOWN"] = endpoint
    return endpoint


@pytest.fixture(scope="session")
def skillbus_bin() -> Path:
    path = Path(os.environ.get("SKILLBUS_BIN", ROOT / "target" / "debug" / "skillbus"))
    assert path.exists(), f"{path} missing: build it first (cargo build)"
    return path


@pytest.fixture
def namespace(request) -> str:
    return f"py-{request.node.name[:30]}-{os.getpid()}-{next(_counter)}".replace("[", "-").replace("]", "")


class Proc:
    """A running `skillbus` subcommand; its output lines are kept in `seen`."""

    def __init__(self, args, env):
        self.args = args
        self.p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True, env=env)
        self.seen = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.p.stdout:
            self.seen.append(line.rstrip("\n"))

    def wait_for(self, needle: str, timeout: float = 60.0) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for line in list(self.seen):
                if needle in line:
                    return line
            if self.p.poll() is not None and not self._reader.is_alive():
                break
            time.sleep(0.05)
        raise AssertionError(f"{needle!r} not seen from {self.args}:\n" + "\n".join(self.seen))

    def wait(self, timeout: float = 120.0) -> int:
        code = self.p.wait(timeout=timeout)
        self._reader.join(timeout=5)
        return code

    def stop(self):
        if self.p.poll() is None:
            self.p.terminate()
            try:
                self.p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.p.kill()


@pytest.fixture
def spawn(skillbus_bin, namespace):
    """`spawn("sim", "pinball", ...)` starts `skillbus --namespace NS sim pinball ...`."""
    procs = []

    def start(*args, env=None):
        e = dict(os.environ, RUST_LOG="info")
        e.update(env or {})
        p = Proc([str(skillbus_bin), "--namespace", namespace, *args], e)
        procs.append(p)
        return p

    yield start
    for p in reversed(procs):
        p.stop()
