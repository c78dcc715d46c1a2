"""The frame as a render graph: passes declare their inputs and outputs, the graph orders them,
prunes what reaches no output, allocates transient resources by lifetime, and wraps every pass
in a debug group and GPU timestamps.

Graphs are wired in a few lines of Python with ``"pass.slot"`` edges::

    g = RenderGraph()
    g.add("forward", ForwardPass())
    g.add("tonemap", TonemapPass(), hdr="forward.radiance")
    g.output("ldr", "tonemap.ldr")

A pass's I/O table is also the single source of its WGSL declarations (bind group 2): binding
numbers are positions in the table and texture types follow from the slot's format
(gpu/bindings.py). Slots may be sized relative to the frame or absolutely, have mips and array
layers, bind one mip, be internal scratch (``Pass.internals``), persistent, or history (two
copies swapped every frame; ``"pass.slot@prev"`` reads last frame's).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any, ClassVar, Self

from froxel.gpu.bindings import (
    IO_GROUP,
    SCENE_GROUP,
    VIEW_GROUP,
    Access,
    Binding,
    create_layout,
    wgsl_declarations,
)
from froxel.gpu.resources import (
    BufferUsage,
    TextureUsage,
    create_buffer,
    create_texture,
    mip_count,
    texel_bytes,
)

if TYPE_CHECKING:
    from froxel.render.frame import FrameContext
    from froxel.render.shared import SharedResources

PREVIOUS = "@prev"  # edge suffix: the other copy of a history resource (last frame's)


class SlotKind(Enum):
    SAMPLED = "sampled"  # texture read through textureLoad / textureSample
    STORAGE = "storage"  # storage texture (written, or read_write by ``access``)
    COLOR = "color"  # colour attachment of a raster pass
    DEPTH = "depth"  # depth attachment
    BUFFER = "buffer"  # storage buffer (read-only when an input, read-write when an output)
    # A small block of constants, bound as a read-only storage buffer, never a uniform one:
    # Mesa 22.3's lavapipe recompiles every shader that branches on uniform-buffer values at
    # each dispatch and never frees the copies (about 0.16 MB a dispatch; tests/test_leak.py).
    UNIFORM = "uniform"
    SAMPLER = "sampler"  # one of the shared samplers (``Slot.sampler``)
    COPY_SRC = "copy_src"  # read by a copy command (not bound)
    COPY_DST = "copy_dst"  # written by a copy command (not bound)


class Lifetime(Enum):
    TRANSIENT = "transient"  # aliased with resources whose lifetime does not overlap
    PERSISTENT = "persistent"  # never aliased: keeps its contents from frame to frame
    HISTORY = "history"  # two copies, swapped every frame


_UNBOUND = (SlotKind.COLOR, SlotKind.DEPTH, SlotKind.COPY_SRC, SlotKind.COPY_DST)
_BUFFERS = (SlotKind.BUFFER, SlotKind.UNIFORM)


@dataclass(frozen=True)
class Extent:
    """The size of the frame a graph is compiled for (the main view's viewport)."""

    width: int
    height: int


@dataclass(frozen=True)
class Sizes(Extent):
    """What buffer sizes depend on: the extent and capacities that change at run time (powers
    of two, so they change rarely). A change of capacity reallocates only the buffers that grow;
    it never recompiles the graph."""

    local_lights: int = 64  # point and spot lights per-light buffers are sized for
    light_list: int = 1 << 16  # light references the per-cell light lists can hold
    instances: int = 1  # instances per-instance buffers are sized for (culling)
    draw_groups: int = 1  # draw groups per-group buffers are sized for
    triangles: int = 1  # drawn triangles (visibility ids) of the compute rasteriser's list
    raster_chunks: int = 1  # its workgroups: 64-triangle chunks of the instances
    shadow_views: int = 1  # shadow views drawn in one frame (their GPU culling's lists)

    @property
    def extent(self) -> Extent:
        return Extent(self.width, self.height)


BufferSize = Callable[[Sizes], int]


@dataclass(frozen=True)
class Slot:
    """One row of a pass's I/O table: its reflection is just this table."""

    name: str
    kind: SlotKind
    description: str
    format: str | None = None  # textures
    optional: bool = False
    # An output that continues the input of the same name (loaded, not cleared).
    inout: bool = False
    var: str | None = None  # the WGSL identifier (default: the slot name)
    wgsl_type: str = ""  # buffers: the WGSL type, e.g. "array<LightBounds>"
    access: Access | None = None  # default: read (inputs), write / read_write (outputs)
    dimension: str = "2d"  # view dimension as bound: 2d, 2d-array, cube
    filterable: bool = False  # float32 textures sampled with a filtering sampler
    sampler: str = "clamp"  # SAMPLER rows: the shared sampler's name
    # Allocation of textures: relative to the extent (``scale``) or absolute (``size``).
    scale: float = 1.0
    size: tuple[int, int] | None = None
    mips: int = 1  # 0: the full chain
    layers: int = 1  # e.g. a cube has 6
    mip: int | None = None  # bind only this mip level (else all)
    samples: int = 1  # > 1: a multisampled render target (MSAA)
    # Buffers: bytes for the frame's sizes.
    buffer_size: BufferSize | None = None
    lifetime: Lifetime = Lifetime.TRANSIENT
    # Usages beyond the kind's (e.g. INDIRECT for draw records, RENDER_ATTACHMENT for a depth
    # texture a pass renders and then reads from compute).
    usage: int = 0

    @property
    def wgsl_name(self) -> str:
        return self.var or self.name

    def texture_size(self, extent: Extent) -> tuple[int, int]:
        if self.size is not None:
            return self.size
        return (
            max(1, round(extent.width * self.scale)),
            max(1, round(extent.height * self.scale)),
        )

    def mip_levels(self, extent: Extent) -> int:
        return mip_count(*self.texture_size(extent)) if self.mips == 0 else self.mips

    def binding(self, output: bool) -> Binding:
        """This row as a bind-group entry (gpu/bindings.py)."""
        var = self.wgsl_name
        if self.kind == SlotKind.UNIFORM:  # read-only storage (see SlotKind.UNIFORM)
            return Binding(var, "storage", self.wgsl_type)
        if self.kind == SlotKind.BUFFER:
            access = self.access or ("read_write" if output else "read")
            return Binding(var, "storage", self.wgsl_type, access=access)
        if self.kind == SlotKind.SAMPLED:
            return Binding(
                var, "texture", format=self.format, dimension=self.dimension,
                filterable=self.filterable, multisampled=self.samples > 1,
            )  # fmt: skip
        if self.kind == SlotKind.STORAGE:
            access = self.access or ("write" if output else "read")
            return Binding(
                var, "storage_texture", format=self.format, dimension=self.dimension, access=access
            )
        if self.kind == SlotKind.SAMPLER:
            return Binding(var, "sampler")
        raise ValueError(f"slot {self.name!r} ({self.kind.value}) cannot be bound")


_KIND_USAGE = {
    SlotKind.SAMPLED: TextureUsage.TEXTURE_BINDING,
    SlotKind.STORAGE: TextureUsage.STORAGE_BINDING,
    SlotKind.COLOR: TextureUsage.RENDER_ATTACHMENT,
    SlotKind.DEPTH: TextureUsage.RENDER_ATTACHMENT,
    SlotKind.BUFFER: BufferUsage.STORAGE,
    SlotKind.UNIFORM: BufferUsage.STORAGE,
    SlotKind.SAMPLER: 0,
    SlotKind.COPY_SRC: TextureUsage.COPY_SRC,
    SlotKind.COPY_DST: TextureUsage.COPY_DST,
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


@dataclass
class _Resource:
    """One GPU texture or buffer of a compiled graph (two for history resources)."""

    key: str  # "pass.slot" of the producer (or the import's name)
    slot: Slot  # the producing row: allocation parameters
    usage: int = 0
    first: int = 0
    last: int = 0
    objs: list[Any] = field(default_factory=list)
    imported: bool = False
    views: dict[tuple[Any, ...], Any] = field(default_factory=dict)
    nbytes: int = 0

    def obj(self, parity: int, previous: bool = False) -> Any:
        if len(self.objs) == 1:
            return self.objs[0]
        return self.objs[(parity + int(previous)) % 2]

    def view(self, parity: int, previous: bool, row: Slot) -> Any:
        obj = self.obj(parity, previous)
        key = (id(obj), row.mip, row.dimension)
        if key not in self.views:
            if row.mip is None:
                self.views[key] = obj.create_view(dimension=row.dimension)
            else:
                self.views[key] = obj.create_view(
                    dimension=row.dimension, base_mip_level=row.mip, mip_level_count=1
                )
        return self.views[key]


@dataclass(frozen=True)
class _Row:
    slot: Slot
    output: bool
    resource: _Resource
    previous: bool = False  # an input edge ending in @prev


class Resources:
    """The GPU objects bound to a pass's rows for one execution."""

    def __init__(self, compiled: CompiledGraph, rows: list[_Row]) -> None:
        self._compiled = compiled
        self._rows = rows
        # Lookups by slot name: the output row wins over the input row of an in-out pair.
        self._by_name: dict[str, _Row] = {}
        for row in rows:
            if row.output or row.slot.name not in self._by_name:
                self._by_name[row.slot.name] = row

    def __contains__(self, name: str) -> bool:
        return name in self._by_name

    def _obj(self, row: _Row) -> Any:
        return row.resource.obj(self._compiled.parity, row.previous)

    def texture(self, name: str) -> Any:
        return self._obj(self._by_name[name])

    def buffer(self, name: str) -> Any:
        return self._obj(self._by_name[name])

    def view(self, name: str) -> Any:
        row = self._by_name[name]
        return row.resource.view(self._compiled.parity, row.previous, row.slot)

    def at_mips(self, mips: Mapping[str, int]) -> Resources:
        """These bindings with the rows of the WGSL variables ``mips`` names bound at the given
        mip level: a pass filling a mip chain whose length follows the extent (one dispatch
        per level) rebinds its source and destination rows level by level."""
        rows = [
            dataclasses.replace(r, slot=dataclasses.replace(r.slot, mip=mips[r.slot.wgsl_name]))
            if r.slot.wgsl_name in mips
            else r
            for r in self._rows
        ]
        return Resources(self._compiled, rows)

    def row(self, slot: Slot, output: bool) -> _Row | None:
        return next(
            (r for r in self._rows if r.slot.name == slot.name and r.output == output), None
        )

    def bound(self, slot: Slot, output: bool, shared: SharedResources) -> Any:
        """The bind-group resource of one row (view, buffer or sampler)."""
        if slot.kind == SlotKind.SAMPLER:
            return shared.named_sampler(slot.sampler)
        row = self.row(slot, output)
        if row is None:
            raise KeyError(f"{slot.name!r} is not connected")
        if slot.kind in _BUFFERS:
            return {"buffer": self._obj(row)}
        return row.resource.view(self._compiled.parity, row.previous, row.slot)


class Pass:
    """A unit of GPU work with a declared I/O table. Subclasses set ``inputs``, ``outputs``,
    ``internals`` (scratch) and ``Options``, build pipelines in ``setup`` and encode in
    ``execute``. ``uses_scene`` / ``uses_view`` say whether bind groups 0 (the GPU scene) and 1
    (the view) are part of its pipeline layout; ``side_effect`` passes are never pruned."""

    inputs: tuple[Slot, ...] = ()
    outputs: tuple[Slot, ...] = ()
    internals: tuple[Slot, ...] = ()
    uses_scene: ClassVar[bool] = True
    uses_view: ClassVar[bool] = True
    side_effect: ClassVar[bool] = False
    Options: ClassVar[type[PassOptions]] = PassOptions

    def __init__(self, options: PassOptions | Mapping[str, Any] | None = None) -> None:
        if isinstance(options, PassOptions):
            self.options = options
        else:
            self.options = self.Options.from_dict(options)
        self._bind_cache: dict[tuple[Any, ...], Any] = {}
        self._layout: Any = None
        self._layout_device: Any = None

    def setup(self, shared: SharedResources) -> None:
        """Build pipelines; called once per device, before the first execute."""

    def execute(self, ctx: FrameContext, res: Resources) -> None:
        raise NotImplementedError

    def slot(self, name: str, *, output: bool) -> Slot:
        for s in self.outputs if output else self.inputs:
            if s.name == name:
                return s
        side = "output" if output else "input"
        raise KeyError(f"{type(self).__name__} has no {side} slot {name!r}")

    # --- bindings: the I/O table is their single source ---------------------------------
    def bound_rows(self) -> list[tuple[Slot, bool]]:
        """(slot, is_output) of every row bound in group 2, in binding order: inputs, outputs,
        internals. The input half of an in-out pair is bound through its output row unless it
        names a WGSL variable of its own (e.g. another mip of the same texture)."""
        out_vars = {s.name: s.wgsl_name for s in self.outputs if s.inout}
        rows = [
            (s, False)
            for s in self.inputs
            if s.kind not in _UNBOUND and out_vars.get(s.name) != s.wgsl_name
        ]
        rows += [(s, True) for s in self.outputs if s.kind not in _UNBOUND]
        rows += [(s, True) for s in self.internals if s.kind not in _UNBOUND]
        return rows

    def io_table(self) -> tuple[Binding, ...]:
        return tuple(s.binding(out) for s, out in self.bound_rows())

    def io_source(self) -> tuple[str, str]:
        """The WGSL declarations of group 2, as a composed source."""
        name = f"<{type(self).__name__} I/O>"
        return name, wgsl_declarations(IO_GROUP, self.io_table(), f"{type(self).__name__} I/O")

    def io_layout(self, shared: SharedResources) -> Any:
        if self._layout is None or self._layout_device is not shared.device:
            self._layout = create_layout(shared.device, type(self).__name__, self.io_table())
            self._layout_device = shared.device
        return self._layout

    def bind_group_layouts(self, shared: SharedResources) -> list[Any]:
        """[scene or empty, view or empty, this pass's I/O]."""
        return [
            shared.scene_layout if self.uses_scene else shared.empty_layout,
            shared.view_layout if self.uses_view else shared.empty_layout,
            self.io_layout(shared),
        ]

    def pipeline_layout(self, shared: SharedResources) -> Any:
        return shared.device.create_pipeline_layout(
            bind_group_layouts=self.bind_group_layouts(shared)
        )

    def io_bind_group(self, ctx: FrameContext, res: Resources) -> Any:
        """Group 2: every bound row of the I/O table, in table order."""
        resources = [res.bound(s, out, ctx.shared) for s, out in self.bound_rows()]
        key = tuple(id(r["buffer"]) if isinstance(r, dict) else id(r) for r in resources)
        group = self._bind_cache.get(key)
        if group is None:
            # History slots alternate, mip chains bind level by level: keep a few dozen.
            if len(self._bind_cache) > 32:
                self._bind_cache.clear()
            layout = self.io_layout(ctx.shared)
            entries = [{"binding": i, "resource": r} for i, r in enumerate(resources)]
            group = ctx.device.create_bind_group(
                label=type(self).__name__, layout=layout, entries=entries
            )
            self._bind_cache[key] = group
        return group

    def scene_bind_group(self, ctx: FrameContext) -> Any:
        """Group 0 as this pass binds it (a pass that draws the shadow maps binds the scene
        without them: a texture may not be sampled where it is rendered)."""
        return ctx.require_scene().bind_group

    def bind(self, encoder_pass: Any, ctx: FrameContext, res: Resources, view: int = 0) -> None:
        """Set groups 0-2 on a compute or render pass encoder (``view``: index in the frame's
        view set)."""
        shared = ctx.shared
        if self.uses_scene:
            ctx.set_bind_group(encoder_pass, SCENE_GROUP, self.scene_bind_group(ctx))
        else:
            ctx.set_bind_group(encoder_pass, SCENE_GROUP, shared.empty_bind_group)
        if self.uses_view:
            ctx.bind_view(encoder_pass, view)
        else:
            ctx.set_bind_group(encoder_pass, VIEW_GROUP, shared.empty_bind_group)
        ctx.set_bind_group(encoder_pass, IO_GROUP, self.io_bind_group(ctx, res))


@dataclass
class _Node:
    name: str
    pass_: Pass
    edges: dict[str, str] = field(default_factory=dict)  # input slot -> "pass.slot[@prev]"


class CompiledGraph:
    """A graph's order and resources for one extent; ``parity`` flips history resources."""

    def __init__(self, extent: Extent) -> None:
        self.extent = extent
        self.order: list[tuple[_Node, Resources]] = []
        self.outputs: dict[str, _Resource] = {}
        self.resources: list[_Resource] = []
        self.parity = 0
        self.sizes: Sizes | None = None

    @property
    def resource_bytes(self) -> dict[str, int]:
        """ "pass.slot" -> bytes of each resource the graph allocated."""
        return {r.key: r.nbytes for r in self.resources if r.nbytes}

    @property
    def allocated_bytes(self) -> int:
        return sum(self.resource_bytes.values())

    def bytes_written_by(self, node: str) -> int:
        return sum(b for k, b in self.resource_bytes.items() if k.split(".")[0] == node)

    def output(self, name: str) -> Any:
        return self.outputs[name].obj(self.parity)

    def resource(self, key: str) -> Any:
        """This frame's GPU object of ``"pass.slot"`` (any resource, for tests and debugging)."""
        for r in self.resources:
            if r.key == key:
                return r.obj(self.parity)
        raise KeyError(f"the compiled graph has no resource {key!r}")

    def release(self) -> None:
        """Destroy every resource this graph allocated (imports stay)."""
        seen: set[int] = set()
        for r in self.resources:
            if r.imported:
                continue
            for obj in r.objs:
                if id(obj) not in seen:
                    seen.add(id(obj))
                    obj.destroy()
            r.objs, r.views = [], {}
        self.resources, self.order, self.outputs = [], [], {}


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
        self._invalidate()

    def replace(self, name: str, pass_: Pass) -> None:
        """Swap the pass of node ``name`` for another with the same slots (e.g. a variant
        under study); its edges stay."""
        node = self._nodes[name]
        for slot in node.edges:
            pass_.slot(slot, output=False)
        node.pass_ = pass_
        self._invalidate()

    def output(self, name: str, source: str) -> None:
        self._outputs[name] = source
        self._invalidate()

    def import_resource(self, name: str, slot: Slot, obj: Any) -> None:
        """An externally owned texture or buffer, addressed as ``"name.value"``; passes may
        read it, or write it through an in-out slot."""
        self._imports[name] = (slot, obj)
        self._invalidate()

    def _invalidate(self) -> None:
        if self._compiled is not None:
            self._compiled.release()
        self._compiled = None

    @property
    def passes(self) -> dict[str, Pass]:
        return {n: node.pass_ for n, node in self._nodes.items()}

    @property
    def compiled(self) -> CompiledGraph | None:
        return self._compiled

    def release(self) -> None:
        """Free the compiled graph's resources (they are made again on the next compile)."""
        self._invalidate()

    def to_dot(self, title: str = "") -> str:
        """The graph in Graphviz DOT: passes as boxes, imports as ellipses, edges labelled with
        the input slot (dashed: last frame's history), outputs as plain text."""
        lines = [
            "digraph render_graph {",
            "  rankdir=LR; node [fontname=Helvetica fontsize=10]; edge [fontsize=8];",
        ]
        if title:
            lines.append(f'  label="{title}"; labelloc=t;')
        for name in self._imports:
            lines.append(f'  "{name}" [shape=ellipse];')
        for name, node in self._nodes.items():
            kind = type(node.pass_).__name__
            lines.append(f'  "{name}" [shape=box label="{name}\\n({kind})"];')
            for slot, edge in node.edges.items():
                src = edge.removesuffix(PREVIOUS).partition(".")[0]
                style = " style=dashed" if edge.endswith(PREVIOUS) else ""
                lines.append(f'  "{src}" -> "{name}" [label="{slot}"{style}];')
        for out, edge in self._outputs.items():
            lines.append(f'  "out:{out}" [shape=plaintext label="{out}"];')
            lines.append(f'  "{edge.partition(".")[0]}" -> "out:{out}";')
        lines.append("}")
        return "\n".join(lines) + "\n"

    # --- compilation -------------------------------------------------------------------------
    def _producer(self, edge: str) -> tuple[str, str, bool]:
        """(node, slot, previous) of an edge ``"node.slot"`` or ``"node.slot@prev"``."""
        previous = edge.endswith(PREVIOUS)
        node, _, slot = edge.removesuffix(PREVIOUS).partition(".")
        if not slot:
            raise ValueError(f"edge {edge!r} is not of the form 'pass.slot'")
        if node in self._imports:
            if previous:
                raise ValueError(f"edge {edge!r}: an imported resource has no history")
            return node, slot, False
        if node not in self._nodes:
            raise ValueError(f"edge {edge!r} names no pass")
        out = self._nodes[node].pass_.slot(slot, output=True)
        if previous and out.lifetime != Lifetime.HISTORY:
            raise ValueError(f"edge {edge!r}: {node}.{slot} is not a history slot")
        return node, slot, previous

    def _order(self) -> list[_Node]:
        needed: set[str] = set()
        stack = [self._producer(e)[0] for e in self._outputs.values()]
        stack += [n for n, node in self._nodes.items() if node.pass_.side_effect]
        while stack:
            name = stack.pop()
            if name in needed or name in self._imports:
                continue
            needed.add(name)
            node = self._nodes[name]
            for slot in node.pass_.inputs:
                if slot.name in node.edges:
                    stack.append(self._producer(node.edges[slot.name])[0])
                elif not slot.optional and slot.kind != SlotKind.SAMPLER:
                    raise ValueError(
                        f"pass {name!r}: required input {slot.name!r} is not connected"
                    )
        # Kahn's algorithm, stable in insertion order; last frame's history is no dependency.
        deps = {
            n: {p for p, _, prev in map(self._producer, self._nodes[n].edges.values()) if not prev}
            & needed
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

    def compile(self, device: Any, sizes: Extent, shared: SharedResources) -> CompiledGraph:
        """Order, set up and allocate for ``sizes``; reuses the compiled graph while the
        extent is the same (capacities in :class:`Sizes` only grow buffers)."""
        full = sizes if isinstance(sizes, Sizes) else Sizes(sizes.width, sizes.height)
        extent = full.extent
        compiled = self._compiled
        if compiled is not None and compiled.extent == extent and self._shared is shared:
            _grow_buffers(device, compiled, full)
            return compiled
        self._invalidate()
        order = self._order()
        for node in order:
            # A pass is set up once per device, whichever graphs it is part of.
            if getattr(node.pass_, "_setup_for", None) is not shared:
                node.pass_.setup(shared)
                node.pass_._setup_for = shared  # type: ignore[attr-defined]
        self._shared = shared
        compiled = CompiledGraph(extent)
        compiled.sizes = full

        resources: dict[str, _Resource] = {}
        writes: dict[tuple[str, str], _Resource] = {}  # (node, output) -> resource
        rows: dict[str, list[_Row]] = {n.name: [] for n in order}

        def source(edge: str) -> tuple[_Resource, bool]:
            node, slot, previous = self._producer(edge)
            if node in self._imports:
                if edge not in resources:
                    islot, obj = self._imports[node]
                    resources[edge] = _Resource(edge, islot, objs=[obj], imported=True, first=-1)
                return resources[edge], False
            return writes[(node, slot)], previous

        for index, node in enumerate(order):
            # History written later in the frame may be read here (last frame's copy): make
            # the producers' resources first.
            for slot in node.pass_.outputs:
                if not slot.inout:
                    key = f"{node.name}.{slot.name}"
                    resources[key] = _Resource(key, slot, first=index, last=index)
                    writes[(node.name, slot.name)] = resources[key]
        for index, node in enumerate(order):
            for slot in node.pass_.inputs:
                if slot.name not in node.edges:
                    continue
                res, previous = source(node.edges[slot.name])
                _check_format(node.name, slot, res)
                res.usage |= _KIND_USAGE[slot.kind] | slot.usage
                res.first = min(res.first, index)
                res.last = max(res.last, index) if not previous else len(order)
                rows[node.name].append(_Row(slot, False, res, previous))
            for slot in node.pass_.outputs:
                if slot.inout:
                    if slot.name not in node.edges:
                        raise ValueError(
                            f"pass {node.name!r}: in-out slot {slot.name!r} has no input"
                        )
                    res, _ = source(node.edges[slot.name])
                    writes[(node.name, slot.name)] = res
                else:
                    res = writes[(node.name, slot.name)]
                res.usage |= _KIND_USAGE[slot.kind] | slot.usage
                res.last = max(res.last, index)
                rows[node.name].append(_Row(slot, True, res))
            for slot in node.pass_.internals:
                key = f"{node.name}.{slot.name}"
                res = _Resource(
                    key, slot, usage=_KIND_USAGE[slot.kind] | slot.usage, first=index, last=index
                )
                resources[key] = res
                rows[node.name].append(_Row(slot, True, res))
        for name, edge in self._outputs.items():
            res, _ = source(edge)
            # Outputs can be read back, and sampled by whoever receives them (LUTs, viewers).
            res.usage |= (
                TextureUsage.COPY_SRC | TextureUsage.TEXTURE_BINDING
                if res.slot.kind not in _BUFFERS
                else BufferUsage.COPY_SRC
            )
            res.last = len(order)
            compiled.outputs[name] = res
        for res in resources.values():
            if res.slot.lifetime != Lifetime.TRANSIENT:
                res.first, res.last = -1, len(order)  # alive across frames
        compiled.resources = list(resources.values())
        _allocate(device, full, compiled.resources)
        compiled.order = [(node, Resources(compiled, rows[node.name])) for node in order]
        self._compiled = compiled
        return compiled

    def execute(self, ctx: FrameContext, compiled: CompiledGraph, only: str | None = None) -> None:
        """Encode every pass (or only node ``only``) on ``ctx.encoder``. A whole frame first
        swaps the copies of history resources: "@prev" edges then read the last frame's, and
        outputs are this frame's."""
        if only is None:
            compiled.parity ^= 1
        for node, res in compiled.order:
            if only is not None and node.name != only:
                continue
            ctx.encoder.push_debug_group(node.name)
            ctx.node = node.name
            node.pass_.execute(ctx, res)
            ctx.encoder.pop_debug_group()


def _check_format(node: str, slot: Slot, res: _Resource) -> None:
    if slot.format and res.slot.format and slot.format != res.slot.format:
        raise ValueError(
            f"pass {node!r}: input {slot.name!r} wants {slot.format}, but {res.key} is "
            f"{res.slot.format}"
        )


def _buffer_bytes(slot: Slot, sizes: Sizes) -> int:
    return max(16, (slot.buffer_size(sizes) if slot.buffer_size else 16))


def _allocate(device: Any, sizes: Sizes, resources: list[_Resource]) -> None:
    """Create transient resources, reusing a texture whose lifetime ended before the next
    began. Buffers are never aliased: passes fill some from the host (queue.write_buffer),
    which lands before the whole submission runs, not in pass order."""
    pool: list[tuple[tuple[Any, ...], int, list[Any]]] = []  # (key, free after, objects)
    extent = sizes.extent
    for res in sorted((r for r in resources if not r.imported), key=lambda r: r.first):
        s = res.slot
        copies = 2 if s.lifetime == Lifetime.HISTORY else 1
        if s.kind == SlotKind.SAMPLER:
            continue
        if s.kind in _BUFFERS:
            nbytes = _buffer_bytes(s, sizes)
            key: tuple[Any, ...] = ("buffer", nbytes, res.usage)
        else:
            w, h = s.texture_size(extent)
            levels = s.mip_levels(extent)
            key = ("texture", (w, h), s.format, res.usage, s.layers, levels, s.samples)
        aliasable = s.lifetime == Lifetime.TRANSIENT and s.kind not in _BUFFERS
        reuse = (
            next((p for p in pool if p[0] == key and p[1] < res.first), None) if aliasable else None
        )
        if reuse is not None:
            pool.remove(reuse)
            res.objs = reuse[2]
        else:
            res.objs = [_create(device, res, extent, sizes) for _ in range(copies)]
            res.nbytes = copies * _nbytes(res, extent, sizes)
        if aliasable:
            pool.append((key, res.last, res.objs))


def _create(device: Any, res: _Resource, extent: Extent, sizes: Sizes) -> Any:
    s = res.slot
    if s.kind in _BUFFERS:
        # Every buffer can be read back (CompiledGraph.resource, for tests and debugging).
        usage = res.usage | BufferUsage.COPY_DST | BufferUsage.COPY_SRC
        return create_buffer(device, res.key, usage, size=_buffer_bytes(s, sizes))
    return create_texture(
        device,
        res.key,
        s.texture_size(extent),
        s.format or "rgba16float",
        res.usage,
        layers=s.layers,
        mip_levels=s.mip_levels(extent),
        samples=s.samples,
    )


def _nbytes(res: _Resource, extent: Extent, sizes: Sizes) -> int:
    s = res.slot
    if s.kind in _BUFFERS:
        return int(res.objs[0].size)
    w, h = s.texture_size(extent)
    levels = s.mip_levels(extent)
    texels = sum(max(1, w >> m) * max(1, h >> m) for m in range(levels))
    return texels * s.layers * s.samples * texel_bytes(s.format or "rgba16float")


def _grow_buffers(device: Any, compiled: CompiledGraph, sizes: Sizes) -> None:
    """Reallocate the buffers that ``sizes`` needs larger (an alias that grows gets its own)."""
    if compiled.sizes == sizes:
        return
    compiled.sizes = sizes
    for res in compiled.resources:
        if res.imported or res.slot.kind not in _BUFFERS or res.slot.buffer_size is None:
            continue
        if _buffer_bytes(res.slot, sizes) > int(res.objs[0].size):
            copies = len(res.objs)
            res.objs = [_create(device, res, compiled.extent, sizes) for _ in range(copies)]
            res.nbytes = copies * int(res.objs[0].size)
