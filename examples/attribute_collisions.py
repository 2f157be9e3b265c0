#!/usr/bin/env python3
"""Put each collision of a scored sweep down to a stage of the navigator.

    python3 examples/attribute_collisions.py SWEEP_OUT [--window-s 3]

SWEEP_OUT is the --out folder of `roverloop sweep` with `score: true` in the sweep file (each
episode's perception.jsonl then carries the renderer's instance id and true TTC of every flow
vector). For the rock each collision touched, over the last --window-s seconds before contact,
it counts per frame the vectors on that rock, those the ground model called obstacles, and the
clusters they fell in, and names the first stage that let the rock through:

  avoided, still hit        the navigator turned in the window, and hit the rock anyway
                            (the manoeuvre, or a rock that left the view at the flank)
  not seen                  no vector on the rock in the window
  seen, never an obstacle   vectors on it, none placed above the ground in the corridor
  obstacle, no threat       obstacle vectors on it, but no cluster of them under the TTC
                            threshold (too few in one cluster, or their TTC too long)
  threat, not avoided       a cluster on it under the threshold, and no turn followed

Prints one line per collision and the tally. Only the standard library is needed.
"""
import argparse
import collections
import json
import os
import sys

STAGES = ("avoided, still hit", "not seen", "seen, never an obstacle", "obstacle, no threat",
          "threat, not avoided")


def median(values):
    v = sorted(values)
    return v[len(v) // 2] if v else float("nan")


def attribute(records, rock, window_s, threshold_s):
    """The stage and the figures behind it, from one episode's perception records."""
    t_end = records[-1]["t_s"]
    seen = obstacle_frames = threat_frames = avoid_frames = 0
    pairs, heights = [], []
    for p in records:
        if p["t_s"] < t_end - window_s:
            continue
        avoid_frames += p["decision"]["behaviour"] == "avoid"
        score = p.get("score") or {}
        on = [i for i, k in enumerate(score.get("flow_instance", [])) if k == rock]
        seen += bool(on)
        places = p.get("flow_place", [])
        obstacles = [i for i in on if i < len(places) and places[i] and places[i][2]]
        obstacle_frames += bool(obstacles)
        for i in on:
            if i < len(places) and places[i]:
                heights.append(places[i][1])
            est, true = p["flow_ttc_s"][i], score["flow_true_ttc_s"][i]
            if est is not None and true:
                pairs.append((est, true))
        clusters = {p["flow_cluster"][i] for i in obstacles}
        if any(0 <= c < len(p["clusters"]) and p["clusters"][c]["ttc_s"] is not None and
               p["clusters"][c]["ttc_s"] < threshold_s for c in clusters):
            threat_frames += 1
    if avoid_frames:
        stage = STAGES[0]
    elif not seen:
        stage = STAGES[1]
    elif not obstacle_frames:
        stage = STAGES[2]
    elif not threat_frames:
        stage = STAGES[3]
    else:
        stage = STAGES[4]
    figures = {
        "frames_seen": seen,
        "obstacle_frames": obstacle_frames,
        "threat_frames": threat_frames,
        "median_height_m": round(median(heights), 3),
        "median_ttc_rel_error": round(median([abs(e - t) / t for e, t in pairs]), 3),
    }
    return stage, figures


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep_out", help="the --out folder of a scored sweep")
    ap.add_argument("--window-s", type=float, default=3.0,
                    help="seconds before the contact to look at (default 3)")
    ap.add_argument("--threshold-s", type=float, default=3.0,
                    help="the navigator's nav.avoid.ttc_threshold_s (default 3, the robust preset)")
    a = ap.parse_args(argv)
    index = os.path.join(a.sweep_out, "episodes.jsonl")
    if not os.path.isfile(index):
        print(f"{index}: no such file; give the --out folder of `roverloop sweep`", file=sys.stderr)
        return 2
    tally = collections.Counter()
    for line in open(index):
        e = json.loads(line)
        if e.get("outcome") != "collision":
            continue
        folder = os.path.join(a.sweep_out, "episodes", e["key"])
        rock = json.load(open(os.path.join(folder, "summary.json"))).get("collision_rock")
        records = [json.loads(l) for l in open(os.path.join(folder, "perception.jsonl"))]
        if not records or "score" not in records[-1]:
            print(f"{folder}: its perception.jsonl carries no score; put `score: true` in the "
                  "sweep file", file=sys.stderr)
            return 2
        stage, figures = attribute(records, rock, a.window_s, a.threshold_s)
        tally[stage] += 1
        print(f"{e['key']} (seed {e['seed']}): rock {rock}: {stage}  {json.dumps(figures)}")
    print("collisions by stage: " + (", ".join(f"{s} {tally[s]}" for s in STAGES if tally[s])
                                     or "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
