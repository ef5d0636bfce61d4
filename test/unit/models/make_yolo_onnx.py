#!/usr/bin/python3
"""Test data for opencv_yolo_detector_test (issue 18): tiny YOLO-like ONNX graphs with raw heads.

Run by the test at test time: /usr/bin/python3 make_yolo_onnx.py OUT_DIR (python3-onnx,
python3-numpy). Only ops OpenCV 4.6 DNN runs correctly (../shared/docs/perception-notes.md,
sections 2 and 5): strided Conv with constant weights, Reshape with a constant shape, Concat on a
positive axis, Sigmoid, Log; opset 11, ir_version 7.

Weights are a closed formula the C++ test evaluates too (it computes the heads in plain loops):
  level l, output channel o, input channel i, kernel row ky, column kx:
    w = 0.05 * sin(1 + 0.7 o + 1.3 i + 0.37 ky + 0.11 kx + 0.5 l)
    b = 0.1 * cos(o + l) + BIAS (BIAS: -0.5 on class / objectness channels, see below)
Every level l with stride s is one Conv, kernel s x s, stride s, 3 -> C channels.

Files written:
  yolov8_tiny.onnx      images 1x3x64x64 -> output0 1x(4*4+3)x(64+16+4); reg_max 4, 3 classes,
                        strides 8/16/32; levels Reshape(1, C, h*w) + Concat(axis 2). Logits.
  yolov8_tiny_nan.onnx  the same, then Log: negative logits become NaN.
  yolov7_tiny.onnx      images 1x3x64x64 -> p3 1x(2*(5+2))x8x8, p4 1x14x4x4 (strides 8, 16,
                        2 anchors, 2 classes), Sigmoid in the graph (probabilities).
"""

import math
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper


def weight(level, out_ch, in_ch, k):
    w = np.zeros((out_ch, in_ch, k, k), dtype=np.float64)
    for o in range(out_ch):
        for i in range(in_ch):
            for ky in range(k):
                for kx in range(k):
                    w[o, i, ky, kx] = 0.05 * math.sin(
                        1 + 0.7 * o + 1.3 * i + 0.37 * ky + 0.11 * kx + 0.5 * level)
    return w.astype(np.float32)


def bias(level, out_ch, score_channel):
    b = np.zeros(out_ch, dtype=np.float64)
    for o in range(out_ch):
        b[o] = 0.1 * math.cos(o + level) + (-0.5 if score_channel(o) else 0.0)
    return b.astype(np.float32)


def conv_level(nodes, inits, level, stride, out_ch, score_channel, out_name):
    wn, bn = f"w{level}", f"b{level}"
    inits.append(helper.make_tensor(wn, TensorProto.FLOAT, [out_ch, 3, stride, stride],
                                    weight(level, out_ch, 3, stride).flatten().tolist()))
    inits.append(helper.make_tensor(bn, TensorProto.FLOAT, [out_ch],
                                    bias(level, out_ch, score_channel).tolist()))
    nodes.append(helper.make_node("Conv", ["images", wn, bn], [out_name], name=f"conv{level}",
                                  kernel_shape=[stride, stride], strides=[stride, stride]))


def save(graph, path):
    model = helper.make_model(graph, producer_name="divnav make_yolo_onnx.py",
                              opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    onnx.save(model, path)


def yolov8(path, with_nan):
    size, reg_max, nc, strides = 64, 4, 3, [8, 16, 32]
    channels = 4 * reg_max + nc
    nodes, inits, flat = [], [], []
    for level, s in enumerate(strides):
        cells = (size // s) * (size // s)
        conv_level(nodes, inits, level, s, channels, lambda o: o >= 4 * reg_max, f"head{level}")
        shape = f"shape{level}"
        inits.append(helper.make_tensor(shape, TensorProto.INT64, [3], [1, channels, cells]))
        nodes.append(helper.make_node("Reshape", [f"head{level}", shape], [f"flat{level}"],
                                      name=f"reshape{level}"))
        flat.append(f"flat{level}")
    anchors = sum((size // s) ** 2 for s in strides)
    concat_out = "concat" if with_nan else "output0"
    nodes.append(helper.make_node("Concat", flat, [concat_out], name="concat_levels", axis=2))
    if with_nan:
        nodes.append(helper.make_node("Log", ["concat"], ["output0"], name="log"))
    graph = helper.make_graph(
        nodes, "yolov8_tiny",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, size, size])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, channels, anchors])],
        inits)
    save(graph, path)


def yolov7(path):
    size, na, nc, strides = 64, 2, 2, [8, 16]
    fields = 5 + nc
    nodes, inits, outputs = [], [], []
    for level, s in enumerate(strides):
        conv_level(nodes, inits, level, s, na * fields, lambda o: o % fields >= 4, f"raw{level}")
        name = f"p{level + 3}"
        nodes.append(helper.make_node("Sigmoid", [f"raw{level}"], [name], name=f"sigmoid{level}"))
        outputs.append(helper.make_tensor_value_info(name, TensorProto.FLOAT,
                                                     [1, na * fields, size // s, size // s]))
    graph = helper.make_graph(
        nodes, "yolov7_tiny",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, size, size])],
        outputs, inits)
    save(graph, path)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_yolo_onnx.py OUT_DIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    yolov8(os.path.join(out, "yolov8_tiny.onnx"), with_nan=False)
    yolov8(os.path.join(out, "yolov8_tiny_nan.onnx"), with_nan=True)
    yolov7(os.path.join(out, "yolov7_tiny.onnx"))


if __name__ == "__main__":
    main()
