// The ground truth of volumetric AO in f32, for the scene's definition of a chord's free length:
// the viewer's reference. CPU twin (f64): `src/cpu/ao_exact.rs`. V(x) = vol(S ∩ {f ≥ 0}) / vol(S)
// (Eq. 6) or the first-hit fraction for the tangent sphere S, by chords parallel to N through the
// cells of an equal-area polar grid of the disk across S, each walked up from the tangent plane,
// marching |f| and bisecting each sign change. Needs: map(p), chord.wgsl and chord_*.wgsl.
//
// Where it differs from the twin, and why: llvmpipe caps a loop at 65535 iterations over a
// 4x4 block (docs/numerics.md), so the grid is at most GPU_EXACT_MAX_CHORDS² (codegen) chords,
// a chord at most EXACT_MAX_STEPS steps, and a bisection a fixed EXACT_BISECTIONS halvings (the
// twin's tolerance of 1e-7 R is below f32's resolution of z). A chord also steps at least a
// 32nd of its length, where the twin steps at least 1e-4 R: a sheet thinner than that step,
// within that distance of the chord, can be stepped over (docs/numerics.md). The twin also takes
// two shortcuts that give the same answer for fewer evaluations: the free ball about the
// sphere's centre (no chord where it holds the sphere, and no step inside it), and secant steps
// in place of halvings to narrow a sign change.

const EXACT_MAX_STEPS: u32 = 64u;
const EXACT_BISECTIONS: u32 = 16u;
// A chord's steps are at least its length over this, so that a chord that runs beside a wall
// (|f| small all along it) still ends within EXACT_MAX_STEPS.
const EXACT_MIN_STEPS_PER_CHORD: f32 = 32.0;

// The sign change of f along q + a z in [lo, hi], where f(q + a lo) >= 0 is `open_at_lo`.
fn exact_bisect(q: vec3<f32>, a: vec3<f32>, lo_in: f32, hi_in: f32, open_at_lo: bool) -> f32 {
    var lo = lo_in;
    var hi = hi_in;
    for (var i = 0u; i < EXACT_BISECTIONS; i++) {
        let mid = 0.5 * (lo + hi);
        if (map(q + a * mid) >= 0.0) == open_at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

// The length of {z in [-h, h] : f(q + a z) >= 0}, or of its first run (first hit).
fn chord_free_length(q: vec3<f32>, a: vec3<f32>, h: f32, min_step: f32) -> f32 {
    var chord = chord_new(vec2<f32>(-h, h), h);
    var z = -h;
    var fz = map(q + a * z);
    for (var i = 0u; i < EXACT_MAX_STEPS; i++) {
        if z >= h || chord.done {
            break;
        }
        let z1 = min(z + max(abs(fz), min_step), h);
        let f1 = map(q + a * z1);
        let open_before = fz >= 0.0;
        if open_before == (f1 >= 0.0) {
            chord_piece(&chord, z1, select(z1, z, open_before), z1);
        } else {
            let root = exact_bisect(q, a, z, z1, open_before);
            if open_before {
                chord_piece(&chord, z1, z, root);
            } else {
                chord_piece(&chord, z1, root, z1);
            }
        }
        z = z1;
        fz = f1;
    }
    return chord.free;
}

fn ao_exact(x: vec3<f32>, normal: vec3<f32>) -> f32 {
    let radius = params.radius;
    let r = 0.5 * radius;
    let centre = x + normal * r;
    let frame = tangent_frame(normal);
    let m = u32(params.chords);
    var free = 0.0;
    var total = 0.0;
    for (var j = 0u; j < m; j++) {
        let rho = sqrt((f32(j) + 0.5) / f32(m));
        let h = r * sqrt(1.0 - rho * rho);
        for (var k = 0u; k < m; k++) {
            let phi = 6.2831853 * (f32(k) + 0.5) / f32(m);
            let q = centre + (frame[0] * cos(phi) + frame[1] * sin(phi)) * (r * rho);
            free += chord_free_length(q, normal, h, max(1e-4 * radius, 2.0 * h / EXACT_MIN_STEPS_PER_CHORD));
            total += 2.0 * h;
        }
    }
    return clamp(free / total, 0.0, 1.0);
}
