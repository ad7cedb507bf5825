"""How much faster two Python threads simulate than one after the other (the GIL is released
while Rust runs). Prints the wall times and their ratio; on 2 idle cores expect about 1.9.

    python python/benchmarks/threads.py [--runs N] [--scenario NAME]
"""

from __future__ import annotations

import argparse
import os
import threading
import time

import flpec


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=4, help="runs per thread (default 4)")
    parser.add_argument("--scenario", default="closed-loop")
    args = parser.parse_args()
    scenario = flpec.scenario(args.scenario)
    flpec.run(scenario, trace=False, events=False)  # warm up

    def batch() -> None:
        for _ in range(args.runs):
            flpec.run(scenario, trace=False, events=False)

    t0 = time.perf_counter()
    batch()
    batch()
    serial = time.perf_counter() - t0

    threads = [threading.Thread(target=batch) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    parallel = time.perf_counter() - t0

    print(
        f"{2 * args.runs} runs of {args.scenario} on {os.cpu_count()} cores: "
        f"one after the other {serial:.2f} s, two threads {parallel:.2f} s, "
        f"ratio {serial / parallel:.2f}x"
    )


if __name__ == "__main__":
    main()
