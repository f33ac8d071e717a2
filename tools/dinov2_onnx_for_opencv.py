#!/usr/bin/env python3
"""Makes an ONNX export of DINOv2 loadable by OpenCV 4.6's dnn module (Debian 12), which rekep uses.

OpenCV 4.6 turns Mul/Add/Sub/Div by a constant of shape (D,) into a "Scale" layer along axis 1, so on a
1 x T x D token tensor it scales the wrong axis (an error when T != D, wrong numbers when T == D). PyTorch
exports LayerNorm (opset <= 16) and DINOv2's LayerScale exactly that way. This rewrites each such constant to
the full static shape of the other operand (1 x T x D), which OpenCV handles exactly. The export size must be
fixed (rekep's features.input_width/input_height); numbers are unchanged.

Usage (on your machine, after exporting, see docs/perception.md):
    python3 tools/dinov2_onnx_for_opencv.py dinov2_raw.onnx dinov2_vits14.onnx
Needs the `onnx` and `numpy` packages. rekep itself never runs Python.
"""
import sys

import numpy as np
import onnx
from onnx import numpy_helper, shape_inference


def _static_shape(value_info):
    dims = value_info.type.tensor_type.shape.dim
    shape = [d.dim_value if d.HasField("dim_value") else None for d in dims]
    return None if not shape or None in shape else shape


def broadcast_affine_constants(model):
    """Returns the number of constants rewritten; edits `model` in place."""
    inferred = shape_inference.infer_shapes(model)
    shapes = {}
    for vi in list(inferred.graph.value_info) + list(inferred.graph.input) + list(inferred.graph.output):
        shape = _static_shape(vi)
        if shape:
            shapes[vi.name] = shape
    inits = {init.name: init for init in model.graph.initializer}
    rewritten = 0
    for index, node in enumerate(model.graph.node):
        if node.op_type not in ("Mul", "Add", "Sub", "Div") or len(node.input) != 2:
            continue
        for slot in (0, 1):
            const, other = node.input[slot], node.input[1 - slot]
            if const not in inits or other not in shapes:
                continue
            arr = numpy_helper.to_array(inits[const])
            target = shapes[other]
            if arr.size == 1 or len(target) < 3 or arr.ndim >= len(target) and arr.shape == tuple(target):
                continue
            try:
                full = np.ascontiguousarray(np.broadcast_to(arr, target))
            except ValueError:
                continue
            name = f"{const}__full_{index}"
            model.graph.initializer.append(numpy_helper.from_array(full.astype(arr.dtype), name))
            node.input[slot] = name
            rewritten += 1
    used = {name for node in model.graph.node for name in node.input}
    keep = [init for init in model.graph.initializer if init.name in used]
    del model.graph.initializer[:]
    model.graph.initializer.extend(keep)
    return rewritten


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    model = onnx.load(argv[1])
    count = broadcast_affine_constants(model)
    onnx.checker.check_model(model)
    onnx.save(model, argv[2])
    print(f"{argv[2]}: {count} constants broadcast to full shape")


if __name__ == "__main__":
    main(sys.argv)
