#version 430
// The exact light pass (spec/shading.md, "Light pass" 3) as ONE workgroup that walks the particles
// in light order: the whole group sums each read patch, then splats it (light_exact.py says why).
layout(local_size_x = GROUP_SIZE) in;

// The light buffer: an image, not an SSBO (llvmpipe loads images about 5× faster).
layout(r32f, binding = 0) coherent uniform image2D u_light;

layout(std430, binding = 1) readonly buffer Patches { ivec4 patches[]; };   // x0, x1, y0, y1
layout(std430, binding = 2) readonly buffer Splats { vec4 splats[]; };      // x, y, rho, opacity
layout(std430, binding = 3) readonly buffer SplatBoxes { ivec4 boxes[]; };  // i0, i1, j0, j1
layout(std430, binding = 4) readonly buffer Colours { float colour_factor[]; };
layout(std430, binding = 5) writeonly buffer Transmittance { float transmittance[]; };

uniform int u_first;  // first particle (light order) of this dispatch
uniform int u_count;  // particles in this dispatch

// Per-invocation partial sums: a tiny image, because llvmpipe loads shared memory slowly.
layout(r32f, binding = 1) coherent uniform image2D u_partial;

// Walk texels lid, lid + G, lid + 2G, … of a width-wide box in row-major order without a
// division per texel: one step is G / width rows and G % width columns.
struct Walk { ivec2 at; int dr; int dc; int width; };

Walk start(int lid, int x0, int y0, int width) {
    Walk w;
    w.width = max(width, 1);
    w.at = ivec2(x0 + lid % w.width, y0 + lid / w.width);
    w.dr = GROUP_SIZE / w.width;
    w.dc = GROUP_SIZE % w.width;
    return w;
}

ivec2 step(inout Walk w, int x0) {
    ivec2 here = w.at;
    w.at += ivec2(w.dc, w.dr);
    if (w.at.x >= x0 + w.width) {
        w.at += ivec2(-w.width, 1);
    }
    return here;
}

void main() {
    int lid = int(gl_LocalInvocationIndex);
    for (int k = u_first; k < u_first + u_count; ++k) {
        // I_k: the mean over the read patch [x0, x1) × [y0, y1).
        ivec4 p = patches[k];
        int area = (p.y - p.x) * (p.w - p.z);
        Walk w = start(lid, p.x, p.z, p.y - p.x);
        float acc = 0.0;
        for (int idx = lid; idx < area; idx += GROUP_SIZE) {
            acc += imageLoad(u_light, step(w, p.x)).r;
        }
        imageStore(u_partial, ivec2(lid, 0), vec4(acc));
        memoryBarrierImage();
        barrier();
        float total = SUM_PARTIALS;  // Σ partials, unrolled by light_exact.py
        float intensity = total / float(area);
        if (lid == 0) {
            transmittance[k] = intensity;
        }
        // Splat: dst = c·s + (1 − s)·dst at texel centres with f = r/ρ < 1.
        vec4 sp = splats[k];
        ivec4 b = boxes[k];
        int box_area = (b.y - b.x) * (b.w - b.z);
        float colour = colour_factor[k] * intensity;
        w = start(lid, b.x, b.z, b.y - b.x);
        for (int idx = lid; idx < box_area; idx += GROUP_SIZE) {
            ivec2 t = step(w, b.x);
            float f = length(vec2(t) + 0.5 - sp.xy) / sp.z;
            if (f < 1.0) {
                float s = sp.w * ((2.0 * f - 3.0) * f * f + 1.0);
                float dst = imageLoad(u_light, t).r;
                imageStore(u_light, t, vec4(colour * s + (1.0 - s) * dst));
            }
        }
        memoryBarrierImage();
        barrier();
    }
}
