// GGX-prefiltered radiance, one mip level per dispatch (Karis 2013, "Real Shading in Unreal
// Engine 4", split-sum first term): with N = V = R, the level of perceptual roughness r holds
//   sum L(l) NoL / sum NoL  over l = reflect(-V, h), h ~ D_GGX(a = r^2) NoH,
// reading each sample from the source mip whose texel solid angle matches the sample's
// (Colbert & Krivanek 2007, GPU Gems 3 ch. 20), so bright small lights do not alias.
// level.sample_count grows with roughness (render/passes/prefilter.py): wide lobes need more.

override LOD_BIAS: f32 = 0.5;

@group(0) @binding(0) var source: texture_cube<f32>;
@group(0) @binding(1) var source_sampler: sampler;
@group(0) @binding(2) var prefiltered: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(3) var<storage, read> level: PrefilterLevel;

// Duff et al. 2017, "Building an Orthonormal Basis, Revisited", listing 3
fn orthonormal_basis(n: vec3f) -> mat3x3f {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = vec3f(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bt = vec3f(b, sign + n.y * n.y * a, -n.y);
    return mat3x3f(t, bt, n);
}

// Colbert & Krivanek 2007, GPU Gems 3 ch. 20, eq. 13: the source LOD whose texels subtend the
// solid angle 1 / (n pdf) of one sample, plus LOD_BIAS (theirs is one level).
fn prefilter_source_lod(pdf: f32, sample_count: u32, source_size: f32) -> f32 {
    let omega_sample = 1.0 / (f32(sample_count) * pdf + 1e-6);
    let omega_texel = 4.0 * PI / (6.0 * source_size * source_size);
    return max(0.5 * log2(omega_sample / omega_texel) + LOD_BIAS, 0.0);
}

@compute @workgroup_size(8, 8, 1)
fn cs_prefilter(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(prefiltered).x;
    if (id.x >= size || id.y >= size) {
        return;
    }
    let N = cube_texel_direction(id.z, id.xy, size);
    let basis = orthonormal_basis(N);
    let a = level.perceptual_roughness * level.perceptual_roughness;
    var sum = vec3f(0.0);
    var weight = 0.0;
    let n = level.sample_count;
    for (var i = 0u; i < n; i++) {
        let H = basis * importance_sample_ggx(hammersley(i, n), a);
        let NoH = saturate(dot(N, H));
        let L = 2.0 * NoH * H - N;
        let NoL = dot(N, L);
        if (NoL > 0.0) {
            // pdf(L) = D(h) NoH / (4 VoH), and VoH = NoH when V = N.
            let pdf = D_GGX(NoH, a) * 0.25;
            let lod = prefilter_source_lod(pdf, n, level.source_size);
            sum += textureSampleLevel(source, source_sampler, L, lod).rgb * NoL;
            weight += NoL;
        }
    }
    textureStore(prefiltered, vec2i(id.xy), i32(id.z), vec4f(sum / max(weight, 1e-6), 1.0));
}
