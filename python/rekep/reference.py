"""Drop-ins for the reference implementation's helpers (huangwl18/ReKep), so its main.py changes in a few lines
(docs/python.md)."""
import json
import os
import re

from . import _core

_FILE = re.compile(r"^(?:(left|right)_)?stage(\d+)_(subgoal|path)_constraints\.txt$")


def load_functions_from_txt(txt_path, get_grasping_cost_fn=None, keypoints=None):
    """The reference's ``utils.load_functions_from_txt``: the constraints of one
    ``stage{k}_{subgoal|path}_constraints.txt`` of a reference-layout folder, compiled (no Python is executed)
    into ``rekep.Constraint`` objects that the solvers run with exact gradients and that are callable as
    ``f(end_effector, keypoints)``. ``get_grasping_cost_fn`` is accepted for the reference's signature and not
    called: the grasp state comes from the solver's ``held`` flags (default: the keypoint movable mask).
    ``keypoints``: K the functions take (default: the folder's metadata.json ``num_keypoints``). Raises
    ``rekep.LangError`` with file:line:col for a file the language does not accept."""
    del get_grasping_cost_fn
    if txt_path is None or not os.path.exists(txt_path):
        return []
    folder, name = os.path.split(os.path.abspath(txt_path))
    m = _FILE.match(name)
    if m is None:
        raise ValueError(f"{txt_path}: expected a file named [left_|right_]stage<k>_<subgoal|path>_constraints.txt "
                         "in a folder with metadata.json (the reference's layout)")
    arm = 1 if m.group(1) == "right" else 0
    stage, kind = int(m.group(2)), m.group(3)
    if keypoints is None:
        meta = os.path.join(folder, "metadata.json")
        if os.path.exists(meta):
            with open(meta) as f:
                keypoints = json.load(f).get("num_keypoints")
    program = _core.load_program(folder, keypoints)
    return (program.subgoal_constraints if kind == "subgoal" else program.path_constraints)(stage, arm)
