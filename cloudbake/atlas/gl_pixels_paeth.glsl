// PNG's Paeth filter (PNG spec, 9.4 "Filter type 4 Paeth"), byte by byte on the 8-bit texels:
// each byte minus the predictor from its left, upper and upper-left bytes (0 off the image).
layout(rgba8ui, binding = 0) uniform readonly uimage2D texels;  // row 0 on top
layout(rgba8ui, binding = 1) uniform writeonly uimage2D residuals;

ivec4 texel(ivec2 p) {
    return all(greaterThanEqual(p, ivec2(0))) ? ivec4(imageLoad(texels, p)) : ivec4(0);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(texels)))) {
        return;
    }
    ivec4 x = texel(p), a = texel(p - ivec2(1, 0)), b = texel(p - ivec2(0, 1));
    ivec4 c = texel(p - ivec2(1, 1));
    ivec4 pa = abs(b - c), pb = abs(a - c), pc = abs(a + b - 2 * c);
    ivec4 predictor = ivec4(0);
    for (int i = 0; i < 4; ++i) {
        predictor[i] = pa[i] <= pb[i] && pa[i] <= pc[i] ? a[i] : (pb[i] <= pc[i] ? b[i] : c[i]);
    }
    imageStore(residuals, p, uvec4((x - predictor) & 255));
}
