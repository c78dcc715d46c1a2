"""render/graph.py with tiny compute passes of the test's own: ordering, pruning, validation,
transient reuse by lifetime, GPU timings, and pass options."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from froxel.gpu.resources import read_texture
from froxel.gpu.timers import GpuTimer
from froxel.render.compute import ComputeKernel
from froxel.render.frame import FrameContext
from froxel.render.graph import (
    CompiledGraph,
    Lifetime,
    Pass,
    PassOptions,
    RenderGraph,
    Sizes,
    Slot,
    SlotKind,
)
from froxel.render.passes.dfg_lut import DfgLutOptions
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.tonemap import TonemapOptions
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin

F32 = "rgba32float"
VIEW = Sizes(8, 4)

# The passes' WGSL names the slots of their I/O tables; the declarations are generated.
FILL_WGSL = (
    "test_graph_fill.wgsl",
    """\
override VALUE: f32 = 0.0;

@compute @workgroup_size(8, 8)
fn fill(@builtin(global_invocation_id) id: vec3u) {
    if (all(id.xy < textureDimensions(out))) {
        textureStore(out, id.xy, vec4f(VALUE));
    }
}
""",
)

COMBINE_WGSL = (
    "test_graph_combine.wgsl",
    """\
// out = SCALE * a (+ b). Two entry points rather than a has_b override: the generated
// declarations name only the connected rows of each pass's table.
override SCALE: f32 = 1.0;

@compute @workgroup_size(8, 8)
fn scale_a(@builtin(global_invocation_id) id: vec3u) {
    if (all(id.xy < textureDimensions(out))) {
        textureStore(out, id.xy, SCALE * textureLoad(a, id.xy, 0));
    }
}
""",
)

COMBINE_B_WGSL = (
    "test_graph_combine_b.wgsl",
    """\
override SCALE: f32 = 1.0;

@compute @workgroup_size(8, 8)
fn scale_a_add_b(@builtin(global_invocation_id) id: vec3u) {
    if (all(id.xy < textureDimensions(out))) {
        textureStore(out, id.xy, SCALE * textureLoad(a, id.xy, 0) + textureLoad(b, id.xy, 0));
    }
}
""",
)


@dataclass(frozen=True)
class FillOptions(PassOptions):
    value: float = 0.0


@dataclass(frozen=True)
class CombineOptions(PassOptions):
    scale: float = 1.0


class ComputePass(Pass):
    """One compute kernel from a (name, text) source, dispatched over the frame."""

    uses_scene = False
    uses_view = False
    source: tuple[str, str]
    entry: str

    def constants(self) -> dict[str, Any]:
        return {}

    def setup(self, shared: Any) -> None:
        self.kernel = ComputeKernel(
            shared, self, self.entry, [self.source], self.entry, self.constants()
        )

    def execute(self, ctx: FrameContext, res: Any) -> None:
        self.kernel.run_per_pixel(ctx, res)


class Fill(ComputePass):
    outputs = (Slot("out", SlotKind.STORAGE, "constant value", format=F32),)
    Options = FillOptions
    source, entry = FILL_WGSL, "fill"

    def constants(self) -> dict[str, Any]:
        return {"VALUE": self.options.value}  # type: ignore[attr-defined]


class Combine(ComputePass):
    outputs = (Slot("out", SlotKind.STORAGE, "scale * a + b", format=F32),)
    Options = CombineOptions

    def __init__(self, options: dict[str, Any] | None = None, *, with_b: bool = False) -> None:
        super().__init__(options)
        a = Slot("a", SlotKind.SAMPLED, "scaled input", format=F32)
        b = Slot("b", SlotKind.SAMPLED, "added input", format=F32, optional=True)
        self.inputs = (a, b) if with_b else (a,)
        self.source, self.entry = (
            (COMBINE_B_WGSL, "scale_a_add_b")
            if with_b
            else (
                COMBINE_WGSL,
                "scale_a",
            )
        )

    def constants(self) -> dict[str, Any]:
        return {"SCALE": self.options.scale}  # type: ignore[attr-defined]


class HalfFloatReader(Combine):
    """Declares its input as rgba16float: connecting an rgba32float producer is an error."""

    def __init__(self) -> None:
        super().__init__()
        self.inputs = (Slot("a", SlotKind.SAMPLED, "wants half floats", format="rgba16float"),)


class InPlace(Pass):
    """A colour target drawn over in place (loaded, not cleared): an in-out slot."""

    inputs = (Slot("target", SlotKind.COLOR, "drawn over", format=F32),)
    outputs = (Slot("target", SlotKind.COLOR, "the same texture", format=F32, inout=True),)


def run(shared, graph: RenderGraph, timer: GpuTimer | None = None) -> CompiledGraph:
    compiled = graph.compile(shared.device, VIEW, shared)
    encoder = shared.device.create_command_encoder()
    ctx = FrameContext(shared.device, encoder, shared, VIEW, timer=timer)
    if timer is not None:
        timer.begin_frame()
    graph.execute(ctx, compiled)
    if timer is not None:
        timer.resolve(encoder)
    shared.device.queue.submit([encoder.finish()])
    return compiled


def value_of(shared, compiled: CompiledGraph, output: str) -> float:
    texels = read_texture(shared.device, compiled.output(output))
    assert np.all(texels == texels.flat[0]), "every texel gets the same value"
    return float(texels.flat[0])


def order(compiled: CompiledGraph) -> list[str]:
    return [node.name for node, _ in compiled.order]


def test_topological_order_regardless_of_insertion(shared) -> None:
    g = RenderGraph()
    g.add("sum", Combine(with_b=True), a="double.out", b="one.out")
    g.add("double", Combine({"scale": 2.0}), a="one.out")
    g.add("one", Fill({"value": 1.0}))
    g.output("result", "sum.out")
    compiled = run(shared, g)
    assert order(compiled) == ["one", "double", "sum"]
    assert value_of(shared, compiled, "result") == 3.0


def test_passes_that_reach_no_output_are_pruned(shared) -> None:
    g = RenderGraph()
    g.add("one", Fill({"value": 1.0}))
    g.add("unused_fill", Fill({"value": 5.0}))
    g.add("unused_reader", Combine(), a="one.out")
    g.add("triple", Combine({"scale": 3.0}), a="one.out")
    g.output("result", "triple.out")
    compiled = run(shared, g)
    assert order(compiled) == ["one", "triple"]
    assert value_of(shared, compiled, "result") == 3.0


def test_missing_required_input_is_an_error(shared) -> None:
    g = RenderGraph()
    g.add("reader", Combine())
    g.output("result", "reader.out")
    with pytest.raises(ValueError, match=r"pass 'reader': required input 'a' is not connected"):
        g.compile(shared.device, VIEW, shared)
    # An optional input may stay unconnected (as far as the graph is concerned).
    g = RenderGraph()
    g.add("one", Fill({"value": 2.0}))
    g.add("reader", Combine(with_b=True), a="one.out")
    g.output("result", "reader.out")
    assert order(g.compile(shared.device, VIEW, shared)) == ["one", "reader"]


def test_unknown_slots_and_edges_are_errors() -> None:
    g = RenderGraph()
    with pytest.raises(KeyError, match="no input slot 'c'"):
        g.add("reader", Combine(), c="x.out")
    g.add("one", Fill())
    with pytest.raises(ValueError, match="already has a node 'one'"):
        g.add("one", Fill())
    g.add("reader", Combine(), a="one.nothing")
    g.output("result", "reader.out")
    with pytest.raises(KeyError, match="no output slot 'nothing'"):
        g.compile(None, VIEW, None)


def test_format_mismatch_is_an_error(shared) -> None:
    g = RenderGraph()
    g.add("one", Fill())
    g.add("reader", HalfFloatReader(), a="one.out")
    g.output("result", "reader.out")
    with pytest.raises(ValueError, match=r"wants rgba16float, but one\.out is rgba32float"):
        g.compile(shared.device, VIEW, shared)


def test_cycle_is_an_error(shared) -> None:
    g = RenderGraph()
    g.add("x", Combine(), a="y.out")
    g.add("y", Combine(), a="x.out")
    g.add("z", Combine(), a="x.out")
    g.output("result", "z.out")
    with pytest.raises(ValueError, match="render graph has a cycle among"):
        g.compile(shared.device, VIEW, shared)


def test_transient_textures_are_reused_by_lifetime(shared) -> None:
    """one -> a -> b -> c: 'one.out' dies after 'a' reads it, so 'b.out' (born later) takes its
    texture; 'a.out' is still read by 'b' when 'b.out' is born, so they stay apart. The values
    prove the reuse did not clobber live data."""
    g = RenderGraph()
    g.add("one", Fill({"value": 1.0}))
    g.add("a", Combine({"scale": 2.0}), a="one.out")
    g.add("b", Combine({"scale": 3.0}), a="a.out")
    g.add("c", Combine({"scale": 5.0}), a="b.out")
    g.output("result", "c.out")
    compiled = run(shared, g)
    res = {node.name: r for node, r in compiled.order}
    texel_bytes = 16
    assert res["b"].texture("out") is res["one"].texture("out")  # aliased
    assert res["a"].texture("out") is not res["one"].texture("out")
    assert compiled.allocated_bytes == 3 * VIEW.width * VIEW.height * texel_bytes
    assert value_of(shared, compiled, "result") == 30.0

    # When 'one.out' is also read by the last pass its lifetime covers the chain: no reuse.
    g = RenderGraph()
    g.add("one", Fill({"value": 1.0}))
    g.add("a", Combine({"scale": 2.0}), a="one.out")
    g.add("b", Combine({"scale": 3.0}), a="a.out")
    g.add("c", Combine({"scale": 5.0}, with_b=True), a="b.out", b="one.out")
    g.output("result", "c.out")
    compiled = run(shared, g)
    res = {node.name: r for node, r in compiled.order}
    textures = {id(res[n].texture("out")) for n in ("one", "a", "b", "c")}
    assert len(textures) == 4
    assert compiled.allocated_bytes == 4 * VIEW.width * VIEW.height * texel_bytes
    assert value_of(shared, compiled, "result") == 31.0


def test_inout_slot_continues_its_input(shared) -> None:
    g = RenderGraph()
    g.add("one", Fill())
    g.add("over", InPlace(), target="one.out")
    g.output("result", "over.target")
    # Only bookkeeping: Fill's storage slot and InPlace's colour slot name one texture.
    compiled = g.compile(shared.device, VIEW, shared)
    res = {node.name: r for node, r in compiled.order}
    assert res["over"].texture("target") is res["one"].texture("out")
    assert compiled.output("result") is res["one"].texture("out")
    g = RenderGraph()
    g.add("over", InPlace())
    g.output("result", "over.target")
    with pytest.raises(ValueError, match="required input 'target'"):
        g.compile(shared.device, VIEW, shared)


def test_gpu_timings_per_pass(gpu, shared) -> None:
    if not gpu.has_timestamps:
        pytest.skip(f"{gpu.name} has no timestamp-query feature")
    g = RenderGraph()
    g.add("one", Fill({"value": 1.0}))
    g.add("a", Combine({"scale": 2.0}), a="one.out")
    g.output("result", "a.out")
    timer = GpuTimer(shared.device)
    run(shared, g, timer)
    times = timer.read()
    assert set(times) == {"one", "a"}
    assert all(isinstance(t, float) and t >= 0.0 for t in times.values())
    # The renderer reports the same per node of its graph.
    frame = Renderer(size=(32, 32), gpu=gpu).render(load_builtin("spheres"))
    assert {"forward", "tonemap"} <= set(frame.gpu_times_ms)
    assert sum(frame.gpu_times_ms.values()) > 0.0


@pytest.mark.parametrize(
    "options",
    [
        FillOptions(value=2.5),
        ShadingOptions(brdf="seed", diffuse="burley", hdr_format="rgba32float"),
        TonemapOptions(tonemap="neutral"),
        DfgLutOptions(sample_count=64),
    ],
    ids=lambda o: type(o).__name__,
)
def test_options_round_trip_and_reject_unknown_keys(options: PassOptions) -> None:
    cls = type(options)
    assert cls.from_dict(options.to_dict()) == options
    assert cls.from_dict({}) == cls()
    with pytest.raises(ValueError, match=r"unknown option\(s\) bogus, colour; known: "):
        cls.from_dict({**options.to_dict(), "bogus": 1, "colour": 2})


def test_options_reject_bad_values_and_passes_reject_bad_keys() -> None:
    with pytest.raises(ValueError, match="brdf must be one of seed, gltf, gltf-ms"):
        ShadingOptions.from_dict({"brdf": "phong"})
    with pytest.raises(ValueError, match="tonemap must be one of"):
        TonemapOptions(tonemap="reinhard")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="unknown option"):
        Fill({"valeu": 1.0})


# --- generated bindings -----------------------------------------------------------------------
def test_io_table_generates_declarations_and_layout() -> None:
    """Binding numbers are table positions; WGSL types follow from formats and access."""
    p = Combine(with_b=True)
    text = p.io_source()[1]
    assert "@group(2) @binding(0) var a: texture_2d<f32>;" in text
    assert "@group(2) @binding(1) var b: texture_2d<f32>;" in text
    assert "@group(2) @binding(2) var out: texture_storage_2d<rgba32float, write>;" in text
    entries = [b.layout_entry(i) for i, b in enumerate(p.io_table())]
    assert entries[0]["texture"]["sample_type"] == "unfilterable-float"
    assert entries[2]["storage_texture"]["format"] == F32


def test_no_wgsl_file_declares_a_binding() -> None:
    """Every binding comes from a table (STYLE.md sec. 4): no .wgsl file writes one by hand."""
    from froxel.gpu.shaders import SHADER_DIR

    for path in SHADER_DIR.rglob("*.wgsl"):
        text = path.read_text()
        assert "@binding(" not in text and "@group(" not in text, path.name


# --- sizes, mips, scratch, history, side effects -----------------------------------------------
class SizedFill(Fill):
    """Fills a texture of an absolute size with a mip chain (only mip 0 is written)."""

    outputs = (
        Slot("out", SlotKind.STORAGE, "64x32 with mips", format=F32, size=(64, 32), mips=0, mip=0),
    )

    def execute(self, ctx: FrameContext, res: Any) -> None:
        self.kernel.run(ctx, res, 8, 4)


def test_absolute_size_and_mip_chain(shared) -> None:
    g = RenderGraph()
    g.add("big", SizedFill({"value": 4.0}))
    g.output("result", "big.out")
    compiled = run(shared, g)
    tex = compiled.output("result")
    assert (tex.width, tex.height, tex.mip_level_count) == (64, 32, 7)
    assert np.all(read_texture(shared.device, tex) == 4.0)
    # The frame's own extent (8x4) did not size it.
    assert compiled.allocated_bytes == 16 * sum(max(1, 64 >> m) * max(1, 32 >> m) for m in range(7))


SCRATCH_WGSL = (
    "test_graph_scratch.wgsl",
    """\
@compute @workgroup_size(8, 8)
fn twice(@builtin(global_invocation_id) id: vec3u) {
    if (all(id.xy < textureDimensions(out))) {
        let i = id.y * 8u + id.x;
        scratch[i] = 2.0 * textureLoad(a, id.xy, 0).x;
        textureStore(out, id.xy, vec4f(scratch[i]));
    }
}
""",
)


class ScratchPass(Combine):
    """Goes through an internal storage buffer: scratch the graph allocates but no edge names."""

    def __init__(self) -> None:
        super().__init__()
        self.internals = (
            Slot(
                "scratch",
                SlotKind.BUFFER,
                "per-texel temporaries",
                wgsl_type="array<f32>",
                buffer_size=lambda s: 4 * 8 * s.height,
            ),
        )
        self.source, self.entry = SCRATCH_WGSL, "twice"

    def constants(self) -> dict[str, Any]:
        return {}


def test_internal_scratch_is_allocated_and_bound(shared) -> None:
    g = RenderGraph()
    g.add("one", Fill({"value": 1.5}))
    g.add("scratch", ScratchPass(), a="one.out")
    g.output("result", "scratch.out")
    compiled = run(shared, g)
    assert "scratch.scratch" in compiled.resource_bytes
    assert value_of(shared, compiled, "result") == 3.0
    with pytest.raises(KeyError, match="no output slot 'scratch'"):
        g.output("bad", "scratch.scratch")
        g.compile(shared.device, VIEW, shared)


ACCUMULATE_WGSL = (
    "test_graph_accumulate.wgsl",
    """\
@compute @workgroup_size(8, 8)
fn accumulate(@builtin(global_invocation_id) id: vec3u) {
    if (all(id.xy < textureDimensions(out))) {
        textureStore(out, id.xy, textureLoad(a, id.xy, 0) + textureLoad(b, id.xy, 0));
    }
}
""",
)


class Accumulate(Combine):
    """out = a + last frame's out: a history slot read through "node.out@prev"."""

    def __init__(self) -> None:
        super().__init__(with_b=True)
        self.outputs = (
            Slot("out", SlotKind.STORAGE, "running sum", format=F32, lifetime=Lifetime.HISTORY),
        )
        self.source, self.entry = ACCUMULATE_WGSL, "accumulate"

    def constants(self) -> dict[str, Any]:
        return {}


def test_history_slot_keeps_last_frame(shared) -> None:
    g = RenderGraph()
    g.add("one", Fill({"value": 1.0}))
    g.add("sum", Accumulate(), a="one.out", b="sum.out@prev")
    g.output("result", "sum.out")
    sums = []
    for _ in range(4):
        sums.append(value_of(shared, run(shared, g), "result"))
    assert sums == [1.0, 2.0, 3.0, 4.0]
    with pytest.raises(ValueError, match="not a history slot"):
        bad = RenderGraph()
        bad.add("one", Fill())
        bad.add("x", Combine(with_b=True), a="one.out", b="one.out@prev")
        bad.output("r", "x.out")
        bad.compile(shared.device, VIEW, shared)


class Marker(Fill):
    """Writes nothing anyone reads: kept only because it is a side-effect pass."""

    side_effect = True


def test_side_effect_passes_are_not_pruned(shared) -> None:
    g = RenderGraph()
    g.add("one", Fill({"value": 1.0}))
    g.add("marker", Marker())
    g.add("unused", Fill())
    g.output("result", "one.out")
    assert order(run(shared, g)) == ["one", "marker"]


def test_release_frees_resources_and_renderer_evicts_graphs(shared, gpu) -> None:
    g = RenderGraph()
    g.add("one", Fill({"value": 1.0}))
    g.output("result", "one.out")
    compiled = run(shared, g)
    assert compiled.allocated_bytes > 0
    g.release()
    assert compiled.allocated_bytes == 0 and g.compiled is None
    assert value_of(shared, run(shared, g), "result") == 1.0  # compiles again
    # A renderer keeps a bounded number of graphs: trying every technique does not pile up.
    from froxel.render.renderer import GRAPH_CACHE
    from froxel.render.techniques import TECHNIQUES

    r = Renderer(size=(16, 16), gpu=gpu, env=None)
    scene = load_builtin("spheres")
    kept = []
    for technique in TECHNIQUES:
        r.technique = technique
        r.draw(scene)
        kept.append(r.cached_graphs)
    assert max(kept) == GRAPH_CACHE < len(TECHNIQUES)


def test_capacity_change_grows_buffers_without_recompiling(shared) -> None:
    """More lights than a per-light buffer holds reallocate that buffer only: textures (and
    pipelines) stay."""
    g = RenderGraph()
    g.add("one", Fill({"value": 1.0}))
    g.add("scratch", ScratchPass(), a="one.out")
    g.output("result", "scratch.out")
    compiled = g.compile(shared.device, Sizes(8, 4, local_lights=64), shared)
    texture = compiled.output("result")
    again = g.compile(shared.device, Sizes(8, 4, local_lights=4096), shared)
    assert again is compiled and again.output("result") is texture
