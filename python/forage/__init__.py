"""forage from Python: run division-of-labour scenarios, get Arrow tables, write policies.

``forage.run(scenario, runs=None, seed=None, threads=None, policies=None)`` runs a job on the
same runtime as the ``forage`` command line and returns a :class:`Result` whose
``timeseries``, ``robots`` and ``phases`` are Arrow tables (the columns of the CSV files of those names,
exported through the Arrow PyCapsule interface, so ``polars.DataFrame(table)`` reads them without a
copy) and whose ``summary`` is the structure of ``summary.json``.

A scenario is a built-in name (``forage.scenarios()`` lists them), a path to a ``.toml`` file,
TOML text, a dict with the file's structure, or a :class:`Scenario`. A scenario that cannot
be run raises :class:`ScenarioError` with the command line's message.

A policy written in Python is any object with a ``decide(self, observation)`` method that
returns a task index; ``policies={"History1": MyPolicy()}`` makes it decide for that variant
(in a swept scenario, for every variant swept from ``History1``, unless one is named itself).

``Table.to_pandas()`` needs pandas and numpy (the extra ``pandas``), ``Table.to_polars()``
needs polars (the extra ``polars``): ``pip install './python[pandas,polars]'``.
"""

from ._forage import (
    Observation,
    Result,
    Scenario,
    ScenarioError,
    Table,
    __version__,
    run,
    scenarios,
    show,
)

__all__ = [
    "Observation",
    "Result",
    "Scenario",
    "ScenarioError",
    "Table",
    "__version__",
    "run",
    "scenarios",
    "show",
]
