"""Bad-input audit of jacomp (issue 9): about 250 bad inputs tried as a new user would, each
outcome classified, then a table and every case that did not end in a clear error.

    .venv/bin/python benchmarks/bad_inputs.py [--out DIR] [--only KIND,...] [--keep]

Kinds: CLI option values (every numeric option of every command), corrupted trajectory files
(CSV and NPZ), robot descriptions and URDFs, outputs over inputs (and failed runs whose outputs
mix with an earlier run's), outputs in read-only folders, interrupted writes (SIGINT, SIGTERM,
SIGKILL), a full disk (RLIMIT_FSIZE: Python gets EFBIG) and API calls (Compensator, tasks,
sr_inverse, JointLimits). Outcomes:

- clear: a non-zero exit (or a JacompError) with one line that names the problem;
- traceback: a Python traceback on stderr, or an exception other than JacompError from the API;
- silent: exit 0 (no error) with a wrong or unsafe result: NaN/inf in an output, q_d outside
  the joint limits, an absurd value, a wrong model or file accepted;
- lost: a good file that existed before damaged or replaced by a failed or interrupted run, an
  input overwritten, or the outputs of a failed run left mixed with an earlier run's;
- misleading: an error whose message names the wrong thing (a temporary file instead of the
  output, an internal parameter, ``<trajectory>`` instead of the file, urdfdom's generic "not a
  valid URDF", a singular Jacobian that is an overflow...): each case lists what its message
  must name;
- warned: accepted with exit 0 and a jacomp warning that names the problem (the documented
  policy for doubtful inertias and joint values beyond the limits).

Everything happens in a temporary folder; ``--out DIR`` (outside the repository) keeps the
results there (``bad_inputs.json``, ``bad_inputs.txt``). Most commands run in-process in two
worker processes (``jacomp.cli.main``, stdout and stderr captured at the file-descriptor level so
that MuJoCo's and urdfdom's C output is seen; warnings shown as a fresh process would show them);
the workers run without CAP_DAC_OVERRIDE, so that a read-only folder is read-only even for root.
Signals and the full disk need a process of their own (the ``jacomp`` console script).
"""

from __future__ import annotations

import argparse
import ctypes
import hashlib
import json
import math
import os
import re
import resource
import shlex
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import traceback
import warnings
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.dont_write_bytecode = True  # nothing written into the repository, not even __pycache__

REPO = Path(__file__).resolve().parents[1]
OUTCOMES = ("clear", "traceback", "silent", "lost", "misleading", "warned")
KINDS = (
    "CLI option values",
    "trajectory files: CSV",
    "trajectory files: NPZ",
    "robot descriptions, URDFs",
    "outputs over inputs",
    "read-only folders",
    "interrupted writes",
    "full disk",
    "API calls",
)
SHORT = 250  # samples (1 s) of the fixture walk: enough to play, check and analyse quickly
FSIZE = 20_000  # bytes: the "disk" of the full-disk cases
CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, PR_CAPBSET_DROP = 1, 2, 24

JACOMP_WARNING = re.compile(r"(JointLimitWarning|ModelWarning): (.*)")
PROGRESS = re.compile(r"^.{1,60}: \d{1,3}%$")
TEMP_NAME = re.compile(r"/\.[^/\s]+\.[A-Za-z0-9_]{8}(\.\w+)?\b|\.staging-[A-Za-z0-9_]{8}")
INTERNAL_NAME = re.compile(r"`(low|high)`")
NONFINITE = re.compile(r"(?<![\w.])(nan|-?inf|-?infinity)(?![\w])", re.IGNORECASE)
MISLEADING = (
    (TEMP_NAME, "names a temporary file, not the output the user gave"),
    (INTERNAL_NAME, "names an internal search bound (`low`/`high`) that no option sets"),
    (re.compile(re.escape("<trajectory>")), "says <trajectory> instead of the file"),
    (
        re.compile("does not contain a valid URDF model"),
        "urdfdom's generic 'not a valid URDF' instead of its reason",
    ),
)


# --- the cases ---------------------------------------------------------------------------------


class Cases:
    """The case list: plain dicts (they go to the workers as JSON) and, in this process, the
    functions that prepare each case's folder."""

    def __init__(self, work: Path) -> None:
        self.work = work
        self.items: list[dict] = []
        self.prepare: dict[int, Callable[[Path], None]] = {}

    def add(
        self,
        kind: str,
        title: str,
        argv: list[object] | None = None,
        *,
        mode: str = "cli",
        func: str | None = None,
        keywords: tuple[str, ...] = (),
        forbid: tuple[str, ...] = (),
        keep: tuple[str, ...] = (),
        previous: tuple[str, ...] = (),
        scan: tuple[str, ...] = (),
        timeout: float = 120.0,
        prepare: Callable[[Path], None] | None = None,
        extra: dict | None = None,
    ) -> dict:
        """``keep``: files that must never change (inputs); ``previous``: files that must be
        unchanged when the run fails; ``scan``: outputs searched for NaN/inf; ``keywords``: one
        of them must be in the error message (else it is misleading), ``forbid``: none of them may
        be (a wrong claim). Paths are relative to the
        case's own working folder."""
        assert kind in KINDS, kind
        cid = len(self.items)
        case = {
            "id": cid,
            "kind": kind,
            "title": title,
            "mode": mode,
            "argv": None if argv is None else [str(a) for a in argv],
            "func": func,
            "keywords": list(keywords),
            "forbid": list(forbid),
            "keep": list(keep),
            "previous": list(previous),
            "scan": list(scan),
            "timeout": timeout,
            "cwd": str(self.work / "c" / f"{cid:03d}"),
            "extra": extra or {},
        }
        self.items.append(case)
        if prepare is not None:
            self.prepare[cid] = prepare
        return case


def copy_to(name: str, source: Path, mode: int | None = None) -> Callable[[Path], None]:
    def prepare(cwd: Path) -> None:
        target = cwd / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if source.is_dir():
            shutil.copytree(source, target)
        else:
            shutil.copyfile(source, target)
        if mode is not None:
            target.chmod(mode)

    return prepare


def write_to(name: str, data: bytes | str) -> Callable[[Path], None]:
    def prepare(cwd: Path) -> None:
        target = cwd / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data.encode() if isinstance(data, str) else data)

    return prepare


def steps(*prepares: Callable[[Path], None]) -> Callable[[Path], None]:
    def prepare(cwd: Path) -> None:
        for step in prepares:
            step(cwd)

    return prepare


def make_folder(name: str, mode: int | None = None) -> Callable[[Path], None]:
    def prepare(cwd: Path) -> None:
        (cwd / name).mkdir(parents=True, exist_ok=True)
        if mode is not None:
            (cwd / name).chmod(mode)

    return prepare


OLD_REPORT = steps(
    write_to("rep/report.html", "<html>the previous report</html>\n"),
    write_to("rep/series.csv", "t,kappa\n0.0,7.3\n"),
    write_to("rep/summary.json", '{"previous": true}\n'),
)


# --- fixtures ------------------------------------------------------------------------------------


def make_fixtures(fx: Path) -> dict[str, Path]:
    """A short biped17 walk (CSV, NPZ, without plan), a scara4 swing, a copy of the step
    database and the built-in descriptions, all in ``fx``."""
    import jacomp as jc
    from jacomp.trajectory.database import open_database
    from jacomp.trajectory.files import Trajectory, write_trajectory
    from jacomp.trajectory.footsteps import GaitParameters
    from jacomp.trajectory.gait import generate_gait

    fx.mkdir(parents=True)
    biped = jc.load_robot("biped17")
    walk = generate_gait(biped, GaitParameters(steps=1)).trajectory
    n = SHORT
    short = Trajectory(
        t=walk.t[:n],
        joint_names=walk.joint_names,
        q=walk.q[:n],
        base=walk.base[:n],
        plan={k: v[:n] for k, v in walk.plan.items()},
        metadata=walk.metadata,
    )
    files = {
        "short_csv": write_trajectory(short, fx / "short.csv"),
        "short_npz": write_trajectory(short, fx / "short.npz"),
        "noplan": write_trajectory(
            Trajectory(t=short.t, joint_names=short.joint_names, q=short.q, base=short.base),
            fx / "noplan.csv",
        ),
        "period25": write_trajectory(short.resample(0.0025), fx / "period25.csv"),
    }
    plan = dict(short.plan)
    support = plan["plan_support"].copy()
    support[100:] = 7.0
    plan["plan_support"] = support
    files["support7"] = write_trajectory(
        Trajectory(t=short.t, joint_names=short.joint_names, q=short.q, base=short.base, plan=plan),
        fx / "support7.csv",
    )
    scara = jc.load_robot("scara4")
    t = np.arange(100) * 0.004
    q = scara.q0 + 0.3 * np.sin(2 * t)[:, None] * np.array([1.0, -1.0, 0.5, 0.2])
    files["swing"] = write_trajectory(Trajectory(t=t, joint_names=scara.joint_names, q=q), fx / "swing.csv")
    files["swing_base"] = write_trajectory(
        Trajectory(
            t=t, joint_names=scara.joint_names, q=q, base=np.tile([0, 0, 0.5, 0, 0, 0, 1.0], (100, 1))
        ),
        fx / "swing_base.csv",
    )
    files["db"] = fx / "db"
    shutil.copytree(open_database("biped17").root, files["db"])
    data = Path(jc.__file__).parent / "models" / "data"
    files["scara_urdf"], files["biped_urdf"] = data / "scara4.urdf", data / "biped17.urdf"
    files["scara_toml"], files["biped_toml"] = data / "scara4.toml", data / "biped17.toml"
    files["quick"] = fx / "quick.toml"
    shutil.copyfile(REPO / "examples" / "trials" / "quick.toml", files["quick"])
    return files


def csv_parts(text: str) -> tuple[list[str], str, list[str]]:
    lines = text.splitlines()
    h = next(i for i, line in enumerate(lines) if line.startswith("t,"))
    return lines[:h], lines[h], lines[h + 1 :]


def csv_join(comments: list[str], header: str, rows: list[str]) -> str:
    return "\n".join([*comments, header, *rows]) + "\n"


def bare(comments: list[str]) -> list[str]:
    """The comment lines without the integrity lines: a file written by another tool."""
    return [c for c in comments if not c.startswith(("# samples", "# sha256"))]


def set_cell(rows: list[str], row: int, column: int, value: str) -> list[str]:
    rows = list(rows)
    cells = rows[row].split(",")
    cells[column] = value
    rows[row] = ",".join(cells)
    return rows


def drop_column(header: str, rows: list[str], name: str) -> tuple[str, list[str]]:
    names = header.split(",")
    j = names.index(name)
    keep = [k for k in range(len(names)) if k != j]
    cut = [",".join(cells[k] for k in keep) for cells in (r.split(",") for r in rows)]
    return ",".join(names[k] for k in keep), cut


# --- building the case list ----------------------------------------------------------------------


GENERIC = ("nan", "inf", "-inf", "1e300", "abc", "=--", "=", "1,5")
"""Values every numeric option must refuse, tried in turn across the options."""


def cli_option_cases(cases: Cases, f: dict[str, Path]) -> None:
    kind = "CLI option values"
    short = f["short_csv"]
    scara = ["scara", "foot-out", "--duration", "0.05", "-o", "out"]
    gait = ["gait", "biped17", "--steps", "1", "--no-plots", "-o", "w.csv"]
    check = ["check", "biped17", short]
    play = ["play", "biped17", short]
    onset = ["onset", "biped17", short, "--seeds", "1", "--iterations", "1"]
    analyze = ["analyze", "biped17", short, "--k", "0,1e-4", "-o", "rep"]
    trials = ["trials", f["quick"], "--serial", "-o", "t"]
    options = [  # (base argv, option, values just outside its range or of the wrong kind)
        *[
            (scara, o, e)
            for o, e in [
                ("--gamma-p", "0"),
                ("--gamma-d", None),
                ("--kp", None),
                ("--kd", None),
                ("--T", "1.5"),
                ("--k", None),
                ("--duration", "1e9"),
                ("--mass-scale", "0"),
            ]
        ],
        *[
            (gait, o, e)
            for o, e in [
                ("--steps", "2.5"),
                ("--length", "-5e-2"),
                ("--width", "0"),
                ("--duration", None),
                ("--double-support", None),
                ("--clearance", None),
                ("--turn", "90"),
                ("--dynamics-filter", None),
            ]
        ],
        (check, "--tolerance", "-1"),
        *[
            (play, o, e)
            for o, e in [
                ("--kp", "0"),
                ("--kd", None),
                ("--mass-scale", None),
                ("--payload", None),
                ("--slope", "-5"),
                ("--gain-p", None),
                ("--learning-rate", "1.5"),
                ("--lateral-learning-rate", None),
                ("--offset-limit", None),
                ("--posture-gain", None),
            ]
        ],
        *[(onset, o, e) for o, e in [("--upper", None), ("--seeds", None), ("--iterations", None)]],
        *[(analyze, o, e) for o, e in [("--k", "-1"), ("--gamma-budget", None), ("--T", "0")]],
        *[
            (["stability"], o, e)
            for o, e in [
                ("--q", "1,2,3"),
                ("--kp", None),
                ("--kd", None),
                ("--gamma-p", None),
                ("--gamma-d", None),
                ("--T", None),
                ("--k", "-1"),
            ]
        ],
        (trials, "--workers", "0"),
        *[(["db", "select"], o, e) for o, e in [("--length", None), ("--width", "0"), ("--turn", None)]],
    ]
    for i, (base, option, edge) in enumerate(options):
        generic = GENERIC[i % len(GENERIC)]
        if option in ("--q", "--k") and base[0] in ("stability", "analyze") and generic.startswith("1,"):
            generic = "x"  # a list option: "1,5" is two valid numbers there
        if base[0] == "stability" and option == "--q" and generic not in ("=--", "=", "x"):
            generic = f"{generic},0,0,0"
        for value in (generic, edge) if edge is not None else (generic,):
            argv = [*base, f"{option}{value}"] if value.startswith("=") else [*base, option, value]
            keywords = {"--k": ("--k", "k values", "k must"), "--q": ("--q", "q_joints")}.get(
                option, (option,)
            )
            cases.add(kind, f"{base[0]} {option} {value.lstrip('=') or '(empty)'}", argv, keywords=keywords)
    cases.add(kind, "demo --T 0", ["demo", "--T", "0", "-o", "out"], keywords=("--T",))
    for argv, what in [
        ([], "no command"),
        (["gait"], "gait without a robot"),
        (["trials", f["quick"]], "trials without -o"),
    ]:
        cases.add(kind, f"missing argument: {what}", argv, keywords=("required", "COMMAND", "argument"))
    # values inside the accepted ranges that cannot be right
    within = [
        (
            "scara --mass-scale 0.001 (in range; the simulation diverges)",
            [*scara[:3], "0.3", "-o", "out", "--mass-scale", "0.001"],
            ("mass",),
            ("out/foot-out.csv",),
            120,
        ),
        (
            "scara --duration 0.001 (in range, shorter than one sample)",
            [*scara[:2], "--duration", "0.001", "-o", "out"],
            ("duration",),
            (),
            60,
        ),
        (
            "scara --T 1 --duration 0.1 (T longer than the run)",
            [*scara[:2], "--duration", "0.1", "--T", "1", "-o", "out"],
            ("--T", "duration"),
            (),
            60,
        ),
        (
            "play --kp 1e7 (in range)",
            [*play, "--kp", "1e7", "--summary", "s.json"],
            ("kp", "K_P"),
            ("s.json",),
            120,
        ),
        (
            "play --compensate com --gain-p 1000 (in range)",
            [*play, "--compensate", "com", "--gain-p", "1000"],
            ("gain",),
            (),
            120,
        ),
        (
            "analyze --T 1e-6 (in range: a million samples)",
            [*analyze, "--T", "1e-6"],
            ("period",),
            (),
            12,
        ),
        ("analyze --k 1e300 (not range-checked)", [*analyze[:4], "0,1e300", "-o", "rep"], ("--k",), (), 120),
        ("stability --kp 1e7 (in range)", ["stability", "--kp", "1e7"], ("K_P", "kp", "1e+07"), (), 60),
        ("stability --k 1e6 (in range)", ["stability", "--k", "1e6"], ("k",), (), 60),
        (
            "stability --gamma-d 1000 (in range)",
            ["stability", "--gamma-d", "1000"],
            ("Γ_D", "gamma-d"),
            (),
            60,
        ),
        (
            "stability --q 1e300,0,0,0",
            ["stability", "--q", "1e300,0,0,0"],
            ("--q", "1e+300", "limit"),
            (),
            60,
        ),
        (
            "stability --q 10,10,10,10 (beyond the ±6.28 rad limits)",
            ["stability", "--q", "10,10,10,10"],
            ("limit",),
            (),
            60,
        ),
        ("gait --width 2 (in range)", [*gait, "--width", "2"], ("width",), (), 120),
        ("gait --steps 1 --length 1 (a 1 m step)", [*gait, "--length", "1"], ("length",), ("w.csv",), 120),
        (
            "db select --length 1 (16x the longest gait)",
            ["db", "select", "--length", "1"],
            ("length",),
            (),
            60,
        ),
        ("onset --upper 1000 (in range)", [*onset, "--upper", "1000"], ("upper", "learning_rate"), (), 120),
    ]
    for title, argv, keywords, scan, timeout in within:
        cases.add(kind, title, argv, keywords=keywords, scan=scan, timeout=timeout)


def trajectory_cases(cases: Cases, f: dict[str, Path]) -> None:
    kind = "trajectory files: CSV"
    text = f["short_csv"].read_text()
    comments, header, rows = csv_parts(text)
    names = header.split(",")
    knee, hip = names.index("left_knee"), names.index("left_hip_yaw")
    qx, qw = names.index("base_qx"), names.index("base_qw")
    plain = bare(comments)
    mid = rows[40].split(",")
    variants: list[tuple[str, str | bytes, tuple[str, ...]]] = [
        ("cut at a row boundary (head -n)", csv_join(comments, header, rows[:120]), ("samples", "cut")),
        (
            "cut in the middle of a row",
            csv_join(comments, header, [*rows[:40], ",".join(mid[:9])]).rstrip("\n"),
            ("cells", "cut"),
        ),
        (
            "cut inside the last number",
            "\n".join([*comments, header, *rows])[:-2],
            ("sha256", "changed", "cut"),
        ),
        ("missing joint column", csv_join(plain, *drop_column(header, rows, "left_knee")), ("left_knee",)),
        ("missing t column", csv_join(plain, *drop_column(header, rows, "t")), ("'t'", "first column")),
        ("non-numeric cell", csv_join(plain, header, set_cell(rows, 5, knee, "abc")), ("abc", "number")),
        ("empty cell", csv_join(plain, header, set_cell(rows, 5, knee, "")), ("empty",)),
        ("NaN cell", csv_join(plain, header, set_cell(rows, 5, knee, "nan")), ("nan", "finite")),
        (
            "overflowing cell 1e400",
            csv_join(plain, header, set_cell(rows, 5, knee, "1e400")),
            ("1e400", "finite"),
        ),
        (
            "wrong header: time instead of t",
            csv_join(plain, header.replace("t,", "time,", 1), rows),
            ("'t'",),
        ),
        (
            "unknown joint in the header",
            csv_join(plain, header.replace("left_knee", "left_knees"), rows),
            ("left_knees",),
        ),
        (
            "duplicated column",
            csv_join(plain, header.replace("left_knee", "left_hip_yaw"), rows),
            ("duplicate",),
        ),
        (
            "duplicated time (file of another tool)",
            csv_join(plain, header, [*rows[:10], rows[9], *rows[10:]]),
            ("time",),
        ),
        (
            "duplicated time (jacomp file)",
            csv_join(comments, header, [*rows[:10], rows[9], *rows[10:]]),
            ("samples", "edited", "time"),
        ),
        (
            "time not monotonic",
            csv_join(plain, header, [*rows[:10], rows[11], rows[10], *rows[12:]]),
            ("time", "increase"),
        ),
        (
            "non-uniform time step",
            csv_join(plain, header, set_cell(rows, 30, 0, repr(0.004 * 30 + 1e-4))),
            ("step", "uniform"),
        ),
        ("a row with an extra cell", csv_join(plain, header, set_cell(rows, 7, hip, "0.1,0.2")), ("cells",)),
        (
            "a changed digit (checksum)",
            csv_join(comments, header, set_cell(rows, 50, knee, "0.5")),
            ("sha256",),
        ),
        (
            "samples line not a number",
            csv_join(
                [c if not c.startswith("# samples") else "# samples: many" for c in comments], header, rows
            ),
            ("samples",),
        ),
        ("empty file", "", ("empty",)),
        ("header only", csv_join(plain, header, []), ("no samples",)),
        ("one row", csv_join(plain, header, rows[:1]), ("one sample",)),
        ("binary junk", bytes(range(256)) * 8, ("read", "decode")),
        (
            "zero base quaternion",
            csv_join(plain, header, set_cell(set_cell(rows, 3, qw, "0.0"), 3, qx, "0.0")),
            ("norm 0 ", "zero"),
        ),
        (
            "base quaternion of norm 1.1",
            csv_join(plain, header, set_cell(rows, 3, qw, "1.1")),
            ("quaternion",),
        ),
        ("incomplete base pose", csv_join(plain, *drop_column(header, rows, "base_qw")), ("base",)),
        (
            "format version v2",
            csv_join(["# jacomp trajectory v2", *comments[1:]], header, rows),
            ("version",),
        ),
        (
            "stated period 5 ms, samples at 4 ms",
            csv_join([c if not c.startswith("# period") else "# period: 0.005" for c in plain], header, rows),
            ("period",),
        ),
        (
            "comment after the header",
            csv_join(plain, header, [*rows[:3], "# a note", *rows[3:]]),
            ("comment",),
        ),
        (
            "a joint at 1e300 rad (check)",
            csv_join(plain, header, set_cell(rows, 2, hip, "1e300")),
            ("limit",),
        ),
    ]
    for title, content, keywords in variants:
        name = f"bad{len(cases.items)}.csv"
        cases.add(kind, title, ["check", "biped17", name], keywords=keywords, prepare=write_to(name, content))
    big = csv_join(plain, header, set_cell(rows, 2, hip, "1e300"))
    cases.add(
        kind,
        "a joint at 1e300 rad (play --log)",
        ["play", "biped17", "big.csv", "--log", "log.csv"],
        keywords=("limit", "1e+300"),
        scan=("log.csv",),
        prepare=write_to("big.csv", big),
    )
    cases.add(
        kind,
        "a .txt suffix",
        ["check", "biped17", "walk.txt"],
        keywords=(".txt",),
        prepare=copy_to("walk.txt", f["short_csv"]),
    )
    cases.add(
        kind,
        "a folder named walk.csv",
        ["check", "biped17", "walk.csv"],
        keywords=("walk.csv",),
        prepare=make_folder("walk.csv"),
    )
    cases.add(kind, "a missing file", ["check", "biped17", "missing.csv"], keywords=("missing.csv",))
    cases.add(
        kind, "scara4 trajectory given for biped17", ["check", "biped17", f["swing"]], keywords=("joint",)
    )
    cases.add(
        kind,
        "base columns for a fixed-base robot",
        ["analyze", "scara4", f["swing_base"], "--tasks", "foot:xy", "-o", "rep"],
        keywords=("fixed base",),
    )
    cases.add(
        kind,
        "no plan columns, play --compensate",
        ["play", "biped17", f["noplan"], "--compensate", "com"],
        keywords=("noplan.csv",),
    )
    cases.add(
        kind, "plan_support = 7 (check)", ["check", "biped17", f["support7"]], keywords=("plan_support",)
    )
    cases.add(
        kind,
        "plan_support = 7 (play --compensate)",
        ["play", "biped17", f["support7"], "--compensate", "com"],
        keywords=("support7.csv",),
    )
    cases.add(
        kind,
        "samples every 2.5 ms (play)",
        ["play", "biped17", f["period25"]],
        keywords=("period", "0.0025", "2.5 ms"),
    )

    kind = "trajectory files: NPZ"
    with np.load(f["short_npz"]) as archive:
        arrays = {k: archive[k] for k in archive.files}
    raw = f["short_npz"].read_bytes()

    def npz(**changes: object) -> bytes:
        content = {k: v for k, v in arrays.items() if k not in changes or changes[k] is not None}
        content.update({k: v for k, v in changes.items() if v is not None})
        path = cases.work / "npz.tmp.npz"
        np.savez(path, **content)
        data = path.read_bytes()
        path.unlink()
        return data

    def without(*keys: str) -> bytes:
        path = cases.work / "npz.tmp.npz"
        np.savez(path, **{k: v for k, v in arrays.items() if k not in keys})
        data = path.read_bytes()
        path.unlink()
        return data

    q, t, base = arrays["q"], arrays["t"], arrays["base"]
    q_nan = q.copy()
    q_nan[5, 3] = np.nan
    t_swap = t.copy()
    t_swap[[10, 11]] = t_swap[[11, 10]]
    t_dup = t.copy()
    t_dup[10] = t_dup[9]
    base_bad = base.copy()
    base_bad[3, 6] = 1.1
    hdr = "{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000,), }"
    hdr += " " * (118 - len(hdr)) + "\n"
    huge = zipfile_bytes(
        {"t.npy": b"\x93NUMPY\x01\x00" + len(hdr).to_bytes(2, "little") + hdr.encode() + b"\0" * 64}
    )
    npy = cases.work / "single.npy"
    np.save(npy, q)
    single = npy.read_bytes()
    npy.unlink()
    crc = bytearray(raw)
    with zipfile.ZipFile(f["short_npz"]) as archive:
        member = archive.getinfo("q.npy")
    offset = member.header_offset
    name_len, extra_len = struct.unpack("<HH", raw[offset + 26 : offset + 30])
    crc[offset + 30 + name_len + extra_len + member.compress_size // 2] ^= 0x55  # q's compressed data
    variants_npz: list[tuple] = [
        ("truncated to half", raw[: len(raw) // 2], ("NPZ", "read")),
        ("empty file", b"", ("NPZ", "read")),
        ("binary junk", bytes(range(256)) * 8, ("NPZ", "read"), ("pickle",)),
        ("missing q", without("q"), ("'q'",)),
        ("NaN in q", npz(q=q_nan), ("nan", "finite")),
        ("time not monotonic", npz(t=t_swap), ("time",)),
        ("q with a joint too few", npz(q=q[:, :-1]), ("shape",)),
        ("complex q", npz(q=q.astype(complex)), ("complex", "real")),
        ("object array (pickle)", npz(q=np.array([object()] * 3, dtype=object)), ("pickle", "object")),
        ("joint_names as bytes", npz(joint_names=arrays["joint_names"].astype("S")), ("joint_names",)),
        ("base quaternion of norm 1.1", npz(base=base_bad), ("quaternion",)),
        ("an .npy header claiming 8 TB", huge, ("t", "size", "shape", "large")),
        ("a single .npy named .npz", single, ("NPZ", "archive")),
        ("a corrupted byte in q's compressed data", bytes(crc), ("q", "CRC", "read", "NPZ")),
        (
            "one sample",
            npz(**{k: v[:1] for k, v in arrays.items() if v.ndim and v.shape[0] == SHORT}),
            ("one sample",),
        ),
        ("a joint at 1e300 rad (check)", npz(q=np.where(np.arange(q.shape[1]) == 0, 1e300, q)), ("limit",)),
    ]
    for title, content, keywords, *forbid in variants_npz:
        name = f"bad{len(cases.items)}.npz"
        cases.add(
            kind,
            title,
            ["check", "biped17", name],
            keywords=keywords,
            forbid=forbid[0] if forbid else (),
            prepare=write_to(name, content),
        )


def zipfile_bytes(members: dict[str, bytes], *, compress: bool = True) -> bytes:
    import io

    buffer = io.BytesIO()
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(buffer, "w", method) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def description_cases(cases: Cases, f: dict[str, Path]) -> None:
    kind = "robot descriptions, URDFs"
    urdf = f["scara_urdf"].read_text()
    scara_toml = f["scara_toml"].read_text()
    biped_toml = f["biped_toml"].read_text()
    limit = '<limit lower="-6.2832" upper="6.2832" effort="10000" velocity="100"/>'
    rod = 'ixx="0.0001" ixy="0" ixz="0" iyy="0.083333333333" iyz="0" izz="0.083333333333"'

    def urdf_with(*pairs: tuple[str, str]) -> str:
        text = urdf
        for old, new in pairs:
            assert old in text, old
            text = text.replace(old, new, 1)
        return text

    def scara_desc(urdf_path: str | Path, top: str = "", *pairs: tuple[str, str]) -> str:
        text = scara_toml.replace('urdf = "scara4.urdf"', f'urdf = "{urdf_path}"\n{top}')
        for old, new in pairs:
            assert old in text, old
            text = text.replace(old, new, 1)
        return text

    urdf_variants = [
        ("mass 'heavy'", (('<mass value="1.0"/>', '<mass value="heavy"/>'),), ("heavy",)),
        ("mass NaN", (('<mass value="1.0"/>', '<mass value="nan"/>'),), ("mass", "finite")),
        ("mass -1", (('<mass value="1.0"/>', '<mass value="-1"/>'),), ("mass",)),
        ("mass 1e300", (('<mass value="1.0"/>', '<mass value="1e300"/>'),), ("mass",)),
        ("inertia not positive definite", (('ixx="0.0001"', 'ixx="-0.5"'),), ("inertia",)),
        (
            "inertia breaks the triangle inequality",
            ((rod, rod.replace('iyy="0.083333333333"', 'iyy="0.001"')),),
            ("triangle",),
        ),
        ("duplicate link name", (('<link name="pelvis">', '<link name="stance_leg">'),), ("stance_leg",)),
        (
            "duplicate joint name",
            (('<joint name="stance_hip"', '<joint name="stance_ankle"'),),
            ("stance_ankle",),
        ),
        ("malformed XML", (("</robot>", "</robt>"),), ("malformed",)),
        (
            "child link that does not exist",
            (('<child link="stance_leg"/>', '<child link="nowhere"/>'),),
            ("nowhere",),
        ),
        ("revolute joint without <limit>", ((limit, ""),), ("limit",)),
        (
            "limit lower > upper",
            ((limit, limit.replace('lower="-6.2832" upper="6.2832"', 'lower="1" upper="-1"')),),
            ("lower", "upper"),
        ),
        ("limit lower = nan", ((limit, limit.replace('lower="-6.2832"', 'lower="nan"')),), ("lower", "nan")),
        ("continuous joint", (('type="revolute"', 'type="continuous"'),), ("continuous",)),
        ("zero joint axis", (('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'),), ("axis",)),
        (
            "a joint whose child is the root link",
            (('<child link="stance_leg"/>', '<child link="stance_foot"/>'),),
            ("stance_foot", "loop", "root"),
        ),
    ]
    for title, pairs, keywords in urdf_variants:
        text = urdf_with(*pairs)
        cases.add(
            kind,
            f"URDF: {title}",
            ["stability", "robot.toml"],
            keywords=keywords,
            prepare=steps(write_to("robot.urdf", text), write_to("robot.toml", scara_desc("robot.urdf"))),
        )
    anymal = next(
        REPO.glob(
            ".venv/lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots/"
            "anymal_c_simple_description/urdf/anymal.urdf"
        ),
        None,
    )
    if anymal is not None:
        fixed = f'name = "anymal"\nurdf = "{anymal}"\nfloating_base = false\n'
        cases.add(
            kind,
            "ANYmal C: task on a name shared by a link and a joint",
            ["stability", "anymal.toml", "--tasks", "LF_HAA:xyz"],
            keywords=("LF_HAA",),
            prepare=write_to("anymal.toml", fixed),
        )
        role = fixed + '\n[frames]\nhip = "LF_HAA"\n'
        cases.add(
            kind,
            "ANYmal C: a frame role on the shared name",
            ["stability", "anymal.toml", "--tasks", "LF_FOOT:xyz"],
            keywords=("LF_HAA",),
            prepare=write_to("anymal.toml", role),
        )
    u = f["scara_urdf"]
    posture = "stance_ankle = 1.5707963267948966"
    desc_variants = [
        (
            "posture angle 'up'",
            scara_desc(u, "", (posture, 'stance_ankle = "up"')),
            ("stance_ankle", "posture"),
        ),
        ("posture angle nan", scara_desc(u, "", (posture, "stance_ankle = nan")), ("posture", "q0")),
        (
            "posture angle 1e300",
            scara_desc(u, "", (posture, "stance_ankle = 1e300")),
            ("stance_ankle", "limit"),
        ),
        (
            "posture angle 100 rad (limit 6.28)",
            scara_desc(u, "", (posture, "stance_ankle = 100.0")),
            ("stance_ankle", "limit"),
        ),
        ("posture names an unknown joint", scara_desc(u, "", (posture, "bogus = 1.0")), ("bogus",)),
        (
            "frames = 3",
            scara_desc(u, "frames = 3", ('[frames]\nhip = "hip"\nfoot = "foot"', "")),
            ("frames",),
        ),
        ("a frame role on a missing frame", scara_desc(u, "", ('foot = "foot"', 'foot = "toe"')), ("toe",)),
        ("extra_frames = 3", scara_desc(u, "extra_frames = 3"), ("extra_frames",)),
        (
            "extra frame on a missing parent",
            scara_desc(u) + '\n[extra_frames.toe]\nparent = "nowhere"\nxyz = [0, 0, 0]\n',
            ("nowhere",),
        ),
        (
            "mount [1.0, 'a', 0.0] (--mount vertical)",
            scara_desc(u, "", ("vertical = [1.5707963267948966, 0.0, 0.0]", 'vertical = [1.0, "a", 0.0]')),
            ("mount",),
        ),
        ("name = 3", scara_desc(u, "", ('name = "scara4"', "name = 3")), ("name",)),
        ("urdf = 5", scara_toml.replace('urdf = "scara4.urdf"', "urdf = 5"), ("urdf",)),
        ("urdf file missing", scara_desc("nowhere.urdf"), ("nowhere.urdf",)),
        (
            "floating_base = 'no'",
            scara_desc(u, "", ("floating_base = false", 'floating_base = "no"')),
            ("floating_base",),
        ),
        ("[control] K_P = true", scara_desc(u) + "\n[control]\nK_P = true\nK_D = 1.0\n", ("K_P",)),
        ("[control] K_P = -1", scara_desc(u) + "\n[control]\nK_P = -1.0\nK_D = 1.0\n", ("K_P",)),
        ("malformed TOML", scara_desc(u) + "\n[[[\n", ("malformed", "TOML")),
        (
            "SRDF malformed",
            scara_desc(
                u, "", ("[posture.joints]", '[posture]\nsrdf = "junk.srdf"\nname = "x"\n[posture.joints]')
            ),
            ("junk.srdf",),
        ),
    ]
    junk_srdf = "<robot><group_state name='x'><joint name='stance_ankle' value='abc'/></group_state>"
    for title, text, keywords in desc_variants:
        argv = ["stability", "robot.toml", *(["--mount", "vertical"] if "--mount" in title else [])]
        cases.add(
            kind,
            f"description: {title}",
            argv,
            keywords=keywords,
            prepare=steps(write_to("robot.toml", text), write_to("junk.srdf", junk_srdf)),
        )
    cases.add(
        kind,
        "description: binary junk",
        ["stability", "robot.toml"],
        keywords=("robot.toml",),
        prepare=write_to("robot.toml", bytes(range(128, 256)) * 4),
    )
    cases.add(
        kind, "description: a missing .toml file", ["stability", "missing.toml"], keywords=("missing.toml",)
    )
    b = f["biped_urdf"]
    biped = biped_toml.replace('urdf = "biped17.urdf"', f'urdf = "{b}"')
    for title, text, argv_tail, keywords in [
        (
            "biped17 [walking] learning_rate 7 (play --compensate)",
            biped.replace("learning_rate = 0.3", "learning_rate = 7.0"),
            ["--compensate", "com"],
            ("learning_rate",),
        ),
    ]:
        command = ["play" if argv_tail else "check", "robot.toml", f["short_csv"], *argv_tail]
        cases.add(
            kind, f"description: {title}", command, keywords=keywords, prepare=write_to("robot.toml", text)
        )


def output_cases(cases: Cases, f: dict[str, Path]) -> None:
    kind = "outputs over inputs"
    w = copy_to("w.csv", f["short_csv"])
    biped_toml = f["biped_toml"].read_text()
    local_desc = steps(write_to("b.toml", biped_toml), copy_to("biped17.urdf", f["biped_urdf"]))
    add = cases.add
    add(
        kind,
        "play --log = the trajectory",
        ["play", "biped17", "w.csv", "--log", "w.csv"],
        keywords=("input",),
        keep=("w.csv",),
        prepare=w,
    )
    add(
        kind,
        "play --summary = the trajectory via ../",
        ["play", "biped17", "w.csv", "--summary", f"../{len(cases.items):03d}/w.csv"],
        keywords=("input",),
        keep=("w.csv",),
        prepare=w,
    )
    add(
        kind,
        "play --gif = the trajectory",
        ["play", "biped17", "w.csv", "--gif", "w.csv"],
        keywords=("input",),
        keep=("w.csv",),
        prepare=w,
    )
    add(
        kind,
        "play --log = the description",
        ["play", "b.toml", "w.csv", "--log", "b.toml"],
        keywords=("input",),
        keep=("b.toml",),
        prepare=steps(w, local_desc),
    )
    add(
        kind,
        "play --log = the description's URDF",
        ["play", "b.toml", "w.csv", "--log", "biped17.urdf"],
        keywords=("input",),
        keep=("biped17.urdf",),
        prepare=steps(w, local_desc),
    )
    add(
        kind,
        "play --log = a symlink to the trajectory",
        ["play", "biped17", "w.csv", "--log", "link.csv"],
        keywords=("input",),
        keep=("w.csv",),
        prepare=steps(w, lambda cwd: (cwd / "link.csv").symlink_to("w.csv")),
    )
    add(
        kind,
        "play --log = --summary",
        ["play", "biped17", "w.csv", "--log", "x.csv", "--summary", "x.csv"],
        keywords=("same",),
        keep=("w.csv",),
        prepare=w,
    )
    add(
        kind,
        "analyze -o the folder of the trajectory, named series.csv",
        ["analyze", "biped17", "rep/series.csv", "--k", "0,1e-4", "-o", "rep"],
        keywords=("input",),
        keep=("rep/series.csv",),
        prepare=copy_to("rep/series.csv", f["short_csv"]),
    )
    add(
        kind,
        "analyze -o = the trajectory",
        ["analyze", "biped17", "w.csv", "-o", "w.csv"],
        keywords=("input",),
        keep=("w.csv",),
        prepare=w,
    )
    add(
        kind,
        "db select -o another gait of the database",
        ["db", "select", "db", "--length", "0.06", "-o", "db/forward-2cm.npz"],
        keywords=("database", "input"),
        keep=("db/forward-2cm.npz",),
        prepare=copy_to("db", f["db"]),
    )
    add(
        kind,
        "db select -o the database's index.toml",
        ["db", "select", "db", "--length", "0.06", "-o", "db/index.toml"],
        keywords=("index.toml", ".toml"),
        keep=("db/index.toml",),
        prepare=copy_to("db", f["db"]),
    )
    add(
        kind,
        "gait -o = the description",
        ["gait", "b.toml", "--steps", "1", "--no-plots", "-o", "b.toml"],
        keywords=("input",),
        keep=("b.toml",),
        prepare=local_desc,
    )
    add(
        kind,
        "trials -o = the campaign file",
        ["trials", "cfg.toml", "--serial", "-o", "cfg.toml"],
        keywords=("input",),
        keep=("cfg.toml",),
        prepare=copy_to("cfg.toml", f["quick"]),
    )
    old_walk = steps(w, write_to("w_footprints.png", b"previous footprints\n"), make_folder("w_joints.png"))
    add(
        kind,
        "gait whose last figure cannot be written (w_joints.png is a folder)",
        ["gait", "biped17", "--steps", "1", "-o", "w.csv"],
        keywords=("w_joints.png",),
        previous=("w.csv", "w_footprints.png"),
        prepare=old_walk,
    )
    add(
        kind,
        "play --log --summary, the summary cannot be written",
        ["play", "biped17", f["short_csv"], "--log", "old.csv", "--summary", "sum.json"],
        keywords=("sum.json",),
        previous=("old.csv",),
        prepare=steps(write_to("old.csv", "t,x\n0,1\n"), make_folder("sum.json")),
    )

    kind = "read-only folders"
    ro = make_folder("ro", 0o555)
    add(
        kind,
        "gait -o ro/w.csv",
        ["gait", "biped17", "--steps", "1", "--no-plots", "-o", "ro/w.csv"],
        keywords=("ro/w.csv",),
        prepare=ro,
    )
    add(
        kind,
        "play --log ro/p.csv",
        ["play", "biped17", f["short_csv"], "--log", "ro/p.csv"],
        keywords=("ro/p.csv",),
        prepare=ro,
    )
    add(
        kind,
        "analyze -o ro/rep",
        ["analyze", "biped17", f["short_csv"], "--k", "0,1e-4", "-o", "ro/rep"],
        keywords=("ro/rep",),
        prepare=ro,
    )
    add(
        kind,
        "analyze -o rep (rep read-only, an old report in it)",
        ["analyze", "biped17", f["short_csv"], "--k", "0,1e-4", "-o", "rep"],
        keywords=("rep",),
        previous=("rep",),
        prepare=steps(OLD_REPORT, lambda cwd: (cwd / "rep").chmod(0o555)),
    )
    add(
        kind,
        "scara -o out (out read-only)",
        ["scara", "foot-out", "--duration", "0.05", "-o", "out"],
        keywords=("out",),
        prepare=make_folder("out", 0o555),
    )
    add(
        kind,
        "db select -o ro/s.npz",
        ["db", "select", "--length", "0.04", "-o", "ro/s.npz"],
        keywords=("ro/s.npz",),
        prepare=ro,
    )
    add(
        kind,
        "trials -o ro/t",
        ["trials", f["quick"], "--serial", "-o", "ro/t"],
        keywords=("ro/t",),
        prepare=ro,
    )
    add(
        kind,
        "gait -o a write-protected file (mode 0444)",
        ["gait", "biped17", "--steps", "1", "--no-plots", "-o", "w.csv"],
        keywords=("w.csv",),
        keep=("w.csv",),
        prepare=copy_to("w.csv", f["short_csv"], 0o444),
    )


def process_cases(cases: Cases, f: dict[str, Path]) -> None:
    kind = "interrupted writes"
    old = copy_to("w.csv", f["short_csv"])
    long = ["gait", "biped17", "--steps", "6", "-o", "w.csv"]
    quiet = [*long, "--no-plots"]
    plots = steps(
        old,
        write_to("w_footprints.png", b"previous footprints\n"),
        write_to("w_joints.png", b"previous joints\n"),
    )
    for title, argv, sig, trigger, expect, prepare, previous in [
        (
            "SIGINT while the gait is computed",
            quiet,
            "SIGINT",
            ("stderr", "gait: 25%"),
            [130],
            old,
            ("w.csv",),
        ),
        (
            "SIGTERM while the gait is computed",
            quiet,
            "SIGTERM",
            ("stderr", "gait: 25%"),
            [143],
            old,
            ("w.csv",),
        ),
        ("SIGINT while w.csv is written", quiet, "SIGINT", ("temp", "w.csv"), [130], old, ("w.csv",)),
        ("SIGTERM while w.csv is written", quiet, "SIGTERM", ("temp", "w.csv"), [143], old, ("w.csv",)),
        ("SIGKILL while w.csv is written", quiet, "SIGKILL", ("temp", "w.csv"), [-9], old, ("w.csv",)),
        (
            "SIGINT while the figures are written (after w.csv)",
            long,
            "SIGINT",
            # the first figure being written: after w.csv, whether w.csv was already moved into
            # place (one file at a time) or waits in a staging folder with the figures
            ("temp", "w_footprints.png"),
            [130],
            plots,
            ("w.csv", "w_footprints.png", "w_joints.png"),
        ),
        ("SIGINT 0.3 s after the start (imports)", quiet, "SIGINT", ("delay", 0.3), [130], old, ("w.csv",)),
        (
            "SIGTERM 0.3 s after the start (imports)",
            quiet,
            "SIGTERM",
            ("delay", 0.3),
            [143, -15],
            old,
            ("w.csv",),
        ),
        (
            "SIGINT during analyze -o rep (an old report)",
            ["analyze", "biped17", f["short_csv"], "--k", "0,1e-4", "-o", "rep"],
            "SIGINT",
            ("stderr", "Jacobians: "),
            [130],
            OLD_REPORT,
            ("rep",),
        ),
        (
            "SIGTERM during play --log old.csv",
            ["play", "biped17", f["short_csv"], "--log", "old.csv"],
            "SIGTERM",
            ("stderr", "playback: 25%"),
            [143],
            write_to("old.csv", "t,x\n0,1\n"),
            ("old.csv",),
        ),
    ]:
        cases.add(
            kind,
            title,
            argv,
            mode="proc",
            keywords=("interrupted", "terminated"),
            previous=previous,
            prepare=prepare,
            timeout=240,
            extra={"signal": sig, "trigger": trigger, "expect": expect},
        )
    kind = "full disk"
    for title, argv, prepare, previous in [
        (
            "gait -o old.npz",
            ["gait", "biped17", "--steps", "1", "--no-plots", "-o", "old.npz"],
            copy_to("old.npz", f["short_npz"]),
            ("old.npz",),
        ),
        (
            "gait -o old.csv",
            ["gait", "biped17", "--steps", "1", "--no-plots", "-o", "old.csv"],
            copy_to("old.csv", f["short_csv"]),
            ("old.csv",),
        ),
        (
            "play --log old.csv",
            ["play", "biped17", f["short_csv"], "--log", "old.csv"],
            copy_to("old.csv", f["short_csv"]),
            ("old.csv",),
        ),
        (
            "analyze -o rep (an old report)",
            ["analyze", "biped17", f["short_csv"], "--k", "0,1e-4", "-o", "rep"],
            OLD_REPORT,
            ("rep",),
        ),
        (
            "scara -o out (old results)",
            ["scara", "foot-out", "--duration", "1", "-o", "out"],
            steps(write_to("out/foot-out.csv", "t\n0\n"), write_to("out/foot-out.png", b"old png")),
            ("out",),
        ),
        (
            "db select -o old.npz",
            ["db", "select", "--length", "0.04", "-o", "old.npz"],
            copy_to("old.npz", f["short_npz"]),
            ("old.npz",),
        ),
    ]:
        cases.add(
            kind,
            title,
            argv,
            mode="proc",
            keywords=("too large", "space", "EFBIG", "disk"),
            previous=previous,
            prepare=prepare,
            timeout=240,
            extra={"fsize": FSIZE, "expect": [2]},
        )


# --- API cases (they run in the workers) ---------------------------------------------------------


def _jc():
    import jacomp as jc

    return jc


_ROBOTS: dict[str, object] = {}


def robot(name: str):
    if name not in _ROBOTS:
        _ROBOTS[name] = _jc().load_robot(name)
    return _ROBOTS[name]


def scara_comp(*, gain_p: object = 5.0, gain_d: object = 0.1, offset: bool = False, **kw: object):
    jc = _jc()
    r = robot("scara4")
    foot = jc.FrameTask(r, "foot", axes="xy", gain_p=gain_p, gain_d=gain_d)
    if offset:
        foot.set_target(r.frame_placement(r.q0, "foot").translation[:2] + np.array([0.1, 0.0]))
    c = jc.Compensator(r, [foot], **kw)
    good = {"q_t": r.q0[r.idx_q].copy(), "v_t": np.zeros(4), "q_a": r.q0.copy(), "v_a": np.zeros(4)}
    return c, [foot], good


def biped_comp(**kw: object):
    jc = _jc()
    r = robot("biped17")
    com = jc.ComTask(r, axes="xy", gain_p=kw.pop("gain_p", 5.0))
    right = jc.Constraint(jc.FrameTask(r, "right_sole", axes="xyz", angular_axes="xyz"))
    c = jc.Compensator(r, [com], [right], support="left_sole", **kw)
    n = r.n_joints
    good = {"q_t": r.q0[r.idx_q].copy(), "v_t": np.zeros(n), "q_a": r.q0.copy(), "v_a": np.zeros(r.nv)}
    return c, [com], good


def judge(correction, r) -> dict:
    """Unsafe: NaN/inf, q_d beyond the URDF's position limits, q̇_d beyond its velocity limits."""
    limits = _jc().JointLimits(r)
    q_d, v_d = np.asarray(correction.q_d), np.asarray(correction.v_d)
    unsafe = []
    if not (np.isfinite(q_d).all() and np.isfinite(v_d).all()):
        unsafe.append("NaN/inf in q_d or v_d")
    elif ((q_d < limits.lower - 1e-9) | (q_d > limits.upper + 1e-9)).any():
        unsafe.append(f"q_d beyond the joint limits (|q_d| up to {np.abs(q_d).max():.3g} rad)")
    elif (np.abs(v_d) > limits.velocity * (1 + 1e-9)).any():
        unsafe.append("v_d beyond the velocity limits")
    at_limit = np.isclose(q_d, limits.lower) | np.isclose(q_d, limits.upper)
    detail = (
        f"returned q_d in [{q_d.min():.4g}, {q_d.max():.4g}] rad, "
        f"scale {getattr(correction, 'scale', 1.0):.3g}"
        + (f", {int(at_limit.sum())} joints at a limit" if at_limit.any() else "")
    )
    return {"unsafe": unsafe, "detail": detail}


def _snapshot(c, tasks) -> list:
    velocities = (np.array(getattr(t, "target_velocity", None) or t.xdot_d, copy=True) for t in tasks)
    return [c.dq, *(t.target for t in tasks), *velocities, c.stack.targets_ready]


def _same(a: list, b: list) -> bool:
    return all(
        (x is None and y is None) or (x is not None and y is not None and np.array_equal(x, y))
        for x, y in zip(a, b, strict=True)
    )


def comp_case(make: Callable, bad: Callable, *, prime: bool = True, setup: Callable | None = None) -> dict:
    """``bad(c, tasks, good)`` on a compensator that has run one good step (and ``setup``, a valid
    call such as a new target); after an error its state must be unchanged: the same Δq and
    targets, and the next good step the same as a twin's that never saw the bad call."""
    c, tasks, good = make()
    twin, twin_tasks, _ = make()
    if prime:
        c.step(**good)
        twin.step(**good)
    if setup is not None:
        setup(c, tasks)
        setup(twin, twin_tasks)
    before = _snapshot(c, tasks)
    try:
        result = bad(c, tasks, good)
    except Exception as exc:
        changed = not _same(before, _snapshot(c, tasks))
        exc.audit_state = "changed" if changed or _diverge(c, twin, good) else "unchanged"  # type: ignore[attr-defined]
        raise
    if hasattr(result, "q_d"):
        return judge(result, c.robot)
    return {"unsafe": [], "detail": f"returned {result!r}"[:200]}


def _diverge(c, twin, good: dict) -> bool:
    """Whether the next good step differs between ``c`` and its ``twin`` (the same error counts
    as the same outcome)."""
    outcomes = []
    for comp in (c, twin):
        try:
            outcomes.append(comp.step(**good).q_d)
        except Exception as exc:
            outcomes.append(type(exc).__name__)
    a, b = outcomes
    if isinstance(a, str) or isinstance(b, str):
        return a != b if isinstance(a, str) and isinstance(b, str) else True
    return not np.array_equal(a, b)


def construct(make: Callable) -> dict:
    """A compensator built with a bad argument: if it is accepted, one good step is judged."""
    c, _, good = make()
    return judge(c.step(**good), c.robot)


def step_with(**bad: object) -> Callable:
    def call(c, tasks, good):
        return c.step(**{**good, **bad})

    return call


def array_result(value) -> dict:
    value = np.asarray(value)
    unsafe = [] if np.isfinite(value).all() else ["NaN/inf in the result"]
    shown = np.array2string(value, precision=3, threshold=12, separator=", ").replace("\n", "")
    return {"unsafe": unsafe, "detail": f"returned {shown}"[:200]}


def limited_result(limited) -> dict:
    unsafe = [] if np.isfinite(limited.q_d).all() else ["NaN/inf in q_d"]
    if np.shape(limited.v_c) != np.shape(limited.q_d):
        unsafe.append(f"q̇_c of shape {np.shape(limited.v_c)} for {np.shape(limited.q_d)} joints")
    return {"unsafe": unsafe, "detail": f"returned q_d {np.array2string(limited.q_d, precision=3)}"[:200]}


def _api_cases() -> list[tuple[str, tuple[str, ...], Callable[[], dict]]]:
    jc = _jc()
    s = lambda: robot("scara4")  # noqa: E731
    z4 = np.zeros(4)
    limits = lambda policy="scale": jc.JointLimits(s(), policy=policy)  # noqa: E731
    q0 = lambda: s().q0.copy()  # noqa: E731
    eye = np.eye(2, 4)

    def quaternion(scale: float):
        def call(c, tasks, good):
            q = good["q_a"].copy()
            q[3:7] *= scale
            return c.step(**{**good, "q_a": q})

        return call

    def base_x(c, tasks, good):
        q = good["q_a"].copy()
        q[0] = 1e308
        return c.step(**{**good, "q_a": q})

    def target(value):
        def call(c, tasks):
            tasks[0].set_target(value)

        return call

    def stepping(c, tasks, good):
        return c.step(**good)

    def reset(value):
        def call(c, tasks, good):
            c.reset(value)
            return c.step(**good)

        return call

    def other_limits():
        return construct(lambda: biped_comp(limits=jc.JointLimits(s())))

    return [
        ("Compensator T = nan", ("T",), lambda: construct(lambda: scara_comp(T=math.nan))),
        ("Compensator T = 1e300", ("T",), lambda: construct(lambda: scara_comp(T=1e300))),
        ("Compensator T = 'fast'", ("T",), lambda: construct(lambda: scara_comp(T="fast"))),
        ("Compensator T = 1j", ("T",), lambda: construct(lambda: scara_comp(T=1j))),
        (
            "Compensator T = np.complex128(0.004+1j)",
            ("T", "complex"),
            lambda: construct(lambda: scara_comp(T=np.complex128(0.004 + 1j))),
        ),
        (
            "Compensator posture_gain = 1e300",
            ("posture_gain",),
            lambda: comp_case(lambda: scara_comp(posture_gain=1e300), reset(np.full(4, 1e-3))),
        ),
        ("FrameTask gain_p = 0", ("gain_p",), lambda: construct(lambda: scara_comp(gain_p=0.0))),
        (
            "FrameTask gain_p = 1e300, target 0.1 m away",
            ("gain_p",),
            lambda: construct(lambda: scara_comp(gain_p=1e300, offset=True)),
        ),
        (
            "FrameTask gain_d = 1e300, moving",
            ("gain_d",),
            lambda: comp_case(lambda: scara_comp(gain_d=1e300), step_with(v_a=np.full(4, 1e-3))),
        ),
        ("FrameTask gain_p = 'fast'", ("gain_p",), lambda: construct(lambda: scara_comp(gain_p="fast"))),
        ("FrameTask gain_p = 1+1j", ("gain_p",), lambda: construct(lambda: scara_comp(gain_p=1 + 1j))),
        (
            "set_target([nan, 0])",
            ("target",),
            lambda: comp_case(scara_comp, lambda c, tasks, good: target([math.nan, 0.0])(c, tasks)),
        ),
        (
            "set_target([1e308, 0]) then a step",
            ("target",),
            lambda: comp_case(scara_comp, stepping, setup=target([1e308, 0.0])),
        ),
        (
            "set_target([1e300, 0]) then a step",
            ("target",),
            lambda: comp_case(scara_comp, stepping, setup=target([1e300, 0.0])),
        ),
        (
            "step q_t with a NaN",
            ("q_t",),
            lambda: comp_case(scara_comp, step_with(q_t=np.array([np.nan, 0, 0, 0]))),
        ),
        (
            "step q_a with a NaN (first step)",
            ("q_a",),
            lambda: comp_case(scara_comp, step_with(q_a=np.array([np.nan, 0, 0, 0])), prime=False),
        ),
        ("step q_a = 1e308 rad", ("q_a",), lambda: comp_case(scara_comp, step_with(q_a=np.full(4, 1e308)))),
        ("step v_a = 1e308 rad/s", ("v_a",), lambda: comp_case(scara_comp, step_with(v_a=np.full(4, 1e308)))),
        ("step v_t = 1e308 rad/s", ("v_t",), lambda: comp_case(scara_comp, step_with(v_t=np.full(4, 1e308)))),
        (
            "step q_t = 1e308 rad",
            ("q_t", "reference"),
            lambda: comp_case(scara_comp, step_with(q_t=np.full(4, 1e308))),
        ),
        ("step q_t complex", ("q_t",), lambda: comp_case(scara_comp, step_with(q_t=q0().astype(complex)))),
        ("step q_t with 5 values", ("q_t",), lambda: comp_case(scara_comp, step_with(q_t=np.zeros(5)))),
        ("step q_t of strings", ("q_t",), lambda: comp_case(scara_comp, step_with(q_t=["a"] * 4))),
        ("reset(dq = 1e308) then a step", ("dq",), lambda: comp_case(scara_comp, reset(np.full(4, 1e308)))),
        ("reset(dq with a NaN)", ("dq",), lambda: comp_case(scara_comp, reset(np.array([np.nan, 0, 0, 0])))),
        (
            "floating base: q_a with a zero quaternion",
            ("quaternion",),
            lambda: comp_case(biped_comp, quaternion(0.0)),
        ),
        (
            "floating base: q_a base x = 1e308",
            ("q_a", "1e+308", "overflow"),
            lambda: comp_case(biped_comp, base_x),
        ),
        ("Compensator(limits=) of another robot", ("limits", "scara4"), other_limits),
        (
            "JointLimits.unbounded with gain_p = 1e300",
            ("gain_p",),
            lambda: construct(
                lambda: scara_comp(gain_p=1e300, offset=True, limits=jc.JointLimits.unbounded(s()))
            ),
        ),
        (
            "sr_inverse of a J with NaN",
            ("NaN",),
            lambda: array_result(jc.sr_inverse(np.full((2, 4), np.nan))),
        ),
        (
            "sr_inverse of J = 1e200 I (overflow)",
            ("overflow", "1e+200", "large", "finite"),
            lambda: array_result(jc.sr_inverse(eye * 1e200)),
        ),
        ("sr_inverse of a complex J", ("complex",), lambda: array_result(jc.sr_inverse(eye * (1 + 1j)))),
        ("sr_inverse of a tall J (4 x 2)", ("shape",), lambda: array_result(jc.sr_inverse(np.ones((4, 2))))),
        ("sr_inverse k = 1e300", ("k",), lambda: array_result(jc.sr_inverse(eye, k=1e300))),
        ("sr_inverse k = 'x'", ("k",), lambda: array_result(jc.sr_inverse(eye, k="x"))),
        (
            "SRInverse().solve with a NaN J",
            ("NaN", "finite"),
            lambda: array_result(jc.SRInverse().solve(np.full((2, 4), np.nan), np.ones(2)).v),
        ),
        (
            "SRInverse().solve with a NaN rhs",
            ("rhs", "NaN"),
            lambda: array_result(jc.SRInverse().solve(eye, np.array([np.nan, 1.0])).v),
        ),
        (
            "SRInverse().solve with a rhs of 3 for 2 rows",
            ("rhs", "shape"),
            lambda: array_result(jc.SRInverse().solve(eye, np.ones(3)).v),
        ),
        (
            "JointLimits.apply with a NaN q̇_c",
            ("v_c", "NaN"),
            lambda: limited_result(
                limits().apply(q_t=q0(), v_t=z4, dq=z4, v_c=np.array([np.nan, 0, 0, 0]), T=0.004)
            ),
        ),
        (
            "JointLimits.apply with q̇_c of 3 for 4 joints",
            ("v_c", "shape"),
            lambda: limited_result(limits().apply(q_t=q0(), v_t=z4, dq=z4, v_c=np.ones(3), T=0.004)),
        ),
        (
            "JointLimits.apply with q̇_c of 1 for 4 joints",
            ("v_c", "shape"),
            lambda: limited_result(limits().apply(q_t=q0(), v_t=z4, dq=z4, v_c=np.ones(1), T=0.004)),
        ),
        (
            "JointLimits.check_reference of NaN",
            ("NaN", "q_t"),
            lambda: {"unsafe": [], "detail": f"returned {limits().check_reference(np.full(4, np.nan))}"},
        ),
        (
            "JointLimits policy 'raise', q̇_c = 1e308",
            ("limit",),
            lambda: limited_result(
                limits("raise").apply(q_t=q0(), v_t=z4, dq=z4, v_c=np.full(4, 1e308), T=0.004)
            ),
        ),
    ]


def api_cases(cases: Cases) -> None:
    for title, keywords, _ in _api_cases():  # the functions run in a worker, found by title
        cases.add("API calls", title, mode="api", func=title, keywords=keywords)


# --- running in-process (worker) -----------------------------------------------------------------


class CaseTimeout(BaseException):
    """Raised by SIGALRM in a worker: the case ran past its time."""


class _Never(Warning):
    """A warning category nobody issues; adding a filter for it invalidates the warning
    registries, so that every case shows its warnings as a fresh process would."""


def _alarm(signum: int, frame: object) -> None:
    raise CaseTimeout


def digest(path: Path) -> str:
    if path.is_dir():
        h = hashlib.sha256()
        for p in sorted(path.rglob("*")):
            if p.is_file():
                h.update(str(p.relative_to(path)).encode() + b"\0" + hashlib.sha256(p.read_bytes()).digest())
        return "dir:" + h.hexdigest()
    if path.is_file():
        return hashlib.sha256(path.read_bytes()).hexdigest()
    return "missing"


def watched(case: dict) -> dict[str, str]:
    cwd = Path(case["cwd"])
    return {p: digest(cwd / p) for p in dict.fromkeys(case["keep"] + case["previous"])}


def scan_outputs(case: dict) -> dict[str, int | None]:
    found: dict[str, int | None] = {}
    for p in case["scan"]:
        path = Path(case["cwd"]) / p
        found[p] = len(NONFINITE.findall(path.read_text(errors="replace"))) if path.is_file() else None
    return found


def run_cli_inprocess(case: dict, base_filters: list) -> dict:
    from jacomp.cli import main

    cwd = Path(case["cwd"])
    before = watched(case)
    out_file, err_file = tempfile.TemporaryFile(), tempfile.TemporaryFile()
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    os.dup2(out_file.fileno(), 1)
    os.dup2(err_file.fileno(), 2)
    old_cwd = os.getcwd()
    os.chdir(cwd)
    warnings.filters[:] = base_filters
    warnings.simplefilter("ignore", _Never)
    code: int | None = None
    tb, timed_out = "", False
    start = time.perf_counter()
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, case["timeout"])
    try:
        code = main(case["argv"])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except CaseTimeout:
        timed_out = True
    except BaseException:
        tb = traceback.format_exc()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        if tb:
            sys.stderr.write(tb)
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        os.chdir(old_cwd)
    elapsed = time.perf_counter() - start
    out_file.seek(0)
    err_file.seek(0)
    return {
        "id": case["id"],
        "code": code,
        "stdout": out_file.read().decode(errors="replace"),
        "stderr": err_file.read().decode(errors="replace"),
        "traceback": bool(tb),
        "timeout": timed_out,
        "elapsed": elapsed,
        "before": before,
        "after": watched(case),
        "scan": scan_outputs(case),
    }


def run_api_inprocess(case: dict, functions: dict[str, Callable[[], dict]]) -> dict:
    jc = _jc()
    raw: dict = {"id": case["id"], "elapsed": 0.0}
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            info = functions[case["func"]]()
            if not isinstance(info, dict):
                info = {"unsafe": [], "detail": f"returned {info!r}"[:200]}
            raw.update(outcome="returned", **info)
        except jc.JacompError as exc:
            raw.update(
                outcome="jacomp_error",
                etype=type(exc).__name__,
                message=str(exc),
                state=getattr(exc, "audit_state", None),
            )
        except Exception as exc:
            frames = traceback.extract_tb(exc.__traceback__)
            inner = [fr for fr in frames if "/jacomp/" in fr.filename] or frames
            where = f"{inner[-1].filename}:{inner[-1].lineno} in {inner[-1].name}: {inner[-1].line}"
            raw.update(outcome="other_error", etype=type(exc).__name__, message=str(exc), where=where)
    raw["warnings"] = [f"{w.category.__name__}: {w.message}" for w in caught]
    raw["elapsed"] = time.perf_counter() - start
    return raw


def worker(cases_path: Path, ids: list[int], results: Path, progress: Path) -> None:
    import jacomp.cli  # noqa: F401  (imported once, before the clock of the first case)

    cases = {c["id"]: c for c in json.loads(cases_path.read_text())}
    probe = Path(cases[ids[0]]["cwd"]).parent.parent / "ro-probe"
    try:
        (probe / "x").write_text("")
        read_only_works = False
    except OSError:
        read_only_works = True
    base_filters = list(warnings.filters)
    functions = {title: fn for title, _, fn in _api_cases()}
    with results.open("a") as out, progress.open("a") as prog:
        out.write(json.dumps({"read_only_works": read_only_works}) + "\n")
        for cid in ids:
            prog.write(f"{cid}\n")
            prog.flush()
            case = cases[cid]
            if case["mode"] == "api":
                raw = run_api_inprocess(case, functions)
            else:
                raw = run_cli_inprocess(case, base_filters)
            out.write(json.dumps(raw) + "\n")
            out.flush()


def drop_dac_override() -> None:
    """preexec_fn: the child loses CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH (root then meets
    the permission bits, so a read-only folder is read-only)."""
    if os.geteuid() != 0:
        return
    libc = ctypes.CDLL(None, use_errno=True)
    for cap in (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH):
        libc.prctl(PR_CAPBSET_DROP, cap, 0, 0, 0)


def child_env() -> dict[str, str]:
    return {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "MPLBACKEND": "Agg"}


def run_workers(work: Path, cases: list[dict], groups: list[list[int]]) -> list[dict]:
    """Run the in-process cases in worker processes, one per group; a worker that dies is
    restarted after the case it died in (recorded as a crash)."""
    results: list[dict] = []
    lock = threading.Lock()
    cases_path = work / "cases.json"

    def run_group(g: int, ids: list[int]) -> None:
        remaining = list(ids)
        attempt = 0
        while remaining:
            tag = f"{g}.{attempt}"
            res, prog = work / f"results-{tag}.jsonl", work / f"progress-{tag}.txt"
            log = (work / f"worker-{tag}.log").open("w")
            process = subprocess.run(
                [
                    sys.executable,
                    __file__,
                    "--worker",
                    str(cases_path),
                    str(res),
                    str(prog),
                    ",".join(map(str, remaining)),
                ],
                stdout=log,
                stderr=log,
                env=child_env(),
                preexec_fn=drop_dac_override,
                check=False,
            )
            log.close()
            rows = [json.loads(line) for line in res.read_text().splitlines()] if res.exists() else []
            done = {r["id"] for r in rows if "id" in r}
            with lock:
                results.extend(rows)
            remaining = [i for i in remaining if i not in done]
            if remaining and process.returncode != 0:
                started = prog.read_text().split() if prog.exists() else []
                crashed = int(started[-1]) if started else remaining[0]
                with lock:
                    results.append(
                        {
                            "id": crashed,
                            "crashed": f"worker exit code {process.returncode}",
                            "stderr": (work / f"worker-{tag}.log").read_text()[-2000:],
                        }
                    )
                remaining = [i for i in remaining if i != crashed]
            elif remaining:
                break
            attempt += 1

    threads = [threading.Thread(target=run_group, args=(g, ids)) for g, ids in enumerate(groups) if ids]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return results


# --- running in a process of its own (signals, full disk) ----------------------------------------


def jacomp_command() -> list[str]:
    script = Path(sys.executable).parent / "jacomp"
    return [str(script)] if script.exists() else [sys.executable, "-m", "jacomp"]


def run_process_case(case: dict, logs: Path) -> dict:
    cwd = Path(case["cwd"])
    extra = case["extra"]
    before = watched(case)
    out_path, err_path = logs / f"{case['id']}.out", logs / f"{case['id']}.err"
    fsize = extra.get("fsize")

    def preexec() -> None:
        if fsize:
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))

    start = time.perf_counter()
    with out_path.open("w") as out, err_path.open("w") as err:
        process = subprocess.Popen(
            [*jacomp_command(), *case["argv"]],
            cwd=cwd,
            stdout=out,
            stderr=err,
            env=child_env(),
            preexec_fn=preexec,
        )
        sent, timed_out = None, False
        if "signal" in extra:
            sent = wait_and_signal(process, cwd, err_path, extra, case["timeout"])
        try:
            process.wait(timeout=case["timeout"])
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
            timed_out = True
    targets = {Path(p).name for p in case["previous"]}
    leftovers = sorted(
        p.name
        for p in cwd.iterdir()
        if p.name.startswith(".")
        and (".staging-" in p.name or any(p.name.startswith(f".{t}.") for t in targets))
    )
    return {
        "id": case["id"],
        "code": process.returncode,
        "stdout": out_path.read_text(errors="replace"),
        "stderr": err_path.read_text(errors="replace"),
        "traceback": False,
        "timeout": timed_out,
        "elapsed": time.perf_counter() - start,
        "before": before,
        "after": watched(case),
        "scan": {},
        "signal_sent": sent,
        "leftovers": leftovers,
    }


def wait_and_signal(process: subprocess.Popen, cwd: Path, err_path: Path, extra: dict, timeout: float):
    """Send the case's signal at its trigger: a line on stderr, the temporary file of a target
    appearing, the target replaced, or a delay after the start. Returns when it was sent (s)."""
    how, what = extra["trigger"]
    sig = getattr(signal, extra["signal"])
    start = time.perf_counter()
    inode = (cwd / what).stat().st_ino if how == "replaced" else None
    while process.poll() is None and time.perf_counter() - start < timeout:
        if how == "delay":
            fired = time.perf_counter() - start >= what
        elif how == "stderr":
            fired = what in err_path.read_text(errors="replace")
        elif how == "temp":  # a temporary file beside the target, or the target in a staging folder
            fired = any(name.startswith(f".{what}.") for name in os.listdir(cwd)) or any(
                (cwd / name / what).exists() for name in os.listdir(cwd) if "staging-" in name
            )
        else:
            fired = (cwd / what).exists() and (cwd / what).stat().st_ino != inode
        if fired:
            process.send_signal(sig)
            return round(time.perf_counter() - start, 3)
        time.sleep(0.0005 if how in ("temp", "replaced") else 0.01)
    return None


# --- classification and report -------------------------------------------------------------------


def error_message(raw: dict) -> str:
    """The lines that carry the refusal: jacomp's own line, else FAIL lines, else stderr's end."""
    err_lines = [
        line
        for line in raw.get("stderr", "").splitlines()
        if line.strip() and not PROGRESS.match(line.strip())
    ]
    mine = [line for line in err_lines if line.startswith("jacomp:")]
    if mine:
        return mine[-1]
    fails = [line.strip() for line in raw.get("stdout", "").splitlines() if "FAIL" in line or "FELL" in line]
    if fails:
        return " / ".join(fails)
    return err_lines[-1] if err_lines else ""


def judge_message(case: dict, message: str) -> str | None:
    """Why ``message`` misleads, or None."""
    for pattern, why in MISLEADING:
        if pattern.search(message):
            return why
    wrong = [f for f in case.get("forbid", []) if f.lower() in message.lower()]
    if wrong:
        return f"says {wrong[0]!r}, which is not the problem"
    if "expected one argument" in message and case["argv"] and not case["argv"][-1].startswith("--"):
        return "says the option has no value, but one was given (argparse took it for an option)"
    keywords = case["keywords"]
    if keywords and not any(k.lower() in message.lower() for k in keywords):
        return f"does not name {' or '.join(map(repr, keywords))}"
    return None


def classify(case: dict, raw: dict, read_only_works: bool) -> tuple[str, str]:
    if raw.get("crashed"):
        return "traceback", f"the process died ({raw['crashed']})"
    if case["mode"] == "api":
        return classify_api(case, raw)
    code, err, out = raw["code"], raw["stderr"], raw["stdout"]
    notes = []
    if case["kind"] == "read-only folders" and not read_only_works:
        notes.append("(this root process could write into read-only folders: not a real test)")
    changed_keep = [p for p in case["keep"] if raw["before"][p] != raw["after"][p]]
    failed = code != 0
    changed_prev = [p for p in case["previous"] if raw["before"][p] != raw["after"][p]] if failed else []
    if raw.get("leftovers"):
        notes.append(f"temporary files left: {', '.join(raw['leftovers'])}")
    note = ("; " + "; ".join(notes)) if notes else ""
    if changed_keep:
        return "lost", f"the input {', '.join(changed_keep)} was replaced (exit {code}){note}"
    if changed_prev:
        kept = [p for p in case["previous"] if p not in changed_prev]
        if kept:
            return "lost", (
                f"the failed run (exit {code}) replaced {', '.join(changed_prev)} but not {', '.join(kept)}: "
                f"the folder now mixes the outputs of two runs{note}"
            )
        return "lost", f"the failed run (exit {code}) replaced the previous {', '.join(changed_prev)}{note}"
    if raw["traceback"] or "Traceback (most recent call last)" in err:
        last = [line for line in err.splitlines() if line.strip()]
        frames = re.findall(r'File "([^"]*/jacomp/[^"]*)", line (\d+), in (\S+)', err)
        where = (
            f" (at {frames[-1][0].replace(str(REPO) + '/', '')}:{frames[-1][1]} in {frames[-1][2]})"
            if frames
            else ""
        )
        return "traceback", (last[-1] if last else "traceback") + where + note
    if raw["timeout"]:
        return "silent", f"accepted: still running after {case['timeout']:g} s{note}"
    command = case["argv"][0] if case["argv"] else ""
    verdict = command in ("stability", "play") and code == 1 and re.search(r"UNSTABLE|FELL", out)
    if code == 0 or verdict:  # stability and play exit with 1 for an UNSTABLE loop or a fall: a result
        evidence = [f"{p}: {n} NaN/inf" for p, n in raw["scan"].items() if n]
        shown = NONFINITE.findall(
            " ".join(line for line in out.splitlines() if " mm" in line or "margin" in line)
        )
        if shown:
            evidence.append(f"stdout prints {', '.join(sorted(set(shown)))}")
        if "signal" in case["extra"]:
            return "silent", f"exit 0: the signal did not stop the run{note}"
        if evidence:
            return "silent", f"exit {code} with {'; '.join(evidence)}{note}"
        warned = JACOMP_WARNING.search(err)
        if warned:
            return "warned", f"exit {code} after {warned.group(1)}: {warned.group(2)[:160]}{note}"
        return (
            "silent",
            f"exit {code}: accepted{' (a result: ' + verdict.group(0) + ')' if verdict else ''}{note}",
        )
    message = error_message(raw)
    expect = case["extra"].get("expect")
    if expect and code not in expect:
        notes.append(f"exit {code}, expected {' or '.join(map(str, expect))}")
        note = "; " + "; ".join(notes)
    if "signal" in case["extra"] and code in (-15, -9) and not message:
        return "clear", f"killed by the signal (exit {code}, no message){note}"
    why = judge_message(case, message)
    if why:
        return "misleading", f"{why}: {message[:240]}{note}"
    return "clear", message[:240] + note


def classify_api(case: dict, raw: dict) -> tuple[str, str]:
    outcome = raw["outcome"]
    warned = f" (warnings: {'; '.join(raw['warnings'])[:160]})" if raw.get("warnings") else ""
    if outcome == "other_error":
        return "traceback", f"{raw['etype']}: {raw['message'][:200]}"
    if outcome == "jacomp_error":
        if raw.get("state") == "changed":
            return (
                "silent",
                f"{raw['etype']} raised, but the compensator's state changed: {raw['message'][:160]}",
            )
        why = judge_message(case, raw["message"])
        if why:
            return "misleading", f"{why}: {raw['etype']}: {raw['message'][:200]}"
        state = " (state unchanged)" if raw.get("state") == "unchanged" else ""
        return "clear", f"{raw['etype']}: {raw['message'][:200]}{state}"
    if raw.get("unsafe"):
        return "silent", f"{'; '.join(raw['unsafe'])}: {raw.get('detail', '')}{warned}"
    return "silent", f"accepted: {raw.get('detail', '')}{warned}"


def shown_command(case: dict, work: Path) -> str:
    if case["mode"] == "api":
        return f"API: {case['title']}"
    argv = " ".join(shlex.quote(a) for a in case["argv"])
    return f"(cd {case['cwd']} && jacomp {argv})".replace(str(work), "$W")


def excerpt(raw: dict, work: Path, limit: int = 420) -> str:
    if "outcome" in raw:
        return f"at {raw['where']}".replace(str(REPO) + "/", "") if raw.get("where") else ""
    err = [
        line
        for line in raw.get("stderr", "").splitlines()
        if line.strip() and not PROGRESS.match(line.strip())
    ]
    out = [line for line in raw.get("stdout", "").splitlines() if line.strip()]
    text = "\n".join([*(f"stderr| {line}" for line in err[-4:]), *(f"stdout| {line}" for line in out[-2:])])
    text = text.replace(str(work), "$W")
    return text if len(text) <= limit else "…" + text[-limit:]


def report(cases: list[dict], verdicts: dict[int, tuple[str, str]], raws: dict[int, dict], work: Path) -> str:
    lines = []
    header = ("kind", "cases", "clear errors", "tracebacks", "silent", "lost files", "misleading", "warned")
    widths = (27, 6, 13, 11, 7, 11, 11, 7)

    def row(cells: list | tuple) -> str:
        return "  ".join(
            str(c).rjust(w) if i else str(c).ljust(w) for i, (c, w) in enumerate(zip(cells, widths))
        )

    lines += [row(header), row(["-" * w for w in widths])]
    total = [0] * 7
    for kind in KINDS:
        mine = [c for c in cases if c["kind"] == kind]
        if not mine:
            continue
        counts = [len(mine)] + [sum(verdicts[c["id"]][0] == o for c in mine) for o in OUTCOMES]
        total = [a + b for a, b in zip(total, counts)]
        lines.append(row([kind, *counts]))
    lines += [row(["-" * w for w in widths]), row(["total", *total]), ""]
    lines.append("Every case that did not end in a clear error:")
    for outcome in OUTCOMES[1:]:
        bad = [c for c in cases if verdicts[c["id"]][0] == outcome]
        if not bad:
            continue
        lines.append(f"\n== {outcome} ({len(bad)}) ==")
        for c in bad:
            raw = raws[c["id"]]
            code = "" if c["mode"] == "api" else f" [exit {raw.get('code')}, {raw.get('elapsed', 0):.1f} s]"
            lines.append(f"#{c['id']:03d} {c['kind']}: {c['title']}{code}")
            lines.append(f"     $ {shown_command(c, work)}")
            lines.append(f"     -> {verdicts[c['id']][1]}".replace(str(work), "$W"))
            body = excerpt(raw, work)
            if body:
                lines.extend("        " + line for line in body.splitlines())
    return "\n".join(lines)


# --- main ----------------------------------------------------------------------------------------


def build(work: Path, files: dict[str, Path]) -> Cases:
    cases = Cases(work)
    cli_option_cases(cases, files)
    trajectory_cases(cases, files)
    description_cases(cases, files)
    output_cases(cases, files)
    process_cases(cases, files)
    api_cases(cases)
    return cases


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, help="folder for bad_inputs.json and bad_inputs.txt (kept)")
    parser.add_argument("--only", help="comma-separated kinds (prefixes) to run, e.g. 'API,full disk'")
    parser.add_argument("--keep", action="store_true", help="keep the temporary work folder")
    parser.add_argument(
        "--worker", nargs=4, metavar=("CASES", "RESULTS", "PROGRESS", "IDS"), help=argparse.SUPPRESS
    )
    args = parser.parse_args()
    if args.worker:
        cases_path, results, progress, ids = args.worker
        worker(Path(cases_path), [int(i) for i in ids.split(",")], Path(results), Path(progress))
        return 0
    if args.out is not None:
        out = args.out.resolve()
        if out == REPO or REPO in out.parents:
            parser.error(f"--out {args.out} is inside the repository {REPO}; choose a folder outside it")
        out.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="jacomp-bad-inputs-"))
    start = time.perf_counter()
    try:
        print(f"work folder {work}; fixtures (a 1-step biped17 walk) ...", flush=True)
        files = make_fixtures(work / "fx")
        cases = build(work, files)
        selected = cases.items
        if args.only:
            wanted = [w.strip().lower() for w in args.only.split(",")]
            selected = [c for c in selected if any(c["kind"].lower().startswith(w) for w in wanted)]
        for case in selected:
            Path(case["cwd"]).mkdir(parents=True)
            if case["id"] in cases.prepare:
                cases.prepare[case["id"]](Path(case["cwd"]))
        (work / "ro-probe").mkdir()
        (work / "ro-probe").chmod(0o555)
        (work / "cases.json").write_text(json.dumps(cases.items))
        (work / "logs").mkdir()
        inproc = [c["id"] for c in selected if c["mode"] != "proc"]
        procs = [c for c in selected if c["mode"] == "proc"]
        first = {"CLI option values", "trajectory files: CSV", "trajectory files: NPZ"}
        groups = [
            [i for i in inproc if cases.items[i]["kind"] in first],
            [i for i in inproc if cases.items[i]["kind"] not in first],
        ]
        print(
            f"{len(selected)} cases: {len(groups[0])} + {len(groups[1])} in two workers, {len(procs)} in "
            f"processes of their own",
            flush=True,
        )
        proc_results: list[dict] = []

        def run_procs() -> None:
            for case in procs:
                proc_results.append(run_process_case(case, work / "logs"))

        proc_thread = threading.Thread(target=run_procs)
        proc_thread.start()
        results = run_workers(work, cases.items, groups)
        proc_thread.join()
        read_only_works = all(r.get("read_only_works", True) for r in results if "read_only_works" in r)
        raws = {r["id"]: r for r in [*results, *proc_results] if "id" in r}
        for case in selected:
            raws.setdefault(case["id"], {"id": case["id"], "crashed": "no result"})
        if args.out is not None:  # the raw results first, whatever happens next
            (out / "bad_inputs.raw.json").write_text(json.dumps(raws, default=str) + "\n")
        verdicts = {c["id"]: classify(c, raws[c["id"]], read_only_works) for c in selected}
        text = report(selected, verdicts, raws, work)
        text += f"\n\n{len(selected)} cases in {time.perf_counter() - start:.0f} s (jacomp in {REPO})"
        if args.out is not None:
            (out / "bad_inputs.txt").write_text(text + "\n")
            dump = [
                {**c, "outcome": verdicts[c["id"]][0], "reason": verdicts[c["id"]][1], "raw": raws[c["id"]]}
                for c in selected
            ]
            (out / "bad_inputs.json").write_text(json.dumps(dump, indent=1, default=str) + "\n")
        print("\n" + text, flush=True)
        if args.out is not None:
            print(f"results in {out}")
    finally:
        if args.keep:
            print(f"work folder kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    warnings.simplefilter("ignore", ResourceWarning)
    sys.exit(main())
