"""Check a constraint program and evaluate each constraint with its gradient on NumPy arrays.
    python3 check_program.py [ANSWER_OR_FOLDER]   (default: the installed pen task's cached program)"""
import os
import sys

import numpy as np

import rekep

path = sys.argv[1] if len(sys.argv) > 1 else next(
    os.path.join(r, "tasks", "pen", "program.md") for r in rekep.data_roots()
    if os.path.isfile(os.path.join(r, "tasks", "pen", "program.md")))
try:
    program = rekep.load_program(path)
except rekep.LangError as e:  # str(e): every diagnostic as file:line:col: error: ...
    sys.exit(str(e))
print(f"{path}: {program.num_stages} stages, {program.num_keypoints} keypoints")
ee = np.array([0.0, 0.0, 0.1])
keypoints = np.outer(np.arange(program.num_keypoints), [0.05, 0.0, 0.0])
for c in program.constraints():
    value, d_ee, d_kp = c.value_and_grad(ee, keypoints)
    print(f"  {c.name} ({os.path.basename(c.file)}:{c.line}) = {value:.4f}, d/d ee = {np.round(d_ee, 4)}")

try:
    rekep.parse_answer("num_stages = 1\n", file="broken.md")
except rekep.LangError as e:
    print(f"a broken answer is reported at {e.file}:{e.line}:{e.column}")
