"""The largest sideways push toward the stance foot that a walk without crossing steps can survive.

    python benchmarks/push_limit.py [summary.json of a sideways push-margin campaign ...]

On the linear inverted pendulum the DCM ξ = c + ċ/ω jumps by Δv/ω at a push Δv; from then on the
CoP must reach ξ for the robot to stop. Pushed in single support toward the stance foot, the only
foot on the ground is the stance foot, and the swing foot may not cross it (issue 12's bound), so
the CoP is at most at that sole's outer edge: Δv > ω (y_edge − ξ_y) cannot be caught by stepping
or by the ankles (angular momentum about the CoM, a hip strategy, is left out of this bound).
For the walk of each sideways push campaign (examples/trials/pushes-<robot>-sideways.toml), this
prints that Δv at the middle of each single support, where the campaigns push. Given the
summary.json of sideways margin campaigns (pushes to a random side), it also prints each
controller's margins split by the push's side relative to the stance foot.
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

import numpy as np

from jacomp.trials import parse_campaign
from jacomp.trials.runner import prepare
from jacomp.walking.plan import WalkPlan

CAMPAIGNS = Path(__file__).parent.parent / "examples" / "trials"
"""Where the sideways push campaigns are (``pushes-<robot>-sideways.toml``): their walks."""


def toward_stance_limits(path: Path) -> list[float]:
    """Δv (m/s) that puts the planned DCM on the stance sole's outer edge, at each mid single
    support of the walk of campaign ``path``."""
    campaign = parse_campaign(path.read_text(), path=path)
    setup = prepare(campaign.robot, campaign.walk)
    plan = WalkPlan.of(setup.trajectory)
    if setup.robot.sole_size is None:
        raise SystemExit(f"{campaign.robot}: no [soles] size in its description")
    half_width = setup.robot.sole_size[1] / 2
    limits = []
    for middle in plan.single_support_midpoints():
        stance = int(plan.support[middle])
        outward = 1.0 if stance == 0 else -1.0  # the left sole (0) is on the +y side
        edge = plan.soles[stance, middle, 1] + outward * half_width
        limits.append(float(outward * (edge - plan.dcm(middle)[1]) * plan.omega))
    return limits


def split_by_side(path: Path) -> None:
    """Margins of a sideways push campaign, by the push's side relative to the stance foot."""
    summary = json.loads(path.read_text())
    trials_path = path.parent / "trials.jsonl"
    config = parse_campaign((path.parent / "campaign.toml").read_text(), path=path.parent / "campaign.toml")
    setup = prepare(config.robot, config.walk)
    plan = WalkPlan.of(setup.trajectory)
    middles = plan.single_support_midpoints()
    sides: dict[int, str] = {}
    for line in trials_path.read_text().splitlines():
        record = json.loads(line)
        push = record.get("parameters", {}).get("push")
        if record.get("kind") != "margin" or not isinstance(push, dict) or record["trial"] in sides:
            continue
        stance = int(plan.support[middles[int(push["step"]) - 1]])  # step k: the k-th single support
        toward = (push["direction"] == "left") == (stance == 0)
        sides[record["trial"]] = "toward the stance foot" if toward else "away from it"
    print(f"\n{path}: margins (m/s) by side, median over seeds")
    for controller, result in summary["margins"]["controllers"].items():
        by_side: dict[str, list[float]] = {}
        for seed, margin in enumerate(result["margins"]):
            by_side.setdefault(sides.get(seed, "unknown"), []).append(margin)
        text = ", ".join(
            f"{side}: {statistics.median(values):.2f} on {len(values)} seeds"
            for side, values in sorted(by_side.items())
        )
        print(f"  {controller:<14} median {result['median']:.2f}; {text}")


def main() -> None:
    print("robot    Δv toward the stance foot that puts the DCM on its outer sole edge, mid single support")
    for path in sorted(CAMPAIGNS.glob("pushes-*-sideways.toml")):
        limits = toward_stance_limits(path)
        name = path.stem.split("-")[1]
        print(f"{name:<8} median {np.median(limits):.2f} m/s (steps: {min(limits):.2f}-{max(limits):.2f})")
    print(
        "A push toward the stance foot beyond it cannot be caught without a crossing step; with the\n"
        "side drawn at random, half the seeds are bounded by it, and so is the median margin."
    )
    for argument in sys.argv[1:]:
        split_by_side(Path(argument))


if __name__ == "__main__":
    main()
