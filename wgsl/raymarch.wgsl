// Sphere tracing of primary rays, the reach that primary and shadow rays stop at, and the
// G-buffer pass. The shadow rays are in hard_shadow.wgsl and soft_shadow.wgsl.
// CPU twin: `src/cpu/raymarch.rs` (the step and epsilon policy is documented there).
// Needs: map(p) and material(p) from the scene's generated code.

fn hit_eps(t: f32) -> f32 {
    return max(params.march.y, 0.5 * params.march.z * t);
}

// How far along origin + t dir the march can stop on a surface: to where the ray leaves the
// sphere around the bounded objects, or each plane's slab with its margin, whichever is
// farther; t_max where the scene has no reach. CPU twin: `raymarch::ray_reach`.
fn ray_reach(origin: vec3<f32>, dir: vec3<f32>) -> f32 {
    if params.reach.w < 0.0 {
        return params.march.x;
    }
    let oc = origin - params.reach.xyz;
    let b = dot(oc, dir);
    let c = dot(oc, oc) - params.reach.w * params.reach.w;
    let disc = b * b - c;
    var far = 0.0;
    if disc > 0.0 {
        far = max(sqrt(disc) - b, 0.0);
    }
    let m0 = params.reach_margin.x;
    let m1 = params.reach_margin.y;
    for (var i = 0u; i < params.reach_plane_count; i++) {
        let plane = params.reach_planes[i];
        let h = dot(plane.xyz, origin);
        let along = dot(plane.xyz, dir);
        if -along > m1 {
            // Toward the solid: all is solid once below the slab and its margin.
            far = max(far, (h - plane.w + m0) / (-along - m1));
        } else if along > m1 {
            // Away from it: nothing is left once above the slab and its margin.
            far = max(far, (params.reach_tops[i] - h + m0) / (along - m1));
        } else {
            far = params.march.x;
        }
    }
    return min(far, params.march.x);
}

// Distance along the ray to the first surface, or -1 for a miss.
fn raymarch(origin: vec3<f32>, dir: vec3<f32>) -> f32 {
    let t_far = ray_reach(origin, dir);
    var t = 0.0;
    var d = 1e30;
    for (var i = 0u; i < params.max_steps; i++) {
        d = map(origin + dir * t);
        if d < hit_eps(t) {
            return t;
        }
        t += d;
        if t > t_far {
            return -1.0;
        }
    }
    return select(-1.0, t, d < 10.0 * hit_eps(t));
}

// The gradient from four taps at the corners h k of a tetrahedron (TETRAHEDRON, emitted from
// contract::codes), sum k f(p + h k) / 4h: the sum of k k^T is 4 I. CPU twin:
// `sdf::tetrahedral_gradient`, which sums in the same order.
fn gradient(p: vec3<f32>, h: f32) -> vec3<f32> {
    let k0 = TETRAHEDRON[0];
    let k1 = TETRAHEDRON[1];
    let k2 = TETRAHEDRON[2];
    let k3 = TETRAHEDRON[3];
    let sum = k0 * map(p + k0 * h) + k1 * map(p + k1 * h) + k2 * map(p + k2 * h) + k3 * map(p + k3 * h);
    return sum * (0.25 / h);
}

struct SurfacePoint {
    position: vec3<f32>,
    normal: vec3<f32>,
}

// The unit normal at p and p projected onto the surface (`project_to_surface`: one step of f
// on a distance field, projection_distance.wgsl; Newton steps on a bound, projection_bound.wgsl;
// codegen includes the scene's one). Where the gradient vanishes the normal faces the viewer.
// CPU twin: `raymarch::surface_point`.
fn surface_point(p: vec3<f32>, dir: vec3<f32>) -> SurfacePoint {
    let g = gradient(p, params.march.w);
    let len = length(g);
    var n = -dir;
    // len == len rejects NaN; the bound rejects infinity (WGSL has no isinf).
    if len > 0.0 && len == len && len < 3.0e38 {
        n = g / len;
    }
    return SurfacePoint(project_to_surface(p, n, len), n);
}

// The G-buffer holds f32 values as their bits in uint targets: exact, and renderable on every
// backend (GL and WebGPU cannot render to rgba32float). Read with `gbuffer_load` (common.wgsl).
struct GBuffer {
    // xyz: surface point; w: view depth, or -1 for a miss.
    @location(0) position_depth: vec4<u32>,
    // xyz: unit normal; w: 1 for a hit.
    @location(1) normal_hit: vec4<u32>,
}

// The first hit through `pixel`, as the G-buffer holds it: xyz the surface point and w its view
// depth (-1 for a miss), and the unit normal. The albedo is not in it: the shading takes
// `material` at the point, where it is read. CPU twin: `cpu::raymarch_pass`.
struct PrimaryHit {
    position_depth: vec4<f32>,
    normal: vec3<f32>,
}

fn primary_hit(pixel: vec2<u32>) -> PrimaryHit {
    let origin = params.camera_position.xyz;
    let dir = camera_ray(pixel);
    let t = raymarch(origin, dir);
    if t < 0.0 {
        return PrimaryHit(vec4<f32>(0.0, 0.0, 0.0, -1.0), vec3<f32>(0.0));
    }
    let s = surface_point(origin + dir * t, dir);
    // A hit's depth is at least 0 (a camera inside a solid hits at t = 0, and the projection
    // can move the point behind it); -1 marks a miss. CPU twin: the same clamp.
    let depth = max(dot(s.position - origin, params.camera_forward.xyz), 0.0);
    return PrimaryHit(vec4<f32>(s.position, depth), s.normal);
}

@fragment
fn fs_raymarch(@builtin(position) frag: vec4<f32>) -> GBuffer {
    load_scene_values();
    let hit = primary_hit(vec2<u32>(frag.xy));
    var out: GBuffer;
    out.position_depth = bitcast<vec4<u32>>(hit.position_depth);
    if hit.position_depth.w < 0.0 {
        out.normal_hit = vec4<u32>(0u);
        return out;
    }
    out.normal_hit = bitcast<vec4<u32>>(vec4<f32>(hit.normal, 1.0));
    return out;
}
