#version 430
// Shared by the three passes of gl_pixels.py: the level-0 texels of the float atlas, each
// pass mirroring numpy's float32 operations of atlas/images.py in the same order.
layout(local_size_x = 8, local_size_y = 8) in;

uniform sampler2D source;   // the premultiplied float atlas
uniform bool flip;          // its rows bottom-up (a GL render) rather than top-down
uniform float factor;       // the exposure (exposure.expose: colour × float32(factor))
uniform float empty_alpha;  // images._EMPTY_ALPHA as float32: alpha at most this is empty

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
    precise vec3 colour = exposed(texel) / texel.a;
    return vec4(colour, 1.0);
}
