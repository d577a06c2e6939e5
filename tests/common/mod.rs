//! Helpers shared by the integration tests: analytic scenes and their exact values
//! (`../shared/notes/vao-math.md`, "Exact values for tests").
#![allow(dead_code)]

use std::f64::consts::PI;

use glam::{DVec3, Vec3};
use sdf_vao::contract::{AoMethod, AoParams, Axis, Normalization};
use sdf_vao::cpu::ao_at;
use sdf_vao::scene::Scene;

/// A scene with the given objects (TOML `[[object]]` tables) and `[ao]` radius.
pub fn scene(objects: &str, radius: f64) -> Scene {
    let text = format!(
        "[camera]\nposition = [0.0, 1.6, 3.5]\nlook_at = [0.0, 0.0, 0.0]\n\n[ao]\nradius = {radius}\n\n{objects}"
    );
    sdf_vao::scene::parse("test.toml", &text).expect("test scene is valid")
}

pub const FLOOR: &str = "[[object]]\ntype = \"plane\"\nnormal = [0.0, 1.0, 0.0]\n";

/// A ball of radius `rho` resting on the floor y = 0.
pub fn ball_on_floor(rho: f64, radius: f64) -> Scene {
    scene(
        &format!(
            "{FLOOR}\n[[object]]\ntype = \"sphere\"\ncenter = [0.0, {rho}, 0.0]\nradius = {rho}\n"
        ),
        radius,
    )
}

/// Floor y = 0 meeting a wall solid for x < 0.
pub fn wedge(radius: f64) -> Scene {
    scene(
        &format!("{FLOOR}\n[[object]]\ntype = \"plane\"\nnormal = [1.0, 0.0, 0.0]\n"),
        radius,
    )
}

/// A spherical cavity of radius `rho` centred at the origin, in solid rock.
pub fn cavity(rho: f64, radius: f64) -> Scene {
    scene(
        &format!(
            "[[object]]\ntype = \"difference\"\nchildren = [\n  {{ type = \"box\", half_extents = [50.0, 50.0, 50.0] }},\n  {{ type = \"sphere\", radius = {rho} }},\n]\n"
        ),
        radius,
    )
}

/// Volume of the lens where balls of radii `r` and `rho` with centres `d` apart overlap.
pub fn lens_volume(r: f64, rho: f64, d: f64) -> f64 {
    if d >= r + rho {
        0.0
    } else if d <= (r - rho).abs() {
        4.0 / 3.0 * PI * r.min(rho).powi(3)
    } else {
        PI * (r + rho - d).powi(2)
            * (d * d + 2.0 * d * rho - 3.0 * rho * rho + 2.0 * d * r + 6.0 * r * rho - 3.0 * r * r)
            / (12.0 * d)
    }
}

/// Exact V on the floor at distance `s` from the contact point of a ball of radius `rho`.
pub fn ball_exact(radius: f64, rho: f64, s: f64) -> f64 {
    let r = radius / 2.0;
    let d = (s * s + (rho - r).powi(2)).sqrt();
    1.0 - lens_volume(r, rho, d) / (4.0 / 3.0 * PI * r.powi(3))
}

/// Exact V on the floor at distance `s` from the wall.
pub fn wedge_exact(radius: f64, s: f64) -> f64 {
    let r = radius / 2.0;
    let cap = if s < r {
        PI * (r - s).powi(2) * (2.0 * r + s) / 3.0
    } else {
        0.0
    };
    1.0 - cap / (4.0 / 3.0 * PI * r.powi(3))
}

/// Exact V on the wall of a cavity of radius `rho`.
pub fn cavity_exact(radius: f64, rho: f64) -> f64 {
    let r = radius / 2.0;
    if r <= rho { 1.0 } else { (rho / r).powi(3) }
}

/// The AO of `method` at `x` with normal `n`, with the scene's settings and `samples`.
pub fn ao(scene: &Scene, method: AoMethod, x: DVec3, n: DVec3, samples: u32) -> f64 {
    ao_with(
        scene,
        method,
        x,
        n,
        samples,
        Normalization::Wis,
        Axis::Normal,
    )
}

pub fn ao_with(
    scene: &Scene,
    method: AoMethod,
    x: DVec3,
    n: DVec3,
    samples: u32,
    normalization: Normalization,
    axis: Axis,
) -> f64 {
    let mut settings = scene.ao.clone();
    settings.method = method;
    settings.samples =
        sdf_vao::scene::SampleCount::new(samples).expect("test sample count in range");
    settings.normalization = normalization;
    settings.axis = axis;
    // A point takes the sample set as it is, as the probe does.
    settings.decorrelation = Some(sdf_vao::contract::Decorrelation::None);
    let params = AoParams::of(&settings, &scene.objects);
    let view = (x - scene.camera.position).normalize().as_vec3();
    ao_at(
        scene,
        &params,
        x.as_vec3(),
        n.as_vec3(),
        view,
        sdf_vao::contract::Jitter::NONE,
    ) as f64
}

/// A dense regular grid of `side × side` cells over the unit disk, the cell centres inside it:
/// the pipe estimator with it has negligible sampling error.
pub fn dense_disk(side: usize) -> Vec<[f32; 2]> {
    let mut out = Vec::new();
    for j in 0..side {
        for i in 0..side {
            let x = -1.0 + (2.0 * i as f64 + 1.0) / side as f64;
            let y = -1.0 + (2.0 * j as f64 + 1.0) / side as f64;
            if x * x + y * y < 1.0 {
                out.push([x as f32, y as f32]);
            }
        }
    }
    out
}

pub fn vec3(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// Every scene in `scenes/`, by file name, sorted.
pub fn shipped_scenes() -> Vec<(String, Scene)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).expect("scenes/") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "toml") {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            let scene = sdf_vao::files::load_scene(&p)
                .unwrap_or_else(|e| panic!("shipped scenes are valid: {e}"));
            out.push((name, scene));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// One shipped scene by file name.
pub fn shipped(name: &str) -> Scene {
    shipped_scenes()
        .into_iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no scene {name}"))
        .1
}

/// A renderer for each wgpu backend CI tests (Vulkan, GL) that has an adapter. With
/// `SDF_VAO_REQUIRE_GPU=1` a missing adapter fails; otherwise the skip is counted, and the
/// binary says at exit how many tests it skipped ([`skips`]).
pub fn gpu_renderers(what: &str) -> Vec<(&'static str, sdf_vao::gpu::GpuRenderer)> {
    let require = std::env::var("SDF_VAO_REQUIRE_GPU").is_ok_and(|v| v == "1");
    let mut out = Vec::new();
    for (name, backends) in [
        ("vulkan", wgpu::Backends::VULKAN),
        ("gl", wgpu::Backends::GL),
    ] {
        match pollster::block_on(sdf_vao::gpu::GpuContext::new(backends)) {
            Ok(ctx) => out.push((name, sdf_vao::gpu::GpuRenderer::new(ctx))),
            Err(e) if require => {
                panic!("SDF_VAO_REQUIRE_GPU=1 but the {name} backend has no adapter: {e}")
            }
            Err(e) => skips::record(&format!("needing a GPU on {name}"), what, &e.to_string()),
        }
    }
    out
}

/// The tests a binary skipped for want of a GPU adapter or a display. A run without them
/// passes, so it says so loudly: one line on stderr when the test binary exits, with how many
/// tests each missing thing left out and why.
pub mod skips {
    use std::collections::BTreeMap;
    use std::sync::Mutex;

    /// Per kind ("needing a GPU on gl"): the reason, and the tests skipped.
    static SKIPPED: Mutex<BTreeMap<String, (String, Vec<String>)>> = Mutex::new(BTreeMap::new());

    /// Counts test `what` as skipped for `kind`, because of `why`.
    pub fn record(kind: &str, what: &str, why: &str) {
        let mut skipped = SKIPPED.lock().unwrap_or_else(|e| e.into_inner());
        if skipped.is_empty() {
            // SAFETY: `libc::atexit` is the C library's, and has no Rust-safe wrapper; it is
            // given an `extern "C"` function that takes nothing, returns nothing, does not
            // unwind (it only formats and writes to stderr, ignoring errors) and reads only this
            // module's static, which outlives the process's exit.
            unsafe {
                libc::atexit(report);
            }
        }
        let entry = skipped
            .entry(kind.to_string())
            .or_insert_with(|| (why.to_string(), Vec::new()));
        if !entry.1.iter().any(|w| w == what) {
            entry.1.push(what.to_string());
        }
    }

    /// The summary line, at exit.
    extern "C" fn report() {
        use std::io::Write as _;
        let skipped = SKIPPED.lock().unwrap_or_else(|e| e.into_inner());
        let parts: Vec<String> = skipped
            .iter()
            .map(|(kind, (why, tests))| {
                let noun = if tests.len() == 1 { "test" } else { "tests" };
                format!("{} {noun} {kind} ({why})", tests.len())
            })
            .collect();
        let binary = std::env::args()
            .next()
            .and_then(|a| {
                std::path::Path::new(&a)
                    .file_name()
                    .map(|f| f.to_string_lossy().into_owned())
            })
            // Cargo names a test binary `<target>-<hash>`.
            .map(|f| {
                f.rsplit_once('-')
                    .map_or(f.clone(), |(name, _)| name.to_string())
            })
            .unwrap_or_default();
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED in {binary}: {}. SDF_VAO_REQUIRE_GPU=1 and SDF_VAO_REQUIRE_DISPLAY=1 make a skip a failure.",
            parts.join("; ")
        );
    }
}

/// Runs the `sdf-vao` binary in the crate's directory with `args` and extra environment.
pub fn run_cli(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_sdf-vao"));
    c.current_dir(env!("CARGO_MANIFEST_DIR")).args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("the sdf-vao binary runs")
}

/// A fresh, empty temporary directory for one test.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("sdf-vao-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The known answers for thin and floating occluders (docs/thin-occluders.md), derived here
/// independently of the renderer: analytic occluders, each column of the tangent sphere
/// parallel to N cut by them in closed form, and the columns summed over the disk.
pub mod columns {
    use std::f64::consts::PI;

    /// An occluder over the floor y = 0, in the frame of the shaded point: x at the origin,
    /// N = +y. Each gives, in closed form, the solid part of the vertical line at (X, Z).
    #[derive(Clone, Copy, Debug)]
    pub enum Occluder {
        /// A ball.
        Ball { center: [f64; 3], radius: f64 },
        /// A horizontal slab, solid for `y` in `[bottom, top]`, unbounded across.
        Slab { bottom: f64, top: f64 },
        /// A wall solid where the coordinate `axis` (0: x, 2: z) is below `at`.
        Wall { axis: usize, at: f64 },
        /// A box of half extents `half` about `center`, turned by `tilt` degrees about z.
        Box {
            center: [f64; 3],
            half: [f64; 3],
            tilt: f64,
        },
        /// A hollow ball: solid between the radii `inner` and `outer` about `center`.
        Shell {
            center: [f64; 3],
            inner: f64,
            outer: f64,
        },
    }

    impl Occluder {
        /// Pushes the solid intervals of the vertical line through (X, Z) onto `out`.
        fn solid(&self, x: f64, z: f64, out: &mut Vec<(f64, f64)>) {
            // The half chord of a ball of radius `rho` about (c_x, c_z) at the line.
            let half_chord = |c: [f64; 3], rho: f64| {
                let d2 = (x - c[0]).powi(2) + (z - c[2]).powi(2);
                (d2 < rho * rho).then(|| (rho * rho - d2).sqrt())
            };
            match *self {
                Occluder::Ball { center: c, radius } => {
                    if let Some(half) = half_chord(c, radius) {
                        out.push((c[1] - half, c[1] + half));
                    }
                }
                Occluder::Slab { bottom, top } => out.push((bottom, top)),
                Occluder::Wall { axis, at } => {
                    if (if axis == 0 { x } else { z }) < at {
                        out.push((f64::NEG_INFINITY, f64::INFINITY));
                    }
                }
                Occluder::Box { center, half, tilt } => {
                    // The box's local coordinates along the line, each a y + b: with the turn
                    // R_z(θ), local = Rᵀ (p − c) = (cos θ v_x + sin θ v_y, −sin θ v_x + cos θ v_y, v_z).
                    let (sin, cos) = tilt.to_radians().sin_cos();
                    let (vx, vz) = (x - center[0], z - center[2]);
                    let axes = [
                        (sin, cos * vx - sin * center[1]),
                        (cos, -sin * vx - cos * center[1]),
                        (0.0, vz),
                    ];
                    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                    for ((a, b), h) in axes.into_iter().zip(half) {
                        if a.abs() < 1e-12 {
                            if b.abs() > h {
                                return;
                            }
                        } else {
                            let (t0, t1) = ((-h - b) / a, (h - b) / a);
                            lo = lo.max(t0.min(t1));
                            hi = hi.min(t0.max(t1));
                        }
                    }
                    if lo < hi {
                        out.push((lo, hi));
                    }
                }
                Occluder::Shell {
                    center: c,
                    inner,
                    outer,
                } => match (half_chord(c, outer), half_chord(c, inner)) {
                    (Some(o), Some(i)) => {
                        out.push((c[1] - o, c[1] - i));
                        out.push((c[1] + i, c[1] + o));
                    }
                    (Some(o), None) => out.push((c[1] - o, c[1] + o)),
                    _ => {}
                },
            }
        }
    }

    /// The free and first-hit length of the chord `[lo, hi]` of the line through (X, Z).
    fn column(occluders: &[Occluder], x: f64, z: f64, lo: f64, hi: f64) -> (f64, f64) {
        let mut all = Vec::new();
        for o in occluders {
            o.solid(x, z, &mut all);
        }
        let mut solid: Vec<(f64, f64)> = all
            .into_iter()
            .map(|(a, b)| (a.max(lo), b.min(hi)))
            .filter(|(a, b)| b > a)
            .collect();
        solid.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The free runs between the merged solid intervals.
        let mut runs = Vec::new();
        let mut at = lo;
        for (a, b) in solid {
            if a > at {
                runs.push(a - at);
            }
            at = at.max(b);
        }
        if hi > at {
            runs.push(hi - at);
        }
        (runs.iter().sum(), runs.first().copied().unwrap_or(0.0))
    }

    /// (volume V of Eq. 6, first-hit V) at the origin on the floor, normal up, for radius R:
    /// the chords of an `m × m` equal-area polar grid of S's disk (m² columns).
    pub fn known_answers(occluders: &[Occluder], radius: f64, m: usize) -> (f64, f64) {
        let r = radius / 2.0;
        let (mut volume, mut first, mut total) = (0.0, 0.0, 0.0);
        for j in 0..m {
            let rho = r * ((j as f64 + 0.5) / m as f64).sqrt();
            let h = (r * r - rho * rho).sqrt();
            for k in 0..m {
                let phi = 2.0 * PI * (k as f64 + 0.5) / m as f64;
                let (v, f) = column(occluders, rho * phi.cos(), rho * phi.sin(), r - h, r + h);
                volume += v;
                first += f;
                total += 2.0 * h;
            }
        }
        (volume / total, first / total)
    }

    /// vol(S) for the tangent sphere of radius r.
    pub fn ball_volume(r: f64) -> f64 {
        4.0 / 3.0 * PI * r.powi(3)
    }

    /// The cap of a ball of radius r beyond a plane at signed distance s from its centre: all
    /// of it for s ≤ −r, none for s ≥ r.
    pub fn cap(r: f64, s: f64) -> f64 {
        let s = s.clamp(-r, r);
        PI * (r - s).powi(2) * (2.0 * r + s) / 3.0
    }

    /// Eq. 6 under a slab solid for y in [a, b] (0 ≤ a < b): the part of S in it is the
    /// difference of two caps.
    pub fn slab_volume(radius: f64, a: f64, b: f64) -> f64 {
        let r = radius / 2.0;
        1.0 - (cap(r, a - r) - cap(r, b - r)) / ball_volume(r)
    }

    /// First hit under a slab whose lower face is at height a ≥ R/2 (so that every chord starts
    /// below it): everything above it is hidden, one cap. In k = a / R this is 3k² − 2k³.
    pub fn slab_first_hit(radius: f64, a: f64) -> f64 {
        let r = radius / 2.0;
        1.0 - cap(r, a - r) / ball_volume(r)
    }

    /// Ray-traced obscurance with the cubic membership under a horizontal plane at height a,
    /// O = (1/π) ∫ min(1, (a / (R cos θ))³) cos θ dω, in closed form: with k = a / R ≤ 1 and
    /// u = cos θ, O = 2 ∫₀¹ min(1, k³/u³) u du = k² + 2k²(1 − k) = 3k² − 2k³.
    pub fn slab_obscurance_cubic(radius: f64, a: f64) -> f64 {
        let k = (a / radius).min(1.0);
        3.0 * k * k - 2.0 * k * k * k
    }

    /// First hit under a ball of radius ρ floating on S's axis at height c, above S's centre
    /// (c > r): hidden is the part of S in the columns the ball covers, above the ball's lower
    /// face z_b(w) = c − √(ρ² − w²), up to S's upper face z_t(w) = r + √(r² − w²). The columns
    /// reach out to w*: the circle where the spheres cross when it lies on the ball's lower half
    /// (at height y0 above S's centre, below the ball's centre), else the ball's silhouette ρ:
    /// hidden = ∫₀^w* 2πw (z_t − z_b) dw
    ///        = π w*² (r − c) + (2π/3)(r³ − (r² − w*²)^{3/2}) + (2π/3)(ρ³ − (ρ² − w*²)^{3/2}).
    pub fn floating_ball_first_hit(radius: f64, rho: f64, c: f64) -> f64 {
        let r = radius / 2.0;
        let d = c - r;
        // The spheres' circle of intersection: at height r + y0 above S's centre, radius w.
        let y0 = (d * d + r * r - rho * rho) / (2.0 * d);
        let w_star = if y0 < d && y0 < r {
            (r * r - y0 * y0).sqrt()
        } else {
            rho
        };
        let hidden = PI * w_star * w_star * (r - c)
            + 2.0 * PI / 3.0 * (r.powi(3) - (r * r - w_star * w_star).powf(1.5))
            + 2.0 * PI / 3.0 * (rho.powi(3) - (rho * rho - w_star * w_star).max(0.0).powf(1.5));
        1.0 - hidden / ball_volume(r)
    }
}
