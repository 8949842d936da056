"""A script run in a fresh interpreter, its kernels compiled or run as Python
(``NUMBA_DISABLE_JIT=1``): what it prints as JSON."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_script(script: str, disable_jit: bool) -> dict:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    if disable_jit:
        env["NUMBA_DISABLE_JIT"] = "1"
    r = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)
