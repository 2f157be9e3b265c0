#!/usr/bin/env python3
"""Put each false alarm of a scored sweep down to what its trigger was.

    python3 examples/attribute_false_alarms.py SWEEP_OUT [--ttc-tolerance 0.25]

SWEEP_OUT is the --out folder of `roverloop sweep` with `score: true` in the sweep file. A false
alarm is the first frame of an avoidance manoeuvre with no hazard rock in reach (the
scorecard's `alarm` without `hazard_in_reach`). Its trigger is the obstacle features of the
clusters that triggered, in that frame and the frame before (a trigger is confirmed over
frames). Each such feature is put down to the first of these that holds, by the renderer's
truth at it:

  skyline                 its vector has no true flow to score: it started within the
                          scorecard's skyline band, or on a pixel without truth (the sky)
  a rock                  it lies on a rock (one too small to be a hazard, or out of reach)
  wrong track             its vector is more than 3 px from the true flow
  wrong TTC               its flow is right, its TTC off the true one by more than the
                          tolerance (the FOE, or too little flow for the TTC)
  ground placed high      flow and TTC right: the ground model's plane is not the ground there

and the alarm to the cause most of its features share. Prints one line per false alarm and the
tally. Only the standard library is needed.
"""
import argparse
import collections
import json
import os
import sys

CAUSES = ("skyline", "a rock", "wrong track", "wrong TTC", "ground placed high")
WRONG_TRACK_PX = 3.0  # the scorecard's "more than 3 px wrong"


def feature_cause(record, i, ttc_tolerance):
    """The cause of feature i of a perception record (CAUSES)."""
    score = record["score"]
    error = score["flow_error_px"][i]
    if not isinstance(error, (int, float)):  # "skyline", or None: no truth at its start
        return CAUSES[0]
    if score["flow_instance"][i] > 0:
        return CAUSES[1]
    if error > WRONG_TRACK_PX:
        return CAUSES[2]
    est, true = record["flow_ttc_s"][i], score["flow_true_ttc_s"][i]
    if est is None or not isinstance(true, (int, float)) or not true or \
            abs(est - true) > ttc_tolerance * true:
        return CAUSES[3]
    return CAUSES[4]


def trigger_features(record):
    """Indices of the obstacle features in the clusters that triggered in this record."""
    threats = {c for c, cl in enumerate(record["clusters"]) if cl.get("threat")}
    places = record.get("flow_place", [])
    return [i for i, c in enumerate(record["flow_cluster"])
            if c in threats and i < len(places) and places[i] and places[i][2]]


def attribute(records, index, ttc_tolerance):
    """The cause of the false alarm at records[index], and the counts of its features' causes."""
    counts = collections.Counter()
    for r in records[max(0, index - 1):index + 1]:
        for i in trigger_features(r):
            counts[feature_cause(r, i, ttc_tolerance)] += 1
    if not counts:
        return "no obstacle features", counts
    best = max(counts.values())
    return next(c for c in CAUSES if counts[c] == best), counts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep_out", help="the --out folder of a scored sweep")
    ap.add_argument("--ttc-tolerance", type=float, default=0.25,
                    help="relative TTC error above which a TTC is wrong (default 0.25)")
    a = ap.parse_args(argv)
    index = os.path.join(a.sweep_out, "episodes.jsonl")
    if not os.path.isfile(index):
        print(f"{index}: no such file; give the --out folder of `roverloop sweep`", file=sys.stderr)
        return 2
    tally = collections.defaultdict(collections.Counter)  # per configuration
    for line in open(index):
        e = json.loads(line)
        folder = os.path.join(a.sweep_out, "episodes", e["key"])
        path = os.path.join(folder, "perception.jsonl")
        if not os.path.isfile(path):
            continue  # an episode that did not finish writes no perception log
        records = [json.loads(l) for l in open(path)]
        if records and "score" not in records[-1]:
            print(f"{folder}: its perception.jsonl carries no score; put `score: true` in the "
                  "sweep file", file=sys.stderr)
            return 2
        for k, r in enumerate(records):
            s = r["score"]
            if not s.get("alarm") or s.get("hazard_in_reach"):
                continue
            cause, counts = attribute(records, k, a.ttc_tolerance)
            tally[e.get("config", 0)][cause] += 1
            print(f"{e['key']} (seed {e['seed']}) frame {r['frame']} t = {r['t_s']:.1f} s: "
                  f"{cause}  {json.dumps(dict(counts))}")
    order = CAUSES + ("no obstacle features",)
    for config in sorted(tally) or [0]:
        t = tally[config]
        print(f"configuration {config}: false alarms by cause: " +
              (", ".join(f"{c} {t[c]}" for c in order if t[c]) or "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
