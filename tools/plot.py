#!/usr/bin/python3
"""Plots a herding run folder like the paper's figures.

  tools/plot.py RUN_DIR --scenario SCENARIO.yaml [--bin build/bin] [--animate [--speedup X] [--fps F]]

writes RUN_DIR/trajectories.png (like Fig. herdWithObst1), RUN_DIR/safety.png (like Fig.
crit_rel_dist_and_speeds) and RUN_DIR/field.png (like Fig. vectFieldDef: arrows of F^f);
--animate also writes RUN_DIR/run.gif: the same drawing as trajectories.png, the run played at X
times real time (default 10) with F frames per second (default 10), trails growing.
Every number plotted comes from the project's own tools (herd_field for F^f and the inflated
super-ellipses, herd_metrics for the critical ratios): this script computes no equation itself.
Needs Debian's python3-matplotlib and python3-yaml; run it with /usr/bin/python3.
"""
import argparse
import csv
import io
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402


def run_tool(args):
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit(f"plot.py: {os.path.basename(args[0])} failed: {result.stderr.strip()}")
    return list(csv.DictReader(io.StringIO(result.stdout)))


def read_trajectory(path):
    series = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            # "heading": runs with unicycles (common/io/run_output.h).
            keys = ("t", "x", "y", "vx", "vy") + (("heading",) if "heading" in row else ())
            s = series.setdefault(row["id"], {k: [] for k in keys})
            for k in s:
                s[k].append(float(row[k]))
    return {agent: {k: np.array(v) for k, v in s.items()} for agent, s in series.items()}


def is_defender(agent):
    return len(agent) > 1 and agent[0] == "d" and agent[1:].isdigit()


def defender_ids(traj):
    return sorted((k for k in traj if is_defender(k)), key=lambda k: int(k[1:]))


def attacker_ids(traj):
    """The attackers in the trajectory's own order (the scenario's): "attacker" or a1..aM."""
    return [k for k in traj if not is_defender(k)]


# Colour groups: attacker i in a strong colour, its team's defenders in shades of one colour map.
# Spare defenders are grey, so no group is: the third is teal (herd_logger's scene has the same colours).
GROUPS = [("red", "Blues"), ("darkorange", "Greens"), ("purple", "Teals"), ("brown", "Purples"),
          ("deeppink", "Oranges")]


def colour_map(name):
    """matplotlib's colour map of that name, or "Teals" (matplotlib has none)."""
    if name == "Teals":
        return matplotlib.colors.LinearSegmentedColormap.from_list("Teals", ["#c7eae5", "#01665e"])
    return plt.get_cmap(name)


def agent_colours(traj, summary):
    """{agent: colour}: one group per attacker and its team (summary.json "attackers"), spares grey;
    a one-attacker run keeps matplotlib's cycle for its defenders."""
    attackers = attacker_ids(traj)
    # A group's team is listed under each member; it takes its lead's colours.
    teams = {a["id"]: a.get("team", []) for a in summary.get("attackers") or []
             if a.get("group", a["id"]) == a["id"]}
    colours = {}
    for i, attacker in enumerate(attackers):
        strong, shades = GROUPS[i % len(GROUPS)]
        colours[attacker] = strong
        team = teams.get(attacker, [])
        cmap = colour_map(shades)
        for k, d in enumerate(team):
            colours[d] = cmap(0.45 + 0.5 * (k + 1) / (len(team) + 1))
    if teams:
        for d in defender_ids(traj):
            colours.setdefault(d, "0.6")
    return colours


def attacker_groups(summary):
    """{attacker: [the members of its group at the end]} from summary.json's "group" (its lead's id)."""
    by_lead = {}
    for a in summary.get("attackers") or []:
        by_lead.setdefault(a.get("group", a["id"]), []).append(a["id"])
    return {a: members for members in by_lead.values() for a in members}


def unicycle_ids(scenario, traj):
    """The agents the scenario's `dynamics` block makes unicycles."""
    dynamics = scenario.get("dynamics") or {}
    kinds = {kind for kind in ("defenders", "attackers")
             if (dynamics.get(kind) or {}).get("model") == "unicycle"}
    return [a for a in traj if "heading" in traj[a] and ("defenders" if is_defender(a) else "attackers") in kinds]


def draw_headings(ax, s, colour, every_s=5.0):
    """A unicycle's heading as an arrow every `every_s` seconds of its path, and at its end."""
    t = s["t"]
    marks = np.searchsorted(t, np.arange(t[0], t[-1], every_s))
    marks = np.unique(np.append(marks, len(t) - 1))
    ax.quiver(s["x"][marks], s["y"][marks], np.cos(s["heading"][marks]), np.sin(s["heading"][marks]),
              color=colour, angles="xy", scale_units="xy", scale=0.6, width=0.004, headwidth=4, zorder=4)


def draw_world(ax, scenario, outlines):
    for o in scenario.get("obstacles") or []:
        (cx, cy), (w, h) = o["center"], o["size"]
        ax.add_patch(plt.Rectangle((cx - w / 2, cy - h / 2), w, h, color="0.35", zorder=2))
    by_obstacle = {}
    for row in outlines:
        by_obstacle.setdefault(row["obstacle"], []).append((float(row["x"]), float(row["y"])))
    for points in by_obstacle.values():
        xy = np.array(points)
        ax.plot(xy[:, 0], xy[:, 1], color="0.5", lw=0.8, ls="--", zorder=2)
    for key, colour, label in (("protected_area", "m", "P"), ("safe_area", "g", "S")):
        c = scenario[key]
        ax.add_patch(plt.Circle(c["center"], c["radius"], fill=False, ls=":", lw=1.5, color=colour))
        ax.annotate(label, c["center"], color=colour, ha="center", va="center", fontsize=12)


def plot_trajectories(run_dir, scenario, outlines, traj, out):
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    fig, ax = plt.subplots(figsize=(7, 8))
    draw_world(ax, scenario, outlines)
    colours = agent_colours(traj, summary)
    attackers = attacker_ids(traj)
    groups = attacker_groups(summary)
    unicycles = unicycle_ids(scenario, traj)
    for agent in attackers + defender_ids(traj):
        s = traj[agent]
        colour = colours.get(agent)
        label = agent
        if agent in groups and len(groups[agent]) > 1:
            label = f"{agent} (group {', '.join(groups[agent])})"
        line, = ax.plot(s["x"], s["y"], color=colour, lw=1.4 if agent in attackers else 1.0, label=label)
        ax.plot(s["x"][0], s["y"][0], "o", color=line.get_color(), ms=4)
        ax.plot(s["x"][-1], s["y"][-1], "s", color=line.get_color(), ms=4)
        if agent in unicycles:
            draw_headings(ax, s, line.get_color())
    # Each group of several attackers at the end: a dashed circle round its members, in its lead's colour.
    for members in {tuple(m) for m in groups.values() if len(m) > 1}:
        xy = np.array([[traj[a]["x"][-1], traj[a]["y"][-1]] for a in members])
        centre = xy.mean(axis=0)
        radius = np.max(np.hypot(*(xy - centre).T)) + 1.0
        ax.add_patch(plt.Circle(centre, radius, fill=False, ls="--", lw=1.0, color=colours.get(members[0]), zorder=3))
    t_safe = summary.get("t_safe")
    outcome = "success" if summary.get("success") else "not a success"
    when = f"T_s = {t_safe:.1f} s" if t_safe is not None else "never herded"
    if summary.get("attackers"):
        herded = sum(1 for a in summary["attackers"] if a["herded"])
        when += f" (last attacker), {herded}/{len(summary['attackers'])} herded"
    ax.set_title(f"{summary.get('name')}: {outcome}, {when}")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def animate(run_dir, scenario, outlines, traj, out, speedup, fps):
    """run.gif: trajectories.png's drawing, frame k at simulated time k * speedup / fps."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    colours = agent_colours(traj, summary)
    attackers = attacker_ids(traj)
    agents = attackers + defender_ids(traj)
    t = traj[agents[0]]["t"]
    fig, ax = plt.subplots(figsize=(7, 8))
    draw_world(ax, scenario, outlines)
    xs = np.concatenate([traj[a]["x"] for a in agents])
    ys = np.concatenate([traj[a]["y"] for a in agents])
    pad = 5.0
    ax.set_xlim(min(xs.min(), ax.get_xlim()[0]) - pad, max(xs.max(), ax.get_xlim()[1]) + pad)
    ax.set_ylim(min(ys.min(), ax.get_ylim()[0]) - pad, max(ys.max(), ax.get_ylim()[1]) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    trails, heads = {}, {}
    for agent in agents:
        colour = colours.get(agent)
        trails[agent], = ax.plot([], [], color=colour, lw=1.4 if agent in attackers else 1.0, label=agent)
        heads[agent], = ax.plot([], [], "o", color=trails[agent].get_color(), ms=5 if agent in attackers else 4)
    ax.legend(loc="best", fontsize=8)
    title = ax.set_title("")
    frames = max(1, int(t[-1] * fps / speedup) + 1)

    def draw(k):
        i = min(len(t) - 1, int(np.searchsorted(t, k * speedup / fps)))
        for agent in agents:
            s = traj[agent]
            trails[agent].set_data(s["x"][: i + 1], s["y"][: i + 1])
            heads[agent].set_data([s["x"][i]], [s["y"][i]])
        title.set_text(f"{summary.get('name')}: t = {t[i]:.1f} s ({speedup:g}x)")
        return list(trails.values()) + list(heads.values()) + [title]

    FuncAnimation(fig, draw, frames=frames, blit=False).save(out, writer=PillowWriter(fps=fps), dpi=80)
    plt.close(fig)
    return frames


def plot_safety(metrics, scenario, traj, out):
    t = np.array([float(r["t"]) for r in metrics])
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    worst = 1.0
    for key, label in (("E_ao", r"$E_{rel}^{ao}$"), ("E_do", r"$E_{rel}^{do}$"),
                       ("R_dd", r"$R_{rel}^{dd}$"), ("R_ad", r"$R_{rel}^{ad}$")):
        values = np.array([float(r[key]) for r in metrics])
        worst = max(worst, float(values.max()))
        top.plot(t, values, label=label)
    top.axhline(1.0, color="k", ls="--", lw=1)
    top.set_ylim(0, min(3.0, worst * 1.1))
    top.set_ylabel("critical relative distance")
    top.legend(loc="upper right", ncol=4, fontsize=8)
    top.grid(alpha=0.3)
    for agent in defender_ids(traj):
        s = traj[agent]
        bottom.plot(s["t"], np.hypot(s["vx"], s["vy"]), lw=0.8, label=f"|v_{agent}|")
    for i, attacker in enumerate(attacker_ids(traj)):
        a = traj[attacker]
        label = "|v_a|" if attacker == "attacker" else f"|v_{attacker}|"
        bottom.plot(a["t"], np.hypot(a["vx"], a["vy"]), color=GROUPS[i % len(GROUPS)][0], lw=0.8, label=label)
    bottom.axhline(scenario["defenders"]["max_speed"], color="k", ls="--", lw=1, label="v_max,d")
    bottom.set_xlabel("t [s]")
    bottom.set_ylabel("speed [m/s]")
    bottom.legend(loc="upper right", ncol=3, fontsize=8)
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def plot_field(scenario_path, scenario, outlines, herd_field, out, step):
    xs = [scenario["protected_area"]["center"][0], scenario["safe_area"]["center"][0]]
    ys = [scenario["protected_area"]["center"][1], scenario["safe_area"]["center"][1]]
    for o in scenario.get("obstacles") or []:
        xs.append(o["center"][0])
        ys.append(o["center"][1])
    pad = 8.0
    grid = [min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad, step]
    rows = run_tool([herd_field, scenario_path, "--grid", *map(str, grid)])
    col = lambda k: np.array([float(r[k]) for r in rows])
    x, y, fx, fy, sigma = col("x"), col("y"), col("fx"), col("fy"), col("sigma")
    norm = np.maximum(np.hypot(fx, fy), 1e-12)
    fig, ax = plt.subplots(figsize=(7, 8))
    draw_world(ax, scenario, outlines)
    arrows = ax.quiver(x, y, fx / norm, fy / norm, sigma, cmap="viridis", scale=1.0 / (0.8 * step),
                       scale_units="x", width=0.0022)
    fig.colorbar(arrows, ax=ax, label="largest sigma over obstacles", shrink=0.7)
    ax.set_aspect("equal")
    ax.set_title("formation field F^f (Eq. combVectField1), unit arrows")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", help="folder with trajectory.csv and summary.json")
    p.add_argument("--scenario", required=True, help="the scenario YAML of the run")
    p.add_argument("--bin", default=os.path.join(here, "..", "build", "bin"),
                   help="folder with herd_field and herd_metrics (default: build/bin)")
    p.add_argument("--field-step", type=float, default=1.5, help="arrow spacing of field.png [m]")
    p.add_argument("--animate", action="store_true", help="also write RUN_DIR/run.gif")
    p.add_argument("--speedup", type=float, default=10.0, help="run.gif plays the run this many times faster")
    p.add_argument("--fps", type=float, default=10.0, help="frames per second of run.gif")
    args = p.parse_args()
    if not (args.speedup > 0 and args.fps > 0):
        print("plot.py: --speedup and --fps must be positive", file=sys.stderr)
        return 2
    herd_field = os.path.join(args.bin, "herd_field")
    herd_metrics = os.path.join(args.bin, "herd_metrics")
    trajectory = os.path.join(args.run_dir, "trajectory.csv")
    for path in (args.scenario, trajectory, os.path.join(args.run_dir, "summary.json"), herd_field, herd_metrics):
        if not os.path.exists(path):
            print(f"plot.py: {path}: no such file", file=sys.stderr)
            return 2
    with open(args.scenario) as f:
        scenario = yaml.safe_load(f)
    outlines = run_tool([herd_field, args.scenario, "--outlines"])
    traj = read_trajectory(trajectory)
    plot_trajectories(args.run_dir, scenario, outlines, traj, os.path.join(args.run_dir, "trajectories.png"))
    metrics = run_tool([herd_metrics, args.scenario, trajectory])
    plot_safety(metrics, scenario, traj, os.path.join(args.run_dir, "safety.png"))
    plot_field(args.scenario, scenario, outlines, herd_field, os.path.join(args.run_dir, "field.png"), args.field_step)
    if args.animate:
        gif = os.path.join(args.run_dir, "run.gif")
        frames = animate(args.run_dir, scenario, outlines, traj, gif, args.speedup, args.fps)
        print(f"plot.py: {gif}: {frames} frames, {args.speedup:g}x real time at {args.fps:g} fps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
