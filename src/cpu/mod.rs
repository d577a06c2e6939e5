//! The CPU renderer: sphere tracing, every AO estimator and shading, parallel over tiles.
//!
//! The f32 stages (`raymarch`, `ao_volumetric`, `ao_containment`, `interleave`, `shade`) mirror
//! the GPU shaders of the same names in `wgsl/`; `ao_raytraced` and `ao_exact` are f64 ground
//! truths. Passes: raymarch + AO into a G-buffer → optional interleaving filter → shading.

pub(crate) mod ao_containment;
pub(crate) mod ao_crytek;
pub(crate) mod ao_exact;
pub(crate) mod ao_heightfield;
pub(crate) mod ao_normal_march;
pub(crate) mod ao_raytraced;
pub(crate) mod ao_relief;
pub(crate) mod ao_texel;
pub(crate) mod ao_volumetric;
pub(crate) mod ao_zbuffer;
pub(crate) mod chord;
pub(crate) mod decorrelate;
pub(crate) mod denoise;
pub(crate) mod depth_buffer;
mod fields;
pub(crate) mod interleave;
pub(crate) mod packets;
pub(crate) mod pipe_models;
pub(crate) mod pipes;
pub mod raymarch;
pub mod shade;

use glam::Vec3;
use rayon::prelude::*;

use crate::contract::{AoMethod, AoParams, Axis, Jitter};
use crate::frame::Frame;
use crate::scene::Scene;
use crate::sdf::{Program, Vector};
use ao_texel::AoTexel;
use decorrelate::PixelSamples;

use crate::contract::StepPolicy;
pub use ao_containment::ao_containment;
pub use ao_crytek::ao_crytek;
pub use ao_exact::ao_exact;
pub use ao_normal_march::ao_normal_march;
pub use ao_raytraced::ao_raytraced;
use ao_volumetric::PIPE_LANES;
pub use ao_volumetric::{
    PipeSet, VolumetricAo, ao_volumetric, ao_volumetric_bent, ao_volumetric_pipes, pipe_free_length,
};
pub use ao_zbuffer::ao_zbuffer;
pub use depth_buffer::DepthBuffer;
pub use fields::{Compilations, Fields, NO_SURFACE, Occluders};

/// Side of the square tiles that rayon renders in parallel.
const TILE_SIDE: u32 = 16;

/// The AO of one method at surface point `x` with unit normal `normal`, seen along `view`.
/// `jitter` turns and shifts the sample set (a pixel's decorrelation); `exact` ignores it. Only
/// the [`AoMethod::POINTWISE`] methods have a value here; the screen-space ones give 1.
pub fn ao_at(
    scene: &Scene,
    params: &AoParams,
    x: Vec3,
    normal: Vec3,
    view: Vec3,
    jitter: Jitter,
) -> f32 {
    let program = Program::new(&scene.objects);
    let occluders = Occluders::split(&scene.objects, params.relief_occlusion);
    let fields = Fields::new(&program, &occluders, None);
    ao_at_with(&fields, params, x, normal, view, jitter)
}

/// [`ao_at`] on given distance functions.
pub fn ao_at_with(
    fields: &Fields,
    params: &AoParams,
    x: Vec3,
    normal: Vec3,
    view: Vec3,
    jitter: Jitter,
) -> f32 {
    ao_and_bent_normal_at(fields, params, x, normal, view, jitter).0
}

/// [`ao_at_with`] and the bent normal, the average open direction: the volumetric estimator's
/// (`ao_volumetric_bent`), the surface normal for the other methods.
pub fn ao_and_bent_normal_at(
    fields: &Fields,
    params: &AoParams,
    x: Vec3,
    normal: Vec3,
    view: Vec3,
    jitter: Jitter,
) -> (f32, Vec3) {
    let f32_field = |p: Vec3| fields.f32(p);
    let ao = match params.method {
        AoMethod::Volumetric => {
            let v = volumetric_at(fields, params, x, normal, view, jitter);
            if params.debug_pipes {
                return (v.pipes_taken as f32 / params.samples.len() as f32, normal);
            }
            return (v.openness, v.bent);
        }
        AoMethod::Containment => {
            ao_containment(&f32_field, x, normal, &PixelSamples::new(params, jitter))
        }
        AoMethod::Raytraced => {
            let radius = params.radius as f64;
            let reach =
                params.membership.max_distance(radius) + ao_raytraced::origin_offset(radius);
            let near = fields.within(x, reach as f32, None);
            let (ao, evaluations) = ao_raytraced::ao_raytraced_lanes(
                &|p| near.distance(p),
                &|p| near.distance(p),
                x.to_dvec3(),
                normal.to_dvec3().normalize(),
                radius,
                params.membership,
                &decorrelate::PixelRays::new(params, jitter),
            );
            near.count(evaluations);
            ao as f32
        }
        AoMethod::Exact => {
            // The chords lie in the tangent sphere. They are short marches: bounding each
            // object along them (packets::Union) cost more than it saved (16.6 s against
            // 15.0 s, table at 160×120).
            let r = 0.5 * params.radius;
            let near = fields.within(x + normal * r, r, None);
            let field = |p| near.distance(p);
            let (ao, evaluations) = ao_exact::ao_exact_lanes(
                &field,
                x.to_dvec3(),
                normal.to_dvec3().normalize(),
                params.radius as f64,
                params.chords,
                params.free_length,
            );
            near.count(evaluations);
            ao as f32
        }
        AoMethod::NormalMarch => ao_normal_march(&f32_field, x, normal, params.radius),
        // A screen-space method reads a whole frame's depth buffer and has no value at an
        // isolated point: `render` computes it in its AO pass. Here nothing occludes.
        AoMethod::Crytek | AoMethod::ZBuffer | AoMethod::None => 1.0,
    };
    (ao, normal)
}

/// The volumetric estimator at `x`, with the pipes it took and its error estimate: the scene's
/// implicit part stepped by the pipe model, its height fields and the shaded object's relief as
/// the other factors.
pub fn volumetric_at(
    fields: &Fields,
    params: &AoParams,
    x: Vec3,
    normal: Vec3,
    view: Vec3,
    jitter: Jitter,
) -> VolumetricAo {
    let axis = match params.axis {
        Axis::Normal => normal,
        Axis::View => view,
        Axis::Up => Vec3::Y,
    };
    let step = params
        .derivative_step
        .max(params.derivative_step_per_distance * x.length());
    let relief = fields.relief_at(x, step);
    let own = relief.as_ref().map(|r| r.index);
    let r = 0.5 * params.radius;
    // Every model but Newton's evaluates on the chords, in the tangent sphere, and a difference
    // up to its step beyond; Newton's steps may leave it.
    let newton = params.pipe_model == crate::contract::PipeModel::Taylor && params.newton_steps > 0;
    let fields = &if newton {
        fields.clone()
    } else {
        let farthest = x.length() + params.radius;
        let step = params
            .derivative_step
            .max(params.derivative_step_per_distance * farthest);
        fields.within(x + normal * r, r + step, own)
    };
    let implicit = |p: Vec3| fields.implicit_f32(p, own);
    let dual = |p: Vec3, a: Vec3| fields.implicit_dual(p, a, own);
    let others = |q: Vec3, a: Vec3, h: f32, delta: f32| {
        let (mut lo, mut hi) = if fields.has_height_fields() {
            fields.height_fields_free(q, a, h, delta)
        } else {
            (-h, h)
        };
        if let Some(r) = &relief {
            let (l, u) = fields.relief_free(r, q, a, h, delta);
            lo = lo.max(l);
            hi = hi.min(u);
        }
        (lo, hi)
    };
    let mut pipes = PipeSet::for_pixel(params, jitter);
    pipes.unseen = crate::cpu::pipes::unseen_share(fields.f32(x + normal * r) / r);
    pipes.analytic = Some(&dual);
    let dual_lanes =
        |p: crate::lanes::LanesVec<crate::dual::Dual, PIPE_LANES>| fields.implicit_lanes(p, own);
    let count = |n: u64| fields.count(n);
    pipes.analytic_lanes = Some(ao_volumetric::PacketSlope {
        eval: &dual_lanes,
        count: &count,
    });
    if fields.has_height_fields() || relief.is_some() {
        pipes.other_factors = Some(&others);
    }
    ao_volumetric_pipes(&implicit, x, normal, axis, params.radius, &pipes)
}

/// The AO of `params.method` at each point, in camera-relative coordinates as the renderer
/// evaluates it: the CPU twin of the GPU's `fs_ao_points`.
pub fn ao_at_points(
    scene: &Scene,
    params: &AoParams,
    points: &[crate::contract::AoPoint],
) -> Vec<f32> {
    let origin = scene.camera.position;
    let local = scene.camera_relative();
    // Split once for all the points, not once a point.
    let program = Program::new(&local.objects);
    let occluders = Occluders::split(&local.objects, params.relief_occlusion);
    let fields = Fields::new(&program, &occluders, None);
    points
        .iter()
        .map(|p| {
            ao_at_with(
                &fields,
                params,
                (p.position - origin).as_vec3(),
                p.normal.as_vec3(),
                p.view.as_vec3(),
                p.jitter,
            )
        })
        .collect()
}

/// The volumetric estimator at one point with its pipes and error estimate (the probe's report
/// of the target-error mode), camera-relative as [`ao_at_points`] evaluates.
pub fn volumetric_at_point(
    scene: &Scene,
    params: &AoParams,
    p: &crate::contract::AoPoint,
) -> VolumetricAo {
    let local = scene.camera_relative();
    let program = Program::new(&local.objects);
    let occluders = Occluders::split(&local.objects, params.relief_occlusion);
    let fields = Fields::new(&program, &occluders, None);
    volumetric_at(
        &fields,
        params,
        (p.position - scene.camera.position).as_vec3(),
        p.normal.as_vec3(),
        p.view.as_vec3(),
        p.jitter,
    )
}

/// One pixel of the G-buffer.
#[derive(Clone, Copy, Debug)]
struct Sample {
    depth: f32,
    position: Vec3,
    normal: Vec3,
}

const MISS: Sample = Sample {
    depth: f32::INFINITY,
    position: Vec3::ZERO,
    normal: Vec3::ZERO,
};

/// The rectangles that rayon renders in parallel, as (x0, y0) corners.
fn tiles(w: u32, h: u32) -> Vec<(u32, u32)> {
    let tiles_x = w.div_ceil(TILE_SIDE);
    (0..tiles_x * h.div_ceil(TILE_SIDE))
        .map(|i| ((i % tiles_x) * TILE_SIDE, (i / tiles_x) * TILE_SIDE))
        .collect()
}

/// The pixels of the tile at (x0, y0), clipped to the image.
fn tile_pixels(x0: u32, y0: u32, w: u32, h: u32) -> impl Iterator<Item = (u32, u32)> {
    (y0..(y0 + TILE_SIDE).min(h))
        .flat_map(move |y| (x0..(x0 + TILE_SIDE).min(w)).map(move |x| (x, y)))
}

/// Renders `scene` on the CPU. `progress` is called with the number of pixels finished by each
/// tile of the AO pass (of each accumulated frame), from rayon's threads. Deterministic: the
/// same scene gives the same bytes.
pub fn render(scene: &Scene, progress: &(dyn Fn(u64) + Sync)) -> Frame {
    // Evaluate in camera-relative coordinates, as the GPU does (docs/numerics.md).
    let scene = &scene.camera_relative();
    let (w, h) = (scene.image.width(), scene.image.height());
    let params = AoParams::for_scene(scene);
    let policy = StepPolicy::for_scene(scene);
    let gbuffer = raymarch_pass(scene, &policy);
    let depth: Vec<f32> = gbuffer.iter().map(|s| s.depth).collect();
    let (raw, mut sdf_evals) = ao_pass(scene, &params, &gbuffer, &depth, progress);
    let hits = || gbuffer.iter().filter(|s| s.depth.is_finite());
    let mut non_finite = crate::frame::NonFinite {
        raymarch: hits()
            .map(|s| {
                let values = [s.position.to_array(), s.normal.to_array()];
                crate::frame::count_non_finite(values.iter().flatten())
            })
            .sum(),
        ..Default::default()
    };
    non_finite.ao = crate::frame::count_non_finite(raw.iter().map(|t| &t[0]));
    let mut history: Vec<AoTexel> = gbuffer
        .par_iter()
        .zip(&raw)
        .map(|(s, v)| texel(s, *v))
        .collect();
    for k in 1..params.accumulate {
        let mut frame = params.clone();
        frame.frame_index = params.frame_index.wrapping_add(k);
        let (raw, evals) = ao_pass(scene, &frame, &gbuffer, &depth, progress);
        sdf_evals += evals;
        accumulate(&mut history, &raw, &gbuffer, k);
    }
    let view_rays = raymarch::ViewRays::new(&scene.camera, w, h);
    let rays: Vec<Vec3> = (0..w * h)
        .into_par_iter()
        .map(|i| view_rays.at(i % w, i / w))
        .collect();
    let filtered = denoise::filter_pass(&params, history, &depth, &rays, w, h);
    if params.denoises() {
        non_finite.denoise = crate::frame::count_non_finite(filtered.iter().map(|t| &t.ao));
    }
    let ao: Vec<f32> = filtered.iter().map(|t| t.ao).collect();
    let bent: Vec<[f32; 3]> = filtered.iter().map(|t| t.bent.to_array()).collect();
    let color = shade_pass(scene, &policy, &gbuffer, &ao, &bent);
    non_finite.shade = crate::frame::count_non_finite(color.iter().flatten());
    Frame {
        width: w,
        height: h,
        color,
        ao,
        depth,
        non_finite,
        sdf_evals: Some(sdf_evals),
    }
}

/// The AO texel the AO pass stores at a pixel of the G-buffer for its estimate `[ao, bent]`:
/// the point's view depth and its normal, the normals as their codes read back. GPU twin: the
/// end of `fs_ao`.
fn texel(s: &Sample, [ao, bx, by, bz]: [f32; 4]) -> AoTexel {
    if !s.depth.is_finite() {
        return AoTexel::MISS.stored();
    }
    AoTexel {
        ao,
        z: s.depth,
        normal: s.normal,
        bent: Vec3::new(bx, by, bz),
    }
    .stored()
}

/// Blends frame `k`'s estimates (from 0) into the running mean of the frames before it, of the
/// AO and the bent normal: `mean += (frame − mean) / (k + 1)`, stored as the AO pass stores a
/// texel. GPU twin: `ao_output` in `wgsl/accumulate.wgsl`.
fn accumulate(history: &mut [AoTexel], frame: &[[f32; 4]], gbuffer: &[Sample], k: u32) {
    let weight = crate::contract::accumulate_weight(k);
    history
        .par_iter_mut()
        .zip(frame)
        .zip(gbuffer)
        .for_each(|((m, f), s)| {
            let mean = [m.ao, m.bent.x, m.bent.y, m.bent.z];
            let blended: [f32; 4] = std::array::from_fn(|c| mean[c] + (f[c] - mean[c]) * weight);
            *m = texel(s, blended);
        });
}

/// The G-buffer pass: each pixel's first hit, projected onto the surface, with its normal. The
/// albedo is the shade pass's, at the point. Each tile's rays march on packets
/// (`cpu::packets`). GPU twin: `fs_raymarch` (wgsl/raymarch.wgsl).
fn raymarch_pass(scene: &Scene, policy: &StepPolicy) -> Vec<Sample> {
    let (w, h) = (scene.image.width(), scene.image.height());
    let forward = scene.camera.frame().2.as_vec3();
    let program = Program::new(&scene.objects);
    let field = packets::SceneField::scene(&program);
    let view_rays = raymarch::ViewRays::new(&scene.camera, w, h);
    let rendered: Vec<Vec<(usize, Sample)>> = tiles(w, h)
        .par_iter()
        .map(|&(x0, y0)| {
            let pixels: Vec<(u32, u32)> = tile_pixels(x0, y0, w, h).collect();
            let rays: Vec<(Vec3, Vec3)> = pixels
                .iter()
                .map(|&(x, y)| view_rays.camera_ray(x, y))
                .collect();
            let ts = packets::raymarch(&field, &rays, policy);
            let hit: Vec<(usize, (Vec3, Vec3))> = ts
                .iter()
                .zip(&rays)
                .enumerate()
                .filter_map(|(k, (t, &(o, dir)))| Some((k, (o + dir * (*t)?, dir))))
                .collect();
            let at: Vec<(Vec3, Vec3)> = hit.iter().map(|h| h.1).collect();
            let surface = packets::surface_points(&field, &at, policy);
            let mut samples = vec![MISS; pixels.len()];
            for (&(k, _), (position, normal)) in hit.iter().zip(surface) {
                samples[k] = Sample {
                    // At least 0, as on the GPU: a camera inside a solid hits at t = 0.
                    depth: (position - rays[k].0).dot(forward).max(0.0),
                    position,
                    normal,
                };
            }
            pixels
                .iter()
                .zip(samples)
                .map(|(&(x, y), s)| ((y * w + x) as usize, s))
                .collect()
        })
        .collect();
    let mut gbuffer = vec![MISS; (w * h) as usize];
    for (i, s) in rendered.into_iter().flatten() {
        gbuffer[i] = s;
    }
    gbuffer
}

/// The AO pass: each hit pixel's AO and bent normal, `[ao, bent.x, bent.y, bent.z]` (a miss has
/// `[1, 0, 0, 0]`), and the SDF evaluations it took. GPU twin: `fs_ao` (wgsl/ao_pass.wgsl).
fn ao_pass(
    scene: &Scene,
    params: &AoParams,
    gbuffer: &[Sample],
    depth: &[f32],
    progress: &(dyn Fn(u64) + Sync),
) -> (Vec<[f32; 4]>, u64) {
    let (w, h) = (scene.image.width(), scene.image.height());
    let depth_buffer = DepthBuffer::new(&scene.camera, w, h, depth);
    // Counting the SDF evaluations of each tile.
    let program = Program::new(&scene.objects);
    let occluders = Occluders::split(&scene.objects, params.relief_occlusion);
    // The program compiled once for the pass; each tile counts its own evaluations.
    let compiled = std::sync::Arc::new(Compilations::new(&program));
    // Per tile: (pixel, AO, bent normal) and the tile's SDF evaluations.
    type AoTile = (Vec<(usize, f32, Vec3)>, u64);
    let ao_tiles: Vec<AoTile> = tiles(w, h)
        .par_iter()
        .map(|&(x0, y0)| {
            let evals = std::cell::Cell::new(0u64);
            let fields = Fields::with(&program, compiled.clone(), &occluders, Some(&evals));
            let out: Vec<(usize, f32, Vec3)> = tile_pixels(x0, y0, w, h)
                .map(|(x, y)| {
                    let i = (y * w + x) as usize;
                    let s = &gbuffer[i];
                    if !s.depth.is_finite() {
                        return (i, 1.0, Vec3::ZERO);
                    }
                    // As the GPU's AO pass does: the view ray to the projected point.
                    let view = (s.position - scene.camera.position.as_vec3()).normalize();
                    let jitter = decorrelate::pixel_jitter(params, x, y);
                    let (ao, bent) = match params.method {
                        AoMethod::Crytek => (
                            ao_crytek(
                                &depth_buffer,
                                s.position,
                                view,
                                params.radius,
                                &PixelSamples::new(params, jitter),
                            ),
                            s.normal,
                        ),
                        AoMethod::ZBuffer => (
                            ao_zbuffer(
                                &depth_buffer,
                                s.position,
                                s.normal,
                                view,
                                params.radius,
                                &PipeSet::for_pixel(params, jitter),
                            ),
                            s.normal,
                        ),
                        _ => ao_and_bent_normal_at(
                            &fields, params, s.position, s.normal, view, jitter,
                        ),
                    };
                    (i, ao, bent)
                })
                .collect();
            progress(out.len() as u64);
            (out, evals.get())
        })
        .collect();
    let mut raw = vec![[1.0f32, 0.0, 0.0, 0.0]; (w * h) as usize];
    let mut sdf_evals = 0u64;
    for (values, evals) in ao_tiles {
        sdf_evals += evals;
        for (i, a, b) in values {
            raw[i] = [a, b.x, b.y, b.z];
        }
    }
    (raw, sdf_evals)
}

/// The shade pass: sky and sun over the AO, or the background; the shadow rays march on
/// packets (`cpu::packets`), a row of pixels at a time. GPU twin: `fs_shade`
/// (wgsl/shade.wgsl).
fn shade_pass(
    scene: &Scene,
    policy: &StepPolicy,
    gbuffer: &[Sample],
    ao: &[f32],
    bent: &[[f32; 3]],
) -> Vec<[f32; 3]> {
    let (w, h) = (scene.image.width(), scene.image.height());
    let program = Program::new(&scene.objects);
    let field = packets::SceneField::scene(&program);
    let view_rays = &raymarch::ViewRays::new(&scene.camera, w, h);
    let row = w as usize;
    gbuffer
        .par_chunks(row)
        .zip(ao.par_chunks(row).zip(bent.par_chunks(row)))
        .enumerate()
        .flat_map_iter(|(y, (samples, (ao, bent)))| {
            let hits: Vec<(Vec3, Vec3)> = samples
                .iter()
                .filter(|s| s.depth.is_finite())
                .map(|s| (s.position, s.normal))
                .collect();
            let mut light = match &scene.lighting.sun {
                Some(sun) => packets::sun_light(&field, &hits, sun, policy),
                None => vec![1.0; hits.len()],
            }
            .into_iter();
            let positions: Vec<Vec3> = hits.iter().map(|h| h.0).collect();
            let mut albedo = packets::albedos(&program, &field, &positions).into_iter();
            samples
                .iter()
                .zip(ao.iter().zip(bent))
                .enumerate()
                .map(move |(x, (s, (&ao, bent)))| {
                    if !s.depth.is_finite() {
                        let dir = view_rays.camera_ray(x as u32, y as u32).1;
                        return shade::background(&scene.lighting, dir);
                    }
                    let visibility = light.next().unwrap_or(1.0);
                    shade::shade(
                        albedo.next().unwrap_or(crate::scene::DEFAULT_ALBEDO),
                        s.normal,
                        ao,
                        &scene.lighting,
                        visibility,
                        Vec3::from(*bent),
                    )
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The scenes of `scenes/` that parse without assets, at `width`×`height`, with their paths:
/// for the tests that hold a CPU shortcut to the plain computation on real scenes.
#[cfg(test)]
pub(crate) fn shipped_scenes(width: u32, height: u32) -> Vec<(String, Scene)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut scenes = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("scenes/ lists") {
        let path = entry.expect("an entry").path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path).expect("a scene reads");
        if let Ok(mut scene) = crate::scene::parse(&name, &text) {
            scene.image = crate::scene::ImageSize::new(width, height).expect("a valid size");
            scenes.push((name, scene));
        }
    }
    scenes.sort_by(|a, b| a.0.cmp(&b.0));
    scenes
}
