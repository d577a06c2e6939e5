// What the pipe estimators share (Eqs. 7-8): the implicit-surface VAO and the z-buffer VAO.
// CPU twin: `src/cpu/pipes.rs`.

// The free length of the chord [-h, h] when the surface crosses it at z_star, and the pipe
// enters the solid going up (g < 0) or down (g > 0) the axis.
fn free_length_beyond(z_star: f32, g: f32, h: f32) -> f32 {
    let z = clamp(z_star, -h, h);
    return select(h - z, z + h, g < 0.0);
}

// Pipe i of the tangent sphere (centre c, radius r, frame perpendicular to the axis): its
// centre q, through the pixel's disk point i (disk_point, samples_*.wgsl), and its chord's half
// length h. CPU twin: `pipes::pipe_at`.
struct Pipe {
    q: vec3<f32>,
    h: f32,
}

fn pipe_at(i: u32, jitter: Jitter, c: vec3<f32>, frame: array<vec3<f32>, 2>, r: f32) -> Pipe {
    let p = disk_point(i, jitter);
    let h = r * sqrt(max(1.0 - p.x * p.x - p.y * p.y, 0.0));
    return Pipe(c + (frame[0] * p.x + frame[1] * p.y) * r, h);
}

// |a . up| at or above this: a pipe runs along a height field's up axis (or a relief's base
// normal) and its crossing is read from the heights. CPU twin: `ao_heightfield::UP_PARALLEL`.
const UP_PARALLEL: f32 = 0.9999;

// The free part (lo, hi) of the chord [-h, h] when the surface crosses it at z_star: below the
// crossing for g < 0, above it for g > 0.
fn interval_beyond(z_star: f32, g: f32, h: f32) -> vec2<f32> {
    let z = clamp(z_star, -h, h);
    return select(vec2<f32>(z, h), vec2<f32>(-h, z), g < 0.0);
}

// The free part of the chord under the linear model f + z g (Eq. 7); a pipe parallel to the
// surface is all free or all solid by the sign of f. An empty part has lo = hi.
fn pipe_free_interval(f: f32, g: f32, h: f32) -> vec2<f32> {
    if abs(g) < params.parallel_eps {
        return select(vec2<f32>(h, h), vec2<f32>(-h, h), f >= 0.0);
    }
    return interval_beyond(-f / g, g, h);
}

// V from the summed free lengths and chord lengths of n pipes: WIS or Eq. 8 (params.normalization),
// clamped to [0, 1].
fn pipe_openness(free: f32, chords: f32, n: u32) -> f32 {
    var v = 1.0;
    if params.normalization == NORMALIZATION_WIS {
        if chords > 0.0 {
            v = free / chords;
        }
    } else {
        // No pipe (the target-error mode's certified-open sphere) is open.
        v = select(1.0, 3.0 * free / (2.0 * params.radius * f32(n)), n > 0u);
    }
    return clamp(v, 0.0, 1.0);
}

// The free part of the piece [lo, hi] under the linear model f + g (t - m) of Eq. 7 around its
// centre m: up to z* = m - f/g where the walk enters the solid (g < 0), from it where it leaves
// (g > 0), all or nothing by the sign of f where the piece runs parallel.
// CPU twin: `pipes::linear_piece`.
fn linear_piece(f: f32, g: f32, m: f32, lo: f32, hi: f32) -> vec2<f32> {
    if abs(g) < params.parallel_eps {
        return select(vec2<f32>(hi, hi), vec2<f32>(lo, hi), f >= 0.0);
    }
    let z = clamp(m - f / g, lo, hi);
    return select(vec2<f32>(z, hi), vec2<f32>(lo, z), g < 0.0);
}

// The share of the tangent sphere outside the free ball of radius clearance r about its centre
// (f is 1-Lipschitz), where pipes that all came out open may have missed an occluder.
// CPU twin: `pipes::unseen_share`.
fn unseen_share(clearance: f32) -> f32 {
    let c = clamp(clearance, 0.0, 1.0);
    return 1.0 - c * c * c;
}
