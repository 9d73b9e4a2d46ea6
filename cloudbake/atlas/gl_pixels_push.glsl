// One push-pull level coarser (images._push): each 2 × 2 block's mean filled colour, w = 1
// where the block had a filled texel; the sum in _push's order ((a + b) + c) + d.
layout(rgba32f, binding = 0) uniform readonly image2D finer;  // level k - 1 when k > 1
layout(rgba32f, binding = 1) uniform writeonly image2D coarser;
uniform bool from_source;  // k == 1: the finer level is the atlas itself
uniform ivec2 finer_size;

vec4 finer_texel(ivec2 q) {
    return from_source ? straight(q) : imageLoad(finer, q);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(coarser)))) {
        return;
    }
    precise vec3 sum = vec3(0.0);
    float count = 0.0;
    for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
            ivec2 q = 2 * p + ivec2(dx, dy);
            if (all(lessThan(q, finer_size))) {
                vec4 texel = finer_texel(q);
                if (texel.w > 0.0) {
                    sum += texel.rgb;
                    count += 1.0;
                }
            }
        }
    }
    float n = max(count, 1.0);
    vec3 mean = vec3(divide(sum.r, n), divide(sum.g, n), divide(sum.b, n));
    imageStore(coarser, p, count > 0.0 ? vec4(mean, 1.0) : vec4(0.0));
}
