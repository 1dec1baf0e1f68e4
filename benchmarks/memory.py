"""Peak memory of the chunked TTR case, measured in a process of its own.

``python -m benchmarks.memory SAMPLES CHUNK THREADS`` runs the library's stream with the method
that ``"auto"`` takes, and prints one JSON object: the peak resident
set of the process (``VmHWM``), its resident set before the computation, the wall time and the
SHA-256 digest of the forces, so that the caller can compare them with an unchunked run.
"""

from __future__ import annotations

import json
import resource
import sys
import time

from benchmarks.models import ttr_step
from benchmarks.pipelines import digest, stream
from serialdyn.dynamics import recursion_tier
from serialdyn.robots.ttr import TTRParameters, ttr_robot


def _status_bytes(field: str) -> int | None:
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def peak_rss() -> int:
    """Peak resident set of this process, bytes."""
    hwm = _status_bytes("VmHWM")
    return hwm if hwm is not None else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def main(argv: list[str]) -> int:
    samples, chunk, threads = (int(float(x)) for x in argv)
    params = TTRParameters()
    robot = ttr_robot(params)
    before = _status_bytes("VmRSS") or peak_rss()
    start = time.perf_counter()
    forces = stream(params, robot, samples, ttr_step(params, samples), chunk, threads, recursion_tier(robot))
    seconds = time.perf_counter() - start
    print(json.dumps({"samples": samples, "chunk": chunk, "threads": threads, "peak_rss_bytes": peak_rss(),
                      "rss_before_bytes": before, "seconds": seconds, "digest": digest(forces)}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
