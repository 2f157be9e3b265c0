"""The Python loop's overhead over the C++ loop, per camera frame, A/B in one run.

    PYTHONPATH=build/python python3 tests/bench/bench_python.py [SCENARIO] [--repeats N]

A: roverloop.run(), the whole episode in C++ (run_episode, as `roverloop run` without files).
B: the same episode stepped from Python: Episode.reset/step with the built-in Navigator on each
   Observation (images copied into NumPy, the GIL released while stepping).
Both give the same trajectory; the runs alternate A, B, A, B, ... so that drift hits both.
"""

import argparse
import statistics
import time

import roverloop


def python_loop(sc):
    t0 = time.perf_counter()
    ep = roverloop.Episode(sc)
    obs, nav, outcome = ep.reset(), ep.navigator(), None
    while outcome is None:
        d = nav.step(obs.gray, obs.t_s, gyro=obs.gyro_radps, heading=obs.heading_rad,
                     speed=obs.speed_mps)
        obs, outcome, _ = ep.step(d)
    return time.perf_counter() - t0, ep.summary()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="scenarios/open_plain.yaml")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    sc = roverloop.Scenario.load(a.scenario)
    cpp, py = [], []
    for _ in range(a.repeats):
        s = roverloop.run(sc)
        cpp.append(s["timing"]["wall_s"] / s["metrics"]["frames"])
        wall, s2 = python_loop(sc)
        assert s2["metrics"] == s["metrics"], "the Python loop drove another episode"
        py.append(wall / s2["metrics"]["frames"])
    c, p = statistics.median(cpp), statistics.median(py)
    print(f"{a.scenario}: {s['metrics']['frames']} frames, {s['outcome']}, median of {a.repeats}")
    print(f"  C++ loop     {1e3 * c:7.2f} ms/frame")
    print(f"  Python loop  {1e3 * p:7.2f} ms/frame   overhead {100 * (p - c) / c:+.1f} %")


if __name__ == "__main__":
    main()
