"""The Python package against the command line: same numbers, same columns, same errors.

The CLI is ``FORAGE_BIN`` (default ``target/release/forage`` at the repository's root), built
with the ``parquet`` feature; CI's is ``target/debug/forage``. The package is installed with its
extras ``pandas`` and ``polars``.
"""

import json
import os
import pathlib
import signal
import subprocess
import sys
import time
import traceback

import pandas as pd
import polars as pl
import pytest

import forage

ROOT = pathlib.Path(__file__).resolve().parents[2]
FORAGE = os.environ.get("FORAGE_BIN", str(ROOT / "target" / "release" / "forage"))
sys.path.insert(0, str(ROOT / "python" / "examples"))

from history1 import History1  # noqa: E402


def cli(*args, cwd=None):
    done = subprocess.run([FORAGE, *args], capture_output=True, text=True, cwd=cwd)
    return done


def cli_job(tmp_path, scenario, *args):
    out = tmp_path / "cli"
    done = cli("run", scenario, *args, "--out", str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    return out


def read_csv_as(path, table):
    """A CSV file of the CLI read with the Arrow table's own types, so values compare exactly."""
    frame = pl.DataFrame(table)
    return pl.read_csv(path, schema=frame.schema), frame


@pytest.fixture(scope="module")
def fig3():
    return forage.run("fig3", runs=2, seed=1)


def test_fig3_equals_the_cli_byte_for_byte(tmp_path, fig3):
    out = cli_job(tmp_path, "fig3", "--runs", "2", "--seed", "1")
    assert fig3.summary_json == (out / "summary.json").read_text()
    for name, table in [("timeseries", fig3.timeseries), ("robots", fig3.robots), ("phases", fig3.phases)]:
        from_csv, from_arrow = read_csv_as(out / f"{name}.csv", table)
        assert from_csv.columns == from_arrow.columns
        assert from_csv.equals(from_arrow), name
    assert fig3.scenario.to_toml() == (out / "scenario.toml").read_text()


def test_the_arrow_tables_have_the_csv_columns_and_types(tmp_path, fig3):
    out = cli_job(tmp_path, "fig3", "--runs", "1")
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    ts = pl.DataFrame(fig3.timeseries)
    assert ts.columns == header
    assert fig3.timeseries.column_names == header
    assert ts.height == fig3.timeseries.num_rows == 3 * 2 * 3001
    assert ts.schema["variant"] == pl.String
    assert ts.schema["run"] == pl.UInt64
    assert ts.schema["step"] == pl.UInt64
    assert ts.schema["red_robots"] == pl.UInt32
    assert ts.schema["foraged_red"] == pl.UInt64
    assert ts.schema["red_puck_fraction"] == pl.Float64
    robots = pl.DataFrame(fig3.robots)
    assert robots.columns == (out / "robots.csv").read_text().splitlines()[0].split(",")
    assert robots.schema["robot"] == pl.UInt64
    assert robots.schema["theta_red"] == pl.Float64
    assert robots.height == 3 * 2 * 20
    # Every call exports a fresh stream: the table can be read again.
    assert pl.DataFrame(fig3.timeseries).equals(ts)


def test_to_pandas_needs_no_pyarrow_and_holds_the_same_values(fig3):
    frame = fig3.timeseries.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    ts = pl.DataFrame(fig3.timeseries)
    assert list(frame.columns) == ts.columns
    assert str(frame["red_robots"].dtype) == "uint32"
    assert str(frame["red_puck_fraction"].dtype) == "float64"
    for column in ["run", "step", "red_robots", "foraged_green", "red_puck_fraction"]:
        assert frame[column].tolist() == ts[column].to_list(), column
    assert frame["variant"].tolist() == ts["variant"].to_list()


def test_the_summary_is_summary_json_as_dicts(fig3):
    assert fig3.summary == json.loads(fig3.summary_json)
    variant = fig3.summary["variants"][0]
    assert variant["name"] == "History1"
    assert variant["total"]["switches"]["mean"] > 0
    assert len(variant["phases"]) == 3


SWEEP = """
name = "small-sweep"
runs = 2
[world]
robots = 10
pucks = 25
arena_area_m2 = 157.5
[[phase]]
steps = 300
red_fraction = 0.3
[[variant]]
policy = "history1"
[[variant]]
policy = "history2"
[sweep]
key = "history_length"
label = "L"
values = [2, 10, 20]
"""


def test_a_sweep_matches_the_cli_and_groups_in_polars(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP)
    result = forage.run(path)
    out = cli_job(tmp_path, str(path))
    assert result.summary_json == (out / "summary.json").read_text()
    from_csv, from_arrow = read_csv_as(out / "timeseries.csv", result.timeseries)
    assert from_csv.equals(from_arrow)
    last = (
        from_arrow.filter(pl.col("step") == 300)
        .group_by("base_variant", "sweep_value")
        .agg(pl.col("foraged_red").mean())
        .sort("base_variant", "sweep_value")
    )
    assert last.height == 6
    assert sorted(set(last["sweep_value"])) == ["10", "2", "20"]
    # A sweep from a dict with the same structure runs the same job.
    as_dict = forage.run(
        {
            "name": "small-sweep",
            "runs": 2,
            "world": {"robots": 10, "pucks": 25, "arena_area_m2": 157.5},
            "phase": [{"steps": 300, "red_fraction": 0.3}],
            "variant": [{"policy": "history1"}, {"policy": "history2"}],
            "sweep": {"key": "history_length", "label": "L", "values": [2, 10, 20]},
        }
    )
    assert as_dict.summary_json == result.summary_json


def test_a_bad_scenario_raises_with_its_line_and_key_as_the_cli_says(tmp_path):
    text = 'name = "bad"\n[world]\nrobots = 10\npukcs = 3\n'
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(forage.ScenarioError) as caught:
        forage.Scenario.load(str(path))
    error = caught.value
    assert error.line == 4
    assert error.key == "world.pukcs"
    assert "did you mean `pucks`?" in str(error)
    done = cli("run", str(path), "--quiet")
    assert done.returncode == 2
    assert str(error) in done.stderr
    with pytest.raises(forage.ScenarioError) as from_text:
        forage.run(text)
    assert from_text.value.line == 4 and from_text.value.key == "world.pukcs"
    with pytest.raises(forage.ScenarioError, match="`variant\\[0\\].history_length`"):
        forage.run({"variant": [{"policy": "history1", "history_length": 0}]})
    with pytest.raises(forage.ScenarioError, match="no built-in scenario is named `fig33`"):
        forage.run("fig33")
    assert isinstance(error, ValueError)


def test_a_file_that_is_not_utf8_is_placed_at_its_first_bad_byte_as_the_cli_places_it(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(b"runs = 2\n# caf\xe9\n")
    with pytest.raises(forage.ScenarioError) as caught:
        forage.Scenario.load(str(path))
    error = caught.value
    assert (error.line, error.column, error.key) == (2, 6, None)
    assert "byte 0xe9 at offset 14" in str(error) and "not UTF-8" in str(error)
    done = cli("run", str(path), "--quiet")
    assert done.returncode == 2
    assert str(error) in done.stderr


@pytest.mark.parametrize(
    "arguments, flag, message",
    [
        ({"runs": 0}, "--runs", "expected a whole number from 1 to 1000000, found `0`"),
        ({"runs": 1000001}, "--runs", "expected a whole number from 1 to 1000000, found `1000001`"),
        ({"threads": 0}, "--threads", "expected a whole number from 1 to 1024, found `0`"),
        ({"threads": 100000}, "--threads", "expected a whole number from 1 to 1024, found `100000`"),
        ({"seed": 2**63}, "--seed", f"expected a whole number from 0 to {2**63 - 1}, found `{2**63}`"),
    ],
)
def test_runs_seed_and_threads_have_the_clis_bounds_and_words(arguments, flag, message):
    with pytest.raises(ValueError) as caught:
        forage.run(TINY, **arguments)
    assert str(caught.value).endswith(message)
    (value,) = arguments.values()
    done = cli("run", "fig3", flag, str(value), "--quiet")
    assert done.returncode == 2
    assert message in done.stderr


def test_a_python_history1_gives_the_builtins_results_exactly():
    builtin = forage.run("fig3", runs=2, seed=3)
    python = forage.run("fig3", runs=2, seed=3, policies={"History1": History1()})
    assert python.summary_json == builtin.summary_json
    assert pl.DataFrame(python.timeseries).equals(pl.DataFrame(builtin.timeseries))
    assert pl.DataFrame(python.robots).equals(pl.DataFrame(builtin.robots))


def test_a_python_history1_matches_for_three_tasks_with_random_thresholds():
    scenario = forage.Scenario(
        """
        runs = 2
        [world]
        robots = 30
        pucks = 75
        arena_area_m2 = 472.5
        [[task]]
        name = "a"
        [[task]]
        name = "b"
        [[task]]
        name = "c"
        [[phase]]
        steps = 400
        shares = [0.5, 0.3, 0.2]
        [[variant]]
        name = "h1"
        policy = "history1"
        thresholds = "random"
        """
    )
    builtin = forage.run(scenario)
    python = forage.run(scenario, policies={"h1": History1()}, threads=1)
    assert python.summary_json == builtin.summary_json


class Raises:
    def __init__(self, at_call):
        self.calls = 0
        self.at_call = at_call

    def decide(self, observation):
        self.calls += 1
        if self.calls == self.at_call:
            return observation.robot / 0
        return observation.task


def test_an_exception_in_a_python_policy_stops_the_run_and_is_raised_with_its_traceback():
    with pytest.raises(ZeroDivisionError) as caught:
        forage.run("fig3", runs=2, policies={"History2": Raises(at_call=50)})
    frames = [frame.name for frame in traceback.extract_tb(caught.value.__traceback__)]
    assert "decide" in frames


class ReturnsNonsense:
    def decide(self, observation):
        return 7


def test_a_policy_that_returns_no_task_index_is_an_error():
    with pytest.raises(ValueError, match="decide returned 7; expected a task index in 0..2"):
        forage.run("fig3", runs=1, policies={"Ratio": ReturnsNonsense()})
    with pytest.raises(ValueError, match="no variant `Nope`"):
        forage.run("fig3", runs=1, policies={"Nope": History1()})
    with pytest.raises(TypeError, match="no `decide"):
        forage.run("fig3", runs=1, policies={"Ratio": object()})


class Counting:
    """Per-robot state and the robot's random stream: decides at random, counts decisions."""

    kept = []
    counts = []

    def decide(self, observation):
        observation.state = (observation.state or 0) + 1
        Counting.counts.append(observation.state)
        Counting.kept.append(observation)
        return 0 if observation.uniform() < 0.5 else 1


def test_per_robot_state_and_random_draws_are_reproducible_and_thread_independent():
    one = forage.run("fig3", runs=2, threads=1, policies={"Ratio": Counting()})
    two = forage.run("fig3", runs=2, threads=2, policies={"Ratio": Counting()})
    assert one.summary_json == two.summary_json
    ratio = [v for v in one.summary["variants"] if v["name"] == "Ratio"][0]
    assert ratio["total"]["decisions"]["mean"] > 0
    # A robot's count goes up by one at each of its decisions, so the largest counts sum to
    # the decisions: the state was kept per robot.
    assert max(Counting.counts) > 1
    with pytest.raises(RuntimeError, match="only inside the decide call"):
        Counting.kept[0].uniform()


def test_scenarios_and_show_match_the_cli():
    names = [name for name, _ in forage.scenarios()]
    assert names[:2] == ["fig3", "fig4"] and "tasks3" in names
    assert forage.show("fig3") == cli("show", "fig3").stdout
    assert forage.Scenario.load("tasks3").tasks == ["red", "green", "blue"]


def test_parquet_from_the_cli_has_the_csv_columns_and_values(tmp_path):
    out = tmp_path / "pq"
    done = cli("run", "fig3", "--runs", "2", "--format", "csv,parquet", "--out", str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    for name in ["timeseries", "robots", "phases"]:
        from_parquet = pl.read_parquet(out / f"{name}.parquet")
        from_csv = pl.read_csv(out / f"{name}.csv", schema=from_parquet.schema)
        assert from_parquet.equals(from_csv), name
    python = forage.run("fig3", runs=2)
    assert pl.read_parquet(out / "timeseries.parquet").equals(pl.DataFrame(python.timeseries))


def test_ctrl_c_stops_a_job_with_keyboard_interrupt():
    script = (
        "import signal, sys, forage\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "print('started', flush=True)\n"
        "try:\n"
        "    forage.run('fig8', runs=500, threads=1)\n"
        "except KeyboardInterrupt as e:\n"
        "    print('interrupted:', e, flush=True)\n"
        "    sys.exit(0)\n"
        "sys.exit(1)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "started"
    # The job has 7,000 runs: it is still running when the signal comes.
    time.sleep(1.0)
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=60)
    assert child.returncode == 0, out
    assert "interrupted: the job was stopped after" in out and "nothing was kept" in out



class AlwaysFirst:
    def decide(self, observation):
        return 0


def by_name(result):
    return {v["name"]: v for v in result.summary["variants"]}


def test_a_base_variant_name_stands_for_all_its_swept_variants(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP)
    builtin = forage.run(path)
    swept = [f"history1 L={L}" for L in (2, 10, 20)]
    assert "history1" not in by_name(builtin) and set(swept) <= set(by_name(builtin))
    # "history1" (an unnamed variant is named after its policy), the base of the variants
    # "history1 L=2", "history1 L=10" and "history1 L=20", gives the Python policy to all three.
    python = forage.run(path, policies={"history1": History1()})
    assert python.summary_json == builtin.summary_json
    everyone_first = by_name(forage.run(path, policies={"history1": AlwaysFirst()}))
    for name in swept:
        assert everyone_first[name]["total"] != by_name(builtin)[name]["total"], name
    assert everyone_first["history2 L=10"] == by_name(builtin)["history2 L=10"]


def test_a_swept_variants_own_name_wins_over_its_base(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP)
    builtin = by_name(forage.run(path))
    # In either order of the keys, L=10 has its own policy and the other two the base's.
    for policies in [
        {"history1": AlwaysFirst(), "history1 L=10": History1()},
        {"history1 L=10": History1(), "history1": AlwaysFirst()},
    ]:
        mixed = by_name(forage.run(path, policies=policies))
        assert mixed["history1 L=10"] == builtin["history1 L=10"]
        assert mixed["history1 L=2"]["total"] != builtin["history1 L=2"]["total"]
        assert mixed["history1 L=20"]["total"] != builtin["history1 L=20"]["total"]


def test_an_unknown_policy_name_on_a_sweep_lists_the_variants_and_their_bases(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP)
    with pytest.raises(ValueError) as caught:
        forage.run(path, policies={"History3": History1()})
    message = str(caught.value)
    assert "no variant `History3`" in message
    assert "history1 L=2, history1 L=10, history1 L=20, history2 L=2" in message
    assert message.endswith("the base of swept variants, for all of them: history1, history2")


TINY = {"runs": 1, "phase": [{"steps": 10, "red_fraction": 0.5}]}


def run_without(modules, code):
    """`code` run in a fresh interpreter in which importing any of `modules` fails."""
    blocked = "".join(f"sys.modules[{m!r}] = None\n" for m in modules)
    script = "import sys\n" + blocked + "import forage\n" + code
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)


@pytest.mark.parametrize("missing", [["numpy"], ["pandas"], ["numpy", "pandas"]])
def test_to_pandas_without_numpy_or_pandas_names_the_extra(missing):
    done = run_without(
        missing,
        f"table = forage.run({TINY!r}).timeseries\n"
        "try:\n"
        "    table.to_pandas()\n"
        "except ImportError as e:\n"
        "    print(type(e).__name__, e.__cause__ is not None)\n"
        "    print(e)\n",
    )
    assert done.returncode == 0, done.stderr
    kind, message = done.stdout.split("\n", 1)
    # A plain ImportError, not the ModuleNotFoundError of the failed import (kept as its cause).
    assert kind == "ImportError True"
    assert message.startswith("Table.to_pandas() needs pandas and numpy, which forage does not install by itself")
    assert "pip install './python[pandas]'" in message and "pip install pandas numpy" in message
    assert f"importing {missing[0]} failed" in message


def test_to_polars_without_polars_names_the_extra():
    done = run_without(
        ["polars"],
        "try:\n"
        f"    forage.run({TINY!r}).timeseries.to_polars()\n"
        "except ImportError as e:\n"
        "    print(type(e).__name__, e)\n",
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("ImportError Table.to_polars() needs polars, which forage does not")
    assert "pip install './python[polars]'" in done.stdout


def test_the_extras_are_declared():
    from importlib import metadata

    meta = metadata.metadata("forage")
    assert sorted(meta.get_all("Provides-Extra")) == ["pandas", "polars"]
    requires = [r.replace(" ", "") for r in meta.get_all("Requires-Dist")]
    assert "pandas;extra=='pandas'" in [r.replace('"', "'") for r in requires]
    assert "numpy;extra=='pandas'" in [r.replace('"', "'") for r in requires]
    assert any(r.replace('"', "'").startswith("polars>=1;extra=='polars'") for r in requires)


EVENTS = """
name = "small-events"
runs = 2
seed = 3
[world]
robots = 20
pucks = 50
arena_area_m2 = 315.0
[[phase]]
steps = 240
red_fraction = 0.3
[[event]]
step = 60
remove = 5
select = "task:red"
[[event]]
step = 90
fail = 3
[[event]]
step = 120
add = 4
[[event]]
step = 180
restore = true
[[variant]]
policy = "history1"
[[variant]]
policy = "ratio"
"""


def test_a_scenario_with_events_gives_the_clis_new_columns_on_one_and_two_threads(tmp_path):
    path = tmp_path / "events.toml"
    path.write_text(EVENTS)
    result = forage.run(path, threads=1)
    two = forage.run(path, threads=2)
    assert two.summary_json == result.summary_json
    for name in ["timeseries", "robots", "phases"]:
        assert pl.DataFrame(getattr(two, name)).equals(pl.DataFrame(getattr(result, name))), name
    out = cli_job(tmp_path, str(path))
    assert result.summary_json == (out / "summary.json").read_text()
    tables = [("timeseries", result.timeseries), ("robots", result.robots), ("phases", result.phases)]
    for name, table in tables:
        from_csv, from_arrow = read_csv_as(out / f"{name}.csv", table)
        assert from_csv.columns == from_arrow.columns
        assert from_csv.equals(from_arrow), name
    timeseries = pl.DataFrame(result.timeseries)
    robots = pl.DataFrame(result.robots)
    assert timeseries.columns[-1] == "active_robots"
    for column in ["steps_on_red", "steps_on_green", "removed_at", "failed_at", "added_at", "restored_at", "decisions"]:
        assert column in robots.columns, column
    # 20 robots until the first event, 3 fewer for good from step 90, and the 4 added from 120.
    active = timeseries.filter(pl.col("step") == 240)["active_robots"].to_list()
    assert active == [21] * 4, active
    assert robots.filter(pl.col("added_at").is_not_null()).height == 4 * 2 * 2
    assert robots.filter(pl.col("failed_at") == 90).height == 3 * 2 * 2
