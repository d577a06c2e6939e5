// scenes/showcase.toml at time 0, written by hand the way a Shadertoy author would: one pass,
// the scene as literals, sphere tracing, a tetrahedral normal, a hard sun shadow, and either
// no AO, Quilez's 5-tap normal march, or the paper's volumetric AO with 8 Taylor pipes along
// the normal (central differences for ∂f/∂z). It is the bench's yardstick for the generated
// shaders (benches/handwritten.rs), not part of the renderer.
//
// The runner prepends `WIDTH`, `HEIGHT` and `AO_MODE` (0 none, 1 normal march, 2 volumetric).

struct VsOut {
    @builtin(position) position: vec4<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VsOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return VsOut(vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0));
}

fn sd_box(p: vec3<f32>, b: vec3<f32>) -> f32 {
    let q = abs(p) - b;
    return length(max(q, vec3<f32>(0.0))) + min(max(q.x, max(q.y, q.z)), 0.0);
}

fn sd_capsule(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, r: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = clamp(dot(pa, ba) / dot(ba, ba), 0.0, 1.0);
    return length(pa - ba * h) - r;
}

fn sd_capped_cone(p: vec3<f32>, h: f32, r1: f32, r2: f32) -> f32 {
    let q = vec2<f32>(length(p.xz), p.y);
    let k1 = vec2<f32>(r2, h);
    let k2 = vec2<f32>(r2 - r1, 2.0 * h);
    let ca = vec2<f32>(q.x - min(q.x, select(r2, r1, q.y < 0.0)), abs(q.y) - h);
    let cb = q - k1 + k2 * clamp(dot(k1 - q, k2) / dot(k2, k2), 0.0, 1.0);
    let s = select(1.0, -1.0, cb.x < 0.0 && ca.y < 0.0);
    return s * sqrt(min(dot(ca, ca), dot(cb, cb)));
}

fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = max(k - abs(a - b), 0.0) / k;
    return min(a, b) - h * h * k * 0.25;
}

fn plinth(p: vec3<f32>) -> f32 {
    let a = sd_box(p - vec3<f32>(0.0, 0.1, 0.0), vec3<f32>(1.38, 0.08, 1.38)) - 0.02;
    let b = sd_box(p - vec3<f32>(0.0, 0.3, 0.0), vec3<f32>(0.98, 0.08, 0.98)) - 0.02;
    return min(a, b);
}

fn torus(p: vec3<f32>) -> f32 {
    // Stood up: rotated 90° about x.
    let q = p - vec3<f32>(0.0, 1.09, 0.0);
    return length(vec2<f32>(length(q.xy) - 0.55, q.z)) - 0.14;
}

fn ball(p: vec3<f32>) -> f32 {
    return length(p - vec3<f32>(0.0, 0.62, 0.0)) - 0.22;
}

fn sculpture(p: vec3<f32>) -> f32 {
    let q = p - vec3<f32>(-0.75, 0.4, 0.7);
    let a = sd_capsule(q, vec3<f32>(0.0), vec3<f32>(0.0, 0.6, 0.0), 0.12);
    let b = sd_capsule(q, vec3<f32>(0.0, 0.6, 0.0), vec3<f32>(0.3, 0.9, 0.0), 0.09);
    return smin(smin(a, b, 0.2), length(q) - 0.2, 0.2);
}

fn vase(p: vec3<f32>) -> f32 {
    let cone = abs(sd_capped_cone(p - vec3<f32>(0.75, 0.75, -0.6), 0.45, 0.12, 0.32)) - 0.025;
    return max(cone, sd_box(p - vec3<f32>(0.75, 0.7, -0.6), vec3<f32>(0.5, 0.38, 0.5)));
}

fn columns(p: vec3<f32>) -> f32 {
    // Seven columns 0.9 apart along x.
    let x = p.x + 2.7;
    let q = vec3<f32>(x - 0.9 * clamp(floor(x / 0.9 + 0.5), 0.0, 6.0), p.y - 1.1, p.z + 2.4);
    let d = vec2<f32>(length(q.xz) - 0.16, abs(q.y) - 1.1);
    return min(max(d.x, d.y), 0.0) + length(max(d, vec2<f32>(0.0)));
}

fn lintel(p: vec3<f32>) -> f32 {
    return sd_box(p - vec3<f32>(0.0, 2.32, -2.4), vec3<f32>(3.0, 0.12, 0.3));
}

fn map(p: vec3<f32>) -> f32 {
    var d = p.y;
    d = min(d, plinth(p));
    d = min(d, torus(p));
    d = min(d, ball(p));
    d = min(d, sculpture(p));
    d = min(d, vase(p));
    d = min(d, min(columns(p), lintel(p)));
    return d;
}

fn albedo(p: vec3<f32>) -> vec3<f32> {
    var best = p.y;
    var c = vec3<f32>(0.72, 0.7, 0.66);
    let candidates = array<f32, 7>(plinth(p), torus(p), ball(p), sculpture(p), vase(p), columns(p), lintel(p));
    let colours = array<vec3<f32>, 7>(
        vec3<f32>(0.8, 0.78, 0.72),
        vec3<f32>(0.85, 0.45, 0.25),
        vec3<f32>(0.9, 0.9, 0.92),
        vec3<f32>(0.35, 0.55, 0.8),
        vec3<f32>(0.55, 0.75, 0.5),
        vec3<f32>(0.88, 0.86, 0.8),
        vec3<f32>(0.88, 0.86, 0.8),
    );
    for (var i = 0; i < 7; i++) {
        if candidates[i] < best {
            best = candidates[i];
            c = colours[i];
        }
    }
    return c;
}

const T_MAX: f32 = 200.0;
const STEPS: i32 = 200;
const TAN_HALF: f32 = 0.41421356;

fn normal_at(p: vec3<f32>) -> vec3<f32> {
    let e = vec2<f32>(1.0, -1.0) * 0.5773 * 0.0005;
    return normalize(e.xyy * map(p + e.xyy) + e.yyx * map(p + e.yyx) + e.yxy * map(p + e.yxy) + e.xxx * map(p + e.xxx));
}

fn shadow(x: vec3<f32>, l: vec3<f32>) -> f32 {
    var t = 0.0;
    for (var i = 0; i < 128; i++) {
        let d = map(x + l * t);
        if d < 1e-4 {
            return 0.0;
        }
        t += d;
        if t > 20.0 {
            break;
        }
    }
    return 1.0;
}

fn normal_march_ao(x: vec3<f32>, n: vec3<f32>) -> f32 {
    let unit = 0.9 / 0.13;
    var occ = 0.0;
    var w = 1.0;
    for (var i = 0; i < 5; i++) {
        let h = 0.01 + 0.12 * f32(i) / 4.0;
        occ += (h - map(x + n * (h * unit)) / unit) * w;
        w *= 0.95;
        if occ > 0.35 {
            break;
        }
    }
    return clamp(1.0 - 3.0 * occ, 0.0, 1.0);
}

// The 8 Poisson-disk points of the project's sample set for this scene (seeded, relaxed),
// pasted as a Shadertoy author pastes a table.
const DISK = array<vec2<f32>, 8>(
    vec2<f32>(-0.6337793, -0.31270903),
    vec2<f32>(-0.15440357, 0.6962096),
    vec2<f32>(0.72596157, -0.01923077),
    vec2<f32>(0.43846154, -0.56508875),
    vec2<f32>(-0.6400689, 0.30597016),
    vec2<f32>(0.017386723, -0.0026343518),
    vec2<f32>(0.45814478, 0.5418552),
    vec2<f32>(-0.1556213, -0.7023669),
);

fn volumetric_ao(x: vec3<f32>, n: vec3<f32>) -> f32 {
    let r = 0.45;
    let c = x + n * r;
    // Duff et al.'s orthonormal basis.
    let s = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    let t1 = vec3<f32>(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    let t2 = vec3<f32>(b, s + n.y * n.y * a, -n.y);
    var free = 0.0;
    var total = 0.0;
    for (var i = 0; i < 8; i++) {
        let d = DISK[i];
        let h = r * sqrt(max(1.0 - dot(d, d), 0.0));
        let q = c + (t1 * d.x + t2 * d.y) * r;
        let f = map(q);
        let e = 0.0009;
        let g = (map(q + n * e) - map(q - n * e)) / (2.0 * e);
        var open = select(0.0, 2.0 * h, f >= 0.0);
        if abs(g) >= 1e-3 {
            let z = clamp(-f / g, -h, h);
            open = select(h - z, z + h, g < 0.0);
        }
        free += open;
        total += 2.0 * h;
    }
    return clamp(free / total, 0.0, 1.0);
}

fn srgb(c: f32) -> f32 {
    let x = clamp(c, 0.0, 1.0);
    return select(1.055 * pow(x, 1.0 / 2.4) - 0.055, 12.92 * x, x <= 0.0031308);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let ro = vec3<f32>(3.8, 2.3, 5.2);
    let fw = normalize(vec3<f32>(0.0, 0.8, 0.0) - ro);
    let rt = normalize(cross(fw, vec3<f32>(0.0, 1.0, 0.0)));
    let up = cross(rt, fw);
    let sx = (2.0 * frag.x / WIDTH - 1.0) * (WIDTH / HEIGHT) * TAN_HALF;
    let sy = (1.0 - 2.0 * frag.y / HEIGHT) * TAN_HALF;
    let rd = normalize(fw + rt * sx + up * sy);
    let sky = vec3<f32>(0.5, 0.56, 0.7);
    let cone = 2.0 * TAN_HALF / HEIGHT;
    var t = 0.0;
    var hit = false;
    for (var i = 0; i < STEPS; i++) {
        let d = map(ro + rd * t);
        if d < max(6.6e-5, 0.5 * cone * t) {
            hit = true;
            break;
        }
        t += d;
        if t > T_MAX {
            break;
        }
    }
    var col = sky;
    if hit {
        let x = ro + rd * t;
        let n = normal_at(x);
        var ao = 1.0;
        if AO_MODE == 1u {
            ao = normal_march_ao(x, n);
        } else if AO_MODE == 2u {
            ao = volumetric_ao(x, n);
        }
        let l = normalize(vec3<f32>(0.55, 0.6, 0.35));
        let a = albedo(x);
        col = a * sky * ao;
        let diffuse = max(dot(n, l), 0.0);
        if diffuse > 0.0 {
            col += a * vec3<f32>(0.85, 0.68, 0.45) * diffuse * shadow(x + n * 2.6e-4, l);
        }
    }
    return vec4<f32>(srgb(col.x), srgb(col.y), srgb(col.z), 1.0);
}
