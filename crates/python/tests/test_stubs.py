"""The type stubs (`_native.pyi`) describe the module as built: mypy's stubtest finds every
class, method, argument and default of the runtime in the stubs and nothing more."""

import subprocess
import sys


def test_stubs_match_the_module():
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "coop_testbed._native"],
        capture_output=True, text=True,
    )
    assert out.returncode == 0, out.stdout + out.stderr
