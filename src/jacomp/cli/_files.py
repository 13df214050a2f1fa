"""The files a command reads and writes: outputs staged together, no output over an input."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InvalidParameter


def _gait_figures(out: Path) -> tuple[Path, Path]:
    """The figures ``jacomp gait -o out`` writes beside the walk."""
    stem = out.with_suffix("")
    return Path(f"{stem}_footprints.png"), Path(f"{stem}_joints.png")


_FOLDER_OUTPUTS = {"demo", "scara", "analyze", "application", "trials", "build"}
"""Commands (or db actions) whose ``--output`` is a folder."""


def _outputs(args: argparse.Namespace) -> list[Path]:
    """Every file a command writes (not folders): ``-o``, ``--log``, ``--summary``, ``--gif``
    and the figures ``jacomp gait`` writes beside its walk."""
    files = [
        getattr(args, name)
        for name in ("log", "summary", "gif")
        if isinstance(getattr(args, name, None), Path)
    ]
    output = getattr(args, "output", None)
    if isinstance(output, Path) and not _writes_folder(args):
        files.insert(0, output)
        if args.command == "gait" and not args.no_plots:
            files.extend(_gait_figures(output))
    return files


def _writes_folder(args: argparse.Namespace) -> bool:
    return args.command in _FOLDER_OUTPUTS or getattr(args, "action", None) == "build"


def _inputs(args: argparse.Namespace) -> list[tuple[str, Path]]:
    """Every file a command reads, with what it is: the trajectory, the campaign, a description
    and the URDF and SRDF it points to, a database's files."""
    from ..models.description import description_files

    inputs = [
        (name, getattr(args, name))
        for name in ("trajectory", "config")
        if isinstance(getattr(args, name, None), Path)
    ]
    robot = getattr(args, "robot", None)
    if isinstance(robot, str) and robot.endswith(".toml"):
        inputs.append(("robot description", Path(robot)))
        inputs.extend(("file of the robot description", f) for f in description_files(robot))
    database = getattr(args, "database", None)
    if isinstance(database, str) and Path(database).is_dir():
        inputs.extend(("file of the database", f) for f in sorted(Path(database).iterdir()) if f.is_file())
    return inputs


def _refuse_overwriting_inputs(args: argparse.Namespace) -> None:
    """No output may replace an input: compare the resolved paths of the command's files (for
    an output folder, any input inside it); every output must be writable (checked first, so
    that a run of minutes does not end in a refusal)."""
    from ..atomic import check_writable

    inputs = _inputs(args)
    outputs = [
        (f"--{name}" if name != "output" else "-o", getattr(args, name))
        for name in ("log", "summary", "gif", "output")
        if isinstance(getattr(args, name, None), Path)
    ]
    if any(option == "-o" for option, _ in outputs) and args.command == "gait" and not args.no_plots:
        outputs.extend(("-o (its figure)", figure) for figure in _gait_figures(args.output))
    folder = _writes_folder(args)
    for what, source in inputs:
        for option, target in outputs:
            if target.resolve() == source.resolve():
                raise InvalidParameter(
                    f"{option} {target} is the input {source} ({what}): choose another output file"
                )
            if folder and option == "-o" and target.resolve() in source.resolve().parents:
                raise InvalidParameter(
                    f"-o {target} holds the input {source} ({what}), which the run's files could replace: "
                    f"choose another output folder"
                )
    for i, (option, target) in enumerate(outputs):
        for other, second in outputs[i + 1 :]:
            if target.resolve() == second.resolve():
                raise InvalidParameter(f"{option} and {other} are the same file {target}: give each its own")
    for option, target in outputs:
        check_writable(target, folder=folder and option == "-o")
