"""Shared fixtures of the Python tests: the repository root, the uavarena binary, a CLI runner.

Run by ctest (python_tests) with PYTHONPATH=build/python and UAVARENA_BIN set; by hand:
PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
"""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session", autouse=True)
def repository_root():
    os.chdir(ROOT)  # the tests name models/ and configs/ relative to it, as the CLI's do
    return ROOT


@pytest.fixture(scope="session")
def cli():
    binary = os.environ.get("UAVARENA_BIN", str(ROOT / "build" / "uavarena"))

    def run(*args, json_output=True):
        out = subprocess.run([binary, *args], cwd=ROOT, check=True, capture_output=True, text=True)
        return json.loads(out.stdout) if json_output else out.stdout

    return run
