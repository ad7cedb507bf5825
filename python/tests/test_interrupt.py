"""Ctrl-C (SIGINT) stops a long run or a local sweep called from the main thread."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

import flpec

# The signal must reach the Rust loop, not Python code importing a module (a KeyboardInterrupt
# inside an import can leave that module's import lock taken, and a later import of it from
# another thread, such as Dask's event loop, then waits for ever): import and warm up first.
pytest.importorskip("pandas")


def interrupt_in(seconds: float) -> threading.Timer:
    timer = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    return timer


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="no SIGINT")
def test_ctrl_c_stops_a_long_run():
    flpec.run("injection")
    timer = interrupt_in(0.3)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        flpec.run("closed-loop", trace=False, **{"simulation.t_end_s": 200.0})
    timer.join()
    assert time.perf_counter() - t0 < 10.0
    assert flpec.run("injection").complete  # still usable


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="no SIGINT")
def test_ctrl_c_stops_a_local_sweep():
    flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6)}, design="grid:2",
                **{"simulation.t_end_s": 0.01})
    timer = interrupt_in(0.3)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6)}, design="grid:400")
    timer.join()
    assert time.perf_counter() - t0 < 10.0


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="no SIGINT")
def test_ctrl_c_stops_a_sweep_of_listed_values():
    np = pytest.importorskip("numpy")
    # Lists of values (and distributions drawn by ppf) run as batches on Python threads.
    flpec.sweep("closed-loop", vary={"piston.mass_kg": [0.4, 0.6]},
                **{"simulation.t_end_s": 0.01})
    timer = interrupt_in(0.3)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        flpec.sweep("closed-loop", vary={"piston.mass_kg": np.linspace(0.4, 0.6, 400)})
    timer.join()
    assert time.perf_counter() - t0 < 10.0
