// images._pull: an empty texel of level k takes its parent's (already pulled) colour.
layout(rgba32f, binding = 0) uniform image2D level;
layout(rgba32f, binding = 1) uniform readonly image2D parent;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(level)))) {
        return;
    }
    if (imageLoad(level, p).w == 0.0) {
        imageStore(level, p, vec4(imageLoad(parent, p / 2).rgb, 0.0));
    }
}
