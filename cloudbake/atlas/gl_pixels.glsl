#version 430
// Shared by the three passes of gl_pixels.py: the level-0 texels of the float atlas, each
// pass mirroring numpy's float32 operations of atlas/images.py in the same order.
layout(local_size_x = 8, local_size_y = 8) in;

uniform sampler2D source;   // the premultiplied float atlas
uniform bool flip;          // its rows bottom-up (a GL render) rather than top-down
uniform float factor;       // the exposure (exposure.expose: colour × float32(factor))
uniform float empty_alpha;  // images._EMPTY_ALPHA as float32: alpha at most this is empty

// x's neighbouring float32 towards +inf (up) or -inf, by its bit pattern (x finite, non-zero).
float next_float(float x, bool up) {
    uint bits = floatBitsToUint(x);
    return uintBitsToFloat((x > 0.0) == up ? bits + 1u : bits - 1u);
}

// a / b (b > 0) rounded as IEEE divides (numpy's). GLSL lets a GL's division be 2.5 ulp off,
// so unless the GL's is known exact, q steps towards a / b (the side the remainder a − q·b
// says) while that lessens the remainder: fma makes it exact once q is within an ulp, and a
// quotient is never halfway between two floats.
float divide(float a, float b) {
    precise float q = a / b;
#ifdef DIVISION_ERROR
    // Tests only: the quotient pushed −2…2 ulp off, to check the correction on an exact GL.
    int off = int((floatBitsToUint(a) ^ floatBitsToUint(b) * 7u) % 5u) - 2;
    for (int i = 0; i < abs(off) && q != 0.0 && !isinf(q); ++i) {
        q = next_float(q, off > 0);
    }
#endif
#ifndef EXACT_DIVISION
    precise float r = fma(-q, b, a);
    for (int i = 0; i < 3 && r != 0.0 && q != 0.0 && !isinf(q) && !isnan(q); ++i) {
        float nearer = next_float(q, r > 0.0);
        precise float r_nearer = fma(-nearer, b, a);
        if (!(abs(r_nearer) < abs(r))) {
            break;
        }
        q = nearer;
        r = r_nearer;
    }
#endif
    return q;
}

// Texel p of the image, row p.y counted from the top.
vec4 source_texel(ivec2 p) {
    int rows = textureSize(source, 0).y;
    return texelFetch(source, ivec2(p.x, flip ? rows - 1 - p.y : p.y), 0);
}

// The exposed premultiplied colour (images.expose).
vec3 exposed(vec4 texel) {
    precise vec3 colour = texel.rgb * factor;
    return colour;
}

// images.unpremultiply of the exposed texel: straight colour, and w = 1 where filled.
vec4 straight(ivec2 p) {
    vec4 texel = source_texel(p);
    if (!(texel.a > empty_alpha)) {
        return vec4(0.0);
    }
    vec3 colour = exposed(texel);
    return vec4(divide(colour.r, texel.a), divide(colour.g, texel.a), divide(colour.b, texel.a),
                1.0);
}
