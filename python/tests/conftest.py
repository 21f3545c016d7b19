"""Shared fixtures: the repository's worlds and the `skyguide` binary the CLI tests
compare against (built by `cargo test --release`, or `SKYGUIDE_BIN`)."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """Run the skyguide binary in the repository root; returns (exit code, stdout)."""
    binary = os.environ.get("SKYGUIDE_BIN", str(ROOT / "target" / "release" / "skyguide"))
    if not os.path.exists(binary):
        pytest.fail(f"no skyguide binary at {binary}: build it (cargo build --release) or set SKYGUIDE_BIN")

    def run(*args):
        p = subprocess.run([binary, *args], cwd=ROOT, capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    def run(*args):
        code, out, err = cli(*args)
        assert out, f"skyguide {' '.join(args)} printed nothing (exit {code}): {err}"
        return code, json.loads(out)

    return run
