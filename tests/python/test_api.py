"""The Python API against the command line: a Python loop with the built-in navigator gives
`roverloop run`'s episode bit for bit; observations have their documented shapes; bad input is
an exception naming its place; ground truth equals `record`'s files; a Python driver runs
through `run` and `sweep` with their outcomes and errors.

Environment: ROVERLOOP_BINARY, ROVERLOOP_SOURCE_DIR, and PYTHONPATH with this build's module.
"""

import json
import os
import re
import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest

import roverloop

SOURCE = Path(os.environ.get("ROVERLOOP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BINARY = Path(os.environ.get("ROVERLOOP_BINARY", SOURCE / "build" / "roverloop"))
ROCK_AHEAD = str(SOURCE / "scenarios" / "rock_ahead.yaml")


def cli(*args, cwd=None):
    return subprocess.run([str(BINARY), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=dict(os.environ, DISPLAY=""))


def drive_with_navigator(ep, frames=None):
    """The loop of `roverloop run` in Python: the built-in navigator on each observation."""
    obs, nav, decisions, outcome = ep.reset(), ep.navigator(), [], None
    while outcome is None and (frames is None or len(decisions) < frames):
        d = nav.step(obs.gray, obs.t_s, gyro=obs.gyro_radps, heading=obs.heading_rad,
                     speed=obs.speed_mps)
        decisions.append(d)
        obs, outcome, info = ep.step(d)
    return decisions, outcome


def deterministic(summary):
    return {k: summary[k] for k in ("outcome", "cause", "metrics", "scenario")}


def test_a_python_loop_gives_the_episode_of_roverloop_run(tmp_path):
    done = cli("run", ROCK_AHEAD, "--no-video", "-q", "--out", tmp_path / "run")
    assert done.returncode == 0, done.stderr
    ep = roverloop.Episode(roverloop.Scenario.load(ROCK_AHEAD))
    decisions, outcome = drive_with_navigator(ep)
    ep.write(str(tmp_path / "python"))
    run_csv = (tmp_path / "run" / "trajectory.csv").read_bytes()
    assert (tmp_path / "python" / "trajectory.csv").read_bytes() == run_csv
    run_summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert outcome == run_summary["outcome"]
    assert deterministic(ep.summary()) == deterministic(run_summary)
    # every intermediate result, as perception.jsonl has it
    lines = (tmp_path / "run" / "perception.jsonl").read_text().splitlines()
    assert len(lines) == len(decisions)
    for n in (0, 1, len(lines) // 2, len(lines) - 1):
        assert decisions[n].to_dict() == json.loads(lines[n]), f"frame {n}"
    # and the whole episode in C++ from Python
    assert deterministic(roverloop.run(roverloop.Scenario.load(ROCK_AHEAD))) == deterministic(
        run_summary)


def test_observations_have_their_shapes_and_types():
    sc = roverloop.Scenario.load(ROCK_AHEAD, ["seed=2"])
    assert sc.seed == 2 and sc.name == "rock_ahead" and sc.size == (352, 280)
    ep = roverloop.Episode(sc, seed=3)
    obs = ep.reset()
    assert obs.frame == 0 and obs.t_s == 0.0
    assert obs.gray.shape == (280, 352) and obs.gray.dtype == np.uint8
    assert obs.rgb.shape == (280, 352, 3) and obs.rgb.dtype == np.uint8
    assert obs.gyro_radps is None and obs.speed_mps is None and obs.heading_rad is not None
    assert not obs.gray.flags.writeable
    first = obs.gray.copy()
    obs2, outcome, info = ep.step(1.0, 0.0)
    assert outcome is None and info["frame"] == 0 and info["behaviour"] == "cruise"
    assert obs2.frame == 1 and obs2.t_s > 0 and len(obs2.gyro_radps) == 3
    assert np.array_equal(obs.gray, first), "a later step changed an earlier observation"
    assert ep.summary()["scenario"]["seed"] == 3
    with pytest.raises(RuntimeError, match="ground_truth=True"):
        obs2.gt


def test_bad_input_is_an_exception_that_names_its_place(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"base: {ROCK_AHEAD}\nnav:\n  avoid: {{ttc_treshold_s: 2}}\n")
    with pytest.raises(ValueError, match=r"bad\.yaml:3.*ttc_treshold_s"):
        roverloop.Scenario.load(str(bad))
    with pytest.raises(ValueError, match=r"nav\.avoid\.ttc_threshold_s"):
        roverloop.Scenario.load(ROCK_AHEAD, ["nav.avoid.ttc_threshold_s=-1"])
    with pytest.raises(ValueError, match="no such scenario file"):
        roverloop.Scenario.load(str(tmp_path / "missing.yaml"))
    ep = roverloop.Episode(roverloop.Scenario.load(ROCK_AHEAD, ["limits.max_time_s=1"]))
    with pytest.raises(RuntimeError, match="reset"):
        ep.step(1.0, 0.0)
    ep.reset()
    outcome = None
    while outcome is None:
        _, outcome, info = ep.step(1.0, 0.0)
    assert outcome == "timeout" and "within" in info["cause"]
    with pytest.raises(RuntimeError, match="has ended"):
        ep.step(1.0, 0.0)


def test_commands_and_images_out_of_their_range_are_refused():
    ep = roverloop.Episode(roverloop.Scenario.load(ROCK_AHEAD))
    obs = ep.reset()
    for forward, turn in ((1.5, 0.0), (float("nan"), 0.0), (0.0, -2.0)):
        with pytest.raises(ValueError, match=r"-1 \.\. 1"):
            ep.step(forward, turn)
    nav = ep.navigator()
    with pytest.raises(ValueError, match="uint8"):
        nav.step(obs.gray.astype(np.float32) / 255, obs.t_s)
    with pytest.raises(ValueError, match="uint8"):
        nav.step(obs.rgb, obs.t_s)
    assert ep.step(nav.step(obs.gray, obs.t_s))[1] is None  # the episode goes on
    with pytest.raises(ValueError, match="goal.kind = target"):
        roverloop.Scenario.load(str(SOURCE / "scenarios" / "target_rock.yaml"),
                                ["drive.mode=python", "drive.python=m:f"])


def test_ground_truth_equals_the_files_of_record(tmp_path):
    frames = 4
    done = cli("record", ROCK_AHEAD, "--frames", frames, "--no-video", "--npy", "--out",
               tmp_path / "rec")
    assert done.returncode == 0, done.stderr
    ep = roverloop.Episode(roverloop.Scenario.load(ROCK_AHEAD), ground_truth=True)
    obs, nav = ep.reset(), ep.navigator()
    rec = tmp_path / "rec"
    for i in range(frames):
        name = f"{i:06d}"
        bgr = cv2.imread(str(rec / "frames" / f"{name}.png"))
        assert np.array_equal(obs.rgb, bgr[:, :, ::-1]), f"frame {i}"
        assert np.array_equal(obs.gt["depth_m"], np.load(rec / "depth_npy" / f"{name}.npy"))
        ids = cv2.imread(str(rec / "instances" / f"{name}.png"), cv2.IMREAD_UNCHANGED)
        assert np.array_equal(obs.gt["instances"], ids)
        if i == 0:
            assert obs.gt["flow"] is None and obs.gt["foe"] is None
        else:
            valid = cv2.imread(str(rec / "flow_valid" / f"{name}.png"), cv2.IMREAD_UNCHANGED)
            assert np.array_equal(obs.gt["flow_valid"], valid)
            flow = cv2.readOpticalFlow(str(rec / "flow" / f"{name}.flo"))
            known = valid > 0
            assert known.mean() > 0.3
            assert np.array_equal(obs.gt["flow"][known], flow[known])
            assert len(obs.gt["foe"]) == 2 and obs.gt["ttc"].shape == (280, 352)
        d = nav.step(obs.gray, obs.t_s, gyro=obs.gyro_radps, heading=obs.heading_rad,
                     speed=obs.speed_mps)
        obs, outcome, _ = ep.step(d)
        assert outcome is None
    assert set(obs.gt) == {"depth_m", "instances", "flow", "flow_valid", "foe", "ttc"}


def test_a_python_driver_runs_through_sweep(tmp_path):
    done = cli("sweep", SOURCE / "examples" / "darker_half_sweep.yaml", "--jobs", 2, "--out",
               tmp_path / "sweep")
    assert done.returncode == 0, done.stdout + done.stderr
    rows = [json.loads(l) for l in (tmp_path / "sweep" / "episodes.jsonl").read_text().splitlines()]
    assert len(rows) == 8
    modes = sorted(r["params"]["drive.mode"] for r in rows)
    assert modes == ["navigator"] * 4 + ["python"] * 4
    outcomes = [r["outcome"] for r in rows]
    assert all(o in ("success", "collision", "timeout", "stuck", "tipped") for o in outcomes), outcomes
    python = [r for r in rows if r["params"]["drive.mode"] == "python"]
    assert all(r["metrics"]["avoidance_manoeuvres"] == 0 for r in python)  # not the navigator


def write_driver(folder, body):
    (folder / "driver.py").write_text(f"def policy(obs):\n    {body}\n")
    (folder / "s.yaml").write_text(
        f"base: {ROCK_AHEAD}\ndrive: {{mode: python, python: 'driver:policy'}}\n"
        "limits: {max_time_s: 2}\n")
    return folder / "s.yaml"


@pytest.mark.parametrize("body, message", [
    ("return 1.0, 0.0", None),
    ("return 1 / 0", "raised ZeroDivisionError"),
    ("return 'ahead'", "not \\(forward, turn\\)"),
    ("return float('nan'), 0.0", r"each a finite number in -1 \.\. 1"),
    ("return 2.0, 0.0", r"returned \(2\.0+, 0\.0+\); return \(forward, turn\)"),
])
def test_a_python_driver_in_run_and_its_errors(tmp_path, body, message):
    scenario = write_driver(tmp_path, body)
    done = cli("run", scenario, "--no-video", "-q", "--out", tmp_path / "out")
    if message is None:
        assert done.returncode == 0, done.stderr
        summary = json.loads((tmp_path / "out" / "summary.json").read_text())
        assert summary["outcome"] == "timeout" and summary["metrics"]["distance_m"] > 0.2
        return
    assert done.returncode == 2, done.stderr
    assert "s.yaml: drive.python = 'driver:policy' at frame 0" in done.stderr
    assert re.search(message, done.stderr), done.stderr
    assert done.stderr.count("\n") == 1, "not one line: " + done.stderr


def test_record_runs_a_python_driver_for_several_sequences(tmp_path):
    """One interpreter for the command: NumPy is imported once, not once per sequence."""
    (tmp_path / "driver.py").write_text(
        "import numpy as np\n\ndef policy(obs):\n    return 1.0, float(np.tanh(0.0))\n")
    (tmp_path / "s.yaml").write_text(
        f"base: {ROCK_AHEAD}\ndrive: {{mode: python, python: 'driver:policy'}}\n")
    done = cli("record", tmp_path / "s.yaml", "--seeds", "0..2", "--frames", 3, "--no-video",
               "--out", tmp_path / "rec")
    assert done.returncode == 0, done.stderr
    metas = sorted((tmp_path / "rec").glob("*/meta.json"))
    assert len(metas) == 3
    assert all(json.loads(m.read_text())["frames"] == 3 for m in metas)


def test_a_missing_python_module_is_one_clear_error(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"base: {ROCK_AHEAD}\ndrive: {{mode: python, python: 'nowhere:policy'}}\n")
    done = cli("run", scenario, "--no-video", "-q", "--out", tmp_path / "out")
    assert done.returncode == 2
    assert "s.yaml: drive.python = 'nowhere:policy'" in done.stderr
    assert "No module named 'nowhere'" in done.stderr
    scenario.write_text(f"base: {ROCK_AHEAD}\ndrive: {{mode: python}}\n")
    done = cli("run", scenario, "--no-video", "-q")
    assert done.returncode == 2 and "module:function" in done.stderr
