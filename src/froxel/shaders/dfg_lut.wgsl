// Split-sum BRDF integration LUT (Karis 2013, "Real Shading in Unreal Engine 4", eq. 8):
// E_spec(F0) = F0 * A + B over the hemisphere, by GGX importance sampling.
// Texel (i, j) holds NoV = (i + 0.5) / w and perceptual roughness = (j + 0.5) / h.
// The polar sample is xi = 1 - u^2 with u a Hammersley coordinate (weight dxi/du = 2u): f / pdf
// grows like 1 / NoH as xi -> 1 (H near the tangent plane, which grazing views reach), and the
// substitution cancels it, so 1024 samples meet 0.005 everywhere (tests/test_ibl_lut.py).
//   rg: glTF / gltf-ms lobe, height-correlated Smith V (Heitz 2014)
//   ba: seed lobe, separable Smith with Karis' image-based k = a / 2

override SAMPLE_COUNT: u32 = 1024u;


fn G_SchlickGGX_ibl(NoX: f32, a: f32) -> f32 {
    return G_SchlickGGX(NoX, a / 2.0);
}

@compute @workgroup_size(8, 8)
fn cs_dfg_lut(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(lut);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let NoV = (f32(id.x) + 0.5) / f32(size.x);
    let perceptual_roughness = (f32(id.y) + 0.5) / f32(size.y);
    let a = perceptual_roughness * perceptual_roughness;
    let V = vec3f(sqrt(1.0 - NoV * NoV), 0.0, NoV);
    var gltf = vec2f(0.0);
    var seed = vec2f(0.0);
    for (var i = 0u; i < SAMPLE_COUNT; i++) {
        let xi = hammersley(i, SAMPLE_COUNT);
        let u = 1.0 - xi.y;  // in (0, 1]: xi.y is 0 for i = 0
        let H = importance_sample_ggx(vec2f(xi.x, 1.0 - u * u), a);
        let weight = 2.0 * u;
        let VoH = dot(V, H);
        let L = 2.0 * VoH * H - V;
        let NoL = L.z;
        let NoH = H.z;
        if (NoL > 0.0 && VoH > 0.0) {
            let Fc = pow5(1.0 - VoH);
            // f NoL / pdf with pdf = D NoH / (4 VoH).
            let g_corr = V_SmithGGXCorrelated(NoV, NoL, a) * 4.0 * NoL * VoH / NoH;
            gltf += vec2f(1.0 - Fc, Fc) * g_corr * weight;
            let g_sep = G_SchlickGGX_ibl(NoV, a) * G_SchlickGGX_ibl(NoL, a) * VoH / (NoH * NoV);
            seed += vec2f(1.0 - Fc, Fc) * g_sep * weight;
        }
    }
    let n = f32(SAMPLE_COUNT);
    textureStore(lut, vec2i(id.xy), vec4f(gltf / n, seed / n));
}
