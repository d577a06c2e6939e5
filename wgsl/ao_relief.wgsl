// The self-occlusion factor of displaced surfaces: their relief as a height field over the
// base surface (the paper's Fig. 12). CPU twin: `src/cpu/ao_relief.rs`. Needs (generated):
// relief_object, relief_base_distance, relief_height_at; pipe_free_interval and UP_PARALLEL
// (pipes.wgsl).

// The relief id of the point being shaded (0: none): map_implicit steps that object's base.
var<private> relief_own: u32 = 0u;

struct Relief {
    id: u32,
    // The point's foot on the base surface.
    base_point: vec3<f32>,
    // The base surface's unit normal there.
    base_normal: vec3<f32>,
}

// The relief at x, with the base normal from central differences of step `step`.
fn relief_at(x: vec3<f32>, step: f32) -> Relief {
    let id = relief_object(x);
    if id == 0u {
        return Relief(0u, x, vec3<f32>(0.0, 1.0, 0.0));
    }
    let inv = 0.5 / step;
    let dx = vec3<f32>(step, 0.0, 0.0);
    let dy = vec3<f32>(0.0, step, 0.0);
    let dz = vec3<f32>(0.0, 0.0, step);
    let g = vec3<f32>(
        (relief_base_distance(id, x + dx) - relief_base_distance(id, x - dx)) * inv,
        (relief_base_distance(id, x + dy) - relief_base_distance(id, x - dy)) * inv,
        (relief_base_distance(id, x + dz) - relief_base_distance(id, x - dz)) * inv,
    );
    let n = normalize(g);
    // n == n rejects NaN (a vanishing gradient): no relief then, as on the CPU.
    if !(n.x == n.x && n.y == n.y && n.z == n.z) {
        return Relief(0u, x, vec3<f32>(0.0, 1.0, 0.0));
    }
    return Relief(id, x - n * relief_base_distance(id, x), n);
}

// Height of p above the base surface minus the relief's height at p's foot on the tangent plane.
fn relief_above(r: Relief, p: vec3<f32>) -> f32 {
    let n = r.base_normal;
    let foot = p - n * dot(p - r.base_point, n);
    return relief_base_distance(r.id, p) - relief_height_at(r.id, foot);
}

// The free part of the chord [-h, h] through q along axis that the relief leaves: read along
// the base normal, else a Taylor step with a central difference of step delta.
fn relief_free(r: Relief, q: vec3<f32>, axis: vec3<f32>, h: f32, delta: f32) -> vec2<f32> {
    if r.id == 0u {
        return vec2<f32>(-h, h);
    }
    let a_n = dot(axis, r.base_normal);
    if abs(a_n) >= UP_PARALLEL {
        let z = clamp(-relief_above(r, q) / a_n, -h, h);
        return select(vec2<f32>(-h, z), vec2<f32>(z, h), a_n > 0.0);
    }
    let f = relief_above(r, q);
    let g = (relief_above(r, q + axis * delta) - relief_above(r, q - axis * delta)) / (2.0 * delta);
    return pipe_free_interval(f, g, h);
}
