#!/usr/bin/python3
"""Random-weight YOLOv8n-like detector with a raw head, for bench/models/bm_detector (issue 18).

  /usr/bin/python3 bench/models/make_yolo_like.py OUT_DIR   (python3-torch, python3-onnx)

Writes into OUT_DIR (an ignored build folder; never commit the models), for 320 and 640:
  yolo_like_<size>.onnx + yolo_like_<size>_opencv.yaml   ONNX opset 11 for OpenCV DNN
  yolo_like_<size>.pt   + yolo_like_<size>_torchscript.yaml   TorchScript (torch.jit.trace)
  coco80.names

The network follows YOLOv8n (width 0.25, depth 0.33: Conv-BN-SiLU, C2f, SPPF, PAN neck, decoupled
Detect head with reg_max 16 and 80 classes) and ends at the raw head 1 x 144 x A (box DFL logits
and class logits per anchor point, levels 8/16/32 concatenated): what an ultralytics export looks
like when cut before the DFL decode. C2f splits with explicit sizes as ultralytics' exporter
does (forward_split), and torch 1.13's Identity(initializer) nodes are replaced by the
initializer (opencv/opencv#22446). The class
biases start at ultralytics' bias_init (log(5 / nc / (640 / s)^2)), so, as with a trained model,
few anchors pass the score threshold and the time is the network's, not NMS on noise.
"""

import math
import os
import sys

import onnx
import torch
from torch import nn


class Conv(nn.Module):
    def __init__(self, c1, c2, k=1, s=1):
        super().__init__()
        self.conv = nn.Conv2d(c1, c2, k, s, k // 2, bias=False)
        self.bn = nn.BatchNorm2d(c2)
        self.act = nn.SiLU()

    def forward(self, x):
        return self.act(self.bn(self.conv(x)))


class Bottleneck(nn.Module):
    def __init__(self, c, shortcut=True):
        super().__init__()
        self.cv1 = Conv(c, c, 3)
        self.cv2 = Conv(c, c, 3)
        self.add = shortcut

    def forward(self, x):
        y = self.cv2(self.cv1(x))
        return x + y if self.add else y


class C2f(nn.Module):
    def __init__(self, c1, c2, n=1, shortcut=False):
        super().__init__()
        self.c = c2 // 2
        self.cv1 = Conv(c1, 2 * self.c)
        self.cv2 = Conv((2 + n) * self.c, c2)
        self.m = nn.ModuleList(Bottleneck(self.c, shortcut) for _ in range(n))

    def forward(self, x):
        # ultralytics' C2f.forward_split, which its exporter switches to for ONNX: Split with
        # explicit sizes. (chunk(2, 1) exports as Shape/Gather/Slice and OpenCV 4.6 fails on it
        # with parseBias.)
        y = list(self.cv1(x).split((self.c, self.c), 1))
        for m in self.m:
            y.append(m(y[-1]))
        return self.cv2(torch.cat(y, 1))


class SPPF(nn.Module):
    def __init__(self, c1, c2, k=5):
        super().__init__()
        c_ = c1 // 2
        self.cv1 = Conv(c1, c_)
        self.cv2 = Conv(c_ * 4, c2)
        self.m = nn.MaxPool2d(k, 1, k // 2)

    def forward(self, x):
        x = self.cv1(x)
        y1 = self.m(x)
        y2 = self.m(y1)
        return self.cv2(torch.cat((x, y1, y2, self.m(y2)), 1))


class YoloLike(nn.Module):
    def __init__(self, nc=80, reg_max=16):
        super().__init__()
        self.b0 = Conv(3, 16, 3, 2)
        self.b1 = Conv(16, 32, 3, 2)
        self.b2 = C2f(32, 32, 1, True)
        self.b3 = Conv(32, 64, 3, 2)
        self.b4 = C2f(64, 64, 2, True)
        self.b5 = Conv(64, 128, 3, 2)
        self.b6 = C2f(128, 128, 2, True)
        self.b7 = Conv(128, 256, 3, 2)
        self.b8 = C2f(256, 256, 1, True)
        self.b9 = SPPF(256, 256)
        self.up = nn.Upsample(scale_factor=2.0, mode="nearest")
        self.h12 = C2f(384, 128)
        self.h15 = C2f(192, 64)
        self.h16 = Conv(64, 64, 3, 2)
        self.h18 = C2f(192, 128)
        self.h19 = Conv(128, 128, 3, 2)
        self.h21 = C2f(384, 256)
        c2, c3 = 64, 80
        self.box = nn.ModuleList(
            nn.Sequential(Conv(c, c2, 3), Conv(c2, c2, 3), nn.Conv2d(c2, 4 * reg_max, 1))
            for c in (64, 128, 256))
        self.cls = nn.ModuleList(
            nn.Sequential(Conv(c, c3, 3), Conv(c3, c3, 3), nn.Conv2d(c3, nc, 1))
            for c in (64, 128, 256))
        for seq, s in zip(self.cls, (8, 16, 32)):
            seq[-1].bias.data[:] = math.log(5 / nc / (640 / s) ** 2)
        for seq in self.box:
            seq[-1].bias.data[:] = 1.0

    def forward(self, x):
        p3 = self.b4(self.b3(self.b2(self.b1(self.b0(x)))))
        p4 = self.b6(self.b5(p3))
        p5 = self.b9(self.b8(self.b7(p4)))
        h12 = self.h12(torch.cat((self.up(p5), p4), 1))
        h15 = self.h15(torch.cat((self.up(h12), p3), 1))
        h18 = self.h18(torch.cat((self.h16(h15), h12), 1))
        h21 = self.h21(torch.cat((self.h19(h18), p5), 1))
        outs = []
        for i, f in enumerate((h15, h18, h21)):
            y = torch.cat((self.box[i](f), self.cls[i](f)), 1)
            outs.append(y.flatten(2))
        return torch.cat(outs, 2)


def fix_identity_initializers(path):
    """Replace Identity(initializer) nodes by a copy of the initializer (opencv/opencv#22446)."""
    model = onnx.load(path)
    inits = {t.name: t for t in model.graph.initializer}
    keep = []
    for node in model.graph.node:
        if node.op_type == "Identity" and node.input[0] in inits:
            t = onnx.TensorProto()
            t.CopyFrom(inits[node.input[0]])
            t.name = node.output[0]
            model.graph.initializer.append(t)
        else:
            keep.append(node)
    del model.graph.node[:]
    model.graph.node.extend(keep)
    onnx.checker.check_model(model)
    onnx.save(model, path)


CARD = """# Random-weight YOLOv8n-like model made by bench/models/make_yolo_like.py (benchmark only).
name: yolo_like_{size}_{backend}
kind: detector
backend: {backend}
model: {model}
threads: 1
preprocess:
  input_width_px: {size}
  input_height_px: {size}
  resize: letterbox
  pad_value: 114
detector:
  head: yolov8
  class_names: coco80.names
  reg_max: 16
{outputs}  score_threshold: 0.25
  nms_iou: 0.45
  max_detections: 100
"""


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_yolo_like.py OUT_DIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    torch.manual_seed(0)
    torch.set_num_threads(1)
    model = YoloLike().eval()
    with open(os.path.join(out, "coco80.names"), "w") as f:
        f.write("".join(f"class{i}\n" for i in range(80)))
    for size in (320, 640):
        x = torch.rand(1, 3, size, size)
        onnx_path = os.path.join(out, f"yolo_like_{size}.onnx")
        with torch.no_grad():
            torch.onnx.export(model, x, onnx_path, opset_version=11, input_names=["images"],
                              output_names=["output0"], do_constant_folding=True)
        fix_identity_initializers(onnx_path)
        pt_path = os.path.join(out, f"yolo_like_{size}.pt")
        with torch.no_grad():
            torch.jit.trace(model, x).save(pt_path)
        for backend, model_file, outputs in (
                ("opencv", os.path.basename(onnx_path), "  outputs: [output0]\n"),
                ("torchscript", os.path.basename(pt_path), "")):
            with open(os.path.join(out, f"yolo_like_{size}_{backend}.yaml"), "w") as f:
                f.write(CARD.format(size=size, backend=backend, model=model_file,
                                    outputs=outputs))
        print(f"{size}: {onnx_path}, {pt_path}")


if __name__ == "__main__":
    main()
