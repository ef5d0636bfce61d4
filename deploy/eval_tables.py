#!/usr/bin/env python3
"""Markdown tables from `divnav eval --json` files (SIMULATION results; docs/evaluation.md).

Usage:
  deploy/eval_tables.py main LABEL=FILE.json ...       Table I metrics, SPL, validations, TNF causes
  deploy/eval_tables.py kinds LABEL=FILE.json ...      Table II: by kind and by number of relations
  deploy/eval_tables.py mix FILE.json                  the kind mix of the generated targets
  deploy/eval_tables.py side LABEL=FILE.json ...       Table II side by side: a row per kind and
                                                       per number of relations, SR / FP / TNF per run
Only the standard library is used.
"""
import json
import sys

KIND_ORDER = ["simple", "attribute", "fine-grained", "demand", "proximity", "two-relation",
              "non-proximity", "non-proximity-object", "unsatisfiable"]
CAUSES = ["step_budget", "no_candidates", "approach_timeout", "episode_cap"]


def load(args):
    out = []
    for a in args:
        label, path = a.split("=", 1) if "=" in a else (a, a)
        with open(path) as f:
            out.append((label, json.load(f)))
    return out


def rate(n, d):
    return f"{n / d:.2f}" if d else "-"


def main_table(runs):
    print("| method | episodes | attempted/targets | SRAT | Progress | Success | FP | TNF "
          "| per-object SR | SPL | validations | TNF: budget / no cand. / approach |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for label, j in runs:
        s = j["summary"]
        c = s.get("tnf_causes", {})
        causes = " / ".join(str(c.get(k, 0)) for k in CAUSES[:3])
        if c.get("episode_cap"):
            causes += f" (+{c['episode_cap']} cap)"
        print(f"| {label} | {s['episodes']} | {s['attempted']}/{s['targets']} | {s['SRAT']:.3f} "
              f"| {s['Progress']:.3f} | {s['Success']:.2f} | {s['FP']:.3f} | {s['TNF']:.3f} "
              f"| {s['per_object_SR']:.3f} | {s['SPL']:.3f} | {s.get('validations', 0)} "
              f"| {causes} |")


def kinds_table(runs):
    print("| method | kind | attempted/targets | SR | FP | TNF | validations |")
    print("|---|---|---|---|---|---|---|")
    for label, j in runs:
        rows = j["summary"]["by_kind"]
        for k in KIND_ORDER + sorted(set(rows) - set(KIND_ORDER)):
            if k not in rows:
                continue
            r = rows[k]
            print(f"| {label} | {k} | {r['attempted']}/{r['targets']} "
                  f"| {rate(r['success'], r['attempted'])} "
                  f"| {rate(r['false_positive'], r['attempted'])} "
                  f"| {rate(r['not_found'], r['attempted'])} | {r.get('validations', 0)} |")
    print()
    print("| method | relations | attempted/targets | SR | FP | TNF |")
    print("|---|---|---|---|---|---|")
    for label, j in runs:
        rows = j["summary"].get("by_relations", {})
        for n in sorted(rows, key=int):
            r = rows[n]
            print(f"| {label} | {n} | {r['attempted']}/{r['targets']} "
                  f"| {rate(r['success'], r['attempted'])} "
                  f"| {rate(r['false_positive'], r['attempted'])} "
                  f"| {rate(r['not_found'], r['attempted'])} |")


def side_table(runs):
    head = " | ".join(f"{label}: att. / SR / FP / TNF" for label, _ in runs)
    print(f"| kind | {head} |")
    print("|---" * (len(runs) + 1) + "|")

    def cells(r):
        return (f"{r['attempted']} / {rate(r['success'], r['attempted'])} / "
                f"{rate(r['false_positive'], r['attempted'])} / {rate(r['not_found'], r['attempted'])}")

    kinds = []
    for _, j in runs:
        for k in j["summary"]["by_kind"]:
            if k not in kinds:
                kinds.append(k)
    for k in [k for k in KIND_ORDER if k in kinds] + sorted(set(kinds) - set(KIND_ORDER)):
        row = [cells(j["summary"]["by_kind"][k]) if k in j["summary"]["by_kind"] else "-"
               for _, j in runs]
        print(f"| {k} | " + " | ".join(row) + " |")
    rels = sorted({n for _, j in runs for n in j["summary"].get("by_relations", {})}, key=int)
    for n in rels:
        row = [cells(j["summary"]["by_relations"][n]) if n in j["summary"]["by_relations"]
               else "-" for _, j in runs]
        print(f"| {n} relation{'s' if n != '1' else ''} | " + " | ".join(row) + " |")


def mix_table(runs):
    for label, j in runs:
        mix = j.get("kind_mix", {})
        total = sum(mix.values())
        cells = ", ".join(f"{k} {mix[k]}" for k in KIND_ORDER if k in mix)
        rel = j.get("relation_mix", {})
        rels = ", ".join(f"{n}: {rel[n]}" for n in sorted(rel, key=int))
        print(f"{label}: {total} targets: {cells}; by relations {rels}")


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("main", "kinds", "mix", "side"):
        sys.exit(__doc__)
    {"main": main_table, "kinds": kinds_table, "mix": mix_table,
     "side": side_table}[sys.argv[1]](load(sys.argv[2:]))
