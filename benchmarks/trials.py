"""Throughput of robustness trials: trials per core-minute, and a closed-loop sample against an
open-loop one on the same robot.

    python benchmarks/trials.py [--trials N]

For biped17, Talos and the G1, 10-step walks: N paired trials (masses ±10 %) of each controller,
open loop and the robot's default walking compensator (the campaigns' "compensated": its
description's law, gains and step adjustment), run one after the other in this process through
the campaign's own trial runner (plant build, draw, playback), so one core; then the cost of one
control sample, the compensated loop (sensors, estimator, compensator, servos, physics) against
the open-loop replay (servos and physics) on the nominal plant, best of three runs, in this
thread's CPU time (the machine may be shared), and within the compensated sample the walking
compensator's step (estimator, feedback law, targets, the compensator).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from jacomp.sim import JointPD, MujocoPlant
from jacomp.sim.playback import play
from jacomp.sim.sensors import Sensors
from jacomp.trials import TrialTask, parse_campaign, run_trial
from jacomp.trials.runner import prepare
from jacomp.walking import WalkingCompensator

WALKS = {
    "biped17": "{steps = 10, length = 0.06}",
    "talos": "{steps = 10, length = 0.1, duration = 0.8, double_support = 0.2, clearance = 0.05}",
    "g1": "{steps = 10, length = 0.1}",
}
"""The walks of the walking bar (examples/trials/walking-bar-<robot>.toml)."""

CAMPAIGN = """
robot = "{robot}"
seed = 1
trials = {trials}
[walk]
gait = {walk}
[[controllers]]
name = "open-loop"
kind = "open_loop"
[[controllers]]
name = "compensated"
kind = "compensated"
[[levels]]
name = "masses"
mass_scale = {{uniform = [0.9, 1.1]}}
"""


def _time_steps(walker: WalkingCompensator, spent: list[float]) -> None:
    """Add the CPU time of this thread in each of ``walker``'s steps to ``spent[0]``, s."""
    step = walker.step

    def timed(k, **inputs):
        start = time.thread_time()
        correction = step(k, **inputs)
        spent[0] += time.thread_time() - start
        return correction

    walker.step = timed


def per_sample(robot, trajectory, *, compensated: bool) -> tuple[float, float]:
    """Best CPU time of this thread per control sample over three playbacks, and of the walking
    compensator's step within it (0 open loop), s."""
    best, best_walker = float("inf"), float("inf")
    for _ in range(3):
        plant = MujocoPlant(robot)
        walker = WalkingCompensator(robot, trajectory) if compensated else None
        sensors = Sensors(plant, T=trajectory.T) if compensated else None
        spent = [0.0]
        if walker is not None:
            _time_steps(walker, spent)
        start = time.thread_time()
        result = play(robot, trajectory, JointPD(robot), plant=plant, walker=walker, sensors=sensors)
        best = min(best, (time.thread_time() - start) / len(result.log))
        best_walker = min(best_walker, spent[0] / len(result.log))
    return best, best_walker


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=4, help="paired trials per robot (default: 4)")
    args = parser.parse_args()
    print(
        f"{'robot':<8} {'trials':>6} {'trials/core-min':>15} {'open-loop trial':>15} {'compensated':>11} "
        f"{'open sample':>11} {'closed sample':>13} {'walker step':>11} {'closed/open':>11}"
    )
    for name, walk in WALKS.items():
        text = CAMPAIGN.format(robot=name, trials=args.trials, walk=walk)
        campaign = parse_campaign(text, path=Path(f"benchmark-{name}.toml"))
        setup = prepare(campaign.robot, campaign.walk)  # once per worker in a campaign: not timed
        walls: dict[str, list[float]] = {"open-loop": [], "compensated": []}
        falls = dict.fromkeys(walls, 0)
        for i in range(args.trials):
            for controller in walls:
                start = time.thread_time()
                record = run_trial(campaign, TrialTask("trial", "masses", i, controller))
                walls[controller].append(time.thread_time() - start)
                falls[controller] += record.fell
        total = sum(map(sum, walls.values()))
        rate = 60.0 * sum(map(len, walls.values())) / total
        mean = {k: sum(v) / len(v) for k, v in walls.items()}
        open_sample, _ = per_sample(setup.robot, setup.trajectory, compensated=False)
        closed_sample, walker_step = per_sample(setup.robot, setup.trajectory, compensated=True)
        opened, closed = mean["open-loop"], mean["compensated"]
        print(
            f"{name:<8} {2 * args.trials:>6} {rate:>15.1f} {opened:>14.2f}s {closed:>10.2f}s "
            f"{open_sample * 1e6:>9.0f}µs {closed_sample * 1e6:>11.0f}µs {walker_step * 1e6:>9.0f}µs "
            f"{closed_sample / open_sample:>11.2f}"
            f"  falls: open loop {falls['open-loop']}/{args.trials}, "
            f"compensated {falls['compensated']}/{args.trials}"
        )
    print(
        "trials/core-min: paired trials (half open loop, half compensated) per CPU minute of one core; a "
        "sample: one\ncontrol period of the walk (the physics at 1 kHz inside it); walker step: the walking "
        "compensator's share\nof the compensated sample; closed/open: the issue aims for at most 1.5.\n"
        "A trial that falls stops early, so falls make trials cheaper."
    )


if __name__ == "__main__":
    main()
