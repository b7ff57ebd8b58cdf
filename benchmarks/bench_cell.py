"""Collision-checked waypoints per second for the whole two-arm truck cell, and the time of its
reachability report (prints figures).

Run: ``.venv/bin/python benchmarks/bench_cell.py``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    from roboasm.workcell.layout import load_layout
    from roboasm.workcell.sim import Simulation

    t0 = time.perf_counter()
    sim = Simulation(load_layout(ROOT / "examples" / "skateboard_truck"))
    print(f"cell build (MJCF + compile): {(time.perf_counter() - t0) * 1e3:.0f} ms")
    cell = sim.cell
    start = cell.state.copy_deep()
    for robot, label in (("robot_right", "bare flange"), ("robot_left", "carrying its gripper")):
        home = np.array(cell.state.joints[robot])
        waypoints = home + np.linspace(0, 1, 2000)[:, None] * np.array([0.6, 0.2, -0.3, 0.3, 0.5, 1.0])
        t0 = time.perf_counter()
        cell.check_motion(robot, waypoints)
        dt = time.perf_counter() - t0
        rate = len(waypoints) / dt
        print(f"check_motion, {label}: {len(waypoints)} waypoints, {dt * 1e3:.0f} ms, {rate:,.0f}/s")
        cell.apply(start)
    t0 = time.perf_counter()
    for _ in range(2000):
        cell.hits()
    dt = time.perf_counter() - t0
    print(f"mj_collision + vectorised filter alone: {dt / 2000 * 1e6:.1f} us/waypoint")
    from roboasm.workcell.reach import reachability

    report = reachability(sim.layout)
    print(f"reachability report: {len(report.rows)} targets, {report.seconds:.2f} s")


if __name__ == "__main__":
    main()
