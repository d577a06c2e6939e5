// The surface projection where the field is a distance: x <- x - f(x) N, one step.
// CPU twin: `raymarch::surface_point` where the policy's newton_floor is 0.

fn project_to_surface(p: vec3<f32>, n: vec3<f32>, len: f32) -> vec3<f32> {
    return p - n * map(p);
}
