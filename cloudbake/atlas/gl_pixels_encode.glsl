// The 8-bit texels of atlas.png (images.png_pixels): sRGB codes of the straight colour,
// dilated from level 1 where empty (or of the premultiplied colour), and alpha.
layout(rgba8ui, binding = 0) uniform writeonly uimage2D codes;
layout(rgba32f, binding = 1) uniform readonly image2D parent;  // level 1, pulled
uniform usampler2D buckets;  // images._srgb8_buckets: (base code, step) per 16-bit bucket
uniform bool premultiplied;
uniform bool has_parent;  // false for a 1 × 1 atlas

// images._srgb8_by_table: the code at x's bucket start, plus one from the bucket's step on.
uint srgb8(float x) {
    uint bits = floatBitsToUint(clamp(x, 0.0, 1.0)) & 0x7FFFFFFFu;  // -0.0 is 0
    uint bucket = isnan(x) ? BUCKETS - 1u : min(bits >> 16, BUCKETS - 1u);
    uvec2 entry = texelFetch(buckets, ivec2(bucket % 128u, bucket / 128u), 0).xy;
    return entry.x + uint(bits >= entry.y);
}

// images._to_uint8: rint(clip(a, 0, 1) · 255), ties to even.
uint alpha8(float a) {
    precise float scaled = clamp(a, 0.0, 1.0) * 255.0;
    return uint(roundEven(scaled));
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(codes)))) {
        return;
    }
    vec4 texel = source_texel(p);
    vec3 colour;
    if (premultiplied) {
        colour = exposed(texel);
    } else {
        vec4 own = straight(p);
        colour = own.w > 0.0 ? own.rgb : (has_parent ? imageLoad(parent, p / 2).rgb : vec3(0.0));
    }
    imageStore(codes, p, uvec4(srgb8(colour.r), srgb8(colour.g), srgb8(colour.b),
                               alpha8(texel.a)));
}
