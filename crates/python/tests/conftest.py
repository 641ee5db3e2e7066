import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """Runs the `run-scenario` binary of this checkout (built by `cargo test --release`)."""
    binary = Path(os.environ.get("RUN_SCENARIO", ROOT / "target" / "release" / "run-scenario"))
    if not binary.is_file():
        pytest.fail(f"{binary}: build it first (cargo build --release)")

    def run(*args, json_out=False):
        out = subprocess.run(
            [str(binary), *map(str, args)], cwd=ROOT, check=True, capture_output=True, text=True
        )
        return json.loads(out.stdout) if json_out else out

    return run
