#version 430
// The octaves' light by chords on the GL (shading/light/chords.py, gl_chord_depths): one
// invocation per receiving particle sums, over the puffs binned in the 3 × 3 cells around its
// own (cells of the largest radius in the plane across the light), each puff's optical depth
// −ln(1 − a·s(f)) at the centre's impact f = r/R, times its chord's share on the light's side
// (share_table, bilinear on its nodes) for `to_light`, whole for `line`. chords.py's numpy sums
// are the reference (tests/test_shading_chords.py).
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Puffs { vec4 puff[]; };       // centre (from the mean), R
layout(std430, binding = 1) readonly buffer Peaks { vec2 peak_level[]; }; // a; table level + weight
layout(std430, binding = 2) readonly buffer Cells { ivec2 cell[]; };      // each particle's cell
layout(std430, binding = 3) readonly buffer Order { uint order[]; };      // particles by cell
layout(std430, binding = 4) readonly buffer Starts { uint start[]; };     // cell → first in `order`
layout(std430, binding = 5) writeonly buffer Depths { vec2 depths[]; };   // (to_light, line)

uniform sampler2DArray shares;  // share_table per level: x = v node, y = f node
uniform int n_particles;
uniform ivec2 grid;             // cells across (x, y)
uniform vec3 towards;           // unit, to the light
uniform int nodes;              // share_table's nodes per side

float share_at(int level, float f, float v) {
    float x = clamp(f, 0.0, 1.0) * float(nodes - 1);
    float y = (clamp(v, -1.0, 1.0) + 1.0) * 0.5 * float(nodes - 1);
    int i = min(int(x), nodes - 2);
    int j = min(int(y), nodes - 2);
    float fx = x - float(i);
    float fy = y - float(j);
    float a = texelFetch(shares, ivec3(j, i, level), 0).r;
    float b = texelFetch(shares, ivec3(j + 1, i, level), 0).r;
    float c = texelFetch(shares, ivec3(j, i + 1, level), 0).r;
    float d = texelFetch(shares, ivec3(j + 1, i + 1, level), 0).r;
    float top = a + (b - a) * fy;
    float bottom = c + (d - c) * fy;
    return top + (bottom - top) * fx;
}

void main() {
    int k = int(gl_GlobalInvocationID.x);
    if (k >= n_particles) {
        return;
    }
    vec3 centre = puff[k].xyz;
    ivec2 own = cell[k];
    float to_light = 0.0;
    float line = 0.0;
    for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
            ivec2 c = own + ivec2(dx, dy);  // never off the grid: a border of empty cells
            int index = c.x * grid.y + c.y;
            for (uint s = start[index]; s < start[index + 1]; ++s) {
                uint j = order[s];
                vec4 p = puff[j];
                vec3 rel = centre - p.xyz;
                float t = dot(rel, towards);
                float f2 = max(dot(rel, rel) - t * t, 0.0) / (p.w * p.w);
                vec2 pl = peak_level[j];
                if (f2 < 1.0 && pl.x > 0.0) {
                    float f = sqrt(f2);
                    float depth = -log(1.0 - pl.x * ((2.0 * f - 3.0) * f * f + 1.0));
                    float v = t / max(p.w * sqrt(1.0 - f2), 1e-30);
                    int level = int(pl.y);
                    float w = pl.y - float(level);
                    float share = share_at(level, f, v);
                    if (w > 0.0) {
                        share += w * (share_at(level + 1, f, v) - share);
                    }
                    to_light += depth * share;
                    line += depth;
                }
            }
        }
    }
    depths[k] = vec2(to_light, line);
}
