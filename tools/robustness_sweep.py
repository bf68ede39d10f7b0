#!/usr/bin/env python3
"""Success and breach rates of herd_batch against the robots' limits and the sensing.

Runs herd_batch for every point of four sweeps (unicycle turn rate, double-integrator acceleration
bound, position noise sigma, sensing delay), with the safe approach and the paper's, and writes
OUT/robustness.csv, one figure per sweep (OUT/robustness_<sweep>.png) and the markdown tables of
docs/evaluation.md on stdout. Needs matplotlib (Debian's python3-matplotlib: run with /usr/bin/python3).

  /usr/bin/python3 tools/robustness_sweep.py --bin build/bin --out docs/figures --count 300
"""
import argparse
import csv
import os
import re
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SWEEPS = [
    # name, x label, points, herd_batch arguments for a point
    ("turn_rate", "unicycle turn rate bound [rad/s]", [0.5, 1, 2, 4, 8],
     lambda x: ["--dynamics", f"unicycle:{x}"]),
    ("acceleration", "double-integrator acceleration bound [m/s^2]", [0.5, 1, 2, 4, 8],
     lambda x: ["--dynamics", f"double_integrator:{x}"]),
    ("noise", "position noise sigma [m]", [0, 0.05, 0.1, 0.2, 0.4],
     lambda x: ["--noise", str(x)]),
    ("delay", "sensing delay [steps of 10 ms]", [0, 5, 10, 20, 50],
     lambda x: ["--delay", str(x)]),
]
APPROACHES = ["safe", "paper"]


def rate(text, label):
    match = re.search(re.escape(label) + r"\s+([0-9.]+)%", text)
    if not match:
        raise SystemExit(f"robustness_sweep.py: no '{label}' in herd_batch's table:\n{text}")
    return float(match.group(1))


def run(bin_dir, count, seed, approach, extra):
    args = [os.path.join(bin_dir, "herd_batch"), "--count", str(count), "--seed", str(seed),
            "--approach", approach] + extra
    text = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    return rate(text, "success (herded, safe, in bounds)"), rate(text, "breach of P")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", default="build/bin")
    parser.add_argument("--out", default="docs/figures")
    parser.add_argument("--count", type=int, default=300)
    parser.add_argument("--seed", type=int, default=1)
    o = parser.parse_args()
    os.makedirs(o.out, exist_ok=True)
    baseline = {a: run(o.bin, o.count, o.seed, a, []) for a in APPROACHES}
    rows = []
    for name, label, points, extra in SWEEPS:
        for approach in APPROACHES:
            for x in points:
                success, breach = run(o.bin, o.count, o.seed, approach, extra(x))
                rows.append({"sweep": name, "value": x, "approach": approach, "success": success, "breach": breach})
    with open(os.path.join(o.out, "robustness.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=["sweep", "value", "approach", "success", "breach"])
        writer.writeheader()
        for a in APPROACHES:
            writer.writerow({"sweep": "single_integrator", "value": "", "approach": a,
                             "success": baseline[a][0], "breach": baseline[a][1]})
        writer.writerows(rows)
    for name, label, points, _ in SWEEPS:
        fig, ax = plt.subplots(figsize=(6, 3.6))
        for approach, colour in zip(APPROACHES, ("tab:blue", "tab:orange")):
            mine = [r for r in rows if r["sweep"] == name and r["approach"] == approach]
            xs = [r["value"] for r in mine]
            ax.plot(xs, [r["success"] for r in mine], "o-", color=colour, label=f"{approach}: success")
            ax.plot(xs, [r["breach"] for r in mine], "s--", color=colour, label=f"{approach}: breach of P")
            ax.axhline(baseline[approach][0], color=colour, lw=0.8, ls=":")
        if name in ("turn_rate", "acceleration"):
            ax.set_xscale("log", base=2)
        ax.set_xticks(points)
        ax.set_xticklabels([str(p) for p in points])
        ax.set_xlabel(label)
        ax.set_ylabel(f"% of {o.count} layouts")
        ax.set_ylim(-2, 102)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="center right")
        ax.set_title(f"herd_batch --seed {o.seed}: dotted = single integrators, ideal sensing", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(o.out, f"robustness_{name}.png"), dpi=110)
        plt.close(fig)
    for name, label, points, _ in SWEEPS:
        print(f"\n{label}\n")
        print("| approach | " + " | ".join(str(p) for p in points) + " |")
        print("|---|" + "---|" * len(points))
        for approach in APPROACHES:
            mine = {r["value"]: r for r in rows if r["sweep"] == name and r["approach"] == approach}
            cells = [f"{mine[p]['success']:.1f} / {mine[p]['breach']:.1f}" for p in points]
            print(f"| {approach} | " + " | ".join(cells) + " |")
    print("\nsingle integrators, ideal sensing: " +
          ", ".join(f"{a} {baseline[a][0]:.1f} / {baseline[a][1]:.1f}" for a in APPROACHES))


if __name__ == "__main__":
    main()
