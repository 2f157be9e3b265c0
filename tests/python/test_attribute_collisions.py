"""examples/attribute_collisions.py on a sweep folder written here: each stage it names comes
from the figures that define it, and a folder that is not a scored sweep is refused."""
import importlib.util
import json
import os

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location(
    "attribute_collisions", os.path.join(HERE, "..", "..", "examples", "attribute_collisions.py"))
attr = importlib.util.module_from_spec(spec)
spec.loader.exec_module(attr)

ROCK = 7


def frame(t, behaviour="heading", on_rock=0, obstacle=False, cluster_ttc=None):
    """One perception record: `on_rock` vectors on the rock (cluster 0), one on the ground."""
    n = on_rock + 1
    return {
        "t_s": t,
        "decision": {"behaviour": behaviour},
        "flow_ttc_s": [2.0] * n,
        "flow_place": [[0.0, 0.1, obstacle]] * on_rock + [[0.0, 0.0, False]],
        "flow_cluster": [0] * n,
        "clusters": [{"ttc_s": cluster_ttc}],
        "score": {"flow_instance": [ROCK] * on_rock + [0], "flow_true_ttc_s": [2.2] * n},
    }


CASES = {
    "avoided, still hit": [frame(0.5, "avoid", 3, True, 2.0), frame(1.0)],
    "not seen": [frame(0.5), frame(1.0)],
    "seen, never an obstacle": [frame(0.5, on_rock=3), frame(1.0, on_rock=2)],
    "obstacle, no threat": [frame(0.5, on_rock=3, obstacle=True, cluster_ttc=4.0)],
    "threat, not avoided": [frame(0.5, on_rock=3, obstacle=True, cluster_ttc=2.5)],
}


@pytest.mark.parametrize("stage", list(CASES))
def test_each_stage_from_its_figures(stage):
    got, figures = attr.attribute(CASES[stage], ROCK, window_s=3.0, threshold_s=3.0)
    assert got == stage
    if stage == "seen, never an obstacle":
        assert figures["frames_seen"] == 2 and figures["obstacle_frames"] == 0
        assert figures["median_ttc_rel_error"] == pytest.approx(0.2 / 2.2, abs=1e-3)


def test_frames_before_the_window_do_not_count():
    records = [frame(0.0, "avoid", 3, True, 2.0), frame(5.0, on_rock=3)]
    assert attr.attribute(records, ROCK, window_s=3.0, threshold_s=3.0)[0] == \
        "seen, never an obstacle"


def write_sweep(root, records, score=True):
    ep = root / "episodes" / "c0000-s0001"
    ep.mkdir(parents=True)
    (root / "episodes.jsonl").write_text(
        json.dumps({"key": "c0000-s0001", "seed": 1, "outcome": "collision"}) + "\n" +
        json.dumps({"key": "c0000-s0002", "seed": 2, "outcome": "success"}) + "\n")
    (ep / "summary.json").write_text(json.dumps({"collision_rock": ROCK}))
    if not score:
        records = [{k: v for k, v in r.items() if k != "score"} for r in records]
    (ep / "perception.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))


def test_a_sweep_folder_gives_a_line_per_collision_and_the_tally(tmp_path, capsys):
    write_sweep(tmp_path, CASES["obstacle, no threat"])
    assert attr.main([str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "c0000-s0001 (seed 1): rock 7: obstacle, no threat" in out
    assert "c0000-s0002" not in out
    assert out.strip().endswith("collisions by stage: obstacle, no threat 1")


def test_an_unscored_sweep_or_another_folder_is_refused(tmp_path, capsys):
    assert attr.main([str(tmp_path / "missing")]) == 2
    assert "episodes.jsonl: no such file" in capsys.readouterr().err
    write_sweep(tmp_path, CASES["not seen"], score=False)
    assert attr.main([str(tmp_path)]) == 2
    assert "score: true" in capsys.readouterr().err
