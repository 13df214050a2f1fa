"""Robustness trials: configuration, paired draws, statistics, resume, Dask, outputs."""

import io
import json
import math
import re
import shutil
from dataclasses import replace
from pathlib import Path

import pytest
from scipy.stats import binomtest

import jacomp as jc
from jacomp.cli import main
from jacomp.compensator import default_backend
from jacomp.errors import CampaignMismatch, ConfigError, ResultsFormatError
from jacomp.trials import (
    CONFIG_NAME,
    RESULTS_NAME,
    ResultsFile,
    TrialTask,
    mcnemar_exact,
    parse_campaign,
    run_campaign,
    wilson_interval,
)
from jacomp.trials.execution import Progress
from jacomp.trials.margins import bisect, sweep
from jacomp.trials.progress import ProgressLine
from jacomp.trials.runner import draw_task, prepare

CAMPAIGN = """
name = "test"
robot = "biped17"
seed = 3
trials = 2

[walk]
gait = {steps = 2, length = 0.06, start = 0.8, end = 0.5}  # short: a fast test

[[controllers]]
name = "open-loop"
kind = "open_loop"

[[controllers]]
name = "zmp"
kind = "compensated"
feedback = "zmp"

[common]
mass_scale = {uniform = [0.9, 1.1]}

[[levels]]
name = "payload"
payload = {fraction = 0.2}

[[levels]]
name = "push"
push = {delta_v = 0.3, direction = {choice = ["left", "right"]}, step = {integers = [1, 2]}}
sensors = {delay = 0.004}

[margins]
disturbance = "push"
range = [0.0, 1.0]
seeds = 1
iterations = 1

[margins.errors]
push = {direction = "forward", step = 1}
"""


def sorted_lines(folder: Path) -> list[str]:
    return sorted((folder / RESULTS_NAME).read_text().splitlines())


@pytest.fixture(scope="module")
def config(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("config") / "campaign.toml"
    path.write_text(CAMPAIGN)
    return path


@pytest.fixture(scope="module")
def serial(config, tmp_path_factory) -> tuple[Path, object]:
    out = tmp_path_factory.mktemp("serial")
    return out, run_campaign(config, out, serial=True)


def parse(text: str, tmp_path: Path):
    return parse_campaign(text, path=tmp_path / "c.toml")


# -- configuration ---------------------------------------------------------------------------


CONFIG_ERRORS = [  # (in the campaign above, replace, by, and the message says)
    ("seed = 3", "seed = 3\nsede = 1", "unknown key 'sede'; valid keys: name, robot, seed, trials"),
    ('robot = "biped17"', 'robot = "bipd17"', "unknown robot 'bipd17'; valid: biped17, g1, scara4, talos"),
    ('kind = "compensated"', 'kind = "closed"', "controllers[1].kind: unknown value 'closed'; valid: open"),
    ('feedback = "zmp"', 'feedback = "lqr"', "unknown value 'lqr'; valid: com, zmp, dcm"),
    ("uniform = [0.9", "gauss = [0.9", "common.mass_scale: unknown distribution 'gauss'; valid for a number"),
    ("uniform = [0.9, 1.1]", "normal = [1.0, 0.1]", "normal [1, 0.1], which is unbounded; use uniform"),
    ("payload = {fraction", "payload = {mass", "levels[payload].payload.mass: unknown key 'mass'; valid"),
    ('choice = ["left", "right"]', 'choice = ["up"]', "unknown value 'up'; valid: forward, backward, left"),
    ("sensors = {delay", "sensors = {latency", "unknown key 'latency'; valid keys: encoder_noise"),
    ("push = {direction", "push = {delta_v = 1, direction", "the margins' bisection sets it: remove it"),
    ('disturbance = "push"', 'disturbance = "wind"', "unknown value 'wind'; valid: payload, slope, push"),
    ("gait = {steps", 'file = "walk.csv"\ngait = {steps', "give exactly one of gait, file, database"),
    ("steps = 2", "steps = 0", "walk.gait: steps must be a whole number >= 1"),
    ("trials = 2", "trials = 2.5", "trials: expected a whole number"),
    ('feedback = "zmp"', 'feedback = "zmp"\nbackend = "cpp"', "unknown value 'cpp'; valid: python, core"),
    ('kind = "open_loop"', 'kind = "open_loop"\nbackend = "core"', "controllers[0].backend: unknown key"),
    ('feedback = "zmp"', 'feedback = "zmp"\nestimator = "imu"', "unknown value 'imu'; valid: plan, force"),
    ("seed = 3", "seed = 3\nsettle = -1.0", "settle: must be >= 0, got -1.0"),
]


@pytest.mark.parametrize(("old", "new", "message"), CONFIG_ERRORS)
def test_config_errors_name_the_key_and_the_valid_choices(tmp_path, old, new, message):
    assert old in CAMPAIGN
    with pytest.raises(ConfigError) as error:
        parse(CAMPAIGN.replace(old, new, 1), tmp_path)
    assert message in str(error.value)
    assert str(error.value).startswith(str(tmp_path / "c.toml"))


def test_config_reads_every_part(tmp_path):
    campaign = parse(CAMPAIGN, tmp_path)
    assert [c.name for c in campaign.controllers] == ["open-loop", "zmp"]
    assert campaign.reference.name == "open-loop"
    assert [level.name for level in campaign.levels] == ["payload", "push"]
    # the common errors are under every level, and its own entries are the level's
    assert all(level.mass_scale == campaign.levels[0].mass_scale for level in campaign.levels)
    assert campaign.margins.disturbance == "push" and campaign.margins.errors.push.delta_v is None
    assert campaign.margins.level(0.5).push.delta_v.value == 0.5


def test_config_estimator_of_a_compensated_controller(tmp_path):
    assert parse(CAMPAIGN, tmp_path).controllers[1].estimator == "plan"
    force = parse(CAMPAIGN.replace('feedback = "zmp"', 'feedback = "zmp"\nestimator = "force"'), tmp_path)
    assert force.controllers[1].estimator == "force"


def test_config_backend_of_a_compensated_controller(tmp_path, monkeypatch):
    import jacomp.trials.config

    campaign = parse(CAMPAIGN, tmp_path)
    assert campaign.controllers[0].backend is None  # open loop: no compensator
    assert campaign.controllers[1].backend == default_backend()
    python = parse(CAMPAIGN.replace('feedback = "zmp"', 'feedback = "zmp"\nbackend = "python"'), tmp_path)
    assert python.controllers[1].backend == "python"
    monkeypatch.setattr(jacomp.trials.config, "default_backend", lambda: "python")  # no jacomp_core
    assert parse(CAMPAIGN, tmp_path).controllers[1].backend == "python"
    with pytest.raises(ConfigError) as error:
        parse(CAMPAIGN.replace('feedback = "zmp"', 'feedback = "zmp"\nbackend = "core"'), tmp_path)
    assert "controllers[1].backend: 'core' needs the jacomp_core module" in str(error.value)
    assert "valid here: python" in str(error.value)


@pytest.mark.slow
def test_unknown_body_and_too_late_a_push_fail_before_the_first_trial(tmp_path):
    for old, new, message in [
        ("fraction = 0.2}", 'fraction = 0.2, body = "head"}', "unknown frame 'head'"),
        ("integers = [1, 2]", "integers = [1, 5]", "the walk has 2 single supports"),
        ("delay = 0.004", "delay = 0.003", "whole number of samples"),
    ]:
        path = tmp_path / "c.toml"
        path.write_text(CAMPAIGN.replace(old, new))
        with pytest.raises(ConfigError, match=message):
            run_campaign(path, tmp_path / "out", serial=True)
        assert not (tmp_path / "out" / CONFIG_NAME).exists()


# -- paired, seeded draws ---------------------------------------------------------------------


@pytest.mark.slow
def test_trial_i_of_a_level_is_the_same_plant_for_every_controller(tmp_path):
    campaign = parse(CAMPAIGN, tmp_path)
    nominal = prepare(campaign.robot, campaign.walk).nominal
    for level in ("payload", "push"):
        draws = [draw_task(campaign, TrialTask("trial", level, 1, c), nominal) for c in ("open-loop", "zmp")]
        assert draws[0].parameters == draws[1].parameters
        assert draws[0].errors == draws[1].errors and draws[0].noise_seed == draws[1].noise_seed
    first, second = (draw_task(campaign, TrialTask("trial", "push", i, "zmp"), nominal) for i in (0, 1))
    assert first.parameters["mass_scale"] != second.parameters["mass_scale"]
    # a quantity's stream is its own: adding a push leaves the mass draw of the trial unchanged
    payload = draw_task(campaign, TrialTask("trial", "payload", 0, "zmp"), nominal).parameters
    push = draw_task(campaign, TrialTask("trial", "push", 0, "zmp"), nominal).parameters
    assert set(payload["mass_scale"]) == set(nominal.bodies)
    assert push["push"]["time"] == pytest.approx(nominal.single_supports[push["push"]["step"] - 1] * 0.004)
    masses = [nominal.bodies[body] * scale for body, scale in push["mass_scale"].items()]
    assert push["push"]["mass"] == pytest.approx(sum(masses))


@pytest.mark.slow
def test_campaign_records_pair_the_controllers(serial):
    out, _ = serial
    lines = [json.loads(line) for line in sorted_lines(out)]
    by_trial: dict = {}
    for line in lines:
        key = (line["kind"], line["level"], line["trial"], line.get("iteration"))
        by_trial.setdefault(key, {})[line["controller"]] = line["parameters"]
    trials = [v for k, v in by_trial.items() if k[0] == "trial"]
    assert len(trials) == 4 and all(len(v) == 2 for v in trials)
    assert all(v["open-loop"] == v["zmp"] for v in trials)


# -- statistics --------------------------------------------------------------------------------


def test_wilson_interval_matches_published_values():
    # Newcombe, Statistics in Medicine 17 (1998), Table I: 81/263 and 15/148
    assert wilson_interval(81, 263) == pytest.approx((0.2553, 0.3662), abs=5e-5)
    assert wilson_interval(15, 148) == pytest.approx((0.0624, 0.1605), abs=5e-5)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=5e-5)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=5e-5)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_exact_mcnemar_is_the_two_sided_binomial_test_on_the_discordant_pairs():
    assert mcnemar_exact(1, 9) == 22 / 1024
    assert mcnemar_exact(0, 5) == 2 / 32
    assert mcnemar_exact(0, 0) == 1.0 and mcnemar_exact(3, 3) == 1.0
    for b, c in [(0, 1), (2, 7), (12, 3), (20, 31), (40, 60)]:
        assert mcnemar_exact(b, c) == pytest.approx(binomtest(b, b + c, 0.5).pvalue, rel=1e-12)


def test_bisection_replays_its_outcomes(tmp_path):
    margins = parse(CAMPAIGN.replace("iterations = 1", "iterations = 2"), tmp_path).margins
    assert bisect(margins, []) == (1.0, None)  # the top of the range first
    assert bisect(margins, [False]) == (None, 1.0)  # survived it: the margin is at least that
    assert bisect(margins, [True]) == (0.0, None)
    assert bisect(margins, [True, True]) == (None, 0.0)
    assert bisect(margins, [True, False]) == (0.5, None)
    assert bisect(margins, [True, False, False]) == (0.75, None)
    assert bisect(margins, [True, False, False, True]) == (None, 0.5)
    narrow = replace(margins, low=0.25)
    assert bisect(narrow, [True, True]) == (None, 0.0)  # fell at the bottom too: survived nothing


def test_a_sweep_stops_at_the_first_fall(tmp_path):
    """A sweep up the grid: the margin is the size before the first fall, even where a larger
    size is survived (a bisection, which tries the top first, would report that)."""
    text = CAMPAIGN.replace("iterations = 1", 'search = "sweep"\nstep = 0.25')
    margins = parse(text, tmp_path).margins
    assert margins.grid == (0.0, 0.25, 0.5, 0.75, 1.0) and margins.evaluations == 5
    assert sweep(margins, []) == (0.0, None)  # from the bottom of the range
    assert sweep(margins, [True]) == (None, 0.0)  # fell at the bottom: survived nothing
    assert sweep(margins, [False, False]) == (0.5, None)
    assert sweep(margins, [False, False, True]) == (None, 0.25)
    assert sweep(margins, [False] * 5) == (None, 1.0)
    assert margins.advance([False, True]) == (None, 0.0)
    # a robot that falls at 0.5 and survives 1.0: the bisection's margin is 1.0, the sweep's 0.25
    outcome = {0.0: False, 0.25: False, 0.5: True, 0.75: False, 1.0: False}
    for search, expected in (("sweep", 0.25), ("bisection", 1.0)):
        chosen = replace(margins, search=search, iterations=2)
        falls: list[bool] = []
        while (state := chosen.advance(falls)).next_size is not None:
            falls.append(outcome[state.next_size])
        assert state.margin == expected, search
    default_step = parse(CAMPAIGN.replace("iterations = 1", 'search = "sweep"\niterations = 2'), tmp_path)
    assert default_step.margins.grid == (0.0, 0.25, 0.5, 0.75, 1.0)  # the bisection's resolution
    with pytest.raises(jc.ConfigError, match="the step of search"):
        parse(CAMPAIGN.replace("iterations = 1", "step = 0.25"), tmp_path)
    with pytest.raises(jc.ConfigError, match="bisection, sweep"):
        parse(CAMPAIGN.replace("iterations = 1", 'search = "golden"'), tmp_path)


@pytest.mark.slow
def test_a_sweep_campaign_runs_up_the_grid_to_the_first_fall(tmp_path):
    """A margins-only campaign that sweeps: each chain of a seed and controller tries the grid in
    order and stops at its first fall, and the summary's margin is the size before it."""
    text = CAMPAIGN[: CAMPAIGN.index("[[levels]]")] + CAMPAIGN[CAMPAIGN.index("[margins]") :]
    path = tmp_path / "sweep.toml"
    path.write_text(text.replace("iterations = 1", 'search = "sweep"\nstep = 0.5'))
    run = run_campaign(path, tmp_path / "out", serial=True)
    lines = [json.loads(line) for line in sorted_lines(tmp_path / "out")]
    assert {line["kind"] for line in lines} == {"margin"}
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())["margins"]
    assert summary["search"].startswith("a sweep up [0, 1] in steps of 0.5")
    for controller in ("open-loop", "zmp"):
        chain = sorted((ln for ln in lines if ln["controller"] == controller), key=lambda ln: ln["iteration"])
        sizes, falls = [ln["size"] for ln in chain], [ln["summary"]["fell"] for ln in chain]
        assert sizes == [0.0, 0.5, 1.0][: len(sizes)]  # up the grid, from the bottom
        assert not any(falls[:-1]) and (falls[-1] or len(sizes) == 3)  # stops at the first fall
        expected = 0.0 if falls[0] else sizes[-2] if falls[-1] else 1.0
        assert summary["controllers"][controller]["margins"] == [expected]
    assert run.summary.margins["zmp"].margins == tuple(summary["controllers"]["zmp"]["margins"])


# -- results, resume, execution --------------------------------------------------------------


@pytest.mark.slow
def test_resume_skips_done_trials_and_drops_a_partial_last_line(serial, config, tmp_path):
    out, first = serial
    assert first.reused == 0 and first.ran == len(sorted_lines(out))
    again = run_campaign(config, out, serial=True)  # finished: nothing runs
    assert again.ran == 0 and again.reused == first.ran
    resumed = tmp_path / "resumed"
    shutil.copytree(out, resumed)
    text = (resumed / RESULTS_NAME).read_text()
    (resumed / RESULTS_NAME).write_text(text[: len(text) - 40])  # killed while writing the last line
    assert len(ResultsFile(resumed / RESULTS_NAME).load()) == first.ran - 1
    assert (resumed / RESULTS_NAME).read_text().endswith("\n")  # the partial line is gone from the file
    seen = []
    run = run_campaign(config, resumed, serial=True, on_progress=seen.append)
    assert (run.ran, run.reused) == (1, first.ran - 1)
    assert seen[-1].done == seen[-1].total == first.ran
    assert seen[-1].margins == {"open-loop": (1, 1), "zmp": (1, 1)}  # each seed's bisection ended
    assert sorted_lines(resumed) == sorted_lines(out)


@pytest.mark.slow
def test_a_broken_line_inside_the_results_is_an_error(serial, tmp_path):
    out, _ = serial
    lines = (out / RESULTS_NAME).read_text().splitlines(keepends=True)
    path = tmp_path / RESULTS_NAME
    path.write_text(lines[0] + "{not json\n" + lines[1])
    with pytest.raises(ResultsFormatError, match="line 2"):
        ResultsFile(path).load()


@pytest.mark.slow
def test_another_configuration_is_refused(serial, tmp_path):
    out, _ = serial
    other = tmp_path / "other.toml"
    other.write_text(CAMPAIGN.replace("trials = 2", "trials = 3"))
    with pytest.raises(CampaignMismatch, match=r"differs .* in trials"):
        run_campaign(other, out, serial=True)


def test_a_settling_shorter_than_a_sample_is_refused_before_the_first_trial(tmp_path):
    from jacomp.trials.runner import check_campaign

    with pytest.raises(
        ConfigError, match=r"settle: settle = 0.001 s is shorter than the walk's sample period"
    ):
        check_campaign(parse(CAMPAIGN.replace("seed = 3", "seed = 3\nsettle = 0.001"), tmp_path))


@pytest.mark.slow
def test_trials_of_another_settling_are_not_resumed(serial, config, tmp_path):
    out, _ = serial
    assert all(json.loads(line)["summary"]["settle"] == 1.0 for line in sorted_lines(out))
    old = tmp_path / "old"  # a folder from before the settling: its walks started at once
    shutil.copytree(out, old)
    lines = [json.loads(line) for line in sorted_lines(old)]
    for line in lines:
        del line["summary"]["settle"]
    (old / RESULTS_NAME).write_text("".join(json.dumps(line) + "\n" for line in lines))
    with pytest.raises(
        CampaignMismatch, match=r"settled 0 s before they started, and .* settles 1 s; give settle = 0 there"
    ):
        run_campaign(config, old, serial=True)


@pytest.mark.slow
def test_serial_local_cluster_and_resumed_runs_give_the_same_results(serial, config, tmp_path):
    from distributed import Client, LocalCluster

    out, _ = serial
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
        run_campaign(config, tmp_path / "cluster", scheduler=cluster.scheduler_address)
        with Client(cluster) as client:  # the robot and the walk were built once per worker
            misses = client.run(lambda: prepare.cache_info().misses)
    assert len(misses) == 2 and all(m <= 1 for m in misses.values())
    assert sorted_lines(tmp_path / "cluster") == sorted_lines(out)

    half = tmp_path / "half"  # a run stopped near its end, then resumed on a local cluster by the CLI
    half.mkdir()
    shutil.copy(config, half / CONFIG_NAME)
    lines = (out / RESULTS_NAME).read_text().splitlines(keepends=True)
    (half / RESULTS_NAME).write_text("".join(lines[:-3]))
    assert main(["trials", str(config), "-o", str(half), "--workers", "1"]) == 0
    assert sorted_lines(half) == sorted_lines(out)


# -- outputs ------------------------------------------------------------------------------------


@pytest.mark.slow
def test_outputs_summary_figures_report(serial):
    out, run = serial
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == {"campaign", "levels", "margins"}
    assert list(summary["levels"]) == ["payload", "push"]
    arm = summary["levels"]["push"]["zmp"]
    for key in [
        "trials",
        "falls",
        "fall_rate",
        "fall_rate_ci95",
        "mcnemar_p",
        "discordant",
        "com_error_median",
        "com_error_worst",
        "zmp_margin_median",
        "zmp_margin_worst",
        "fall_time_median",
        "bar_met",
    ]:
        assert key in arm
    assert arm["trials"] == 2 and 0 <= arm["mcnemar_p"] <= 1
    assert summary["levels"]["push"]["open-loop"]["mcnemar_p"] is None
    margins = summary["margins"]["controllers"]
    assert set(margins) == {"open-loop", "zmp"} and len(margins["zmp"]["margins"]) == 1
    for name in ("fall_rates.png", "margins_survival.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.html").read_text()
    assert report.count("data:image/png;base64,") == 2 and 'src="fall_rates.png"' not in report
    assert "jacomp trials" in report and "payload" in report and "push" in report
    assert (out / CONFIG_NAME).read_text() == CAMPAIGN
    assert set(run.files) >= {"config", "trials", "summary", "report", "fall_rates", "margins_survival"}


def test_cli_error_is_one_line(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(CAMPAIGN.replace('robot = "biped17"', 'robot = "r2d2"'))
    assert main(["trials", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("jacomp: error: ") and "r2d2" in err and "\n" not in err
    assert main(["trials", str(path), "-o", str(tmp_path), "--serial", "--workers", "2"]) == 2


def test_progress_in_a_log_prints_a_line_per_tenth():
    stream = io.StringIO()
    line = ProgressLine(stream)
    for done in range(0, 41):
        line(Progress(done, 40, {"open-loop": (done // 4, done // 2), "zmp": (0, done // 2)}))
    lines = stream.getvalue().splitlines()
    assert len(lines) == 11
    assert lines[-1] == "trials 40/40 (100 %); falls: open-loop 10/20 (50 %), zmp 0/20 (0 %)"
    stream = io.StringIO()
    ProgressLine(stream)(Progress(12, 60, {}, {"open-loop": (2, 10), "zmp": (1, 10)}))  # margins alone
    assert stream.getvalue() == "trials 12/60 (20 %); margins found: open-loop 2/10, zmp 1/10\n"


@pytest.mark.slow
def test_the_documented_example_and_the_shipped_campaigns_are_valid():
    from jacomp.trials.runner import check_campaign

    root = Path(__file__).resolve().parents[1]
    docs = root / "docs" / "trials.md"
    (example,) = re.findall(r"```toml\n(.*?)```", docs.read_text(), flags=re.S)
    campaign = parse_campaign(example, path=docs)
    assert len(campaign.controllers) == 3 and campaign.margins.disturbance == "push"
    check_campaign(campaign)  # every level's first plant builds
    for path in sorted((root / "examples" / "trials").glob("*.toml")):
        campaign = parse_campaign(path.read_text(), path=path)
        assert campaign.reference is not None and (campaign.levels or campaign.margins is not None)


def test_a_campaigns_gains_are_checked_over_the_robots(tmp_path):
    from jacomp.trials.runner import check_campaign

    damping = CAMPAIGN.replace('feedback = "zmp"', 'feedback = "zmp"\ngains = {attitude_damping = 0.3}', 1)
    check_campaign(parse(damping.replace('robot = "biped17"', 'robot = "talos"'), tmp_path))  # its K_A is 1
    with pytest.raises(
        ConfigError, match=r"controllers\[zmp\].gains: attitude_damping = 0.3 needs the attitude"
    ):
        check_campaign(parse(damping, tmp_path))  # biped17 has no attitude task
    rate = CAMPAIGN.replace('feedback = "zmp"', 'feedback = "zmp"\ngains = {learning_rate = 2.0}', 1)
    with pytest.raises(ConfigError, match=r"learning_rate must be in \[0, 1\], got 2.0"):
        check_campaign(parse(rate, tmp_path))


def test_a_campaigns_gains_are_set_over_the_robots(tmp_path):
    text = CAMPAIGN.replace('robot = "biped17"', 'robot = "talos"', 1).replace(
        'feedback = "zmp"', 'feedback = "zmp"\ngains = {landing_gain = 5.0}', 1
    )
    controller = parse(text, tmp_path).controller("zmp")
    assert controller.gains == (("landing_gain", 5.0),)
    gains = controller.feedback_gains(jc.load_robot("talos"))
    assert gains.landing_gain == 5.0
    assert gains.offset_limit == 0.05  # Talos's [walking], not the class default (0.03)


def test_a_controllers_stepping_is_a_table_a_flag_or_the_robots(tmp_path):
    campaign = parse(CAMPAIGN, tmp_path)
    assert campaign.controller("zmp").stepping is None  # absent: the description's
    off = parse(CAMPAIGN.replace('feedback = "zmp"', 'feedback = "zmp"\nstepping = false', 1), tmp_path)
    assert off.controller("zmp").stepping is False
    stepping = 'feedback = "zmp"\nstepping = {gain = 0.5}'
    table = parse(CAMPAIGN.replace('feedback = "zmp"', stepping, 1), tmp_path)
    assert table.controller("zmp").stepping.gain == 0.5
    with pytest.raises(ConfigError, match="expected true, false or a table of StepAdjustment fields"):
        parse(CAMPAIGN.replace('feedback = "zmp"', 'feedback = "zmp"\nstepping = 1', 1), tmp_path)
