"""Atomic file writes: a temporary file in the same folder, then `os.replace` (no half-written output)."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["MANIFEST", "replacing", "save_figure", "staged_folder", "write_atomic", "write_atomic_bytes"]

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
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(handle)
    try:
        yield Path(temporary)
        os.chmod(temporary, 0o666 & ~_umask())
        with open(temporary, "rb") as written:
            os.fsync(written.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


@contextmanager
def staged_folder(out: str | Path, *, run: str) -> Iterator[Path]:
    """A temporary folder beside ``out`` for a run's files; when the block succeeds they all move
    into ``out`` (replacing files of the same names, with SIGINT and SIGTERM held back meanwhile)
    and `MANIFEST` records the run of each; when the block fails (an error, Ctrl-C) nothing in
    ``out`` changes. A crash of the machine during the moves can still leave some files new and
    others old; the manifest then names the old run for those. ``run`` names the run."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.staging-"))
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
        held = threading.current_thread() is threading.main_thread()
        if held:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            for p in files:
                os.replace(p, out / p.name)
            write_atomic(manifest, json.dumps({"files": dict(sorted(entries.items()))}, indent=2) + "\n")
        finally:
            if held:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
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
