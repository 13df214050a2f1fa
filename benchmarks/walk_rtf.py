"""Real-time factor of a compensated Talos walk in MuJoCo: the Python path against the C++ core.

    python benchmarks/walk_rtf.py [--steps N] [--feedback zmp] [--repeats R]

One generated Talos gait, played (`jacomp.sim.playback.play`) under the robot's joint servos
with the `WalkingCompensator` on each backend, in the same process, alternating the backends
``repeats`` times. The real-time factor is simulated time over the CPU time of this thread
(`time.thread_time`: the machine is shared, and wall time would count the other processes'),
the best of the repeats. The compensator's own share is timed too: the CPU time spent in the two
`Compensator.step` calls of the walker, the rest being MuJoCo, the sensors, the estimator, the
feedback law and the walker's own kinematics, which the backend does not change.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import jacomp as jc
from jacomp.compensator import default_backend
from jacomp.sim import JointPD
from jacomp.sim.playback import Playback, play
from jacomp.trajectory.files import Trajectory
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import generate_gait
from jacomp.walking import FEEDBACKS, WalkingCompensator

BACKENDS = ("python", "core")


class _StepTimer:
    """Wraps a compensator's ``step`` and sums the CPU time spent in it, s."""

    def __init__(self, step: Callable[..., jc.Correction]) -> None:
        self._step, self.seconds = step, 0.0

    def __call__(self, **inputs: object) -> jc.Correction:
        start = time.thread_time()
        try:
            return self._step(**inputs)
        finally:
            self.seconds += time.thread_time() - start


def run(
    robot: jc.Robot, trajectory: Trajectory, feedback: str, backend: str
) -> tuple[Playback, float, float]:
    """One compensated playback: its outcome, its CPU time and the CPU time in the steps, s."""
    walker = WalkingCompensator(robot, trajectory, feedback=feedback, backend=backend)  # type: ignore[arg-type]
    timers = []
    for compensator in walker._compensators:
        timer = _StepTimer(compensator.step)
        compensator.step = timer  # type: ignore[method-assign]
        timers.append(timer)
    start = time.thread_time()
    result = play(robot, trajectory, JointPD(robot), walker=walker)
    return result, time.thread_time() - start, sum(t.seconds for t in timers)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6, help="steps of the generated walk (default: 6)")
    parser.add_argument("--feedback", choices=FEEDBACKS, default="zmp", help="CoM law (default: zmp)")
    parser.add_argument("--repeats", type=int, default=5, help="playbacks per backend (default: 5)")
    args = parser.parse_args()
    if default_backend() != "core":
        raise SystemExit("walk_rtf.py compares the backends: install the core (docs/core.md)")

    robot = jc.load_robot("talos")
    gait = GaitParameters(steps=args.steps, length=0.1, duration=0.8, double_support=0.2, clearance=0.05)
    trajectory = generate_gait(robot, gait).trajectory
    print(
        f"Talos, {args.steps} steps, {len(trajectory)} samples of {trajectory.T * 1e3:g} ms "
        f"({len(trajectory) * trajectory.T:.2f} s), {args.feedback} law; CPU time of this thread, "
        f"best of {args.repeats}"
    )
    best: dict[str, tuple[Playback, float, float]] = {}
    for _ in range(args.repeats):
        for backend in BACKENDS:
            outcome = run(robot, trajectory, args.feedback, backend)
            if backend not in best or outcome[1] < best[backend][1]:
                best[backend] = outcome
    print(f"{'backend':<8} {'fell':<5} {'CPU':>7} {'RTF':>6} {'in steps':>9} {'per step':>9} {'the rest':>9}")
    for backend, (result, seconds, in_steps) in best.items():
        print(
            f"{backend:<8} {result.fell!s:<5} {seconds:>6.2f}s {result.simulated / seconds:>6.2f} "
            f"{in_steps:>8.2f}s {in_steps / len(result.log) * 1e6:>7.1f}µs {seconds - in_steps:>8.2f}s"
        )
    (_, python_cpu, python_steps), (_, core_cpu, core_steps) = best["python"], best["core"]
    print(
        f"core / python: real-time factor x{python_cpu / core_cpu:.2f}; the compensator's steps "
        f"x{python_steps / core_steps:.2f} faster, {100 * python_steps / python_cpu:.0f} % of the loop's "
        f"CPU time on the Python path, {100 * core_steps / core_cpu:.0f} % on the core"
    )


if __name__ == "__main__":
    main()
