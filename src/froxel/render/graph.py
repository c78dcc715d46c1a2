"""The frame as a render graph: passes declare their inputs and outputs, the graph orders them,
prunes what reaches no output, allocates transient resources by lifetime, and wraps every pass
in a debug group and GPU timestamps.

Graphs are wired in a few lines of Python with ``"pass.slot"`` edges::

    g = RenderGraph()
    g.add("forward", ForwardPass())
    g.add("tonemap", TonemapPass(), hdr="forward.radiance")
    g.output("ldr", "tonemap.ldr")
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any, ClassVar, Self

from froxel.gpu.resources import (
    BufferUsage,
    TextureUsage,
    create_buffer,
    create_texture,
    texel_bytes,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext


class SlotKind(Enum):
    SAMPLED = "sampled"  # texture read through textureLoad / textureSample
    STORAGE = "storage"  # storage texture written by a compute pass
    COLOR = "color"  # colour attachment of a raster pass
    DEPTH = "depth"  # depth attachment
    BUFFER = "buffer"  # storage buffer (read-only when an input, read-write when an output)
    # A small block of constants, bound as a read-only storage buffer: Mesa 22.3's lavapipe
    # recompiles every shader that branches on uniform-buffer values at each dispatch and never
    # frees the copies (about 0.16 MB a dispatch), while storage loads are never inlined.
    UNIFORM = "uniform"


@dataclass(frozen=True)
class View:
    """What the sizes of transient resources depend on: the viewport, and the capacities of
    per-light buffers (powers of two, so they change rarely)."""

    width: int
    height: int
    light_slots: int = 64  # local (point and spot) lights buffers are sized for (pow2, >= 64)
    light_capacity: int = 1 << 16  # light references the per-cell light lists can hold


@dataclass(frozen=True)
class Slot:
    """One row of a pass's I/O table: its reflection is just this table."""

    name: str
    kind: SlotKind
    description: str
    format: str | None = None  # textures
    binding: int | None = None  # group-1 binding, or None for attachments
    optional: bool = False
    # An output that continues the input of the same name (loaded, not cleared).
    inout: bool = False
    # Textures: size relative to the view; buffers: bytes for a view.
    scale: float = 1.0
    buffer_size: Callable[[View], int] | None = None
    # Texture layers (e.g. a cube has 6) and view dimension.
    layers: int = 1
    dimension: str = "2d"
    # Never aliased with another resource: it keeps its contents from frame to frame.
    persistent: bool = False

    def texture_size(self, view: View) -> tuple[int, int]:
        return max(1, round(view.width * self.scale)), max(1, round(view.height * self.scale))


_KIND_USAGE = {
    SlotKind.SAMPLED: TextureUsage.TEXTURE_BINDING,
    SlotKind.STORAGE: TextureUsage.STORAGE_BINDING,
    SlotKind.COLOR: TextureUsage.RENDER_ATTACHMENT,
    SlotKind.DEPTH: TextureUsage.RENDER_ATTACHMENT,
    SlotKind.BUFFER: BufferUsage.STORAGE,
    SlotKind.UNIFORM: BufferUsage.STORAGE,
}


@dataclass(frozen=True)
class PassOptions:
    """Base of a pass's options: a frozen dataclass built from a dict, unknown keys rejected."""

    @classmethod
    def from_dict(cls, values: Mapping[str, Any] | None = None) -> Self:
        values = dict(values or {})
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(
                f"{cls.__qualname__}: unknown option(s) {', '.join(unknown)}; "
                f"known: {', '.join(sorted(known)) or 'none'}"
            )
        return cls(**values)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


class Resources:
    """The GPU objects bound to a pass's slots for one execution."""

    def __init__(self, items: dict[str, Any], views: dict[str, Any]) -> None:
        self._items = items
        self._views = views

    def __contains__(self, name: str) -> bool:
        return name in self._items

    def texture(self, name: str) -> Any:
        return self._items[name]

    def view(self, name: str) -> Any:
        return self._views[name]

    def buffer(self, name: str) -> Any:
        return self._items[name]

    def identity(self, names: tuple[str, ...]) -> tuple[int, ...]:
        return tuple(id(self._items.get(n)) for n in names)


class Pass:
    """A unit of GPU work with a declared I/O table. Subclasses set ``inputs``, ``outputs`` and
    ``Options``, build pipelines in ``setup`` and encode in ``execute``."""

    # The I/O table; a pass whose formats depend on its options sets them per instance.
    inputs: tuple[Slot, ...] = ()
    outputs: tuple[Slot, ...] = ()
    Options: ClassVar[type[PassOptions]] = PassOptions

    def __init__(self, options: PassOptions | Mapping[str, Any] | None = None) -> None:
        if isinstance(options, PassOptions):
            self.options = options
        else:
            self.options = self.Options.from_dict(options)
        self._bind_cache: dict[tuple[Any, ...], Any] = {}

    def setup(self, shared: Any) -> None:
        """Build pipelines; called once, before the first execute."""

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        raise NotImplementedError

    def slot(self, name: str, *, output: bool) -> Slot:
        for s in self.outputs if output else self.inputs:
            if s.name == name:
                return s
        side = "output" if output else "input"
        raise KeyError(f"{type(self).__name__} has no {side} slot {name!r}")

    def bound_slots(self) -> list[tuple[Slot, bool]]:
        """(slot, is_output) of every row with a binding; an in-out resource is bound through
        its output row, so its input row carries no binding."""
        return [(s, False) for s in self.inputs if s.binding is not None] + [
            (s, True) for s in self.outputs if s.binding is not None
        ]

    def io_layout(self, device: Any, label: str = "") -> Any:
        """The group-1 bind group layout, derived from the I/O table."""
        from froxel.gpu.pipelines import create_bind_group_layout

        entries = [_layout_entry(s, out) for s, out in self.bound_slots()]
        return create_bind_group_layout(device, label or type(self).__name__, entries)

    def io_bind_group(self, ctx: FrameContext, res: Resources, layout: Any) -> Any:
        """Group 1: every bound slot of the I/O table, in table order."""
        slots = [s for s, _ in self.bound_slots() if s.name in res]
        key = (id(layout), *res.identity(tuple(s.name for s in slots)))
        if key not in self._bind_cache:
            entries = []
            for s in slots:
                if s.kind in (SlotKind.BUFFER, SlotKind.UNIFORM):
                    entries.append(
                        {"binding": s.binding, "resource": {"buffer": res.buffer(s.name)}}
                    )
                else:
                    entries.append({"binding": s.binding, "resource": res.view(s.name)})
            self._bind_cache = {key: ctx.device.create_bind_group(layout=layout, entries=entries)}
        return self._bind_cache[key]


@dataclass
class _Node:
    name: str
    pass_: Pass
    edges: dict[str, str] = field(default_factory=dict)  # input slot -> "pass.slot"


@dataclass
class _Resource:
    key: str  # "pass.slot" of the producer
    slot: Slot
    usage: int = 0
    first: int = 0
    last: int = 0
    obj: Any = None
    view: Any = None


@dataclass
class CompiledGraph:
    view: View
    order: list[tuple[_Node, Resources]]
    outputs: dict[str, _Resource]
    resource_bytes: dict[str, int]  # "pass.slot" -> bytes of each resource allocated for it

    @property
    def allocated_bytes(self) -> int:
        return sum(self.resource_bytes.values())

    def bytes_written_by(self, node: str) -> int:
        return sum(b for k, b in self.resource_bytes.items() if k.split(".")[0] == node)

    def output(self, name: str) -> Any:
        return self.outputs[name].obj


class RenderGraph:
    def __init__(self) -> None:
        self._nodes: dict[str, _Node] = {}
        self._outputs: dict[str, str] = {}
        self._imports: dict[str, tuple[Slot, Any]] = {}
        self._compiled: CompiledGraph | None = None
        self._shared: Any = None

    # --- wiring ------------------------------------------------------------------------------
    def add(self, name: str, pass_: Pass, **inputs: str) -> None:
        if name in self._nodes or name in self._imports:
            raise ValueError(f"render graph already has a node {name!r}")
        for slot in inputs:
            pass_.slot(slot, output=False)
        self._nodes[name] = _Node(name, pass_, dict(inputs))
        self._compiled = None

    def output(self, name: str, source: str) -> None:
        self._outputs[name] = source
        self._compiled = None

    def import_resource(self, name: str, slot: Slot, obj: Any) -> None:
        """An externally owned texture or buffer, addressed as ``"name.value"``."""
        self._imports[name] = (slot, obj)
        self._compiled = None

    @property
    def passes(self) -> dict[str, Pass]:
        return {n: node.pass_ for n, node in self._nodes.items()}

    # --- compilation -------------------------------------------------------------------------
    def _producer(self, edge: str) -> tuple[str, str]:
        node, _, slot = edge.partition(".")
        if not slot:
            raise ValueError(f"edge {edge!r} is not of the form 'pass.slot'")
        if node in self._imports:
            return node, slot
        if node not in self._nodes:
            raise ValueError(f"edge {edge!r} names no pass")
        self._nodes[node].pass_.slot(slot, output=True)
        return node, slot

    def _order(self) -> list[_Node]:
        needed: set[str] = set()
        stack = [self._producer(e)[0] for e in self._outputs.values()]
        while stack:
            name = stack.pop()
            if name in needed or name in self._imports:
                continue
            needed.add(name)
            node = self._nodes[name]
            for slot in node.pass_.inputs:
                if slot.name in node.edges:
                    stack.append(self._producer(node.edges[slot.name])[0])
                elif not slot.optional:
                    raise ValueError(
                        f"pass {name!r}: required input {slot.name!r} is not connected"
                    )
        # Kahn's algorithm, stable in insertion order.
        deps = {
            n: {self._producer(e)[0] for e in self._nodes[n].edges.values()} & needed
            for n in needed
        }
        order: list[_Node] = []
        done: set[str] = set()
        while len(order) < len(needed):
            ready = [n for n in self._nodes if n in needed and n not in done and deps[n] <= done]
            if not ready:
                raise ValueError(f"render graph has a cycle among {sorted(needed - done)}")
            done.add(ready[0])
            order.append(self._nodes[ready[0]])
        return order

    def compile(self, device: Any, view: View, shared: Any) -> CompiledGraph:
        if self._compiled is not None and self._compiled.view == view:
            return self._compiled
        order = self._order()
        for node in order:
            if self._shared is not shared or not getattr(node.pass_, "_ready", False):
                node.pass_.setup(shared)
                node.pass_._ready = True  # type: ignore[attr-defined]
        self._shared = shared

        resources: dict[str, _Resource] = {}
        # Which resource each (node, output slot) writes; inout outputs continue their input's.
        writes: dict[tuple[str, str], str] = {}
        for index, node in enumerate(order):
            for slot in node.pass_.inputs:
                if slot.name not in node.edges:
                    continue
                src_node, src_slot = self._producer(node.edges[slot.name])
                if src_node in self._imports:
                    key = node.edges[slot.name]
                    if key not in resources:
                        islot, obj = self._imports[src_node]
                        texture = islot.kind not in (SlotKind.BUFFER, SlotKind.UNIFORM)
                        tview = obj.create_view() if texture else None
                        resources[key] = _Resource(key, islot, obj=obj, view=tview, first=-1)
                else:
                    key = writes[(src_node, src_slot)]
                res = resources[key]
                _check_format(node.name, slot, res)
                res.usage |= _KIND_USAGE[slot.kind]
                res.last = max(res.last, index)
            for slot in node.pass_.outputs:
                if slot.inout:
                    if slot.name not in node.edges:
                        raise ValueError(
                            f"pass {node.name!r}: in-out slot {slot.name!r} has no input"
                        )
                    src_node, src_slot = self._producer(node.edges[slot.name])
                    key = (
                        node.edges[slot.name]
                        if src_node in self._imports
                        else writes[(src_node, src_slot)]
                    )
                else:
                    key = f"{node.name}.{slot.name}"
                    resources[key] = _Resource(key, slot, first=index, last=index)
                writes[(node.name, slot.name)] = key
                res = resources[key]
                res.usage |= _KIND_USAGE[slot.kind]
                res.last = max(res.last, index)
        outputs: dict[str, _Resource] = {}
        for name, edge in self._outputs.items():
            src_node, src_slot = self._producer(edge)
            key = edge if src_node in self._imports else writes[(src_node, src_slot)]
            res = resources[key]
            # Outputs can be read back, and sampled by whoever receives them (LUTs, viewers).
            res.usage |= (
                TextureUsage.COPY_SRC | TextureUsage.TEXTURE_BINDING
                if res.slot.kind not in (SlotKind.BUFFER, SlotKind.UNIFORM)
                else BufferUsage.COPY_SRC
            )
            res.last = len(order)
            outputs[name] = res
        allocated = _allocate(device, view, resources)

        bound: list[tuple[_Node, Resources]] = []
        for node in order:
            items: dict[str, Any] = {}
            views: dict[str, Any] = {}
            for slot in node.pass_.inputs:
                if slot.name in node.edges:
                    src_node, src_slot = self._producer(node.edges[slot.name])
                    key = (
                        node.edges[slot.name]
                        if src_node in self._imports
                        else writes[(src_node, src_slot)]
                    )
                    items[slot.name], views[slot.name] = resources[key].obj, resources[key].view
            for slot in node.pass_.outputs:
                key = writes[(node.name, slot.name)]
                items[slot.name], views[slot.name] = resources[key].obj, resources[key].view
            bound.append((node, Resources(items, views)))
        self._compiled = CompiledGraph(view, bound, outputs, allocated)
        return self._compiled

    def execute(self, ctx: FrameContext, compiled: CompiledGraph) -> None:
        for node, res in compiled.order:
            ctx.encoder.push_debug_group(node.name)
            ctx.node = node.name
            node.pass_.execute(ctx, res)
            ctx.encoder.pop_debug_group()


def _sample_type(fmt: str | None) -> str:
    if fmt is None:
        return "float"
    if fmt.startswith("depth"):
        return "depth"
    if fmt.endswith("uint"):
        return "uint"
    if fmt.endswith("sint"):
        return "sint"
    if "32float" in fmt:
        return "unfilterable-float"
    return "float"


def _layout_entry(s: Slot, output: bool) -> dict[str, Any]:
    from froxel.gpu.pipelines import ShaderStage

    compute_fragment = ShaderStage.COMPUTE | ShaderStage.FRAGMENT
    entry: dict[str, Any] = {"binding": s.binding, "visibility": compute_fragment}
    if s.kind == SlotKind.SAMPLED:
        entry["texture"] = {"sample_type": _sample_type(s.format), "view_dimension": s.dimension}
    elif s.kind == SlotKind.STORAGE:
        entry["storage_texture"] = {
            "access": "write-only",
            "format": s.format,
            "view_dimension": s.dimension,
        }
    elif s.kind == SlotKind.BUFFER:
        entry["buffer"] = {"type": "storage" if output else "read-only-storage"}
    elif s.kind == SlotKind.UNIFORM:
        entry["buffer"] = {"type": "read-only-storage"}
        entry["visibility"] = compute_fragment | ShaderStage.VERTEX
    else:
        raise ValueError(f"slot {s.name!r} ({s.kind.value}) cannot be bound")
    return entry


def _check_format(node: str, slot: Slot, res: _Resource) -> None:
    if slot.format and res.slot.format and slot.format != res.slot.format:
        raise ValueError(
            f"pass {node!r}: input {slot.name!r} wants {slot.format}, but {res.key} is "
            f"{res.slot.format}"
        )


def _allocate(device: Any, view: View, resources: dict[str, _Resource]) -> dict[str, int]:
    """Create transient resources, reusing one whose lifetime ended before the next began."""
    pool: list[tuple[tuple[Any, ...], int, Any, Any]] = []  # (key, free after, obj, view)
    allocated: dict[str, int] = {}
    for res in sorted((r for r in resources.values() if r.obj is None), key=lambda r: r.first):
        s = res.slot
        if s.kind in (SlotKind.BUFFER, SlotKind.UNIFORM):
            size = s.buffer_size(view) if s.buffer_size else 16
            key: tuple[Any, ...] = ("buffer", size, res.usage)
        else:
            size_2d = s.texture_size(view)
            key = ("texture", size_2d, s.format, res.usage, s.layers)
        reuse = (
            None
            if s.persistent
            else next((p for p in pool if p[0] == key and p[1] < res.first), None)
        )
        if reuse is not None:
            pool.remove(reuse)
            res.obj, res.view = reuse[2], reuse[3]
        elif s.kind in (SlotKind.BUFFER, SlotKind.UNIFORM):
            res.obj = create_buffer(device, res.key, res.usage | BufferUsage.COPY_DST, size=size)
            allocated[res.key] = int(res.obj.size)
        else:
            w, h = s.texture_size(view)
            res.obj = create_texture(
                device, res.key, (w, h), s.format or "rgba16float", res.usage, layers=s.layers
            )
            res.view = res.obj.create_view(dimension=s.dimension)
            allocated[res.key] = w * h * s.layers * texel_bytes(s.format or "rgba16float")
        if not s.persistent:
            pool.append((key, res.last, res.obj, res.view))
    return allocated
