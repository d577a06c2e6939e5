//! The scene's reach (`contract::Reach`), where primary and hard shadow rays stop instead of at
//! t_max: no surface lies beyond it, by an f64 sphere trace that knows nothing of the reach,
//! and it saves the evaluations it is for.

use std::cell::Cell;

use glam::{DVec3, Vec3};
use sdf_vao::contract::StepPolicy;
use sdf_vao::cpu::raymarch::{ray_reach, raymarch};
use sdf_vao::scene::Scene;
use sdf_vao::sdf::Program;

/// A small xorshift generator: the test needs no statistics, only spread.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn direction(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.unit(), self.unit(), self.unit()) * 2.0 - 1.0;
            let len = v.length();
            if len > 0.1 && len <= 1.0 {
                return v / len;
            }
        }
    }
}

fn shipped_scenes() -> Vec<(String, Scene)> {
    let mut paths: Vec<_> = std::fs::read_dir("scenes")
        .expect("scenes/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let scene = sdf_vao::files::load_scene(&p).expect("a shipped scene parses");
            (p.display().to_string(), scene)
        })
        .collect()
}

/// The camera-relative scenes the renderers evaluate, animated ones at three times.
fn posed_scenes() -> Vec<(String, Scene)> {
    let mut out = Vec::new();
    for (name, scene) in shipped_scenes() {
        let times: &[f64] = if scene.is_animated() {
            &[0.0, 0.7, 2.3]
        } else {
            &[0.0]
        };
        for &t in times {
            out.push((
                format!("{name} at {t} s"),
                scene.at_time(t).camera_relative(),
            ));
        }
    }
    out
}

/// The first t at which a march from `origin` along `dir` with steps of the field and no reach
/// stops as a hit (f < `eps(t)`), in f64; `None` once past `t_max` or after 20 000 steps.
fn first_hit(
    f: &impl Fn(DVec3) -> f64,
    origin: DVec3,
    dir: DVec3,
    t_max: f64,
    eps: impl Fn(f64) -> f64,
) -> Option<f64> {
    let mut t = 0.0;
    for _ in 0..20_000 {
        if t > t_max {
            return None;
        }
        let d = f(origin + dir * t);
        if d < eps(t) {
            return Some(t);
        }
        t += d;
    }
    None
}

/// Along each of 1200 rays a scene, an f64 march with no reach finds every hit within the ray's
/// reach: stopping there cuts off no surface. The rays: primary rays from the camera (the hit
/// rule f < ε(t)); rays from points in the open around the objects; and shadow-like rays from
/// points just off the surfaces the camera sees, toward the sun or into the hemisphere of the
/// normal (the hard shadow's rule f < min_eps). The march steps by the field itself, a bound on the distance to
/// the surface (a distance where the field is exact), so it cannot step over one.
#[test]
fn no_surface_lies_beyond_a_rays_reach() {
    let mut with_reach = 0;
    let mut hits = 0;
    for (name, scene) in posed_scenes() {
        let policy = StepPolicy::for_scene(&scene);
        let Some(reach) = policy.reach else {
            eprintln!("{name}: no reach (marches to t_max)");
            continue;
        };
        with_reach += 1;
        let program = Program::new(&scene.objects);
        let f = |p: DVec3| program.distance(p);
        let t_max = f64::from(policy.t_max);
        let min_eps = f64::from(policy.min_eps);
        let primary = |t: f64| f64::from(policy.eps(t as f32));
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let centre = reach.center.as_dvec3();
        let radius = f64::from(reach.radius).max(1.0);
        for i in 0..1200 {
            let dir = rng.direction();
            let (origin, dir, hit) = match i % 3 {
                0 => (
                    DVec3::ZERO,
                    dir,
                    first_hit(&f, DVec3::ZERO, dir, t_max, primary),
                ),
                1 => {
                    let origin = loop {
                        let p = centre + rng.direction() * radius * rng.unit();
                        if f(p) > 10.0 * min_eps {
                            break p;
                        }
                    };
                    (origin, dir, first_hit(&f, origin, dir, t_max, primary))
                }
                _ => {
                    let Some(t) = first_hit(&f, DVec3::ZERO, dir, t_max, primary) else {
                        continue;
                    };
                    let p = dir * t;
                    let n = sdf_vao::sdf::gradient(&f, p, 1e-6).normalize();
                    // Toward the sun, as the hard shadow's rays go, or anywhere off the surface.
                    let out = match &scene.lighting.sun {
                        Some(sun) if i % 2 == 0 => sun.direction.get(),
                        _ => rng.direction(),
                    };
                    let out = if out.dot(n) < 0.0 { -out } else { out };
                    let origin = p + n * 8.0 * min_eps;
                    (origin, out, first_hit(&f, origin, out, t_max, |_| min_eps))
                }
            };
            let far = f64::from(ray_reach(origin.as_vec3(), dir.as_vec3(), &policy));
            if let Some(t) = hit {
                assert!(
                    t <= far,
                    "{name}: a hit at t = {t} past the reach {far} along {dir} from {origin}"
                );
                hits += 1;
            }
        }
    }
    eprintln!("{with_reach} posed scenes with a reach, {hits} hits checked");
    assert!(
        with_reach >= 10 && hits > 1000,
        "only {with_reach} posed scenes have a reach, {hits} hits"
    );
}

/// The field evaluations a pixel of the showcase takes, by phase, counted on the CPU mirror
/// (whose passes run the GPU's algorithms step for step), at 160×120: primary ray, normal and
/// projection, material, hard shadow, with and without the reach; and the AO pass of three
/// methods at n = 8. The reach changes no hit and no light, and saves primary and shadow
/// evaluations (a sky ray stops where it leaves the sphere, a sunlit floor's shadow ray too).
/// `cargo test --test reach -- --nocapture` prints the table of docs/performance.md.
#[test]
fn evaluations_per_pixel_by_phase() {
    let (w, h) = (160u32, 120u32);
    let scene = sdf_vao::files::load_scene(std::path::Path::new("scenes/showcase.toml"))
        .expect("the showcase parses");
    let mut scene = scene;
    scene.image = sdf_vao::scene::ImageSize::new(w, h).expect("a size");
    let relative = scene.camera_relative();
    let program = Program::new(&relative.objects);
    let evals = Cell::new(0u64);
    let f = |p: Vec3| {
        evals.set(evals.get() + 1);
        program.distance(p)
    };
    let counted = |phase: &mut u64, run: &mut dyn FnMut()| {
        let before = evals.get();
        run();
        *phase += evals.get() - before;
    };
    let sun = relative.lighting.sun.as_ref().expect("a sun");
    let with = StepPolicy::for_scene(&relative);
    assert!(with.reach.is_some(), "the showcase has a reach");
    let without = StepPolicy {
        reach: None,
        ..with
    };
    // Per phase: primary, normal and projection, material, shadow; and what each pixel got.
    let run = |policy: &StepPolicy| {
        let mut phases = [0u64; 4];
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let (o, dir) = sdf_vao::cpu::raymarch::camera_ray(&relative.camera, w, h, x, y);
                let mut hit = None;
                counted(&mut phases[0], &mut || hit = raymarch(&f, o, dir, policy));
                let light = hit.map(|t| {
                    let mut surface = (Vec3::ZERO, Vec3::ZERO);
                    counted(&mut phases[1], &mut || {
                        surface =
                            sdf_vao::cpu::raymarch::surface_point(&f, o + dir * t, dir, policy)
                    });
                    // material() walks the scene once more for the albedo.
                    phases[2] += 1;
                    let mut light = 0.0;
                    counted(&mut phases[3], &mut || {
                        light =
                            sdf_vao::cpu::raymarch::sun_light(&f, surface.0, surface.1, sun, policy)
                    });
                    light
                });
                out.push((hit, light));
            }
        }
        (out, phases)
    };
    let (cut, cut_phases) = run(&with);
    let (full, full_phases) = run(&without);
    let changed = cut.iter().zip(&full).filter(|(a, b)| a != b).count();
    assert_eq!(
        changed, 0,
        "the reach changed {changed} pixels' hits or light"
    );
    assert!(
        cut_phases[0] < full_phases[0] && cut_phases[3] < full_phases[3],
        "no evaluations saved: {cut_phases:?} against {full_phases:?}"
    );
    assert_eq!(
        cut_phases[1..3],
        full_phases[1..3],
        "normals and materials are the same work"
    );
    let pixels = f64::from(w * h);
    let per = |n: u64| format!("{:.1}", n as f64 / pixels);
    eprintln!("| phase | without the reach | with the reach |\n| --- | --- | --- |");
    for (i, phase) in [
        "primary ray",
        "normal and projection",
        "material",
        "hard shadow",
    ]
    .iter()
    .enumerate()
    {
        eprintln!(
            "| {phase} | {} | {} |",
            per(full_phases[i]),
            per(cut_phases[i])
        );
    }
    for method in ["volumetric", "containment", "normal_march"] {
        let mut s = scene.clone();
        s.ao.method = method.parse().expect("a method");
        s.ao.samples = sdf_vao::scene::SampleCount::new(8).expect("n");
        s.ao.denoise = Some(sdf_vao::contract::Denoise::None);
        let frame = sdf_vao::cpu::render(&s, &|_| {});
        let ao = frame.sdf_evals.expect("the CPU counts the AO pass");
        assert!(ao > 0, "{method}: no AO evaluations counted");
        eprintln!("| AO, {method} n = 8 | {} | {} |", per(ao), per(ao));
    }
}
