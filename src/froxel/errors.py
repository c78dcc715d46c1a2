"""The exceptions froxel raises on purpose; anything else escaping is a bug."""

from __future__ import annotations

from pathlib import Path


class FroxelError(Exception):
    """Base class of every error froxel reports to a user."""

    exit_code = 1


class AssetError(FroxelError):
    """An asset file (glTF, image, environment) is malformed, hostile or unsupported.

    ``path`` names the file; ``pointer`` is a JSON pointer into the glTF document
    (``/meshes/3/primitives/0``) and ``offset`` a byte offset, where known.
    """

    exit_code = 3

    def __init__(
        self,
        message: str,
        path: str | Path | None = None,
        pointer: str | None = None,
        offset: int | None = None,
    ) -> None:
        self.message = message
        self.path = None if path is None else str(path)
        self.pointer = pointer
        self.offset = offset
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.path or "<asset>"
        if self.pointer:
            where += f" at {self.pointer}"
        if self.offset is not None:
            where += f" (byte {self.offset})"
        return f"{where}: {self.message}"


class UnsupportedError(AssetError):
    """A valid asset that needs a feature froxel does not have (a required extension, say)."""


class AssetWarning(UserWarning):
    """An asset was loaded with a repair or with a feature ignored (an unsupported optional
    extension, a non-finite normal regenerated, a factor clamped); the message names the file
    and the JSON pointer."""


class UsageError(FroxelError):
    """A command-line value or option combination that cannot work (found before any work)."""

    exit_code = 2


class OutputError(FroxelError):
    """An output file could not be written (disk full, permissions, a library's write error);
    nothing of the command's outputs was left behind."""

    exit_code = 5


class GpuError(FroxelError):
    """The GPU refused or lost work: validation, out of memory, device lost, no adapter."""

    exit_code = 4


class ShaderError(GpuError):
    """A WGSL shader or pipeline failed to build; the message names file and line."""
