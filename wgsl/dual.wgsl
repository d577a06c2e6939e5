// Forward-mode dual numbers for the analytic ∂f/∂z of the volumetric estimator: a scalar is
// vec2(value, derivative along the pipe axis), a point is Dual3. Ties and kinks pick the same
// branch as the CPU twin, `src/dual.rs`: min keeps its first argument on a tie, max too, abs
// and sqrt have derivative 0 at 0 from the left and at 0.

struct Dual3 {
    v: vec3<f32>,
    d: vec3<f32>,
}

fn d_const(x: f32) -> vec2<f32> {
    return vec2<f32>(x, 0.0);
}

fn d_mul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(a.x * b.x, a.x * b.y + a.y * b.x);
}

fn d_div(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(a.x / b.x, (a.y * b.x - a.x * b.y) / (b.x * b.x));
}

fn d_sqrt(a: vec2<f32>) -> vec2<f32> {
    let s = sqrt(a.x);
    return vec2<f32>(s, select(0.0, 0.5 * a.y / s, s > 0.0));
}

fn d_abs(a: vec2<f32>) -> vec2<f32> {
    return select(a, -a, a.x < 0.0);
}

fn d_min(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return select(b, a, a.x <= b.x);
}

fn d_max(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return select(b, a, a.x >= b.x);
}

fn d_clamp(a: vec2<f32>, lo: f32, hi: f32) -> vec2<f32> {
    return d_min(d_max(a, d_const(lo)), d_const(hi));
}

fn d_len2(x: vec2<f32>, y: vec2<f32>) -> vec2<f32> {
    return d_sqrt(d_mul(x, x) + d_mul(y, y));
}

fn d3_x(p: Dual3) -> vec2<f32> {
    return vec2<f32>(p.v.x, p.d.x);
}

fn d3_y(p: Dual3) -> vec2<f32> {
    return vec2<f32>(p.v.y, p.d.y);
}

fn d3_z(p: Dual3) -> vec2<f32> {
    return vec2<f32>(p.v.z, p.d.z);
}

fn d3_sub(p: Dual3, c: vec3<f32>) -> Dual3 {
    return Dual3(p.v - c, p.d);
}

fn d3_scale(p: Dual3, s: f32) -> Dual3 {
    return Dual3(p.v * s, p.d * s);
}

// The rows r0, r1, r2 of a rotation applied to p.
fn d3_rotate(p: Dual3, r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>) -> Dual3 {
    return Dual3(
        vec3<f32>(dot(r0, p.v), dot(r1, p.v), dot(r2, p.v)),
        vec3<f32>(dot(r0, p.d), dot(r1, p.d), dot(r2, p.d)),
    );
}

fn d3_dot(p: Dual3, c: vec3<f32>) -> vec2<f32> {
    return vec2<f32>(dot(p.v, c), dot(p.d, c));
}

fn d3_length(p: Dual3) -> vec2<f32> {
    return d_sqrt(vec2<f32>(dot(p.v, p.v), 2.0 * dot(p.v, p.d)));
}

fn d3_abs(p: Dual3) -> Dual3 {
    let s = select(vec3<f32>(1.0), vec3<f32>(-1.0), p.v < vec3<f32>(0.0));
    return Dual3(p.v * s, p.d * s);
}

fn d3_max0(p: Dual3) -> Dual3 {
    let keep = p.v >= vec3<f32>(0.0);
    return Dual3(select(vec3<f32>(0.0), p.v, keep), select(vec3<f32>(0.0), p.d, keep));
}
