"""Time to generate a 10-step walk, and time and real-time factor of its MuJoCo playback.

    python benchmarks/gait.py

For biped17 (17 joints) and Talos (32 joints): footsteps, ZMP preview control (1.6 s preview),
whole-body IK at 4 ms and the dynamics filter (its default passes); then the playback under
joint PD at 1 kHz physics with foot contacts.
The baseline in the same run is the ZMP preview control alone, the part every generator needs.
"""

from __future__ import annotations

import time

import jacomp as jc
from jacomp.sim import JointPD
from jacomp.sim.playback import play
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import generate_gait
from jacomp.trajectory.preview import PreviewController

WALKS = {
    "biped17": GaitParameters(steps=10, length=0.06),
    "talos": GaitParameters(steps=10, length=0.1, duration=0.8, double_support=0.2, clearance=0.05),
}


def best_of(fn, repeat: int = 3) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    return best, result


def main() -> None:
    print(
        f"{'robot':<8} {'samples':>7} {'walk [s]':>8} {'preview':>8} {'generate':>9} "
        f"{'playback':>9} {'RTF':>6}"
    )
    for name, parameters in WALKS.items():
        robot = jc.load_robot(name)
        generate, gait = best_of(lambda: generate_gait(robot, parameters))  # noqa: B023
        height = robot.com(robot.q0)[2]
        preview, _ = best_of(lambda: PreviewController(com_height=height, T=0.004).track(gait.samples.zmp))  # noqa: B023
        playback, result = best_of(lambda: play(robot, gait.trajectory, JointPD(robot)), repeat=2)  # noqa: B023
        outcome = "fell" if result.fell else f"stayed up, base x = {result.base_final[0]:.2f} m"
        print(
            f"{name:<8} {len(gait.trajectory):>7} {gait.trajectory.duration:>8.1f} {preview:>7.3f}s "
            f"{generate:>8.2f}s {playback:>8.2f}s {result.simulated / playback:>6.1f}  {outcome}"
        )
    print(
        "preview: ZMP preview control alone; generate: footsteps + preview + IK + dynamics filter; playback:"
    )
    print("MuJoCo with PD at 1 kHz and sole contacts; RTF: simulated time / wall time (best of several).")


if __name__ == "__main__":
    main()
