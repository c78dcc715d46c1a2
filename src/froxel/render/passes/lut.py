"""Look-up tables computed once on the GPU: a compute kernel fills a 2D table texture, texel
(i, j) at the centre of cell (i + 0.5, j + 0.5) / size (the split-sum LUT, the sheen LUT)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from froxel.render.compute import ComputeKernel
from froxel.render.frame import FrameContext
from froxel.render.graph import Pass, PassOptions, RenderGraph, Resources, Sizes, Slot, SlotKind

if TYPE_CHECKING:
    from froxel.gpu.shaders import Source
    from froxel.gpu.timers import GpuTimer
    from froxel.render.shared import SharedResources

LUT_FORMAT = "rgba16float"


@dataclass(frozen=True)
class TableOptions(PassOptions):
    size: int = 128  # texels along each axis

    def __post_init__(self) -> None:
        if not 1 <= self.size <= 4096:
            raise ValueError(f"table size must be 1..4096, not {self.size}")


class TablePass(Pass):
    """Writes one ``size`` x ``size`` table (``lut``) with ``ENTRY`` of ``SOURCES``; options
    become the kernel's overrides through :meth:`constants`."""

    uses_scene = False
    uses_view = False
    Options: ClassVar[type[PassOptions]] = TableOptions
    options: TableOptions
    SOURCES: ClassVar[tuple[Source, ...]] = ()
    ENTRY: ClassVar[str] = ""
    DESCRIPTION: ClassVar[str] = ""

    def __init__(self, options: PassOptions | dict[str, Any] | None = None) -> None:
        super().__init__(options)
        n = self.size
        self.outputs = (
            Slot("lut", SlotKind.STORAGE, self.DESCRIPTION, format=LUT_FORMAT, size=(n, n)),
        )

    @property
    def size(self) -> int:
        return self.options.size

    def constants(self) -> dict[str, float | int | bool]:
        return {}

    def setup(self, shared: SharedResources) -> None:
        self.kernel = ComputeKernel(
            shared, self, type(self).__name__, self.SOURCES, self.ENTRY, self.constants()
        )

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        n = self.size
        self.kernel.run(ctx, res, (n + 7) // 8, (n + 7) // 8)


def compute_table(
    shared: SharedResources, name: str, pass_: TablePass, timer: GpuTimer | None = None
) -> Any:
    """Run a table pass once (as graph node ``name``) and return its texture."""
    graph = RenderGraph()
    graph.add(name, pass_)
    graph.output("lut", f"{name}.lut")
    sizes = Sizes(pass_.size, pass_.size)
    compiled = graph.compile(shared.device, sizes, shared)
    encoder = shared.device.create_command_encoder(label=name)
    graph.execute(FrameContext(shared.device, encoder, shared, sizes, timer=timer), compiled)
    if timer is not None:
        timer.resolve(encoder)
    shared.device.queue.submit([encoder.finish()])
    return compiled.output("lut")
