import json
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    """Runs the built `tava` (TAVA_CLI, set by ctest) and returns its stdout; JSON parsed with json=True."""
    path = os.environ.get("TAVA_CLI")
    if not path:
        pytest.fail("TAVA_CLI is not set: run the suite through ctest (python.pytest)")

    def run(*args, json_output=False, check=True):
        done = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and done.returncode != 0:
            raise AssertionError(f"tava {' '.join(map(str, args))}: exit {done.returncode}: {done.stderr}")
        return json.loads(done.stdout) if json_output else done

    return run


@pytest.fixture(scope="session")
def source_dir():
    return os.environ.get("TAVA_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
