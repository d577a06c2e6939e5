// The texel of the AO targets, which the AO pass writes and the filters and the accumulation
// read and write: x the AO, y the view depth z of the surface point (-1 for a miss), z the unit
// normal and w the bent normal, each octahedral in two snorm16 (Cigolle et al. 2014). One load
// gives a filter's tap all it weighs: the point is view_ray(pixel) * z (common.wgsl). CPU twin:
// `src/cpu/ao_texel.rs`.

struct AoTexel {
    ao: f32,
    z: f32,
    normal: vec3<f32>,
    bent: vec3<f32>,
}

fn sign_not_zero(v: vec2<f32>) -> vec2<f32> {
    return select(vec2<f32>(-1.0), vec2<f32>(1.0), v >= vec2<f32>(0.0));
}

// A direction as two snorm16 on the octahedron; the zero vector as +z.
fn oct_encode(n: vec3<f32>) -> u32 {
    let l1 = abs(n.x) + abs(n.y) + abs(n.z);
    if l1 == 0.0 {
        return pack2x16snorm(vec2<f32>(0.0));
    }
    let p = n.xy / l1;
    let q = select(p, (1.0 - abs(p.yx)) * sign_not_zero(p), n.z < 0.0);
    return pack2x16snorm(q);
}

fn oct_decode(e: u32) -> vec3<f32> {
    let p = unpack2x16snorm(e);
    let z = 1.0 - abs(p.x) - abs(p.y);
    let q = select(p, (1.0 - abs(p.yx)) * sign_not_zero(p), z < 0.0);
    return normalize(vec3<f32>(q, z));
}

fn ao_texel_pack(v: AoTexel) -> vec4<u32> {
    return vec4<u32>(bitcast<u32>(v.ao), bitcast<u32>(v.z), oct_encode(v.normal), oct_encode(v.bent));
}

fn ao_texel_unpack(u: vec4<u32>) -> AoTexel {
    return AoTexel(bitcast<f32>(u.x), bitcast<f32>(u.y), oct_decode(u.z), oct_decode(u.w));
}

// The texel of a miss: open, no surface.
fn ao_texel_miss() -> vec4<u32> {
    return ao_texel_pack(AoTexel(1.0, -1.0, vec3<f32>(0.0), vec3<f32>(0.0)));
}
