"""The Python-side speed aims of issue 11, measured in one process (a script, not a test).

Each figure is the median of ``--runs`` timed calls, alternated round-robin so that all
see the same machine load; the open-loop batch from Python (``Dynamics.step_batch`` in
place, 4,096 aircraft) is measured in the same rounds as the in-process baseline, and
every figure is also given as a ratio to it. The load average is printed before and after.

- closed-loop batch: ``wl.run_batch`` of 4,096 distinct gusty simulators (3 m/s wind plus
  light gusts, own seeds; RATC on an endless circle; ideal sensors), flown 1 s (100 steps)
  further per call, ``record_every`` = 10 and 100;
- the estimator's cost: the same batch (``record_every`` = 100) flown on the ``vn200`` and
  ``hobby`` sensor presets (``wl.Sensors`` presets, the chapter-8 estimator), as a ratio to
  ideal sensors;
- the native vector env: ``ImageSurveyVectorEnv(4096)`` (decimation 2, the default;
  ``assisted`` actions, zeros), 20 ``step`` calls back to back as a rollout makes them,
  and one ``step`` alone right after the other cases (cold: the processor has run other
  work or idled, its caches hold other data; measured at about twice the back-to-back
  cost per step);
- a 10-minute flight from Python, every step recorded (``Simulator.run(600)``, 60,000
  steps).

``PYTHONPATH=python python benches/issue11_aims.py [--runs 7]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable

import numpy as np
import wingslevel as wl

N = 4096
DT = 0.01
BATCH_S = 1.0
ROLLOUT = 20


def load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def timed(f: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    air = wl.Aircraft.preset("aerosonde")
    print(f"wingslevel from {wl.__file__}; load before: {load()}")

    # Open-loop batch from Python: the in-process baseline.
    dyn = wl.Dynamics(air, DT)
    t = wl.trim(air, 25.0)
    states = np.tile(np.asarray(t.state), (N, 1))
    states[:, 0] = np.arange(N)
    inputs = np.tile(np.asarray(t.inputs), (N, 1))
    winds = np.tile([0.0, 3.0, 0.0], (N, 1))
    buf = states.copy()
    open_reps = 20

    def open_loop() -> None:
        buf[:] = states
        for _ in range(open_reps):
            dyn.step_batch(buf, inputs, winds, inplace=True)

    def sims(sensors: str) -> list[wl.Simulator]:
        return [
            wl.Simulator(
                air,
                wl.autopilots.ratc(),
                wl.plans.circle(turns=None),
                wl.Wind(steady_ned=(0.0, 3.0, 0.0), gusts="light", seed=i),
                DT,
                sensors=sensors,
            )
            for i in range(N)
        ]

    fleets = {s: sims(s) for s in ("ideal", "vn200", "hobby")}
    for fleet in fleets.values():  # past the start-up (turn onto the circle)
        wl.run_batch(fleet, 5.0, False, 500)

    venv = wl.envs.ImageSurveyVectorEnv(N, plan=wl.plans.circle(turns=None))
    venv.reset(seed=0)
    actions = np.zeros(venv.action_space.shape)
    venv.step(actions)

    def rollout() -> None:
        for _ in range(ROLLOUT):
            venv.step(actions)

    flight = wl.Simulator(air, wl.autopilots.ratc(), wl.plans.circle(turns=None), None, DT)

    def fly() -> None:
        flight.reset()
        r = flight.run(600.0)
        assert r.t.shape == (60_000,)

    cases: dict[str, tuple[Callable[[], object], float]] = {
        # name: (call, aircraft- or env-steps per call)
        "open-loop step_batch 4096 (baseline)": (open_loop, open_reps * N),
        **{
            f"run_batch 4096 gusty {suite}, record_every={every}": (
                lambda suite=suite, every=every: wl.run_batch(fleets[suite], BATCH_S, False, every),
                N * 100,
            )
            for suite, every in [("ideal", 10), ("ideal", 100), ("vn200", 100), ("hobby", 100)]
        },
        "vector env 4096, decimation 2, one step cold": (lambda: venv.step(actions), N),
        "vector env 4096, decimation 2, 20 steps": (rollout, ROLLOUT * N),
        "10-minute flight, every step recorded": (fly, 60_000),
    }
    times: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(args.runs):
        for k, (f, _n) in cases.items():
            times[k].append(timed(f))
    print(f"load after: {load()}; medians of {args.runs} alternated runs")
    base_name = "open-loop step_batch 4096 (baseline)"
    base_rate = cases[base_name][1] / statistics.median(times[base_name])
    ideal = statistics.median(times["run_batch 4096 gusty ideal, record_every=100"])
    for k, (_f, n) in cases.items():
        med = statistics.median(times[k])
        rate = n / med
        line = f"{k:48s} {med * 1e3:9.2f} ms/call  {rate / 1e6:7.2f} M/s  {rate / base_rate:5.2f}x base"
        if "vn200" in k or "hobby" in k:
            line += f"  {med / ideal:5.2f}x ideal"
        print(line)


if __name__ == "__main__":
    main()
