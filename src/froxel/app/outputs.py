"""The output files of one command, checked before any work and then written as a unit.

Every output an option names is checked when the command starts: its format from the
extension, that it is no input of the command, that what is already there is a regular file
(never a device, FIFO or folder), and that its folder exists or can be made and is writable.
After the work, :meth:`OutputPlan.write` writes all files through one
:class:`froxel.io.OutputSet`: all or nothing, with one-line errors naming the path as given.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from froxel.errors import UsageError
from froxel.io import OutputSet, resolve_target


@dataclass(frozen=True)
class _Identity:
    device: int
    inode: int


def _identity(path: Path) -> _Identity | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return _Identity(st.st_dev, st.st_ino)


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a file" if stat.S_ISREG(mode) else "not a regular file"


@dataclass
class OutputPlan:
    """Outputs of a command. ``file`` and ``folder`` check one option's value now; inputs
    named by :meth:`protect` (before or after the outputs) are never written."""

    _targets: dict[Path, str] = field(default_factory=dict)  # resolved target -> option
    _inputs: dict[_Identity, str] = field(default_factory=dict)  # input file -> description
    _pending: list[tuple[Path, str, Callable[[Path], Any]]] = field(default_factory=list)

    def protect(self, paths: Iterable[str | Path], what: str) -> None:
        """Input files of the command (the scene, its buffers and images, an environment
        map); an output that is one of them is refused."""
        for p in paths:
            ident = _identity(Path(p))
            if ident is not None:
                self._inputs.setdefault(ident, f"{what} {p}")
        for target, option in self._targets.items():
            self._check_not_input(option, target)

    def file(self, option: str, given: str, formats: Sequence[str]) -> Path:
        """Check ``given`` as the file ``option`` writes; ``formats`` are the extensions it
        may have (lower case, with the dot)."""
        if not given.strip():
            raise UsageError(f"{option}: empty path")
        target = resolve_target(given)
        self._check_target(option, given, target)  # a device or folder first: clearer
        suffix = Path(given).suffix.lower()
        if suffix not in formats:
            what = f"format {suffix!r}" if suffix else "file without an extension"
            raise UsageError(f"{option} {given}: unsupported {what}; use {', '.join(formats)}")
        self._check_folder(option, given, target.parent)
        return target

    def folder(self, option: str, given: str, names: Sequence[str]) -> Path:
        """Check ``given`` as the folder ``option`` writes the files ``names`` into."""
        if not given.strip():
            raise UsageError(f"{option}: empty path")
        target = resolve_target(given)
        try:
            mode = os.stat(target).st_mode
        except (FileNotFoundError, NotADirectoryError):
            self._check_folder(option, given, target)
        except OSError as exc:
            raise UsageError(f"{option} {given}: {exc.strerror}") from None
        else:
            if not stat.S_ISDIR(mode):
                raise UsageError(f"{option} {given}: is {_kind(mode)}, not a folder")
            self._check_folder(option, given, target)
        for name in names:
            self._check_target(option, str(Path(given) / name), target / name)
        return target

    def add(self, target: Path, write: Callable[[Path], Any], given: str) -> None:
        """Queue a checked output for :meth:`write`."""
        self._pending.append((resolve_target(target), given, write))

    def write(self) -> list[str]:
        """Write every queued output as a unit; returns the paths as given."""
        out = OutputSet()
        for target, given, write in self._pending:
            self._check_not_input(self._targets.get(target, given), target)
            out.add(target, write, given)
        self._pending = []
        return out.commit()

    # --- checks ---------------------------------------------------------------------------
    def _check_target(self, option: str, given: str, target: Path) -> None:
        if target in self._targets:
            raise UsageError(f"{option} {given}: {self._targets[target]} writes it too")
        try:
            mode = os.stat(target).st_mode
        except (FileNotFoundError, NotADirectoryError):
            mode = None
        except OSError as exc:
            raise UsageError(f"{option} {given}: {exc.strerror}") from None
        if mode is not None and not stat.S_ISREG(mode):
            extra = "; give a file name" if stat.S_ISDIR(mode) else ""
            raise UsageError(
                f"{option} {given}: is {_kind(mode)}; froxel only replaces regular files{extra}"
            )
        self._targets[target] = option
        self._check_not_input(option, target)

    def _check_not_input(self, option: str, target: Path) -> None:
        ident = _identity(target)
        if ident is not None and ident in self._inputs:
            raise UsageError(
                f"{option} {target}: is the {self._inputs[ident]}; froxel never overwrites "
                "its inputs"
            )

    def _check_folder(self, option: str, given: str, folder: Path) -> None:
        """``folder`` exists and is writable, or can be made: its nearest existing ancestor
        is a writable folder."""
        ancestor = folder
        while True:
            try:
                mode = os.stat(ancestor).st_mode
                break
            except (FileNotFoundError, NotADirectoryError):
                ancestor = ancestor.parent
            except OSError as exc:
                raise UsageError(f"{option} {given}: {ancestor}: {exc.strerror}") from None
        if not stat.S_ISDIR(mode):
            raise UsageError(
                f"{option} {given}: cannot make folder {folder}: {ancestor} is {_kind(mode)}"
            )
        if not os.access(ancestor, os.W_OK | os.X_OK):
            raise UsageError(f"{option} {given}: folder {ancestor} is not writable")
