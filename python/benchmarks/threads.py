"""How much faster two Python threads simulate than one after the other (the GIL is released
while Rust runs). Prints the wall times and their ratio; on 2 idle cores expect about 1.9.

    python python/benchmarks/threads.py [--runs N] [--scenario NAME]
"""

from __future__ import annotations

import argparse
import os
import statistics
import threading
import time

import flpec


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=4, help="runs per thread (default 4)")
    parser.add_argument("--scenario", default="closed-loop")
    parser.add_argument("--repeat", type=int, default=3, help="medians of this many (default 3)")
    args = parser.parse_args()
    scenario = flpec.scenario(args.scenario)
    flpec.run(scenario, trace=False, events=False)  # warm up

    def batch() -> None:
        for _ in range(args.runs):
            flpec.run(scenario, trace=False, events=False)

    def serial() -> float:
        t0 = time.perf_counter()
        batch()
        batch()
        return time.perf_counter() - t0

    def threaded() -> float:
        threads = [threading.Thread(target=batch) for _ in range(2)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return time.perf_counter() - t0

    # Alternated, so that a change of load or clock speed hits both.
    times = [(serial(), threaded()) for _ in range(args.repeat)]
    serial_s = statistics.median(s for s, _ in times)
    parallel = statistics.median(p for _, p in times)
    print(
        f"{2 * args.runs} runs of {args.scenario} on {os.cpu_count()} cores: "
        f"one after the other {serial_s:.2f} s, two threads {parallel:.2f} s, "
        f"ratio {serial_s / parallel:.2f}x (medians of {args.repeat})"
    )


if __name__ == "__main__":
    main()
