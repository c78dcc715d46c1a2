// Hardware raster of the compute rasteriser's list (raster.wgsl): triangle k of the draw is
// the list's id k, fetched from the scene's stores (no vertex buffers); the fragment stage
// alpha-tests MASK materials and keeps the nearest surface with the same 64-bit atomic
// maximum as the compute path.

struct ListVaryings {
    @builtin(position) clip: vec4f,
    @location(0) uv0: vec2f,
    @location(1) uv1: vec2f,
    @location(2) color: vec4f,
    @location(3) world_position: vec3f,
    @location(4) @interpolate(flat) id: u32,
    @location(5) @interpolate(flat) instance: u32,
}

@vertex
fn vs_raster_list(@builtin(vertex_index) vertex: u32) -> ListVaryings {
    let id = raster_list[vertex / 3u];
    let instance = instance_of_id(id);
    let t = instance_triangle(instance, id - instances[instance].first_id);
    let corner = vertex % 3u;
    let v = select(select(t.v2, t.v1, corner == 1u), t.v0, corner == 0u);
    let P = select(select(t.p2, t.p1, corner == 1u), t.p0, corner == 0u);
    let a = vertex_attributes[v];
    var out: ListVaryings;
    out.clip = view.view_proj * vec4f(P, 1.0);
    out.uv0 = vec2f(a.uv0[0], a.uv0[1]);
    out.uv1 = vec2f(a.uv1[0], a.uv1[1]);
    out.color = vec4f(a.color[0], a.color[1], a.color[2], a.color[3]);
    out.world_position = P;
    out.id = id;
    out.instance = instance;
    return out;
}

@fragment
fn fs_raster_list(in: ListVaryings, @builtin(front_facing) front_facing: bool) {
    // Derivatives of the varyings first, in uniform control flow.
    let g = UvGradients(dpdx(in.uv0), dpdy(in.uv0), dpdx(in.uv1), dpdy(in.uv1));
    let inst = instances[in.instance];
    if ((inst.flags & INSTANCE_MASKED) != 0u) {
        let m = materials[inst.material];
        var a: SurfaceAttributes;
        a.P = in.world_position;
        a.uv0 = in.uv0;
        a.uv1 = in.uv1;
        a.color = in.color;
        a.front_facing = front_facing;
        if (material_base_color(m, a, g).a < m.alpha_cutoff) {
            discard;
        }
    }
    let pixel = vec2u(in.clip.xy);
    atomicMax(&vis64[pixel.y * u32(view.viewport.x) + pixel.x], pack_visibility(in.clip.z, in.id));
}
