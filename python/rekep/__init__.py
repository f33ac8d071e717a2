"""ReKep (Relational Keypoint Constraints) in C++, from Python: docs/python.md.

- the constraint language: ``load_program``, ``parse_answer``, ``Program``, ``Constraint`` (value and gradient
  on NumPy arrays), ``LangError`` (a ValueError whose text and ``.diagnostics`` give file:line:col);
- the solvers with the reference's call signatures: ``SubgoalSolver``, ``PathSolver``, and
  ``load_functions_from_txt`` (the reference's loader of ``stage{k}_{subgoal|path}_constraints.txt``);
- the simulator and the loop: ``Env`` (a task's MuJoCo world: reset, step, observe, capture), ``run_trial``.
"""
import os as _os
import tempfile as _tempfile

from . import _core
from ._core import (  # noqa: F401  (the public names)
    ConfigError,
    Constraint,
    Env,
    LangError,
    ModelError,
    PathSolver,
    Program,
    Stage,
    SubgoalSolver,
    TaskError,
    __version__,
    add_data_root,
    data_roots,
    load_program,
    parse_answer,
)
from .reference import load_functions_from_txt  # noqa: F401

# An installed package finds its data (models/, tasks/, configs/) in <prefix>/share/rekep beside it; a build
# tree's module falls back to the source tree (robot/data_path.hpp).
_data = _os.path.normpath(_os.path.join(_os.path.dirname(_os.path.abspath(__file__)), _core._data_relative))
if _os.path.isdir(_data):
    add_data_root(_data)


def run_trial(task="pen", program="", config_file="", seed=None, out=None, video=False, disturb=False,
              disturb_stage=0, quiet=True):
    """One closed-loop run, as ``rekep run``: returns the summary (dict: success, completed, failure,
    stages_visited, iterations, wall_s, sim_s, planning_ms_p50, …). program: an answer file or cached folder
    (default: the task's cached program). out: the run folder (log.jsonl, summary.json, …); default a new
    temporary folder, whose path is the summary's ``"out"``."""
    if out is None:
        out = _tempfile.mkdtemp(prefix="rekep_run_")
    summary = _core._run_trial(task, str(program), str(config_file), seed, str(out), video, disturb,
                               disturb_stage, quiet)
    summary["out"] = str(out)
    return summary
