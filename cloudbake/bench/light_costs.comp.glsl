#version 430
// One operation, u_n times, in one workgroup of 8 (one llvmpipe SIMD coroutine): the costs the
// exact light pass is designed around (cloudbake/bench/light_pass.py, primitive_costs). The Python
// side prepends one OP_* define.
layout(local_size_x = 8) in;

layout(r32f, binding = 0) coherent uniform image2D u_texels;
layout(rgba32f, binding = 1) coherent uniform image2D u_quads;
layout(rgba32i, binding = 2) readonly uniform iimage2D u_records;
layout(std430, binding = 1) buffer Sink { float sink[]; };
layout(std430, binding = 2) readonly buffer Records { ivec4 records[]; };

shared float exchange[8];
uniform int u_n;

void main() {
    int lid = int(gl_LocalInvocationIndex);
    float acc = 0.0;
    for (int i = 0; i < u_n; ++i) {
        ivec2 t = ivec2((i * 8 + lid) & 255, (i >> 5) & 255);  // 8 different texels per step
#if defined(OP_LOOP)
        acc += float(i) * 0.5;
#elif defined(OP_LOAD)
        acc += imageLoad(u_texels, t).r;
#elif defined(OP_LOAD_STORE)
        imageStore(u_texels, t, vec4(imageLoad(u_texels, t).r * 0.5));
#elif defined(OP_LOAD_VEC4)
        acc += dot(imageLoad(u_quads, ivec2(t.x & 63, t.y)), vec4(1.0));
#elif defined(OP_RECORD_IMAGE)
        acc += float(imageLoad(u_records, ivec2(i & 1023, 0)).x);
#elif defined(OP_RECORD_SSBO)
        acc += float(records[i & 1023].x + records[i & 1023].w);
#elif defined(OP_BARRIER)
        memoryBarrierImage();
        barrier();
#elif defined(OP_INT_DIVISION)
        int w = (i & 31) + 1;
        acc += float(lid / w + lid % w);
#elif defined(OP_FLOAT_QUOTIENT)
        int w = (i & 31) + 1;
        int q = int((float(lid) + 0.5) / float(w));
        acc += float(q + lid - q * w);
#elif defined(OP_SHARED_EXCHANGE)
        exchange[lid] = acc;
        barrier();
        acc += exchange[0] + exchange[1] + exchange[2] + exchange[3] + exchange[4] + exchange[5]
             + exchange[6] + exchange[7];
        barrier();
#elif defined(OP_IMAGE_EXCHANGE)
        imageStore(u_texels, ivec2(lid, 0), vec4(acc));
        memoryBarrierImage();
        barrier();
        for (int j = 0; j < 8; ++j) {  // unrolled: constant count
            acc += imageLoad(u_texels, ivec2(j, 0)).r;
        }
        memoryBarrierImage();
        barrier();
#endif
    }
    sink[lid] = acc;
}
