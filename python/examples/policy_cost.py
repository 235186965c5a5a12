"""What a policy written in Python costs against the built-in one, on fig3's job.

Runs fig3's demand schedule (20 runs × 3000 steps, 20 robots) with History1 alone, once with
the built-in and once with the Python History1 of history1.py, which decides the same; then
the whole fig3 job with the Python History1 in place of the built-in one. Prints the best of
``--repeat`` wall-clock times for 1 and 2 threads and the cost of one Python decision.

    python python/examples/policy_cost.py --repeat 3
"""

import argparse
import pathlib
import sys
import time
from typing import Callable, TypeVar, Union

import forage

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from history1 import History1  # noqa: E402

HISTORY1_ALONE = """
name = "fig3-history1"
runs = 20
[[phase]]
steps = 1000
red_fraction = 0.3
[[phase]]
steps = 1000
red_fraction = 0.8
[[phase]]
steps = 1000
red_fraction = 0.5
[[variant]]
name = "History1"
policy = "history1"
"""


T = TypeVar("T")


def best_of(repeat: int, job: Callable[[], T]) -> tuple[float, T]:
    times: list[float] = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = job()
        times.append(time.perf_counter() - start)
    return min(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    alone = forage.Scenario(HISTORY1_ALONE)
    print(f"{'job':<34} {'threads':>7} {'built-in s':>10} {'Python s':>9} {'ratio':>6} {'µs/decision':>12}")
    jobs: list[tuple[str, Union[forage.Scenario, str]]] = [("fig3, History1 alone", alone), ("fig3, all three variants", "fig3")]
    for name, scenario in jobs:
        for threads in (1, 2):
            builtin_s, builtin = best_of(args.repeat, lambda: forage.run(scenario, threads=threads))
            python_s, python = best_of(
                args.repeat, lambda: forage.run(scenario, threads=threads, policies={"History1": History1()})
            )
            assert python.summary_json == builtin.summary_json, "the Python History1 must decide as the built-in"
            history1 = [v for v in python.summary["variants"] if v["name"] == "History1"][0]
            decisions = history1["total"]["decisions"]["mean"] * python.scenario.runs
            per_decision_us = (python_s - builtin_s) / decisions * 1e6
            print(
                f"{name:<34} {threads:>7} {builtin_s:>10.2f} {python_s:>9.2f} "
                f"{python_s / builtin_s:>5.2f}× {per_decision_us:>12.2f}"
            )


if __name__ == "__main__":
    main()
