// Compositing of transparent layers (docs/transparency.md), shared by the transparent pass and
// its composite; every function has a float64 twin of the same name in
// tests/reference/transparency.py. Layers are premultiplied: rgb = alpha x radiance.

// Porter & Duff 1984, "Compositing Digital Images": src over dst, premultiplied.
fn over(src: vec4f, dst: vec4f) -> vec4f {
    return src + (1.0 - src.a) * dst;
}

// McGuire & Bavoil 2013, "Weighted Blended Order-Independent Transparency", eq. 7:
// w(z, alpha) = alpha max(1e-2, min(3e3, 10 / (1e-5 + (|z| / 5)^2 + (|z| / 200)^6))), z the
// view depth. It falls from its cap 3e3 at |z| = 0.29 to its floor 1e-2 at |z| = 158: layers
// in that range weigh by depth, nearer ones more.
fn oit_weight(view_depth: f32, alpha: f32) -> f32 {
    let z = abs(view_depth);
    let a = z / 5.0;
    let b = pow(z / 200.0, 6.0);
    return alpha * max(1e-2, min(3e3, 10.0 / (1e-5 + a * a + b)));
}

// McGuire & Bavoil 2013, eq. 6: the weighted average colour of the layers, covering
// 1 - revealage of the pixel, over dst. accum = sum of w premultiplied RGBA, revealage = the
// product of (1 - alpha).
fn resolve_weighted(accum: vec4f, revealage: f32, dst: vec4f) -> vec4f {
    var color = vec3f(0.0);
    if (accum.a > 0.0) {
        color = accum.rgb / accum.a;
    }
    let coverage = 1.0 - revealage;
    return vec4f(color * coverage, coverage) + revealage * dst;
}

// A layer as a node of the exact mode's linked lists stores it (float16 x 4).
fn pack_layer(c: vec4f) -> vec2u {
    return vec2u(pack2x16float(c.rg), pack2x16float(c.ba));
}

fn unpack_layer(p: vec2u) -> vec4f {
    return vec4f(unpack2x16float(p.x), unpack2x16float(p.y));
}
