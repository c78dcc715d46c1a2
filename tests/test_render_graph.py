"""render/graph.py with tiny compute passes of the test's own: ordering, pruning, validation,
transient reuse by lifetime, GPU timings, and pass options."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from froxel.gpu.pipelines import create_compute_pipeline
from froxel.gpu.resources import read_texture
from froxel.gpu.timers import GpuTimer
from froxel.render.frame import FrameContext
from froxel.render.graph import CompiledGraph, Pass, PassOptions, RenderGraph, Slot, SlotKind, View
from froxel.render.passes.dfg_lut import DfgLutOptions
from froxel.render.passes.options import ShadingOptions
from froxel.render.passes.tonemap import TonemapOptions
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin

F32 = "rgba32float"
VIEW = View(8, 4)

FILL_WGSL = (
    "test_graph_fill.wgsl",
    """\
override VALUE: f32 = 0.0;
@group(0) @binding(0) var fill_out: texture_storage_2d<rgba32float, write>;

@compute @workgroup_size(8, 8)
fn fill(@builtin(global_invocation_id) id: vec3u) {
    if (all(id.xy < textureDimensions(fill_out))) {
        textureStore(fill_out, id.xy, vec4f(VALUE));
    }
}
""",
)

COMBINE_WGSL = (
    "test_graph_combine.wgsl",
    """\
// out = SCALE * a (+ b). Two entry points rather than a has_b override: a binding used under an
// override-controlled branch still counts as statically used, so a "layout: auto" pipeline
// would demand the optional input even when it is not connected.
override SCALE: f32 = 1.0;
@group(0) @binding(0) var combine_a: texture_2d<f32>;
@group(0) @binding(1) var combine_b: texture_2d<f32>;
@group(0) @binding(2) var combine_out: texture_storage_2d<rgba32float, write>;

@compute @workgroup_size(8, 8)
fn scale_a(@builtin(global_invocation_id) id: vec3u) {
    if (all(id.xy < textureDimensions(combine_out))) {
        textureStore(combine_out, id.xy, SCALE * textureLoad(combine_a, id.xy, 0));
    }
}

@compute @workgroup_size(8, 8)
fn scale_a_add_b(@builtin(global_invocation_id) id: vec3u) {
    if (all(id.xy < textureDimensions(combine_out))) {
        let v = SCALE * textureLoad(combine_a, id.xy, 0) + textureLoad(combine_b, id.xy, 0);
        textureStore(combine_out, id.xy, v);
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
    """Builds one compute pipeline from a (name, text) source and dispatches over the view."""

    source: tuple[str, str]
    entry: str

    def constants(self) -> dict[str, Any]:
        return {}

    def setup(self, shared: Any) -> None:
        module = shared.shaders.module([self.source])
        self.pipeline = create_compute_pipeline(
            shared.device,
            self.entry,
            layout="auto",
            compute={"module": module, "entry_point": self.entry, "constants": self.constants()},
        )

    def execute(self, ctx: FrameContext, res: Any) -> None:
        cp = ctx.compute_pass()
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.io_bind_group(ctx, res, self.pipeline.get_bind_group_layout(0)))
        cp.dispatch_workgroups((ctx.view.width + 7) // 8, (ctx.view.height + 7) // 8)
        cp.end()


class Fill(ComputePass):
    outputs = (Slot("out", SlotKind.STORAGE, "constant value", format=F32, binding=0),)
    Options = FillOptions
    source, entry = FILL_WGSL, "fill"

    def constants(self) -> dict[str, Any]:
        return {"VALUE": self.options.value}  # type: ignore[attr-defined]


class Combine(ComputePass):
    inputs = (
        Slot("a", SlotKind.SAMPLED, "scaled input", format=F32, binding=0),
        Slot("b", SlotKind.SAMPLED, "added input", format=F32, binding=1, optional=True),
    )
    outputs = (Slot("out", SlotKind.STORAGE, "scale * a + b", format=F32, binding=2),)
    Options = CombineOptions
    source = COMBINE_WGSL

    def __init__(self, options: dict[str, Any] | None = None, *, with_b: bool = False) -> None:
        super().__init__(options)
        self.entry = "scale_a_add_b" if with_b else "scale_a"

    def constants(self) -> dict[str, Any]:
        return {"SCALE": self.options.scale}  # type: ignore[attr-defined]


class HalfFloatReader(Combine):
    """Declares its input as rgba16float: connecting an rgba32float producer is an error."""

    inputs = (Slot("a", SlotKind.SAMPLED, "wants half floats", format="rgba16float", binding=0),)


class InPlace(Pass):
    """A colour target drawn over in place (loaded, not cleared): an in-out slot."""

    inputs = (Slot("target", SlotKind.COLOR, "drawn over", format=F32),)
    outputs = (Slot("target", SlotKind.COLOR, "the same texture", format=F32, inout=True),)


def run(shared, graph: RenderGraph, timer: GpuTimer | None = None) -> CompiledGraph:
    compiled = graph.compile(shared.device, VIEW, shared)
    encoder = shared.device.create_command_encoder()
    ctx = FrameContext(shared.device, encoder, shared, None, VIEW, timer)  # type: ignore[arg-type]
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
    # An optional input may stay unconnected.
    g = RenderGraph()
    g.add("one", Fill({"value": 2.0}))
    g.add("reader", Combine(), a="one.out")
    g.output("result", "reader.out")
    assert value_of(shared, run(shared, g), "result") == 2.0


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
    assert res["b"].texture("out") is res["one"].texture("out")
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
