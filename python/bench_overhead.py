"""What the Python binding adds to a frame: the wall time of Pipeline.process from Python minus
the library's own time for the same call (Result.ms, measured in C++ around the detection).

    PYTHONPATH=build/python /usr/bin/python3 python/bench_overhead.py [N]

Prints the medians over N calls (default 300) on a 480 × 300 BGR frame, and on its grey version.
"""
import statistics
import sys
import time
import pathlib

import numpy as np

import horizon

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
from attitude_from_image import synthetic_frame  # noqa: E402


def overhead(p, frame, n):
    extra, inner = [], []
    for _ in range(n):
        t0 = time.perf_counter()
        r = p.process(frame)
        wall_ms = (time.perf_counter() - t0) * 1e3
        extra.append(wall_ms - r.ms)
        inner.append(r.ms)
    return statistics.median(extra), statistics.median(inner)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    p = horizon.Pipeline()
    bgr = synthetic_frame(10.0)
    for name, frame in (("BGR", bgr), ("grey", bgr.mean(axis=2).astype(np.uint8))):
        p.process(frame)  # warm-up: buffers sized
        e, i = overhead(p, frame, n)
        print(f"{name} 480x300: library {i:.3f} ms per frame, Python adds {e:.4f} ms (medians of {n})")


if __name__ == "__main__":
    main()
