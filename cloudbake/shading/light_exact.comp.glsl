#version 430
// The exact light pass (spec/shading.md, "Light pass" 3) as ONE workgroup that walks the particles
// in light order: the group sums each read patch from block sums, splats the particle, then
// recomputes the sums its splat changed (light_exact.py and light_blocks.py say why and how).
// light_exact.py prepends GROUP_SIZE, BLOCK_SHIFT, RECORD_ROW_SHIFT, SUM_PARTIALS and
// SUM_RUN(image, at, dir): the sum of BLOCK texels from `at` along `dir`, unrolled.
layout(local_size_x = GROUP_SIZE) in;

#define BLOCK (1 << BLOCK_SHIFT)

// Images, not SSBOs: llvmpipe loads images several times faster.
layout(r32f, binding = 0) coherent uniform image2D u_light;         // T(i, j)
layout(r32f, binding = 1) coherent uniform image2D u_row_sums;      // R(m, j)
layout(r32f, binding = 2) coherent uniform image2D u_column_sums;   // C(i, n)
layout(r32f, binding = 3) coherent uniform image2D u_block_sums;    // S(m, n)
// Per-invocation partial sums: a tiny image, because llvmpipe loads shared memory slowly.
layout(r32f, binding = 4) coherent uniform image2D u_partial;
// Per particle, 4 texels: patch x0 x1 y0 y1, box i0 i1 j0 j1, splat x y ρ opacity, colour.
layout(rgba32i, binding = 5) readonly uniform iimage2D u_records;

layout(std430, binding = 1) writeonly buffer Transmittance { float transmittance[]; };

uniform int u_first;  // first particle (light order) of this dispatch
uniform int u_count;  // particles in this dispatch

ivec4 record(int k, int part) {
    int row_mask = (1 << RECORD_ROW_SHIFT) - 1;
    return imageLoad(u_records, ivec2(4 * (k & row_mask) + part, k >> RECORD_ROW_SHIFT));
}

// Walk cells lid, lid + G, lid + 2G, … of a width-wide grid in row-major order from (0, 0):
// one step is G / width rows and G % width columns, so no division per cell.
struct Walk { ivec2 at; int dr; int dc; int width; };

// q = a / b for small non-negative ints by a float division (llvmpipe scalarises integer
// division); the +0.5 keeps it exact under the ~2 ulp divisions of GPUs.
int quotient(int a, int b) {
    return int((float(a) + 0.5) / float(b));
}

Walk start(int lid, int width) {
    Walk w;
    w.width = max(width, 1);
    int row = quotient(lid, w.width);
    w.at = ivec2(lid - row * w.width, row);
    w.dr = quotient(GROUP_SIZE, w.width);
    w.dc = GROUP_SIZE - w.dr * w.width;
    return w;
}

ivec2 step(inout Walk w) {
    ivec2 here = w.at;
    w.at += ivec2(w.dc, w.dr);
    if (w.at.x >= w.width) {
        w.at += ivec2(-w.width, 1);
    }
    return here;
}

// Whole blocks of [lo, hi): (mid0, mid1, first block, blocks); none: mid0 = mid1 = hi.
ivec4 split(int lo, int hi) {
    int first = (lo + BLOCK - 1) >> BLOCK_SHIFT;
    int last = hi >> BLOCK_SHIFT;
    if (last <= first) {
        return ivec4(hi, hi, first, 0);
    }
    return ivec4(first << BLOCK_SHIFT, last << BLOCK_SHIFT, first, last - first);
}

// The e-th coordinate of the edge runs [lo, mid0) then [mid1, hi).
int edge(int e, int lo, ivec4 s) {
    return lo + e + (e >= s.x - lo ? s.y - s.x : 0);
}

// Σ T over the patch [p.x, p.y) × [p.z, p.w): this invocation's share (light_blocks.py).
float patch_sum(int lid, ivec4 p) {
    ivec4 sx = split(p.x, p.y);
    ivec4 sy = split(p.z, p.w);
    int edge_w = (p.y - p.x) - (sx.y - sx.x);
    int edge_h = (p.w - p.z) - (sy.y - sy.x);
    float acc = 0.0;
    Walk w = start(lid, sx.w);
    for (int idx = lid; idx < sx.w * sy.w; idx += GROUP_SIZE) {
        acc += imageLoad(u_block_sums, ivec2(sx.z, sy.z) + step(w)).r;
    }
    w = start(lid, edge_w);
    for (int idx = lid; idx < edge_w * sy.w; idx += GROUP_SIZE) {
        ivec2 t = step(w);
        acc += imageLoad(u_column_sums, ivec2(edge(t.x, p.x, sx), sy.z + t.y)).r;
    }
    w = start(lid, sx.w);
    for (int idx = lid; idx < sx.w * edge_h; idx += GROUP_SIZE) {
        ivec2 t = step(w);
        acc += imageLoad(u_row_sums, ivec2(sx.z + t.x, edge(t.y, p.z, sy))).r;
    }
    w = start(lid, edge_w);
    for (int idx = lid; idx < edge_w * edge_h; idx += GROUP_SIZE) {
        ivec2 t = step(w);
        acc += imageLoad(u_light, ivec2(edge(t.x, p.x, sx), edge(t.y, p.z, sy))).r;
    }
    return acc;
}

// dst = c·s + (1 − s)·dst at texel centres with f = r/ρ < 1 (spec/shading.md, "Light pass" 3).
void splat(int lid, ivec4 b, vec4 sp, float colour) {
    int width = b.y - b.x;
    Walk w = start(lid, width);
    for (int idx = lid; idx < width * (b.w - b.z); idx += GROUP_SIZE) {
        ivec2 t = ivec2(b.x, b.z) + step(w);
        float f = length(vec2(t) + 0.5 - sp.xy) / sp.z;
        if (f < 1.0) {
            float s = sp.w * ((2.0 * f - 3.0) * f * f + 1.0);
            float dst = imageLoad(u_light, t).r;
            imageStore(u_light, t, vec4(colour * s + (1.0 - s) * dst));
        }
    }
}

// The BLOCK-aligned runs that [lo, hi) overlaps: (first, count).
ivec2 touched(int lo, int hi) {
    int first = lo >> BLOCK_SHIFT;
    return ivec2(first, hi > lo ? ((hi - 1) >> BLOCK_SHIFT) - first + 1 : 0);
}

// R and C over the box's rows and columns, from the splatted texels.
void update_run_sums(int lid, ivec4 b) {
    ivec2 mx = touched(b.x, b.y);
    ivec2 my = touched(b.z, b.w);
    int height = b.w - b.z;
    int width = b.y - b.x;
    Walk w = start(lid, mx.y);
    for (int idx = lid; idx < mx.y * height; idx += GROUP_SIZE) {
        ivec2 r = ivec2(mx.x, b.z) + step(w);
        float sum = SUM_RUN(u_light, ivec2(r.x << BLOCK_SHIFT, r.y), ivec2(1, 0));
        imageStore(u_row_sums, r, vec4(sum));
    }
    w = start(lid, width);
    for (int idx = lid; idx < width * my.y; idx += GROUP_SIZE) {
        ivec2 c = ivec2(b.x, my.x) + step(w);
        float sum = SUM_RUN(u_light, ivec2(c.x, c.y << BLOCK_SHIFT), ivec2(0, 1));
        imageStore(u_column_sums, c, vec4(sum));
    }
}

// S over the box's blocks, from the fresh row sums.
void update_block_sums(int lid, ivec4 b) {
    ivec2 mx = touched(b.x, b.y);
    ivec2 my = touched(b.z, b.w);
    Walk w = start(lid, mx.y);
    for (int idx = lid; idx < mx.y * my.y; idx += GROUP_SIZE) {
        ivec2 m = ivec2(mx.x, my.x) + step(w);
        float sum = SUM_RUN(u_row_sums, ivec2(m.x, m.y << BLOCK_SHIFT), ivec2(0, 1));
        imageStore(u_block_sums, m, vec4(sum));
    }
}

void main() {
    int lid = int(gl_LocalInvocationIndex);
    for (int k = u_first; k < u_first + u_count; ++k) {
        // I_k: the mean over the read patch.
        ivec4 p = record(k, 0);
        imageStore(u_partial, ivec2(lid, 0), vec4(patch_sum(lid, p)));
        memoryBarrierImage();
        barrier();
        float intensity = SUM_PARTIALS / float((p.y - p.x) * (p.w - p.z));
        if (lid == 0) {
            transmittance[k] = intensity;
        }
        ivec4 b = record(k, 1);
        float colour = intBitsToFloat(record(k, 3).x) * intensity;
        splat(lid, b, intBitsToFloat(record(k, 2)), colour);
        memoryBarrierImage();
        barrier();
        update_run_sums(lid, b);
        memoryBarrierImage();
        barrier();
        update_block_sums(lid, b);
        memoryBarrierImage();
        barrier();
    }
}
