"""Benchmark of the 3D road: the full Mugello lap on ``mugello_3d`` against its level twin.

    python scripts/bench_road.py [--runs 3]

Each case runs in a fresh process: build, then ``--runs`` cold solves from the project's own
quasi-steady guess (periodic lap, default mesh, fast solver path). Prints the median cold
solve (wall and the process's CPU time: on a shared machine the CPU time estimates an idle
run), IPOPT iterations, the lap time, and the 3D/level ratio measured in the same run. Target
(issue 16): the 3D lap converges cold and takes at most 1.5 times the level lap.
"""

import argparse
import statistics
import time
from concurrent.futures import ProcessPoolExecutor


def measure(case: str, runs: int) -> dict:
    """Build and cold solves of one case ("3d" or "level") in this (fresh) process."""
    from moto_exu import ManoeuvreProblem, ManoeuvreSettings, load_bike, load_track
    from moto_exu.road_study import level_twin

    bike = load_bike("aprilia_250_1998")
    t0 = time.perf_counter()
    track = load_track("mugello_3d")
    if case == "level":
        track = level_twin(track)
    prob = ManoeuvreProblem(track, ManoeuvreSettings(mode="lap"))
    out = {"build": time.perf_counter() - t0, "walls": [], "cpus": [], "iters": []}
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        res = prob.solve(bike)
        out["walls"].append(time.perf_counter() - t0)
        out["cpus"].append(time.process_time() - c0)
        out["iters"].append(res.meta["iterations"])
    out["lap"] = res.lap_time
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    runs = ap.parse_args().runs
    rows = {}
    for case in ("level", "3d"):
        with ProcessPoolExecutor(max_workers=1) as ex:
            rows[case] = ex.submit(measure, case, runs).result()
        r = rows[case]
        wall, cpu = statistics.median(r["walls"]), statistics.median(r["cpus"])
        print(f"{case:6s} build {r['build']:5.1f} s, cold median {wall:6.1f} s wall, "
              f"{cpu:6.1f} s CPU, iterations {r['iters']}, "
              f"lap {r['lap']:.3f} s", flush=True)
    ratio = (statistics.median(rows["3d"]["walls"]) + rows["3d"]["build"]) / (
        statistics.median(rows["level"]["walls"]) + rows["level"]["build"])
    cpu = statistics.median(rows["3d"]["cpus"]) / statistics.median(rows["level"]["cpus"])
    print(f"3D / level, build + cold median: {ratio:.2f} wall, {cpu:.2f} CPU (target <= 1.5)")


if __name__ == "__main__":
    main()
