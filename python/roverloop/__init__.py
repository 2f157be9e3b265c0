"""roverloop: a closed-loop simulator of a small tracked planetary rover with a vision navigator.

    import roverloop
    sc = roverloop.Scenario.load("scenarios/default.yaml", ["seed=3"])
    ep = roverloop.Episode(sc)
    obs = ep.reset()
    while True:
        obs, outcome, info = ep.step(forward=1.0, turn=0.0)
        if outcome:
            break
    print(outcome, ep.summary()["metrics"]["distance_m"])

Episode steps the simulator a camera frame at a time with `roverloop run`'s schedule; Navigator
is the built-in navigator; Observation carries the frame as NumPy arrays. docs/python.md is the
guide.
"""
from ._core import (  # noqa: F401
    Decision,
    Episode,
    GroundTruth,
    Navigator,
    Observation,
    Scenario,
    __version__,
    run,
)

__all__ = ["Decision", "Episode", "GroundTruth", "Navigator", "Observation", "Scenario", "run"]
