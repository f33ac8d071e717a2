#!/usr/bin/python3
"""Generate tests/data/lang/fixtures.json: every constraint of every good corpus answer evaluated by CPython +
NumPy (the reference's way: exec with np and the grasp helper) on seeded random inputs, with the grasp helper
seeing no keypoint held and every keypoint held. Run with Debian's /usr/bin/python3 (numpy); the output is
committed so the tests need no Python:  /usr/bin/python3 tests/data/lang/make_fixtures.py
"""
import json
import math
import os
import re
import warnings

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
GOOD = os.path.join(HERE, "corpus", "good")
NAME = re.compile(r"^(left_|right_)?stage[0-9]+_(subgoal|path)_constraint[0-9]*$")
INPUTS_PER_FILE = 4


def extract_code(text):
    """The ```python block defining num_stages (or the only block), else the whole text (as rekep does)."""
    blocks = re.findall(r"^[ \t]*```([^\n]*)\n(.*?)^[ \t]*```", text, flags=re.S | re.M)
    if not blocks:
        return text
    with_stages = [code for _, code in blocks if "num_stages" in code]
    if with_stages:
        return with_stages[0]
    return blocks[0][1]


def number(v):
    v = float(v)
    if math.isnan(v):
        return None
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return v


def main():
    out = {}
    for idx, name in enumerate(sorted(os.listdir(GOOD))):
        text = open(os.path.join(GOOD, name)).read()
        k = int(re.search(r"keypoints:\s*([0-9]+)", text).group(1))
        code = extract_code(text)
        rng = np.random.default_rng(1000 + idx)
        inputs = []
        for _ in range(INPUTS_PER_FILE):
            ee = rng.uniform(-0.5, 0.5, size=3)
            kp = rng.uniform(-0.5, 0.5, size=(k, 3))
            inputs.append({"end_effector": ee.tolist(), "keypoints": kp.tolist()})
        values = {}
        for mode in ("none", "all"):
            held = mode == "all"
            env = {"np": np, "get_grasping_cost_by_keypoint_idx": lambda i, held=held: 0 if held else 1}
            exec(compile(code, name, "exec"), env)
            fns = [n for n, f in env.items() if NAME.match(n) and callable(f)]
            values[mode] = {}
            for fn in fns:
                vals = []
                for inp in inputs:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        v = env[fn](np.array(inp["end_effector"]), np.array(inp["keypoints"]))
                    vals.append(number(v))
                values[mode][fn] = vals
        out[name] = {"keypoints": k, "inputs": inputs, "values": values}
    with open(os.path.join(HERE, "fixtures.json"), "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
        f.write("\n")
    print("wrote", sum(len(v["values"]["none"]) for v in out.values()), "functions from", len(out), "answers")


if __name__ == "__main__":
    main()
