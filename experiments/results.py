"""Writing results: atomically, so an interrupted run never leaves a half-written file,
and checked before a run, so a long run is not lost to a folder it cannot write."""

from __future__ import annotations

import errno
import json
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml


class OutputError(ValueError):
    """An output path the user gave cannot be written; the message names the flag."""


def _read_umask() -> int:
    try:       # Linux reports it; setting the umask to read it is not thread-safe
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _read_umask()
"""The process's umask, read once at import (sweeps write from threads)."""


def _through_links(path: Path) -> Path:
    """The file a write to `path` lands in: a link to a file is written through, as a
    plain write would, not replaced by a file of its own."""
    if not path.is_symlink():
        return path
    try:
        return path.resolve()
    except RuntimeError:          # Python 3.11's resolve() reports a loop this way
        raise OSError(errno.ELOOP, "links in a loop", str(path)) from None


def write_atomic_with(path: Path, write: Callable[[str], None]) -> None:
    """Let `write` fill a temporary file beside `path`, then rename it over `path`. The
    file gets the permissions a plain write would give it (0666 less the umask), not
    the temporary file's 0600, so colleagues can read results on a shared machine."""
    path = _through_links(Path(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        publish(Path(tmp), path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def publish(finished: Path, path: Path) -> None:
    """Rename a finished file over `path`, with the permissions a plain write gives:
    those of the file it replaces (a result the user made private stays private; no
    set-id bits, and its owner can always read and rewrite it), or 0666 less the umask
    for a new one."""
    try:
        mode = (stat.S_IMODE(os.stat(path).st_mode) & 0o777) | 0o600
    except FileNotFoundError:
        mode = 0o666 & ~_UMASK
    os.chmod(finished, mode)
    os.replace(finished, path)


class StreamedFile:
    """A file written by someone else as it goes (a Rerun recording): it is streamed to
    a hidden temporary file beside `path` (`writing`), and `finish` renames it to
    `path`, or, for a run that failed, to NAME.partial.SUFFIX, so that an earlier file
    at `path` is replaced only by a finished one. Temporary files a killed run left for
    the same `path` are removed when a new one starts. A `path` that is a link to a
    file is written through: the temporary and partial files lie beside its target."""

    def __init__(self, path: Path) -> None:
        self.path = _through_links(Path(path))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for stale in self.path.parent.glob(f".{self.path.stem}.*{self.path.suffix}"):
            stale.unlink(missing_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.stem}.", suffix=self.path.suffix,
                                   dir=self.path.parent)
        os.close(fd)
        self.writing = Path(tmp)
        self.kept: Path | None = None

    def finish(self, commit: bool = True) -> Path:
        """Put the finished file in place (idempotent); returns where it is."""
        if self.kept is None:
            self.kept = self.path if commit else \
                self.path.with_name(f"{self.path.stem}.partial{self.path.suffix}")
            if self.writing.exists():
                publish(self.writing, self.kept)
        return self.kept


def write_atomic(path: Path, text: str) -> None:
    """Write `text` to `path` atomically (`write_atomic_with`)."""
    write_atomic_with(path, lambda p: Path(p).write_text(text, encoding="utf-8"))


def write_bytes_atomic(path: Path, data: bytes) -> None:
    write_atomic_with(path, lambda p: Path(p).write_bytes(data))


def save_figure(fig: Any, path: Path, **savefig: Any) -> Path:
    """Save a matplotlib figure to `path` atomically, in the format its suffix names."""
    fmt = path.suffix[1:].lower() or "png"
    write_atomic_with(path, lambda p: fig.savefig(p, format=fmt, **savefig))
    return path


def write_json(path: Path, data: Any) -> None:
    write_atomic(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def write_yaml(path: Path, data: Any) -> None:
    write_atomic(path, yaml.safe_dump(data, sort_keys=False))


def check_output_folder(flag: str, folder: Path) -> None:
    """Raise OutputError unless `folder` is, or can be made, a folder this process can
    write in. Creates nothing: it probes the nearest folder that exists."""
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{flag} {folder}: exists and is not a folder")
    _check_links(flag, folder)
    _check_writable(flag, folder, folder)


def check_output_file(flag: str, path: Path) -> None:
    """Raise OutputError unless `path` can be written (its folder checked as above; for
    a link to a file, the folder of its target, where the write goes)."""
    if path.is_dir():
        raise OutputError(f"{flag} {path}: is a folder; expected a file name")
    _check_links(flag, path)
    _check_writable(flag, path, _through_links(path).parent)


def _check_links(flag: str, given: Path) -> None:
    for link in (given, *given.parents):
        if link.is_symlink() and not link.exists():
            raise OutputError(f"{flag} {given}: {link} is a link to nothing (or to "
                              "itself)")


def _check_writable(flag: str, given: Path, folder: Path) -> None:
    probe = folder
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        raise OutputError(f"{flag} {given}: {probe} is a file, not a folder")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".abba-write-check.", dir=probe)
    except OSError as exc:
        raise OutputError(f"{flag} {given}: cannot write in {probe}: "
                          f"{exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(tmp)
