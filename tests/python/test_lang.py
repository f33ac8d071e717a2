# The language from Python: programs load, errors carry file:line:col, values and gradients match NumPy.
import numpy as np
import pytest

import rekep

ANSWER = '''```python
num_stages = 2
grasp_keypoints = [1, -1]
release_keypoints = [-1, 1]

def stage1_subgoal_constraint1(end_effector, keypoints):
    """Reach keypoint 1."""
    return np.linalg.norm(end_effector - keypoints[1])

def stage2_subgoal_constraint1(end_effector, keypoints):
    offset = keypoints[0] + np.array([0.0, 0.0, 0.1])
    return np.linalg.norm(keypoints[1] - offset) - 0.01

def stage2_path_constraint1(end_effector, keypoints):
    v = keypoints[2] - keypoints[1]
    return np.dot(v, np.array([0, 0, 1])) * np.abs(v[0]) - get_grasping_cost_by_keypoint_idx(1)
```'''


def numpy_value(name, ee, kp, held):
    if name == "stage1_subgoal_constraint1":
        return np.linalg.norm(ee - kp[1])
    if name == "stage2_subgoal_constraint1":
        return np.linalg.norm(kp[1] - (kp[0] + np.array([0.0, 0.0, 0.1]))) - 0.01
    v = kp[2] - kp[1]
    return np.dot(v, np.array([0, 0, 1])) * np.abs(v[0]) - (0.0 if held[1] else 1.0)


def numeric_gradient(f, x, h=1e-6):
    g = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        d = np.zeros_like(x)
        d[i] = h
        g[i] = (f(x + d) - f(x - d)) / (2 * h)
    return g


def test_program_structure():
    p = rekep.parse_answer(ANSWER, keypoints=3, file="mine.md")
    assert (p.num_stages, p.num_arms, p.num_keypoints) == (2, 1, 3)
    assert [c.name for c in p.subgoal_constraints(2)] == ["stage2_subgoal_constraint1"]
    assert [c.name for c in p.path_constraints(2)] == ["stage2_path_constraint1"]
    assert p.stage(1).grasp_keypoint == 1 and p.stage(2).release_keypoint == 1
    first = p.constraints()[0]
    assert (first.file, first.line, first.docstring) == ("mine.md", 6, "Reach keypoint 1.")


@pytest.mark.parametrize("held", [[False, False, False], [False, True, False]])
def test_values_and_gradients_match_numpy(held):
    rng = np.random.default_rng(7)
    p = rekep.parse_answer(ANSWER, keypoints=3)
    for c in p.constraints():
        for _ in range(5):
            ee, kp = rng.normal(size=3), rng.normal(size=(3, 3))
            value, d_ee, d_kp = c.value_and_grad(ee, kp, held=held)
            assert value == pytest.approx(numpy_value(c.name, ee, kp, held), abs=1e-12)
            assert c(ee, kp, held=held) == value
            np.testing.assert_allclose(d_ee, numeric_gradient(lambda e: numpy_value(c.name, e, kp, held), ee), atol=1e-6)
            np.testing.assert_allclose(d_kp, numeric_gradient(lambda k: numpy_value(c.name, ee, k, held), kp), atol=1e-6)


def test_errors_are_exceptions_with_file_line_column():
    bad = ANSWER.replace("np.linalg.norm(end_effector - keypoints[1])", "np.linalg.norm(end_effector - keypoints[9])")
    with pytest.raises(rekep.LangError) as e:
        rekep.parse_answer(bad, keypoints=3, file="bad.md")
    assert isinstance(e.value, ValueError)
    assert (e.value.file, e.value.line) == ("bad.md", 8)
    assert e.value.column > 0
    assert str(e.value).startswith(f"bad.md:8:{e.value.column}: error")
    assert e.value.diagnostics[0]["function"] == "stage1_subgoal_constraint1"


def test_shapes_are_checked_by_name():
    c = rekep.parse_answer(ANSWER, keypoints=3).constraints()[0]
    with pytest.raises(ValueError, match=r"keypoints: expected 3 rows"):
        c(np.zeros(3), np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"end_effector: expected shape \(3,\)"):
        c(np.zeros(2), np.zeros((3, 3)))


def test_reference_folder_and_its_loader(tmp_path):
    ref = pytest.importorskip("conftest").DATA / "pen-reference-folder"
    program = rekep.load_program(str(ref))
    subgoal = rekep.load_functions_from_txt(str(ref / "stage1_subgoal_constraints.txt"), None)
    assert [c.name for c in subgoal] == [c.name for c in program.subgoal_constraints(1)]
    assert rekep.load_functions_from_txt(str(ref / "stage9_path_constraints.txt")) == []
    other = tmp_path / "constraints.txt"
    other.write_text("x = 1\n")
    with pytest.raises(ValueError, match="expected a file named"):
        rekep.load_functions_from_txt(str(other))
