"""fusegraph from Python: pipelines on files or numpy/pandas data, stepping, evaluate, compare,
calibrate, and the building blocks of batch runs on other engines (framework/python/README.md).

Every call into C++ releases the GIL. Configuration errors raise fusegraph.ConfigError (a
ValueError with ``file``, ``line``, ``column``, ``key`` and ``message``).
"""

from . import _core
from ._core import __version__
from ._core import (
    ConfigError,
    calibrate_log,
    calibrate_report,
    calibration_job,
    compare_pipeline_names,
    compare_report,
    compare_run,
    find_recordings,
)
from .batch import calibrate, compare, evaluate, plugins
from .pipeline import Pipeline
from .tables import read_csv, run

__all__ = [
    "__version__",
    "ConfigError",
    "Pipeline",
    "calibrate",
    "calibrate_log",
    "calibrate_report",
    "calibration_job",
    "compare",
    "compare_pipeline_names",
    "compare_report",
    "compare_run",
    "evaluate",
    "find_recordings",
    "plugins",
    "read_csv",
    "run",
]
