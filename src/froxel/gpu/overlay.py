"""The immediate-mode overlay's renderer: imgui (imgui-bundle) drawn with wgpu-py's own backend.

Re-exported here so that only gpu/ imports wgpu; imports imgui-bundle (the ``viewer`` extra).
"""

from __future__ import annotations

from wgpu.utils.imgui import ImguiRenderer

__all__ = ["ImguiRenderer"]
