"""The command line and a sweep's episodes run single-threaded (BLAS and OpenCV): an
episode's arrays are too small for a second thread to do anything but spin."""

from __future__ import annotations

import os
import subprocess
import sys

import cv2
from typer.testing import CliRunner

from experiments.cli import app


def test_importing_experiments_asks_blas_for_one_thread_unless_told():
    code = "import experiments, os; print(os.environ['OPENBLAS_NUM_THREADS'])"
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout.strip()
    assert out == "1"
    env["OPENBLAS_NUM_THREADS"] = "3"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout.strip()
    assert out == "3"


def test_the_command_line_runs_opencv_on_one_thread():
    before = cv2.getNumThreads()
    try:
        cv2.setNumThreads(2)
        assert CliRunner().invoke(app, ["scenarios"]).exit_code == 0
        assert cv2.getNumThreads() == 1
    finally:
        cv2.setNumThreads(before)
