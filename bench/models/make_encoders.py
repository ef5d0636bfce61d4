#!/usr/bin/python3
"""Random-weight encoders of the real architectures, exported to TorchScript with model cards, for
bm_encoders (issue 18; docs/perception.md, "Measured times"). Timing only: the weights are random.

    /usr/bin/python3 bench/models/make_encoders.py build/bench_models [--large]

Writes into the given (ignored, never committed) folder (models already there are kept):
  clip_vit_b32_visual.pt/.yaml  CLIP ViT-B/32 visual tower returning the patch tokens after ln_post
                                and the projection: 1 x 50 x 512 at 224 x 224 (7 x 7 patches + the
                                class token), the MaskCLIP-style dense read-out.
  clip_text_b.pt/.yaml          CLIP ViT-B/32 text tower (width 512, 12 layers, 8 heads, causal
                                mask, argmax-EOT pooling, projection): 1 x 77 int64 -> 1 x 512.
  clip_text_l.pt/.yaml          the same at width 768 (12 heads) -> 1 x 768, the text tower of the
                                CLIP ConvNeXt-L that SED / OneMap use.
  convnext_tiny_768.pt/.yaml    torchvision convnext_tiny features at 768 x 768 (the paper's input):
                                1 x 768 x 24 x 24.
  convnext_large_768.pt/.yaml   (--large) convnext_large features + a 1x1 projection 1536 -> 768 at
                                768 x 768: the shape of SED's CLIP ConvNeXt-L read-out, 24 x 24 x 768.
  bpe_synthetic.txt             a merges file with CLIP's 48894 merges count (pairs of byte symbols;
                                not CLIP's vocabulary, which cannot be downloaded here), so the
                                tokenizer has CLIP's vocabulary size 49408.
Needs python3-torch (1.13) and python3-torchvision (0.14) from Debian.
"""
import os
import sys

import torch
from torch import nn

CLIP_MEAN = [0.48145466, 0.4578275, 0.40821073]
CLIP_STD = [0.26862954, 0.26130258, 0.27577711]
IMAGENET_MEAN = [0.485, 0.456, 0.406]
IMAGENET_STD = [0.229, 0.224, 0.225]


class QuickGELU(nn.Module):
    def forward(self, x):
        return x * torch.sigmoid(1.702 * x)


class Block(nn.Module):
    """CLIP's ResidualAttentionBlock: pre-LN attention and a 4x MLP with QuickGELU."""

    def __init__(self, width, heads, causal_len=0):
        super().__init__()
        self.ln_1 = nn.LayerNorm(width)
        self.attn = nn.MultiheadAttention(width, heads, batch_first=True)
        self.ln_2 = nn.LayerNorm(width)
        self.mlp = nn.Sequential(nn.Linear(width, 4 * width), QuickGELU(), nn.Linear(4 * width, width))
        mask = torch.empty(0)
        if causal_len:
            mask = torch.full((causal_len, causal_len), float("-inf")).triu_(1)
        self.register_buffer("mask", mask)

    def forward(self, x):
        y = self.ln_1(x)
        if self.mask.numel():
            y = self.attn(y, y, y, need_weights=False, attn_mask=self.mask)[0]
        else:
            y = self.attn(y, y, y, need_weights=False)[0]
        x = x + y
        return x + self.mlp(self.ln_2(x))


class ClipVisualTokens(nn.Module):
    def __init__(self, resolution=224, patch=32, width=768, layers=12, heads=12, out_dim=512):
        super().__init__()
        grid = resolution // patch
        scale = width ** -0.5
        self.conv1 = nn.Conv2d(3, width, patch, patch, bias=False)
        self.class_embedding = nn.Parameter(scale * torch.randn(width))
        self.positional_embedding = nn.Parameter(scale * torch.randn(grid * grid + 1, width))
        self.ln_pre = nn.LayerNorm(width)
        self.blocks = nn.Sequential(*[Block(width, heads) for _ in range(layers)])
        self.ln_post = nn.LayerNorm(width)
        self.proj = nn.Parameter(scale * torch.randn(width, out_dim))

    def forward(self, x):
        x = self.conv1(x).flatten(2).transpose(1, 2)  # 1 x (grid*grid) x width, row-major patches
        cls = self.class_embedding.reshape(1, 1, -1).expand(x.shape[0], 1, -1)
        x = torch.cat([cls, x], dim=1) + self.positional_embedding
        x = self.blocks(self.ln_pre(x))
        return self.ln_post(x) @ self.proj  # every token, not only the class token


class ClipText(nn.Module):
    def __init__(self, vocab=49408, context=77, width=512, layers=12, heads=8, out_dim=512):
        super().__init__()
        self.token_embedding = nn.Embedding(vocab, width)
        self.positional_embedding = nn.Parameter(0.01 * torch.randn(context, width))
        self.blocks = nn.Sequential(*[Block(width, heads, context) for _ in range(layers)])
        self.ln_final = nn.LayerNorm(width)
        self.text_projection = nn.Parameter(width ** -0.5 * torch.randn(width, out_dim))

    def forward(self, text):
        x = self.token_embedding(text) + self.positional_embedding
        x = self.ln_final(self.blocks(x))
        x = x[torch.arange(x.shape[0]), text.argmax(dim=-1)]
        return x @ self.text_projection


class ConvnextFeatures(nn.Module):
    def __init__(self, backbone, proj_in=0, proj_out=0):
        super().__init__()
        self.features = backbone.features
        self.proj = nn.Conv2d(proj_in, proj_out, 1) if proj_in else nn.Identity()

    def forward(self, x):
        return self.proj(self.features(x))


def bytes_to_unicode_symbols():
    bs = list(range(ord("!"), ord("~") + 1)) + list(range(0xA1, 0xAC + 1)) + list(range(0xAE, 0xFF + 1))
    cs = bs[:]
    n = 0
    for b in range(256):
        if b not in bs:
            bs.append(b)
            cs.append(256 + n)
            n += 1
    return [chr(c) for c in cs]


def write_merges(path, count=49152 - 256 - 2):
    syms = bytes_to_unicode_symbols()
    lines = ["#version: 0.2 (synthetic, for timing: pairs of byte symbols)"]
    for a in syms:
        for b in syms:
            if len(lines) > count:
                break
            lines.append(f"{a} {b}")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


def save(out, name, module_fn, example, card):
    path = os.path.join(out, name + ".pt")
    if os.path.exists(path) and os.path.exists(os.path.join(out, name + ".yaml")):
        print(f"{path}: exists, kept", flush=True)
        return
    module = module_fn()
    with torch.no_grad():
        traced = torch.jit.trace(module.eval(), example)
        traced.save(path)
        shape = tuple(traced(example).shape)
    with open(os.path.join(out, name + ".yaml"), "w") as f:
        f.write(f"# random weights, timing only (bench/models/make_encoders.py); output {shape}\n")
        f.write(f"name: {name}\nbackend: torchscript\nmodel: {name}.pt\nmethod: forward\nthreads: 1\n")
        f.write(card)
    print(f"{path}: output {shape}, {os.path.getsize(path) / 1e6:.0f} MB", flush=True)


def image_card(size, mean, std, layout):
    return (f"kind: image_encoder\npreprocess:\n  input_width_px: {size}\n  input_height_px: {size}\n"
            f"  resize: stretch\n  mean: {mean}\n  std: {std}\nimage_encoder:\n{layout}")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "build/bench_models"
    large = "--large" in sys.argv
    os.makedirs(out, exist_ok=True)
    torch.manual_seed(0)
    torch.set_num_threads(1)
    write_merges(os.path.join(out, "bpe_synthetic.txt"))
    tokens = torch.zeros(1, 77, dtype=torch.long)
    tokens[0, :4] = torch.tensor([49406, 320, 4530, 49407])
    save(out, "clip_vit_b32_visual", ClipVisualTokens, torch.zeros(1, 3, 224, 224),
         image_card(224, CLIP_MEAN, CLIP_STD,
                    "  layout: tokens\n  skip_tokens: 1\n  grid_rows: 7\n  grid_cols: 7\n  dim: 512\n"))
    for name, width, heads in (("clip_text_b", 512, 8), ("clip_text_l", 768, 12)):
        save(out, name, lambda: ClipText(width=width, heads=heads, out_dim=width), tokens,
             "kind: text_encoder\ntext_encoder:\n  merges: bpe_synthetic.txt\n"
             f"  context_length: 77\n  dim: {width}\n")
    import torchvision
    save(out, "convnext_tiny_768", lambda: ConvnextFeatures(torchvision.models.convnext_tiny()),
         torch.zeros(1, 3, 768, 768),
         image_card(768, IMAGENET_MEAN, IMAGENET_STD,
                    "  layout: feature_map\n  grid_rows: 24\n  grid_cols: 24\n  dim: 768\n"))
    if large:
        save(out, "convnext_large_768",
             lambda: ConvnextFeatures(torchvision.models.convnext_large(), 1536, 768),
             torch.zeros(1, 3, 768, 768),
             image_card(768, CLIP_MEAN, CLIP_STD,
                        "  layout: feature_map\n  grid_rows: 24\n  grid_cols: 24\n  dim: 768\n"))


if __name__ == "__main__":
    main()
