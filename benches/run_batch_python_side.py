"""What Python adds to a batch and to the stepping API (a script, not a test).

In one process, alternated round-robin over ``--runs`` rounds, medians:

- ``_core.run_batch_stacked`` of 4,096 gusty RATC simulators on the endless circle (1 s per
  call, ``record_every`` = 10): the flights in Rust, the interpreter released;
- ``wl.run_batch`` of the same: the flights plus the Python side (the results);
- freeing one call's results (when the next call's results replace them);
- the same two calls for 1,024 ``vn200`` flights (0.5 s, ``record_every`` = 100), whose
  estimated columns come stacked too;
- ``Simulator.step(1)`` and ``Simulator.step(10)`` from Python.

``PYTHONPATH=python python benches/run_batch_python_side.py [--runs 7]``
"""

from __future__ import annotations

import argparse
import statistics
import time
import timeit
from collections.abc import Callable

import wingslevel as wl
from wingslevel import _core


def fleet(n: int, sensors: str) -> list[wl.Simulator]:
    air = wl.Aircraft.preset("aerosonde")
    return [
        wl.Simulator(
            air,
            wl.autopilots.ratc(),
            wl.plans.circle(turns=None),
            wl.Wind(steady_ned=(0.0, 3.0, 0.0), gusts="light", seed=i),
            0.01,
            sensors=sensors,
        )
        for i in range(n)
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    cases: list[tuple[str, list[wl.Simulator], float, int]] = [
        ("4,096 ideal, 1 s, record_every=10", fleet(4096, "ideal"), 1.0, 10),
        ("1,024 vn200, 0.5 s, record_every=100", fleet(1024, "vn200"), 0.5, 100),
    ]
    times: dict[str, list[float]] = {}

    def timed(name: str, f: Callable[[], object]) -> object:
        t0 = time.perf_counter()
        out = f()
        times.setdefault(name, []).append(time.perf_counter() - t0)
        return out

    for _, sims, _, _ in cases:  # past the start-up (the turn onto the circle)
        wl.run_batch(sims, 2.0, False, 100)
    kept: dict[str, object] = {}
    for _ in range(args.runs):
        for label, sims, dur, every in cases:
            cores = [s._core for s in sims]
            out = timed(
                f"{label}: _core.run_batch_stacked",
                lambda cores=cores, dur=dur, every=every: _core.run_batch_stacked(
                    cores, dur, False, every
                ),
            )
            del out
            res = timed(
                f"{label}: wl.run_batch",
                lambda sims=sims, dur=dur, every=every: wl.run_batch(sims, dur, False, every),
            )
            # (the popped list is dropped inside the timed call)
            timed(
                f"{label}: freeing the previous results",
                lambda label=label: kept.pop(label, None) and None,
            )
            kept[label] = res
            del res
    for name, ts in times.items():
        print(f"{name:70s} {statistics.median(ts) * 1e3:8.2f} ms")
    sim = fleet(1, "ideal")[0]
    for n in (1, 10):
        reps = 5000
        t = timeit.timeit(lambda n=n: sim.step(n), number=reps) / reps
        print(f"{f'Simulator.step({n})':70s} {t * 1e6:8.2f} us")


if __name__ == "__main__":
    main()
