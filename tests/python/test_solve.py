# The reference's solver classes through Python on the frozen pen problems (tests/data/solve/pen-problems):
# the same objective as `rekep bench solve --problems` on the same inputs (within 1e-9, the default seed),
# and the binding's overhead (the whole Python call beside the C++ solve's own wall time).
import json
import os
import subprocess

import numpy as np
import pytest

import rekep
from conftest import PEN_PROBLEMS


@pytest.fixture(scope="module")
def bench():
    exe = os.environ.get("REKEP_EXE")
    if not exe:
        pytest.fail("REKEP_EXE (the rekep executable) is not set: run these tests through ctest")
    out = subprocess.run([exe, "bench", "solve", "--problems", str(PEN_PROBLEMS), "--repeat", "1", "--json"],
                         check=True, capture_output=True, text=True).stdout
    figures = json.loads(out)
    return figures.get("figures", figures)


def solvers(root, **kw):
    base = np.array(root["robot"]["base_pose"])
    args = dict(robot_base=base, **kw)
    return (rekep.SubgoalSolver(root["bounds_min"], root["bounds_max"], **args),
            rekep.PathSolver(root["bounds_min"], root["bounds_max"], **args))


def test_pen_stages_match_the_cpp_bench(pen_problems, bench):
    root, cases = pen_problems
    program = rekep.load_program(str(PEN_PROBLEMS / "program.md"), keypoints=len(cases["stage1"]["held"]))
    lines = ["case    python_call_ms  cpp_solve_ms  overhead_ms  objective"]
    for name, c in cases.items():
        sub, path = solvers(root)
        goal = program.subgoal_constraints(c["stage"])
        along = program.path_constraints(c["stage"])
        pose, info = sub.solve(c["ee_pose"], c["keypoints"], c["keypoint_movable_mask"], goal, along,
                               c["sdf_voxels"], c["collision_points"], c["is_grasp_stage"], c["initial_joint_pos"],
                               True, held=c["held"])
        want = bench[name]
        assert info["objective"] == pytest.approx(want["objective"], abs=1e-9), name
        assert info["feasible"] == want["feasible"], (name, info["reason"])
        np.testing.assert_allclose(pose, want["subgoal_pose7"], atol=1e-9)
        poses, pinfo = path.solve(c["ee_pose"], pose, c["keypoints"], c["keypoint_movable_mask"], along,
                                  c["sdf_voxels"], c["collision_points"], c["initial_joint_pos"], True, held=c["held"])
        assert pinfo["objective"] == pytest.approx(want["path_objective"], abs=1e-9), name
        assert poses.shape == (want["path_control_poses"] - 1, 7)
        np.testing.assert_allclose(poses[-1], pose, atol=1e-12)  # the reference's rows end with the goal
        lines.append(f"{name:7s} {info['call_ms']:14.2f} {info['solve_ms']:13.2f} "
                     f"{info['call_ms'] - info['solve_ms']:12.3f}  {info['objective']:.6f}")
    print("\n" + "\n".join(lines))


def test_python_callables_as_constraints_and_ik(pen_problems):
    # The reference's own functions (Python lambdas) and a Python IK for another robot; here the same
    # function as stage 1's compiled one, so the answer must agree with the compiled solve.
    root, cases = pen_problems
    c = cases["stage1"]
    calls = []

    def reach(end_effector, keypoints):
        return float(np.linalg.norm(end_effector - keypoints[1]))

    def ik(target_pose7, seed):
        calls.append(1)
        return (bool(np.linalg.norm(target_pose7[:3] - np.array(root["robot"]["base_pose"])[:3, 3]) < 0.85), 1, seed)

    program = rekep.load_program(str(PEN_PROBLEMS / "program.md"), keypoints=len(c["held"]))
    args = (c["ee_pose"], c["keypoints"], c["keypoint_movable_mask"])
    rest = (c["sdf_voxels"], c["collision_points"], c["is_grasp_stage"], c["initial_joint_pos"], True)
    compiled, _ = solvers(root, ik=None)
    pose_c, info_c = compiled.solve(*args, program.subgoal_constraints(1), [], *rest)
    python, _ = solvers(root, ik=None)
    pose_p, info_p = python.solve(*args, [reach], [], *rest)
    assert info_p["objective"] == pytest.approx(info_c["objective"], abs=1e-4)
    np.testing.assert_allclose(pose_p[:3], pose_c[:3], atol=5e-3)
    robot, _ = solvers(root, ik=ik, reset_joint_pos=c["initial_joint_pos"])
    _, info_r = robot.solve(*args, [reach], [], *rest)
    assert calls and info_r["cost"]["ik_success"]


def test_bad_arguments_name_themselves(pen_problems):
    root, cases = pen_problems
    c = cases["stage1"]
    sub, _ = solvers(root)
    with pytest.raises(ValueError, match="keypoint_movable_mask: expected 8 flags"):
        sub.solve(c["ee_pose"], c["keypoints"], c["keypoint_movable_mask"][:3], [], [], None, c["collision_points"],
                  False, c["initial_joint_pos"], True)
    with pytest.raises(ValueError, match=r"sdf_voxels: expected shape \(n, n, n\)"):
        sub.solve(c["ee_pose"], c["keypoints"], c["keypoint_movable_mask"], [], [], np.zeros((3, 3)),
                  c["collision_points"], False, c["initial_joint_pos"], True)
    with pytest.raises(ValueError, match="ik: expected"):
        rekep.SubgoalSolver(root["bounds_min"], root["bounds_max"], ik="ur5")
