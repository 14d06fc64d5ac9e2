"""The application layer: episodes, experiments, sweeps and the `abba` command line.

An episode is one sequential loop over small arrays, so numpy's BLAS is asked for one
thread (here, before numpy loads it) unless the environment already says how many: a
second thread only spins, and on two cores it doubled the CPU time of `abba run` at the
same wall time. `single_threaded_opencv` does the same for OpenCV in the command line
and in a sweep's workers.
"""

from __future__ import annotations

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")


def single_threaded_opencv() -> None:
    """One OpenCV thread for this process (a frame's warps and remaps are too small to
    share out: the second thread cost CPU and gained no wall time)."""
    import cv2

    cv2.setNumThreads(1)
