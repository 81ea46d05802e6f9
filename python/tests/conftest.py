"""Shared fixtures: the grains program the module is compared with (GRAINS_CLI, set by ctest;
else build/bin/grains) and the source tree's data."""
import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("GRAINS_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = Path(os.environ.get("GRAINS_CLI", SOURCE / "build" / "bin" / "grains"))


@pytest.fixture(scope="session")
def source():
    return SOURCE


@pytest.fixture(scope="session")
def cli():
    """run(*args) -> CompletedProcess of the grains program (text, no check)."""
    if not CLI.exists():
        pytest.fail(f"grains program not found at {CLI} (set GRAINS_CLI)")

    def run(*args, cwd=None):
        return subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, cwd=cwd)

    return run


def cli_error(proc, command):
    """The one-line message the CLI printed after 'grains COMMAND: ' (exit code 2)."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = [l for l in proc.stderr.splitlines() if l.startswith(f"grains {command}: ")]
    assert lines, proc.stderr
    return lines[-1][len(f"grains {command}: "):]


def load_json(path):
    with open(path) as f:
        return json.load(f)
