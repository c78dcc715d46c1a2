"""GPU failures arrive as froxel.GpuError naming what was being done, and a Renderer made after
a device loss works again in the same process."""

from __future__ import annotations

import pytest

import froxel.gpu.context as context_module
from froxel import GpuError, Renderer, load_builtin
from froxel.gpu.context import create_context, get_context
from froxel.gpu.resources import BufferUsage, create_buffer, create_texture


def test_impossible_allocations_name_what_was_allocated(gpu) -> None:
    too_big = int(gpu.limits["max-buffer-size"]) + 4
    with pytest.raises(GpuError, match="light lists"):
        create_buffer(gpu.device, "light lists", BufferUsage.STORAGE, size=too_big)
    side = int(gpu.limits["max-texture-dimension-2d"]) * 2
    with pytest.raises(GpuError, match=r"texture 'huge target' .*rgba16float"):
        create_texture(gpu.device, "huge target", (side, 4), "rgba16float", 4)
    # The device is still usable afterwards.
    create_buffer(gpu.device, "small", BufferUsage.STORAGE, size=64)


def test_device_loss_is_a_gpu_error_and_a_new_renderer_recovers(gpu, monkeypatch) -> None:
    private = create_context()  # not the session's shared context: this one gets destroyed
    scene = load_builtin("cornell")
    renderer = Renderer(size=(32, 24), env=None, gpu=private)
    before = renderer.render(scene).image
    private.device.destroy()
    with pytest.raises(GpuError, match="lost"):
        renderer.render(scene)
    assert private.lost
    # get_context() replaces a lost shared context with a new device.
    monkeypatch.setattr(context_module, "_shared", private)
    fresh = get_context()
    assert fresh is not private and not fresh.lost
    after = Renderer(size=(32, 24), env=None, gpu=fresh).render(scene).image
    assert (after == before).all()
