"""Collision-checked waypoints per second for the whole two-arm truck cell, and the time of its
reachability report (prints figures).

Run: ``.venv/bin/python benchmarks/bench_cell.py``. Prints the rate of checked motions with and
without the clearance skips of :mod:`roboasm.workcell.sweep` (the figure before them), and the
time of one planned move. The motions are joint moves at the cell's own resolution
(:func:`~roboasm.workcell.motion.joint_waypoints`, no point moving more than 4 mm between two
waypoints), each run five times.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from roboasm.workcell import cell as cell_module
from roboasm.workcell import motion, sweep
from roboasm.workcell.sim import Simulation

ROOT = Path(__file__).resolve().parents[1]
_REPEATS = 5
"""Each motion is checked this many times and the mean is printed (one check of a motion takes
only milliseconds, so one would be mostly noise)."""


def _every_waypoint(moved: np.ndarray, k: int, clearance: float) -> int:
    """The check of every waypoint (no clearance skips): the figure before them."""
    return k + 1


class _Sweep:
    """:mod:`roboasm.workcell.sweep` with another choice of the next waypoint to check."""

    def __init__(self, step: object) -> None:
        self.next_check, self.travel, self.MARGIN = step, sweep.travel, sweep.MARGIN


def _planned(sim: Simulation) -> None:
    """Time of one planned move around the other robot's gripper (the scene of tests/test_transit.py)."""
    from roboasm.types import Pose

    down = (0.0, 1.0, 0.0, 0.0)
    times, vias = [], 0
    for _ in range(5):
        fresh = Simulation(sim.layout)
        fresh.workcell.robot("robot_left").move_to(Pose(position=(0.026, -0.264, 0.382), quaternion=down))
        t0 = time.perf_counter()
        fresh.workcell.robot("robot_right").move_to(Pose(position=(-0.19, -0.421, 0.242), quaternion=down))
        times.append(time.perf_counter() - t0)
        vias = len(fresh.log[-1].via)
    median = np.median(times) * 1e3
    print(
        f"planned move_to around the other robot's gripper: {median:.0f} ms median of 5, {vias} via point(s)"
    )


def main() -> None:
    from roboasm.workcell.layout import load_layout

    t0 = time.perf_counter()
    sim = Simulation(load_layout(ROOT / "examples" / "skateboard_truck"))
    print(f"cell build (MJCF + compile): {(time.perf_counter() - t0) * 1e3:.0f} ms")
    cell = sim.cell
    start = cell.state.copy_deep()
    for robot, label in (("robot_right", "bare flange"), ("robot_left", "carrying its gripper")):
        home = np.array(cell.state.joints[robot])
        goal = home + np.array([0.6, 0.2, -0.3, 0.3, 0.5, 1.0])
        waypoints = motion.joint_waypoints(home, goal, sim.tool_length(robot))
        for how, step in (("every waypoint", _every_waypoint), ("clearance skips", sweep.next_check)):
            cell_module.sweep = _Sweep(step)  # type: ignore[assignment]
            dt = 0.0
            for _ in range(_REPEATS):
                t0 = time.perf_counter()
                cell.check_motion(robot, waypoints)
                dt += (time.perf_counter() - t0) / _REPEATS
                cell.apply(start)
            rate = len(waypoints) / dt
            print(
                f"check_motion, {label}, {how}: {len(waypoints)} waypoints, {dt * 1e3:.1f} ms, {rate:,.0f}/s"
            )
        cell_module.sweep = sweep
    _planned(sim)
    home = np.array(cell.state.joints["robot_left"])
    states = home + np.random.default_rng(0).uniform(-0.5, 0.5, (2000, 6))
    with cell.probe("robot_left") as check:
        t0 = time.perf_counter()
        for q in states:
            check(q)
        dt = time.perf_counter() - t0
    print(f"one planner validity check (probe, arm carrying its gripper): {dt / 2000 * 1e6:.1f} us")
    from roboasm.planning.reach import reachability

    report = reachability(sim.layout)
    print(f"reachability report: {len(report.rows)} targets, {report.seconds:.2f} s")


if __name__ == "__main__":
    main()
