#!/usr/bin/python3
"""Latency sweep over `divnav bench latency`: map size and feature dimension (and optionally
queries), every layout; writes a Markdown table and, when matplotlib is installed
(apt install python3-matplotlib; run with /usr/bin/python3), PNG plots of obs -> S_comb p50/p90 against map size and against
feature dimension, one line per layout.

    bench/dataflow/sweep.py [--build build-release] [--frames 40] [--out docs/images]
        [--sizes 300,600,1200] [--dims 256,512,768,1024] [--layouts in-process,all-in-one,per-stage]
        [--bench-args '--malloc-keep']

Each point is one `divnav bench latency` run (W1 image and patch grid, 3 queries, 1.6 Hz); the
JSON of every run is kept in OUT/sweep_json/.
"""
import argparse
import json
import os
import subprocess
import sys


def run_point(args, size, dim, queries, json_path):
    cmd = [os.path.join(args.build, "stages/cli/divnav"), "bench", "latency", "--no-progress",
           "--frames", str(args.frames), "--rate", str(args.rate), "--map-size", str(size),
           "--feature-dim", str(dim), "--queries", str(queries), "--image", args.image,
           "--patch-grid", args.patch_grid, "--layout", args.layouts, "--json", json_path]
    cmd += args.bench_args.split()
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(json_path) as f:
        return json.load(f)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--build", default="build-release")
    p.add_argument("--frames", type=int, default=40)
    p.add_argument("--rate", type=float, default=1.6)
    p.add_argument("--image", default="640x480")
    p.add_argument("--patch-grid", default="24x32")
    p.add_argument("--sizes", default="300,600,1200")
    p.add_argument("--dims", default="256,512,768,1024")
    p.add_argument("--queries", default="3", help="comma list (each with map 600, dim 768)")
    p.add_argument("--layouts", default="in-process,all-in-one,per-stage")
    p.add_argument("--bench-args", default="",
                   help="more options for every run, e.g. '--malloc-keep'")
    p.add_argument("--out", default="docs/images")
    p.add_argument("--replot", action="store_true",
                   help="use the JSON of an earlier sweep in OUT/sweep_json instead of running")
    args = p.parse_args()
    jdir = os.path.join(args.out, "sweep_json")
    os.makedirs(jdir, exist_ok=True)
    rows = []  # (axis, value, layout, report)
    sizes = [int(v) for v in args.sizes.split(",")]
    dims = [int(v) for v in args.dims.split(",")]
    queries = [int(v) for v in args.queries.split(",")]
    points = [("map size", s, s, 768, 3) for s in sizes]
    points += [("feature dim", d, 600, d, 3) for d in dims]
    points += [("queries", q, 600, 768, q) for q in queries if q != 3]
    for axis, value, size, dim, q in points:
        path = os.path.join(jdir, f"{axis.replace(' ', '_')}_{value}.json")
        if args.replot:
            with open(path) as f:
                report = json.load(f)
        else:
            report = run_point(args, size, dim, q, path)
        for layout in report["layouts"]:
            rows.append((axis, value, layout["layout"], layout))
    # p90, not p99: with a few dozen frames the p99 is the slowest frame, the first (cold) one.
    table = ["| sweep | value | layout | obs -> S_comb p50 / p90 / max (ms) | obs -> candidates p50 / "
             "p90 (ms) | lost | CPU per frame (ms) | peak RSS (MiB) |", "|---|---|---|---|---|---|---|---|"]
    for axis, value, layout, l in rows:
        c, k = l["obs_to_combined"], l["obs_to_candidates"]
        cpu = sum(p["cpu_ms_per_frame"] for p in l["processes"])
        rss = sum(p["peak_rss_mib"] for p in l["processes"])
        if c["received"] == 0:  # nothing came back: no latency to show
            table.append(f"| {axis} | {value} | {layout} | nothing back | nothing back | "
                         f"{c['lost']} of {c['sent']} | {cpu:.1f} | {rss:.0f} |")
            continue
        table.append(f"| {axis} | {value} | {layout} | {c['p50_ms']:.1f} / {c['p90_ms']:.1f} / "
                     f"{c['max_ms']:.0f} | {k['p50_ms']:.1f} / {k['p90_ms']:.1f} | {c['lost']} | "
                     f"{cpu:.1f} | {rss:.0f} |")
    md = os.path.join(args.out, "latency_sweep.md")
    with open(md, "w") as f:
        f.write("\n".join(table) + "\n")
    print("wrote", md)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed (apt install python3-matplotlib; run with /usr/bin/python3): no plots", file=sys.stderr)
        return 0
    for axis, name in (("map size", "latency_vs_map_size.png"),
                       ("feature dim", "latency_vs_feature_dim.png")):
        fig, ax = plt.subplots(figsize=(6, 4))
        for layout in args.layouts.split(","):
            pts = sorted(((v, l) for a, v, lay, l in rows
                          if a == axis and lay == layout and l["obs_to_combined"]["received"] > 0),
                         key=lambda p: p[0])
            if not pts:
                continue
            xs = [v for v, _ in pts]
            ax.plot(xs, [l["obs_to_combined"]["p50_ms"] for _, l in pts], marker="o",
                    label=f"{layout} p50")
            ax.plot(xs, [l["obs_to_combined"]["p90_ms"] for _, l in pts], marker="x",
                    linestyle="--", label=f"{layout} p90")
        ax.set_xlabel(axis)
        ax.set_ylabel("obs -> S_comb (ms)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = os.path.join(args.out, name)
        fig.savefig(path, dpi=110)
        print("wrote", path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
