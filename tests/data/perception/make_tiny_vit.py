#!/usr/bin/python3
"""Generates tiny_vit_raw.onnx, a DINOv2-shaped ViT with random weights (patch 14, dim 12, 3 heads, 1 block, a class
token and one register) laid out as PyTorch exports it (LayerNorm affine constants of shape (D,)),
tiny_vit.onnx, the same after tools/dinov2_onnx_for_opencv.py (what a user runs), and tiny_vit_expected.txt, its patch tokens for a fixed image computed with numpy.

Run with Debian's python3 (python3-onnx 1.12, python3-numpy): /usr/bin/python3 make_tiny_vit.py
The outputs are committed; tests do not run Python. Opset 13 (LayerNorm written out), the attention scale is a
Mul after MatMul(q, kᵀ) as PyTorch exports it (the pattern OpenCV 4.6 mis-fuses unless fusion is off)."""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "tools"))
from dinov2_onnx_for_opencv import broadcast_affine_constants  # noqa: E402
H, W, P, D, HEADS, MLP = 28, 42, 14, 12, 3, 16
PH, PW = H // P, W // P
N = PH * PW
PREFIX = 2  # class token + one register
T = PREFIX + N
DH = D // HEADS
rng = np.random.default_rng(7)


def rand(*shape, scale=0.3):
    return (rng.standard_normal(shape) * scale).astype(np.float32)


w = {
    "pe_w": rand(D, 3, P, P, scale=0.05), "pe_b": rand(D), "prefix": rand(1, PREFIX, D), "pos": rand(1, T, D),
    "ln1_g": 1 + rand(D, scale=0.1), "ln1_b": rand(D, scale=0.1),
    "wq": rand(D, D), "bq": rand(D), "wk": rand(D, D), "bk": rand(D), "wv": rand(D, D), "bv": rand(D),
    "wo": rand(D, D), "bo": rand(D),
    "ln2_g": 1 + rand(D, scale=0.1), "ln2_b": rand(D, scale=0.1),
    "w1": rand(D, MLP), "b1": rand(MLP), "w2": rand(MLP, D), "b2": rand(D),
    "lnf_g": 1 + rand(D, scale=0.1), "lnf_b": rand(D, scale=0.1),
}
consts = {
    "shape_tokens": np.array([1, D, N], np.int64), "shape_heads": np.array([1, T, HEADS, DH], np.int64),
    "shape_merge": np.array([1, T, D], np.int64), "eps": np.array(1e-6, np.float32),
    "scale": np.array(DH ** -0.5, np.float32), "half": np.array(0.5, np.float32), "one": np.array(1.0, np.float32),
    "rsqrt2": np.array(1 / np.sqrt(2), np.float32),
}
nodes = []


def node(op, inputs, output, **attrs):
    nodes.append(helper.make_node(op, inputs, [output], **attrs))
    return output


def layer_norm(x, g, b, tag):
    mean = node("ReduceMean", [x], f"{tag}_mean", axes=[-1], keepdims=1)
    xc = node("Sub", [x, mean], f"{tag}_xc")
    var = node("ReduceMean", [node("Mul", [xc, xc], f"{tag}_sq")], f"{tag}_var", axes=[-1], keepdims=1)
    std = node("Sqrt", [node("Add", [var, "eps"], f"{tag}_ve")], f"{tag}_std")
    return node("Add", [node("Mul", [node("Div", [xc, std], f"{tag}_n"), g], f"{tag}_mul"), b], f"{tag}_out")


def linear(x, wn, bn, tag):
    return node("Add", [node("MatMul", [x, wn], f"{tag}_mm"), bn], f"{tag}_out")


x = node("Conv", ["image", "pe_w", "pe_b"], "patches", kernel_shape=[P, P], strides=[P, P])
x = node("Transpose", [node("Reshape", ["patches", "shape_tokens"], "flat")], "tokens", perm=[0, 2, 1])
x = node("Add", [node("Concat", ["prefix", x], "cat", axis=1), "pos"], "x0")
h = layer_norm(x, "ln1_g", "ln1_b", "ln1")
heads = {}
for name, perm in (("q", [0, 2, 1, 3]), ("k", [0, 2, 3, 1]), ("v", [0, 2, 1, 3])):
    y = node("Reshape", [linear(h, "w" + name, "b" + name, name), "shape_heads"], f"{name}_h")
    heads[name] = node("Transpose", [y], f"{name}_t", perm=perm)
s = node("Mul", [node("MatMul", [heads["q"], heads["k"]], "qk"), "scale"], "qk_scaled")
a = node("Softmax", [s], "attn", axis=-1)
o = node("Transpose", [node("MatMul", [a, heads["v"]], "av")], "av_t", perm=[0, 2, 1, 3])
o = linear(node("Reshape", [o, "shape_merge"], "merged"), "wo", "bo", "proj")
x = node("Add", [x, o], "x1")
h = linear(layer_norm(x, "ln2_g", "ln2_b", "ln2"), "w1", "b1", "fc1")
g = node("Mul", [node("Mul", [h, "half"], "gh"),
                 node("Add", [node("Erf", [node("Mul", [h, "rsqrt2"], "gs")], "ge"), "one"], "g1")], "gelu")
x = node("Add", [x, linear(g, "w2", "b2", "fc2")], "x2")
layer_norm(x, "lnf_g", "lnf_b", "lnf")
nodes[-1].output[0] = "tokens_out"

graph = helper.make_graph(
    nodes, "tiny_vit",
    [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, H, W])],
    [helper.make_tensor_value_info("tokens_out", TensorProto.FLOAT, [1, T, D])],
    [numpy_helper.from_array(v, k) for k, v in {**w, **consts}.items()])
model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)], producer_name="rekep make_tiny_vit")
onnx.checker.check_model(model)
onnx.save(model, os.path.join(HERE, "tiny_vit_raw.onnx"))
broadcast_affine_constants(model)
onnx.checker.check_model(model)
onnx.save(model, os.path.join(HERE, "tiny_vit.onnx"))

# The same network in numpy (float64) on the test image, normalised as the backend does (ImageNet mean/std).
u, v = np.meshgrid(np.arange(W), np.arange(H))
rgb = np.stack([(u * 37 + v * 11 + c * 85 + (u * v) % 7) % 256 for c in range(3)], axis=-1).astype(np.float64)
img = (rgb / 255.0 - np.array([0.485, 0.456, 0.406])) / np.array([0.229, 0.224, 0.225])
f = {k: val.astype(np.float64) for k, val in w.items()}
patches = img.reshape(PH, P, PW, P, 3).transpose(0, 2, 4, 1, 3).reshape(N, 3 * P * P)  # (c, ky, kx) order
tokens = patches @ f["pe_w"].reshape(D, -1).T + f["pe_b"]
x = np.concatenate([f["prefix"][0], tokens], axis=0) + f["pos"][0]


def ln(x, g, b):
    m = x.mean(-1, keepdims=True)
    return (x - m) / np.sqrt(((x - m) ** 2).mean(-1, keepdims=True) + 1e-6) * g + b


h = ln(x, f["ln1_g"], f["ln1_b"])
q, k, vv = ((h @ f["w" + n] + f["b" + n]).reshape(T, HEADS, DH).transpose(1, 0, 2) for n in "qkv")
s = q @ k.transpose(0, 2, 1) * DH ** -0.5
a = np.exp(s - s.max(-1, keepdims=True))
a /= a.sum(-1, keepdims=True)
o = (a @ vv).transpose(1, 0, 2).reshape(T, D) @ f["wo"] + f["bo"]
x = x + o
h = ln(x, f["ln2_g"], f["ln2_b"]) @ f["w1"] + f["b1"]
from math import erf  # noqa: E402
g = 0.5 * h * (1 + np.vectorize(erf)(h / np.sqrt(2)))
x = x + g @ f["w2"] + f["b2"]
out = ln(x, f["lnf_g"], f["lnf_b"])
with open(os.path.join(HERE, "tiny_vit_expected.txt"), "w") as fh:
    fh.write(f"# patch tokens of tiny_vit.onnx for the test image: {PH} x {PW} patches, {D} channels, row-major\n")
    fh.write(f"{PH} {PW} {D}\n")
    for row in out[PREFIX:]:
        fh.write(" ".join(f"{val:.9g}" for val in row) + "\n")
