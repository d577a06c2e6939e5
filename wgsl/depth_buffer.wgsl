// The depth buffer as the screen-space estimators read it. CPU twin: `src/cpu/depth_buffer.rs`.
// Needs: gbuf_position (ao_pass.wgsl), whose w holds the view depth (negative for a miss).

// Nothing to occlude a point: a miss, off screen or behind the camera (the CPU's infinity).
const NO_OCCLUDER: f32 = 3.0e38;

// The distance of p from the camera along the camera axis.
fn view_depth(p: vec3<f32>) -> f32 {
    return dot(p - params.camera_position.xyz, params.camera_forward.xyz);
}

// The stored depth at the pixel that p projects into (the inverse of the camera ray).
fn stored_depth(p: vec3<f32>) -> f32 {
    let d = p - params.camera_position.xyz;
    let z = dot(d, params.camera_forward.xyz);
    if z <= 0.0 {
        return NO_OCCLUDER;
    }
    let tan_half = params.camera_position.w;
    let aspect = params.camera_right.w;
    let u = (dot(d, params.camera_right.xyz) / z / (aspect * tan_half) + 1.0) * 0.5 * params.size.x;
    let v = (1.0 - dot(d, params.camera_up.xyz) / z / tan_half) * 0.5 * params.size.y;
    if !(u >= 0.0 && v >= 0.0 && u < params.size.x && v < params.size.y) {
        return NO_OCCLUDER;
    }
    let stored = gbuffer_load(gbuf_position, vec2<u32>(u32(u), u32(v))).w;
    return select(stored, NO_OCCLUDER, stored < 0.0);
}
