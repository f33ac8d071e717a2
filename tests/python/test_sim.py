# The simulator and the loop from Python: a task's world resets reproducibly, steps, renders; a short run.
import json
import pathlib

import numpy as np
import pytest

import rekep


@pytest.fixture(scope="module")
def env():
    return rekep.Env("pen")


def test_reset_step_observe_capture(env):
    env.reset(seed=3)
    first = env.observe()
    env.reset(seed=3)
    again = env.observe()
    np.testing.assert_array_equal(first["keypoints"], again["keypoints"])
    settled = env.time  # reset lets the scene settle
    assert settled < 1.0 and env.num_arms == 1
    start = first["arms"][0]["ee_pose"]
    target = start.copy()
    target[2] += 0.05
    report = env.step(target, precise=True)
    assert report["reached"], report["message"]
    now = env.observe()["arms"][0]["ee_pose"]
    assert now[2] == pytest.approx(start[2] + 0.05, abs=0.03)
    assert env.time > settled
    frames = env.capture()
    assert frames and frames[0]["rgb"].dtype == np.uint8 and frames[0]["rgb"].shape[2] == 3
    assert frames[0]["depth"].shape == frames[0]["rgb"].shape[:2]
    assert frames[0]["rgb"].std() > 0  # a rendered scene, not a blank image
    with pytest.raises(ValueError, match="gripper: expected"):
        env.step(target, gripper="shut")


def test_criterion_reports_each_measured_value_against_its_limit(env):
    # At reset the pen lies on the table: not upright in the holder, and each failed limit is one the report names.
    env.reset(seed=0)
    report = env.check_success()
    assert not report["success"]
    cond = report["conditions"][0]
    assert cond["limits"]["tilt_deg"] == {"max": pytest.approx(15.0)}  # tasks/pen/task.yaml: max_tilt_deg 15
    assert cond["measured"]["tilt_deg"] > 15.0 and "tilted" in cond["message"]
    assert cond["limits"]["held"] == {"max": 0.0} and cond["measured"]["held"] == 0.0  # released: true


def test_unknown_task_names_the_places_searched():
    with pytest.raises(ValueError, match="task 'no_such_task' not found"):
        rekep.Env("no_such_task")


def test_a_short_run_writes_its_summary(tmp_path):
    config = tmp_path / "short.yaml"
    config.write_text("main:\n  max_iterations: 2\n")
    s = rekep.run_trial("pen", config_file=str(config), out=str(tmp_path / "run"))
    assert s["iterations"] <= 2 and s["stages_visited"][0] == 1
    on_disk = json.loads((pathlib.Path(s["out"]) / "summary.json").read_text())
    assert on_disk["iterations"] == s["iterations"]
