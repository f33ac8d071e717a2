# pytest fixtures of the Python module's tests (run by ctest: tests/python/CMakeLists.txt sets PYTHONPATH to
# the build tree's python/ folder, REKEP_EXE to the rekep executable and REKEP_TEST_DATA to tests/data).
import gzip
import json
import os
import pathlib

import numpy as np
import pytest

DATA = pathlib.Path(os.environ.get("REKEP_TEST_DATA", pathlib.Path(__file__).resolve().parents[1] / "data"))
PEN_PROBLEMS = DATA / "solve" / "pen-problems"


def load_pen_problems():
    """tests/data/solve/pen-problems as the reference's solvers receive it: one dict per case with the
    solve() arguments (keypoints with the end-effector row 0, the mask, sdf_voxels on linspace(bounds))."""
    root = json.loads((PEN_PROBLEMS / "problems.json").read_text())
    objects = root.get("keypoint_objects", {})
    cases = {}
    for name, c in sorted(root["cases"].items()):
        raw = PEN_PROBLEMS / c["sdf_file"]
        data = raw.read_bytes() if raw.exists() else gzip.decompress((PEN_PROBLEMS / (c["sdf_file"] + ".gz")).read_bytes())
        sdf = np.frombuffer(data, dtype="<f8").reshape(c["sdf_shape"])
        k = len(c["keypoints_with_ee_row0"]) - 1
        grasped = set(c.get("grasped_objects", []))
        cases[name] = dict(
            stage=c.get("program_stage", c["stage"]),
            ee_pose=np.array(c["ee_pose"]),
            keypoints=np.array(c["keypoints_with_ee_row0"]),
            keypoint_movable_mask=np.array(c["keypoint_movable_mask"]),
            sdf_voxels=sdf,
            collision_points=np.array(c.get("collision_points_fps60", c.get("collision_points"))),
            is_grasp_stage=c["is_grasp_stage"],
            initial_joint_pos=np.array(c["initial_joint_pos"]),
            held=[objects.get(str(i)) in grasped for i in range(k)],
        )
    return root, cases


@pytest.fixture(scope="session")
def pen_problems():
    return load_pen_problems()
