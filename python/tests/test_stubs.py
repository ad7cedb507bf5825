"""The type stubs of the extension (`flpec/_core.pyi`) match the module (mypy's stubtest),
and the examples type-check against the package."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parents[1]


def test_stubs_match_the_extension():
    pytest.importorskip("mypy")
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "flpec._core"],
        capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_package_and_examples_type_check():
    pytest.importorskip("mypy")
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--ignore-missing-imports", "--no-error-summary",
         str(HERE / "flpec"), *map(str, sorted((HERE / "examples").glob("*.py")))],
        capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
