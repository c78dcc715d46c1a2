// The light grid shared by culling kernels and shading: which cell a pixel at a view depth
// falls in. Tiles are grids with a single depth slice.

@group(1) @binding(8) var<storage, read> grid: LightGrid;

// Exponential depth slice of a view depth (Olsson et al. 2012, "Clustered Deferred and Forward
// Shading", sec. 4.1), clamped to the grid.
fn depth_slice(view_depth: f32) -> u32 {
    if (grid.dims.z <= 1u) {
        return 0u;
    }
    let s = floor(log(max(view_depth, 1e-30)) * grid.slice_scale + grid.slice_bias);
    return u32(clamp(s, 0.0, f32(grid.dims.z - 1u)));
}

// View depth where slice k begins (slice 0 begins at the eye, so every depth has a cell).
fn slice_start(k: u32) -> f32 {
    if (k == 0u) {
        return 0.0;
    }
    return exp((f32(k) - grid.slice_bias) / grid.slice_scale);
}

fn slice_end(k: u32) -> f32 {
    if (k + 1u >= grid.dims.z) {
        return 3.0e38;
    }
    return exp((f32(k + 1u) - grid.slice_bias) / grid.slice_scale);
}

fn cell_index(cell: vec3u) -> u32 {
    return (cell.z * grid.dims.y + cell.y) * grid.dims.x + cell.x;
}

fn light_cell(pixel: vec2f, view_depth: f32) -> u32 {
    let t = min(vec2u(pixel / grid.tile_size), grid.dims.xy - vec2u(1u));
    return cell_index(vec3u(t, depth_slice(view_depth)));
}
