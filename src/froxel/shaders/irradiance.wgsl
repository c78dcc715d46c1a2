// Diffuse irradiance cube map by direct convolution of a (small) mip of the source cube:
//   E(n) = integral over the sphere of L(l) max(0, n.l) dl,
// as a sum over source texels weighted by cosine and texel solid angle. The sum is normalised
// by the discrete cosine integral (pi / sum w), which removes the quadrature's bias: a constant
// radiance L gives E = pi L exactly. Each workgroup stages the source texels in shared memory,
// so their direction and solid angle are computed once per workgroup, not once per output.

const IRRADIANCE_GROUP: u32 = 64u;


var<workgroup> staged_direction: array<vec4f, IRRADIANCE_GROUP>;  // xyz: direction, w: solid angle
var<workgroup> staged_radiance: array<vec3f, IRRADIANCE_GROUP>;

@compute @workgroup_size(8, 8, 1)
fn cs_irradiance(@builtin(global_invocation_id) id: vec3u,
                 @builtin(local_invocation_index) local: u32) {
    let size = textureDimensions(irradiance).x;
    let src = textureDimensions(source).x;
    let N = cube_texel_direction(id.z, min(id.xy, vec2u(size - 1u)), size);
    let total = src * src * CUBE_FACES;
    var sum = vec3f(0.0);
    var weight = 0.0;
    for (var base = 0u; base < total; base += IRRADIANCE_GROUP) {
        let i = base + local;
        if (i < total) {
            let face = i / (src * src);
            let texel = vec2u(i % src, (i / src) % src);
            staged_direction[local] = vec4f(cube_texel_direction(face, texel, src),
                                            cube_texel_solid_angle(texel, src));
            staged_radiance[local] = textureLoad(source, vec2i(texel), i32(face), 0).rgb;
        } else {
            staged_direction[local] = vec4f(0.0);
            staged_radiance[local] = vec3f(0.0);
        }
        workgroupBarrier();
        for (var k = 0u; k < IRRADIANCE_GROUP; k++) {
            let d = staged_direction[k];
            let w = max(dot(N, d.xyz), 0.0) * d.w;
            sum += staged_radiance[k] * w;
            weight += w;
        }
        workgroupBarrier();
    }
    if (id.x < size && id.y < size) {
        textureStore(irradiance, vec2i(id.xy), i32(id.z), vec4f(PI * sum / weight, 1.0));
    }
}
