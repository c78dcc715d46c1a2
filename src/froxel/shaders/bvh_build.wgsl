// BVH construction in compute (render/scene_gpu/bvh.py): a linear BVH (Karras 2012,
// "Maximizing Parallelism in the Construction of BVHs, Octrees, and k-d Trees") over a batch
// of segments, each segment one BVH: every bottom-level BVH (one per primitive, in object
// space) in one batch, the top level (one leaf per instance, in world space) in another.
//
//   cs_leaf_keys      Morton code of each leaf's centroid in its segment's frame
//   cs_sort_*         LSD radix sort of (segment, Morton code), RADIX_BITS a pass
//   cs_gather         leaf boxes (and bottom-level triangles) in sorted order
//   cs_reset          arrival counters of the interior nodes
//   cs_topology       Karras's interior nodes: children and parents
//   cs_bounds         boxes bottom-up: the second child to arrive at a node makes its box
//                     (also the refit after vertices move: cs_gather, cs_reset, cs_bounds)
//
// Node n of a segment starting at leaf s is node s + n: a segment of k leaves owns k node
// slots (k - 1 interior nodes, and one spare that makes a root for a single leaf).

override TOP_LEVEL: bool = false;

const NODE_WORDS: u32 = 16u;  // BvhNode as u32 words (bounds are written atomically)
const BIG: f32 = 3.0e38;

// --- leaves -------------------------------------------------------------------------------

struct Box {
    lo: vec3f,
    hi: vec3f,
}

fn empty_box() -> Box {
    return Box(vec3f(BIG), vec3f(-BIG));
}

fn box_union(a: Box, b: Box) -> Box {
    return Box(min(a.lo, b.lo), max(a.hi, b.hi));
}

fn segment_of(leaf: u32) -> u32 {
    if (TOP_LEVEL) {
        return 0u;
    }
    return leaf_segment[leaf];
}

fn leaf_vertex(seg: BvhSegment, triangle: u32, corner: u32) -> vec3f {
    let v = vertex_indices[seg.first_index + 3u * triangle + corner] + seg.base_vertex;
    let p = vertex_positions[v].position;
    return vec3f(p[0], p[1], p[2]);
}

// Arvo 1990, "Transforming axis-aligned bounding boxes": the world box of a bottom-level
// root box under an instance's model matrix.
fn instance_box(instance: u32) -> Box {
    let root = instance_blas[instance];
    if (root == BVH_NONE) {
        return empty_box();
    }
    let n = blas_nodes[root];
    var lo = min(n.lo_a, n.lo_b);
    var hi = max(n.hi_a, n.hi_b);
    if (n.child_b == BVH_NONE) {
        lo = n.lo_a;
        hi = n.hi_a;
    }
    let m = instances[instance].model;
    let center = (lo + hi) * 0.5;
    let half = (hi - lo) * 0.5;
    let c = (m * vec4f(center, 1.0)).xyz;
    let a = mat3x3f(abs(m[0].xyz), abs(m[1].xyz), abs(m[2].xyz));
    let e = a * half;
    return Box(c - e, c + e);
}

// The box of leaf `leaf` (unsorted numbering: segment offset + triangle, or the instance).
fn leaf_box(leaf: u32) -> Box {
    if (TOP_LEVEL) {
        return instance_box(leaf);
    }
    let seg = segments[segment_of(leaf)];
    let t = leaf - seg.leaf_offset;
    let p0 = leaf_vertex(seg, t, 0u);
    let p1 = leaf_vertex(seg, t, 1u);
    let p2 = leaf_vertex(seg, t, 2u);
    return Box(min(p0, min(p1, p2)), max(p0, max(p1, p2)));
}

// 10 bits spread to every third bit of 30 (Karras 2012, "Thinking Parallel, Part III").
fn expand_bits(v: u32) -> u32 {
    var x = v & 0x3ffu;
    x = (x | (x << 16u)) & 0x030000ffu;
    x = (x | (x << 8u)) & 0x0300f00fu;
    x = (x | (x << 4u)) & 0x030c30c3u;
    x = (x | (x << 2u)) & 0x09249249u;
    return x;
}

// 30-bit Morton code of a point of the unit cube.
fn morton3(p: vec3f) -> u32 {
    let q = vec3u(clamp(p * 1024.0, vec3f(0.0), vec3f(1023.0)));
    return (expand_bits(q.x) << 2u) | (expand_bits(q.y) << 1u) | expand_bits(q.z);
}

@compute @workgroup_size(BVH_WORKGROUP)
fn cs_leaf_keys(@builtin(global_invocation_id) id: vec3u) {
    let leaf = id.x;
    if (leaf >= params.leaf_count) {
        return;
    }
    let seg = segments[segment_of(leaf)];
    let b = leaf_box(leaf);
    var key = 0u;
    if (b.lo.x <= b.hi.x) {
        let extent = max(seg.bounds_max - seg.bounds_min, vec3f(1e-30));
        key = morton3(((b.lo + b.hi) * 0.5 - seg.bounds_min) / extent);
    }
    keys_in[leaf] = key;
    values_in[leaf] = leaf;
}

// --- radix sort ---------------------------------------------------------------------------
// Merrill & Grimshaw 2011, "High Performance and Scalable Radix Sorting": per pass, each
// workgroup counts its block's digits (digit-major histogram), one workgroup scans the
// histogram, and each workgroup scatters its block in stable order (local 1-bit splits).
// LSD passes over the Morton code, then over the segment index, sort by (segment, code).

var<workgroup> digit_counts: array<atomic<u32>, RADIX_BUCKETS>;
var<workgroup> lane_values: array<u32, BVH_WORKGROUP>;
var<workgroup> block_keys: array<u32, BVH_WORKGROUP>;
var<workgroup> block_values: array<u32, BVH_WORKGROUP>;
var<workgroup> block_digits: array<u32, BVH_WORKGROUP>;
var<workgroup> digit_start: array<u32, RADIX_BUCKETS>;

fn sort_digit(i: u32) -> u32 {
    var k = keys_in[i];
    if (params.digit_source == 1u) {
        k = segment_of(values_in[i]);
    }
    return (k >> params.shift) & (RADIX_BUCKETS - 1u);
}

@compute @workgroup_size(BVH_WORKGROUP)
fn cs_sort_histogram(@builtin(workgroup_id) wg: vec3u,
                     @builtin(local_invocation_index) lane: u32) {
    if (lane < RADIX_BUCKETS) {
        atomicStore(&digit_counts[lane], 0u);
    }
    workgroupBarrier();
    let i = wg.x * BVH_WORKGROUP + lane;
    if (i < params.leaf_count) {
        atomicAdd(&digit_counts[sort_digit(i)], 1u);
    }
    workgroupBarrier();
    if (lane < RADIX_BUCKETS) {
        histogram[lane * params.block_count + wg.x] = atomicLoad(&digit_counts[lane]);
    }
}

// Exclusive scan of lane_values (Hillis-Steele on inclusive sums); the total ends in the last.
fn scan_lanes(lane: u32, value: u32) -> u32 {
    lane_values[lane] = value;
    workgroupBarrier();
    for (var stride = 1u; stride < BVH_WORKGROUP; stride <<= 1u) {
        var add = 0u;
        if (lane >= stride) {
            add = lane_values[lane - stride];
        }
        workgroupBarrier();
        lane_values[lane] += add;
        workgroupBarrier();
    }
    return lane_values[lane] - value;
}

@compute @workgroup_size(BVH_WORKGROUP)
fn cs_sort_scan(@builtin(local_invocation_index) lane: u32) {
    let n = RADIX_BUCKETS * params.block_count;
    let chunk = (n + BVH_WORKGROUP - 1u) / BVH_WORKGROUP;
    let begin = min(lane * chunk, n);
    let end = min(begin + chunk, n);
    var sum = 0u;
    for (var i = begin; i < end; i++) {
        sum += histogram[i];
    }
    var offset = scan_lanes(lane, sum);
    for (var i = begin; i < end; i++) {
        let c = histogram[i];
        histogram[i] = offset;
        offset += c;
    }
}

@compute @workgroup_size(BVH_WORKGROUP)
fn cs_sort_scatter(@builtin(workgroup_id) wg: vec3u,
                   @builtin(local_invocation_index) lane: u32) {
    let i = wg.x * BVH_WORKGROUP + lane;
    let valid = i < params.leaf_count;
    var key = 0u;
    var value = 0u;
    // Elements past the end take the last digit: being last already, they stay last.
    var digit = RADIX_BUCKETS - 1u;
    if (valid) {
        key = keys_in[i];
        value = values_in[i];
        digit = sort_digit(i);
    }
    if (lane < RADIX_BUCKETS) {
        atomicStore(&digit_counts[lane], 0u);
    }
    workgroupBarrier();
    if (valid) {
        atomicAdd(&digit_counts[digit], 1u);
    }
    // Stable local sort by the digit: one split per bit. The tag carries the digit and
    // whether the element is real.
    var tag = digit | select(0u, 0x100u, valid);
    for (var bit = 0u; bit < RADIX_BITS; bit++) {
        let one = (tag >> bit) & 1u;
        let zeros_before = scan_lanes(lane, 1u - one);
        let zeros = lane_values[BVH_WORKGROUP - 1u];
        let pos = select(zeros_before, zeros + (lane - zeros_before), one == 1u);
        workgroupBarrier();
        block_keys[pos] = key;
        block_values[pos] = value;
        block_digits[pos] = tag;
        workgroupBarrier();
        key = block_keys[lane];
        value = block_values[lane];
        tag = block_digits[lane];
        workgroupBarrier();
    }
    digit = tag & 0xffu;
    if (lane == 0u) {
        var start = 0u;
        for (var d = 0u; d < RADIX_BUCKETS; d++) {
            digit_start[d] = start;
            start += atomicLoad(&digit_counts[d]);
        }
    }
    workgroupBarrier();
    if ((tag & 0x100u) != 0u) {
        let out = histogram[digit * params.block_count + wg.x] + lane - digit_start[digit];
        keys_out[out] = key;
        values_out[out] = value;
    }
}

// --- leaves in sorted order ----------------------------------------------------------------

@compute @workgroup_size(BVH_WORKGROUP)
fn cs_gather(@builtin(global_invocation_id) id: vec3u) {
    let k = id.x;
    if (k >= params.leaf_count) {
        return;
    }
    let leaf = values_in[k];
    let b = leaf_box(leaf);
    leaf_boxes[2u * k] = vec4f(b.lo, 0.0);
    leaf_boxes[2u * k + 1u] = vec4f(b.hi, 0.0);
    if (!TOP_LEVEL) {
        let seg = segments[segment_of(leaf)];
        let t = leaf - seg.leaf_offset;
        var tri: BvhTriangle;
        tri.p0 = leaf_vertex(seg, t, 0u);
        tri.p1 = leaf_vertex(seg, t, 1u);
        tri.p2 = leaf_vertex(seg, t, 2u);
        tri.triangle = t;
        triangles[k] = tri;
    }
}

@compute @workgroup_size(BVH_WORKGROUP)
fn cs_reset(@builtin(global_invocation_id) id: vec3u) {
    let g = id.x;
    if (g >= params.leaf_count) {
        return;
    }
    let seg = segments[segment_of(g)];
    // A single leaf's root has one child: its counter starts as if the other had arrived.
    atomicStore(&counters[g], select(0u, 1u, seg.leaf_count == 1u));
}

// --- interior nodes ------------------------------------------------------------------------

fn store_word(node: u32, word: u32, value: u32) {
    atomicStore(&nodes[node * NODE_WORDS + word], value);
}

fn store_box(node: u32, side: u32, b: Box) {
    let base = node * NODE_WORDS + side * 8u;
    atomicStore(&nodes[base + 0u], bitcast<u32>(b.lo.x));
    atomicStore(&nodes[base + 1u], bitcast<u32>(b.lo.y));
    atomicStore(&nodes[base + 2u], bitcast<u32>(b.lo.z));
    atomicStore(&nodes[base + 4u], bitcast<u32>(b.hi.x));
    atomicStore(&nodes[base + 5u], bitcast<u32>(b.hi.y));
    atomicStore(&nodes[base + 6u], bitcast<u32>(b.hi.z));
}

fn load_box(node: u32, side: u32) -> Box {
    let base = node * NODE_WORDS + side * 8u;
    return Box(
        vec3f(bitcast<f32>(atomicLoad(&nodes[base + 0u])),
              bitcast<f32>(atomicLoad(&nodes[base + 1u])),
              bitcast<f32>(atomicLoad(&nodes[base + 2u]))),
        vec3f(bitcast<f32>(atomicLoad(&nodes[base + 4u])),
              bitcast<f32>(atomicLoad(&nodes[base + 5u])),
              bitcast<f32>(atomicLoad(&nodes[base + 6u]))),
    );
}

// Length of the common prefix of the sorted keys at segment-local positions i and j (-1 out
// of range); equal keys compare their positions instead (Karras 2012, sec. 4).
fn prefix_length(s: u32, n: u32, i: i32, j: i32) -> i32 {
    if (j < 0 || j >= i32(n)) {
        return -1;
    }
    let a = keys_in[s + u32(i)];
    let b = keys_in[s + u32(j)];
    if (a == b) {
        return 32 + i32(countLeadingZeros(u32(i) ^ u32(j)));
    }
    return i32(countLeadingZeros(a ^ b));
}

// A child reference: an interior node, or a leaf at sorted position `position`.
fn child_ref(s: u32, local: u32, is_leaf: bool) -> u32 {
    if (!is_leaf) {
        return s + local;
    }
    if (TOP_LEVEL) {
        return BVH_LEAF | values_in[s + local];  // the instance itself
    }
    return BVH_LEAF | (s + local);  // the triangle slot
}

fn set_parent(s: u32, local: u32, is_leaf: bool, parent: u32, side: u32) {
    let index = select(s + local, params.leaf_count + s + local, is_leaf);
    parents[index] = parent * 2u + side;
}

@compute @workgroup_size(BVH_WORKGROUP)
fn cs_topology(@builtin(global_invocation_id) id: vec3u) {
    let g = id.x;
    if (g >= params.leaf_count) {
        return;
    }
    let seg = segments[segment_of(g)];
    let s = seg.leaf_offset;
    let n = seg.leaf_count;
    let i = i32(g - s);
    if (n == 1u) {
        store_word(g, 3u, child_ref(s, 0u, true));
        store_word(g, 7u, BVH_NONE);
        store_box(g, 1u, empty_box());
        set_parent(s, 0u, true, g, 0u);
        parents[g] = BVH_NONE;
        return;
    }
    if (i >= i32(n) - 1) {
        return;  // the spare slot
    }
    // Direction and extent of node i's range.
    let d = select(-1, 1, prefix_length(s, n, i, i + 1) > prefix_length(s, n, i, i - 1));
    let min_prefix = prefix_length(s, n, i, i - d);
    var l_max = 2;
    while (prefix_length(s, n, i, i + l_max * d) > min_prefix) {
        l_max *= 2;
    }
    var l = 0;
    for (var t = l_max / 2; t >= 1; t /= 2) {
        if (prefix_length(s, n, i, i + (l + t) * d) > min_prefix) {
            l += t;
        }
    }
    let j = i + l * d;
    // Split position: the highest differing bit of the range.
    let node_prefix = prefix_length(s, n, i, j);
    var split = 0;
    var step = l;
    loop {
        step = (step + 1) / 2;
        if (prefix_length(s, n, i, i + (split + step) * d) > node_prefix) {
            split += step;
        }
        if (step <= 1) {
            break;
        }
    }
    let gamma = i + split * d + min(d, 0);
    let left_leaf = min(i, j) == gamma;
    let right_leaf = max(i, j) == gamma + 1;
    store_word(g, 3u, child_ref(s, u32(gamma), left_leaf));
    store_word(g, 7u, child_ref(s, u32(gamma + 1), right_leaf));
    set_parent(s, u32(gamma), left_leaf, g, 0u);
    set_parent(s, u32(gamma + 1), right_leaf, g, 1u);
    if (i == 0) {
        parents[g] = BVH_NONE;
    }
}

// Bottom-up boxes. Boxes go through atomics so that the second child's thread, which reads
// what the first wrote, sees it on GPUs whose caches are not coherent for plain stores.
@compute @workgroup_size(BVH_WORKGROUP)
fn cs_bounds(@builtin(global_invocation_id) id: vec3u) {
    let k = id.x;
    if (k >= params.leaf_count) {
        return;
    }
    var b = Box(leaf_boxes[2u * k].xyz, leaf_boxes[2u * k + 1u].xyz);
    var up = parents[params.leaf_count + k];
    loop {
        let node = up >> 1u;
        store_box(node, up & 1u, b);
        if (atomicAdd(&counters[node], 1u) == 0u) {
            return;  // the other child is not done: its thread carries on
        }
        b = box_union(load_box(node, 0u), load_box(node, 1u));
        up = parents[node];
        if (up == BVH_NONE) {
            return;
        }
    }
}
