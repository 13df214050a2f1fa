"""Atomic file writes: a temporary file in the same folder, then `os.replace` (no half-written output)."""

from __future__ import annotations

import errno
import hashlib
import json
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "MANIFEST",
    "check_writable",
    "replacing",
    "save_figure",
    "staged_files",
    "staged_folder",
    "write_atomic",
    "write_atomic_bytes",
]

MANIFEST = "jacomp-runs.json"
"""Kept by `staged_folder` in an output folder: for every file, the run that wrote it, its size
and SHA-256, so that the files of two runs in one folder can be told apart."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """A temporary path next to ``path`` to write to; it replaces ``path`` when the block succeeds.

    The new file gets the mode a plain ``open`` would give it (mkstemp's is 0600) and is flushed
    to the disk before the rename, so that a crash leaves the old file or the whole new one.
    """
    path = Path(path)
    temporary: str | None = None
    try:  # the temporary file too, so that an interrupt right after mkstemp leaves nothing behind
        check_writable(path)
        handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
        os.close(handle)
        yield Path(temporary)
        os.chmod(temporary, 0o666 & ~_umask())
        with open(temporary, "rb") as written:
            os.fsync(written.fileno())
        os.replace(temporary, path)
    except OSError as exc:
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)
        raise _naming(exc, path) from exc
    except BaseException:
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)
        raise


def _naming(exc: OSError, target: Path) -> OSError:
    """The same error, naming the user's output instead of a temporary file."""
    named = OSError(exc.errno, exc.strerror or str(exc), str(target))
    return named


def check_writable(path: str | Path, *, folder: bool = False) -> None:
    """Refuse an output that cannot be written before anything runs: a folder where a file is
    expected (or a file where a folder is), a write-protected file (mode 0444: its owner asked
    for it to be kept, even if root could replace it), a read-only folder. Raises `OSError`
    naming ``path``."""
    path = Path(path)
    if path.exists():
        if path.is_dir() != folder:
            what = "a folder, not a file" if not folder else "a file, not a folder"
            raise OSError(errno.EISDIR if not folder else errno.ENOTDIR, f"it is {what}", str(path))
        if not folder and not path.stat().st_mode & 0o222:
            raise OSError(errno.EACCES, "the file is write-protected (no write permission)", str(path))
        if folder and not os.access(path, os.W_OK | os.X_OK):
            raise OSError(errno.EACCES, "the folder is read-only", str(path))
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise OSError(errno.ENOTDIR, f"{parent} is not a folder", str(path))
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OSError(errno.EACCES, f"the folder {parent} is read-only", str(path))


@contextmanager
def staged_files(targets: Iterable[str | Path]) -> Iterator[dict[Path, Path]]:
    """Temporary paths for several files of one run (in folders of their own beside each
    target, under the targets' own names); when the block succeeds they all replace their
    targets, with SIGINT and SIGTERM held back meanwhile; when it fails (an error, Ctrl-C)
    no target changes. Yields {target: temporary path}; a target the block did not write is
    left as it was."""
    paths_out = [Path(t) for t in targets]
    stages: dict[Path, Path] = {}
    try:
        for target in paths_out:
            check_writable(target)
        for parent in {t.parent for t in paths_out}:
            parent.mkdir(parents=True, exist_ok=True)
            stages[parent] = Path(tempfile.mkdtemp(dir=parent, prefix=".jacomp-staging-"))
        paths = {t: stages[t.parent] / t.name for t in paths_out}
        yield paths
        written = [(t, p) for t, p in paths.items() if p.is_file()]
        for target, _ in written:  # again, just before the moves: all of them, or none
            check_writable(target)
        for _, p in written:
            os.chmod(p, 0o666 & ~_umask())
            with open(p, "rb") as handle:
                os.fsync(handle.fileno())
        with _signals_held():
            for target, p in written:
                try:
                    os.replace(p, target)
                except OSError as exc:
                    raise _naming(exc, target) from exc
    except OSError as exc:
        if exc.filename and any(str(stage) in str(exc.filename) for stage in stages.values()):
            stage_file = Path(exc.filename)
            raise _naming(exc, stage_file.parent.parent / stage_file.name) from exc
        raise
    finally:
        for stage in stages.values():
            shutil.rmtree(stage, ignore_errors=True)


@contextmanager
def _signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM held back during the block (in the main thread), delivered after."""
    held = threading.current_thread() is threading.main_thread()
    if held:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        if held:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})


@contextmanager
def staged_folder(out: str | Path, *, run: str) -> Iterator[Path]:
    """A temporary folder beside ``out`` for a run's files; when the block succeeds they all move
    into ``out`` (replacing files of the same names, with SIGINT and SIGTERM held back meanwhile)
    and `MANIFEST` records the run of each; when the block fails (an error, Ctrl-C) nothing in
    ``out`` changes. A crash of the machine during the moves can still leave some files new and
    others old; the manifest then names the old run for those. ``run`` names the run."""
    out = Path(out)
    check_writable(out, folder=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        stage = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.staging-"))
    except OSError as exc:
        raise _naming(exc, out) from exc
    try:
        yield stage
        out.mkdir(exist_ok=True)
        files = sorted(p for p in stage.iterdir() if p.is_file())
        manifest = out / MANIFEST
        try:
            entries = json.loads(manifest.read_text())["files"] if manifest.is_file() else {}
        except (ValueError, KeyError, TypeError):
            entries = {}  # a manifest that is not ours is replaced
        for p in files:
            digest = hashlib.sha256(p.read_bytes()).hexdigest()
            entries[p.name] = {"run": run, "bytes": p.stat().st_size, "sha256": digest}
            os.chmod(p, 0o666 & ~_umask())
        with _signals_held():
            for p in files:
                try:
                    os.replace(p, out / p.name)
                except OSError as exc:
                    raise _naming(exc, out / p.name) from exc
            write_atomic(manifest, json.dumps({"files": dict(sorted(entries.items()))}, indent=2) + "\n")
    except OSError as exc:
        if exc.filename and str(stage) in str(exc.filename):  # a file of the stage: name it in out
            raise _naming(exc, out / Path(exc.filename).name) from exc
        raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def write_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path``: readers see the old file or the new."""
    path = Path(path)
    with replacing(path) as temporary:
        temporary.write_text(text, encoding="utf-8", newline="\n")
    return path


def write_atomic_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path``: readers see the old file or the whole new one."""
    path = Path(path)
    with replacing(path) as temporary:
        temporary.write_bytes(data)
    return path


def save_figure(figure: Figure, path: str | Path, *, dpi: int = 110) -> Path:
    """Save a Matplotlib figure (format from the suffix) atomically."""
    path = Path(path)
    with replacing(path) as temporary:
        figure.savefig(temporary, format=path.suffix.lstrip(".") or "png", dpi=dpi)
    return path
