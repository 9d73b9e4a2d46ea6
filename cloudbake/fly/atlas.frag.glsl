#version 430
// A baked impostor: the weighted sum of the three frames the runtime blends (Amplify
// Impostors' triangle of the grid cell; atlas/runtime.py), premultiplied linear RGBA. With a
// depth map, each frame reprojected into the view first: the page's parallax.glsl (its
// functions are put in after the #version line by fly/atlas.py), as atlas/parallax.py; with a
// spread map too, marched as a volume (parallax.glsl's marchFrame).
uniform sampler2D atlas;
uniform vec4 rects[3];   // x, y (from the top), w, h of each frame's content, in texels
uniform float weights[3];
uniform vec2 atlas_size;
uniform bool parallax;
uniform sampler2D depth_map;  // depth.exr: radii
uniform bool volumetric;      // with parallax: spread.exr too, each frame marched as a volume
uniform sampler2D spread_map; // spread.exr: radii
uniform mat3 frames[3];       // each frame's right, up, direction
uniform mat3 view_basis;      // the quad's right, up, direction
in vec2 v_uv;
out vec4 colour;

// The colour at frame coordinates f, at the mip level the plain blend's read would take
// (the shifted coordinates' own derivatives jump at depth edges), kept half a texel inside
// the frame's content rect.
vec4 filtered_atlas(vec4 rect, vec2 f, float lod) {
    vec2 texel = rect.xy + clamp(vec2(0.5 * (f.x + 1.0), 0.5 * (1.0 - f.y)) * rect.zw,
                                 vec2(0.5), rect.zw - 0.5);
    return textureLod(atlas, texel / atlas_size, lod);
}

// parallax.glsl's marchColour: frame k's colour at f, at the level the plain read would take.
float march_lods[3];
vec4 marchColour(int k, vec4 rect, vec2 f) {
    return filtered_atlas(rect, f, march_lods[k]);
}

void main() {
    vec4 sum = vec4(0.0);
    for (int k = 0; k < 3; ++k) {
        vec2 texel = rects[k].xy + vec2(v_uv.x, 1.0 - v_uv.y) * rects[k].zw;
        if (parallax && volumetric) {
            march_lods[k] = textureQueryLod(atlas, texel / atlas_size).y;
            sum += weights[k] * marchFrame(depth_map, spread_map, k, rects[k], frames[k],
                                           view_basis, 2.0 * v_uv - 1.0);
        } else if (parallax) {
            vec2 f = parallaxCoords(depth_map, rects[k], frames[k], view_basis, 2.0 * v_uv - 1.0);
            float lod = textureQueryLod(atlas, texel / atlas_size).y;
            sum += weights[k] * filtered_atlas(rects[k], f, lod);
        } else {
            sum += weights[k] * texture(atlas, texel / atlas_size);
        }
    }
    colour = sum;
}
