"""Two Python threads simulating at once: the GIL is released while Rust runs, so both finish,
with the results they get alone (the speed-up is printed by benchmarks/threads.py, not
asserted here: CI machines are shared)."""

from __future__ import annotations

import threading

import flpec


def summary_without_wall_time(result: flpec.Result) -> dict:
    return {k: v for k, v in result.summary.items() if k != "wall_time_s"}


def test_two_threads_finish_with_the_serial_results():
    jobs = [
        flpec.scenario("closed-loop", **{"simulation.t_end_s": 0.5}),
        flpec.scenario("closed-loop", **{"simulation.t_end_s": 0.5, "piston.mass_kg": 0.6}),
    ]
    serial = [flpec.run(s) for s in jobs]
    results: dict = {}
    errors: list = []

    def work(i: int) -> None:
        try:
            results[i] = flpec.run(jobs[i])
        except BaseException as e:  # reported below, not lost in the thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert not errors
    assert sorted(results) == [0, 1]
    for i in range(2):
        assert summary_without_wall_time(results[i]) == summary_without_wall_time(serial[i])
        for c in serial[i].trace:
            assert (results[i].trace[c] == serial[i].trace[c]).all()


def test_a_python_controller_in_one_thread_and_a_rust_one_in_another():
    reference = flpec.run("injection")
    out: dict = {}

    def python_controlled() -> None:
        out["py"] = flpec.run("injection", controller=lambda t, *p: (t < 0.040 - 1e-9, False, False))

    def rust_controlled() -> None:
        out["rust"] = flpec.run("closed-loop", **{"simulation.t_end_s": 0.3})

    threads = [threading.Thread(target=f) for f in (python_controlled, rust_controlled)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert out["rust"].complete
    assert (out["py"].trace["pc_pa"] == reference.trace["pc_pa"]).all()
