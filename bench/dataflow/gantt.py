#!/usr/bin/python3
"""Gantt chart of one frame from a `divnav bench latency --json` report (the in-process layout's
"timeline": each stage's tick that carried the frame, relative to its stamp, and when S_comb and
the candidates came back). Needs python3-matplotlib (apt).

    bench/dataflow/gantt.py REPORT.json OUT.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        report = json.load(f)
    layouts = [l for l in report["layouts"] if "timeline" in l]
    if not layouts:
        print("no timeline in the report (run the in-process layout)", file=sys.stderr)
        return 1
    t = layouts[0]["timeline"]
    spans = t["stages"]
    fig, ax = plt.subplots(figsize=(7, 2.6))
    for i, s in enumerate(spans):
        ax.barh(i, s["end_ms"] - s["start_ms"], left=s["start_ms"], height=0.5, color="#4a7bb7")
        ax.text(s["end_ms"] + 0.2, i, f"{s['end_ms'] - s['start_ms']:.2f} ms", va="center",
                fontsize=7)
    ax.axvline(t["combined_back_ms"], color="#d9822b", linestyle="--", label="S_comb back")
    ax.axvline(t["candidates_back_ms"], color="#b03a2e", linestyle=":", label="candidates back")
    ax.set_yticks(range(len(spans)), [s["stage"] for s in spans])
    ax.invert_yaxis()
    ax.set_xlabel(f"ms from frame {t['frame']}'s stamp")
    cfg = report["config"]
    ax.set_title(f"one frame, in process: map {cfg['map_size']}, dim {cfg['feature_dim']}, "
                 f"image {cfg['image']}", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print("wrote", sys.argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main())
