// One render-graph texture mapped to display colour (compute), for G-buffer / AOV / heat-map
// views. The output is sRGB-encoded like the tonemapper's, so it is presented the same way.
//   MAPPING 0 color:  linear RGB * SCALE, sRGB-encoded (base colour, unexposed radiance)
//           1 signed: v * 0.5 + 0.5 per channel, shown as is (normals)
//           2 depth:  view distance d of CHANNEL as grey 1 / (1 + d / SCALE); d <= 0 is black
//           3 scalar: CHANNEL * SCALE as grey, shown as is (metallic, roughness, occlusion)
//           4 heat:   CHANNEL / SCALE through the Turbo colour map; 0 is black (light counts)
// The source may be any float or unsigned texture (its declaration comes from the pass's
// I/O table); unsigned values (counters) are converted to float.

override MAPPING: u32 = 0u;
override CHANNEL: u32 = 0u;
override SCALE: f32 = 1.0;


// Mikhailov 2019, "Turbo, An Improved Rainbow Colormap for Visualization" (Google AI blog).
// Polynomial approximation by Ruofei Du, Copyright 2019 Google LLC, Apache-2.0 (gist
// mikhailov-work/0d177465a8151eb6ede1768d51d476c7). Output is display sRGB.
fn turbo(x_in: f32) -> vec3f {
    let x = saturate(x_in);
    let v4 = vec4f(1.0, x, x * x, x * x * x);
    let v2 = v4.zw * v4.z;
    let r = dot(v4, vec4f(0.13572138, 4.61539260, -42.66032258, 132.13108234))
        + dot(v2, vec2f(-152.94239396, 59.28637943));
    let g = dot(v4, vec4f(0.09140261, 2.19418839, 4.84296658, -14.18503333))
        + dot(v2, vec2f(4.27729857, 2.82956604));
    let b = dot(v4, vec4f(0.10667330, 12.64194608, -60.58204836, 110.36276771))
        + dot(v2, vec2f(-89.90310912, 27.34824973));
    return saturate3(vec3f(r, g, b));
}


fn debug_color(v: vec4f) -> vec3f {
    let c = v[min(CHANNEL, 3u)];
    switch MAPPING {
        case 0u: {
            return linear_to_srgb(saturate3(v.rgb * SCALE));
        }
        case 1u: {
            return saturate3(v.xyz * 0.5 + 0.5);
        }
        case 2u: {
            return vec3f(select(0.0, 1.0 / (1.0 + c / SCALE), c > 0.0));
        }
        case 3u: {
            return vec3f(saturate(c * SCALE));
        }
        default: {
            return select(vec3f(0.0), turbo(c / SCALE), c > 0.0);
        }
    }
}

fn in_view(id: vec3u) -> bool {
    let size = textureDimensions(display);
    return id.x < size.x && id.y < size.y;
}

@compute @workgroup_size(8, 8)
fn cs_debug_view(@builtin(global_invocation_id) id: vec3u) {
    if (!in_view(id)) {
        return;
    }
    let v = vec4f(textureLoad(source, vec2i(id.xy), 0));
    textureStore(display, vec2i(id.xy), vec4f(debug_color(v), 1.0));
}
