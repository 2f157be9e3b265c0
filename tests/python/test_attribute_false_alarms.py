"""examples/attribute_false_alarms.py on a sweep folder written here: each cause it names comes
from the truth that defines it, only false alarms are counted, and a folder that is not a scored
sweep is refused."""
import importlib.util
import json
import os

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location(
    "attribute_false_alarms", os.path.join(HERE, "..", "..", "examples",
                                           "attribute_false_alarms.py"))
attr = importlib.util.module_from_spec(spec)
spec.loader.exec_module(attr)


def frame(n, error=0.2, instance=0, ttc=2.0, true_ttc=2.1, alarm=False, hazard=0, frame_no=0):
    """One perception record: n obstacle features in the triggering cluster 0, one ground feature
    in cluster 1."""
    return {
        "frame": frame_no,
        "t_s": frame_no / 7.0,
        "flow_ttc_s": [ttc] * n + [9.0],
        "flow_place": [[0.0, 0.1, True]] * n + [[0.0, 0.0, False]],
        "flow_cluster": [0] * n + [1],
        "clusters": [{"threat": True}, {"threat": False}],
        "score": {"alarm": alarm, "hazard_in_reach": hazard,
                  "flow_error_px": [error] * n + [0.1], "flow_instance": [instance] * n + [0],
                  "flow_true_ttc_s": [true_ttc] * n + [9.0]},
    }


CASES = {
    "skyline": frame(3, error="skyline"),
    "a rock": frame(3, instance=5),
    "wrong track": frame(3, error=4.5),
    "wrong TTC": frame(3, ttc=0.5, true_ttc=12.0),
    "ground placed high": frame(3),
}


@pytest.mark.parametrize("cause", list(CASES))
def test_each_cause_from_its_truth(cause):
    got, counts = attr.attribute([CASES[cause]], 0, ttc_tolerance=0.25)
    assert got == cause
    assert counts[cause] == 3, "the ground feature outside the trigger is not counted"


def test_no_truth_is_the_skyline_even_on_a_rock():
    record = frame(3, error=None, instance=5)
    assert attr.attribute([record], 0, ttc_tolerance=0.25)[0] == "skyline"


def test_the_confirming_frame_before_counts_and_the_majority_decides():
    records = [frame(3, error="skyline"), frame(2, ttc=0.5, true_ttc=12.0)]
    cause, counts = attr.attribute(records, 1, ttc_tolerance=0.25)
    assert cause == "skyline" and counts == {"skyline": 3, "wrong TTC": 2}


def write_sweep(root, records, score=True):
    ep = root / "episodes" / "c0000-s0001"
    ep.mkdir(parents=True)
    (root / "episodes.jsonl").write_text(
        json.dumps({"key": "c0000-s0001", "seed": 1, "config": 0, "outcome": "success"}) + "\n")
    if not score:
        records = [{k: v for k, v in r.items() if k != "score"} for r in records]
    (ep / "perception.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))


def test_a_sweep_folder_gives_a_line_per_false_alarm_and_the_tally(tmp_path, capsys):
    records = [frame(3, error="skyline", frame_no=0),
               frame(3, error="skyline", alarm=True, frame_no=1),  # false: nothing in reach
               frame(3, instance=5, alarm=True, hazard=1, frame_no=2)]  # a true alarm
    write_sweep(tmp_path, records)
    assert attr.main([str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "c0000-s0001 (seed 1) frame 1 t = 0.1 s: skyline" in out
    assert "frame 2" not in out
    assert out.strip().endswith("configuration 0: false alarms by cause: skyline 1")


def test_an_unscored_sweep_or_another_folder_is_refused(tmp_path, capsys):
    assert attr.main([str(tmp_path / "missing")]) == 2
    assert "episodes.jsonl: no such file" in capsys.readouterr().err
    write_sweep(tmp_path, [frame(3)], score=False)
    assert attr.main([str(tmp_path)]) == 2
    assert "score: true" in capsys.readouterr().err
