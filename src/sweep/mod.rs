//! The speed/accuracy sweep: every variant of every AO method at every sample count and
//! radius, scored against its ground truth, timed, and summarised as a CSV table, a Markdown
//! report, a Pareto plot and a contact sheet.
//!
//! Every variant is scored twice: against its own definition (`exact` with the variant's
//! `pipes` for the volumetric estimator and the baselines that estimate the same volume,
//! `raytraced` with the same membership for the containment test, Eq. 2), and against the
//! physical target, ray-traced obscurance with the cubic membership. References are cached on
//! disk under a hash of the scene and reference settings.

pub mod calibration;
pub(crate) mod families;
pub(crate) mod metrics;
mod output;
mod shards;

use std::path::PathBuf;
use std::time::Instant;

use crate::frame::Frame;
use crate::scene::{AoSettings, Length, SampleCount, Scene};

pub(crate) use crate::contract::{physical_reference_settings, reference_settings};
pub use families::{Family, MODELS, families, method_names, pictures};
pub use metrics::{AoError, abs_errors, ao_error, signed_errors};
pub use output::{CSV_COLUMNS, ERROR_SCALE, Figure};
pub use shards::{merge, write_shard};

/// Where the sweep renders its variants.
pub enum Renderer<'a> {
    Cpu,
    Gpu(&'a mut crate::gpu::GpuRenderer),
}

impl Renderer<'_> {
    pub fn name(&self) -> String {
        match self {
            Renderer::Cpu => "cpu".into(),
            Renderer::Gpu(r) => format!(
                "gpu: {} ({:?})",
                r.context.info.name, r.context.info.backend
            ),
        }
    }
}

/// What a sweep reports while it works, so a front end can draw progress bars.
pub trait Progress: Sync {
    /// A new phase of `total` units begins.
    fn start(&self, phase: &str, total: u64);
    /// `n` units of the current phase are done (called from rayon's threads).
    fn advance(&self, n: u64);
    fn finish(&self);
}

/// Progress that nobody sees.
pub struct Silent;
impl Progress for Silent {
    fn start(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
    fn finish(&self) {}
}

pub struct Options {
    pub families: Vec<Family>,
    pub samples: Vec<SampleCount>,
    pub radii: Vec<Length>,
    /// Frames timed per variant; the median is reported.
    pub frames: u32,
    /// Whether to render each variant on the CPU mirror too, to count its SDF evaluations,
    /// when the GPU is the renderer.
    pub count_evals: bool,
    pub cache_dir: PathBuf,
    /// The slice of the variants to run (`Shard::WHOLE` for all).
    pub shard: crate::shard::Shard,
}

/// One variant's scores.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    /// Its index among the sweep's variants, which a shard keeps.
    pub variant: usize,
    pub family: Family,
    pub samples: u32,
    pub radius: f64,
    pub error: AoError,
    /// The error against ray-traced obscurance with the cubic membership.
    pub physical_error: AoError,
    pub ms_per_frame: f64,
    /// Counted on the CPU mirror, where the sweep counts them.
    pub sdf_evals_per_pixel: Option<f64>,
    /// The reference method's name.
    pub reference: String,
    pub ao: Vec<f32>,
    pub abs_error: Vec<Option<f32>>,
    /// The target-error mode's pipes a shaded pixel: mean and most (on the CPU mirror).
    pub pipes_taken: Option<(f64, u32)>,
    /// The target-error mode's n-map: each shaded pixel's pipes over the cap.
    pub pipe_map: Option<Vec<Option<f32>>>,
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Sweep {
    pub scene_name: String,
    pub width: u32,
    pub height: u32,
    pub renderer: String,
    pub frames: u32,
    pub samples: Vec<u32>,
    pub outcomes: Vec<Outcome>,
    /// The variants of the whole sweep (of which a shard ran some).
    pub variants: usize,
    /// References computed (not found in the cache).
    pub references_computed: usize,
}

/// FNV-1a, 64 bit: a hash that stays the same across Rust releases (the std hasher may not).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The cache key of a reference render: the crate version and everything the render reads.
pub fn reference_key(scene: &Scene) -> String {
    let text = format!("sdf-vao {} {scene:?}", env!("CARGO_PKG_VERSION"));
    format!("{:016x}", fnv1a(text.as_bytes()))
}

const CACHE_MAGIC: &[u8; 8] = b"SDFVAOR1";

fn encode_reference(frame: &Frame) -> Vec<u8> {
    let mut b = Vec::with_capacity(16 + 8 * frame.ao.len());
    b.extend_from_slice(CACHE_MAGIC);
    b.extend_from_slice(&frame.width.to_le_bytes());
    b.extend_from_slice(&frame.height.to_le_bytes());
    for v in frame.ao.iter().chain(&frame.depth) {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

/// The AO and depth of a cached reference, if `bytes` is one of `width`×`height`.
fn decode_reference(bytes: &[u8], width: u32, height: u32) -> Option<(Vec<f32>, Vec<f32>)> {
    let n = (width * height) as usize;
    if bytes.len() != 16 + 8 * n || &bytes[..8] != CACHE_MAGIC {
        return None;
    }
    let word = |i: usize| bytes.get(i..i + 4).and_then(|w| w.try_into().ok());
    if word(8).map(u32::from_le_bytes) != Some(width)
        || word(12).map(u32::from_le_bytes) != Some(height)
    {
        return None;
    }
    let values: Vec<f32> = bytes[16..]
        .chunks_exact(4)
        .filter_map(|c| c.try_into().ok().map(f32::from_le_bytes))
        .collect();
    let (ao, depth) = values.split_at(n);
    Some((ao.to_vec(), depth.to_vec()))
}

fn with_ao(scene: &Scene, ao: AoSettings) -> Scene {
    let mut s = scene.clone();
    s.ao = ao;
    s
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs the sweep: references first (cached, or rendered on the CPU in parallel), then every
/// variant on `renderer`.
pub fn run(
    scene_name: &str,
    scene: &Scene,
    options: &Options,
    renderer: &mut Renderer,
    progress: &dyn Progress,
) -> Result<Sweep, String> {
    let (w, h) = (scene.image.width(), scene.image.height());
    let all = variants(scene, options)?;
    let total = all.len();
    // A variant's work: its pipes or rays, the method's cost per pixel (the split's order).
    let costs: Vec<f64> = all
        .iter()
        .map(|(f, s)| {
            let per_sample = match f.method {
                crate::contract::AoMethod::Volumetric => 4.0,
                crate::contract::AoMethod::Containment => 2.0,
                _ => 1.0,
            };
            1.0 + per_sample * s.samples.get() as f64
        })
        .collect();
    let variants: Vec<(usize, (Family, AoSettings))> = options
        .shard
        .pick(&costs)
        .into_iter()
        .map(|i| (i, all[i].clone()))
        .collect();
    let settings: Vec<(Family, AoSettings)> = variants.iter().map(|(_, v)| v.clone()).collect();
    let (references, references_computed) = references(scene, &settings, options, progress)?;
    progress.start(
        &format!("{} variants", variants.len()),
        variants.len() as u64,
    );
    let mut outcomes = Vec::with_capacity(variants.len());
    for (variant, (family, settings)) in variants {
        let variant_scene = with_ao(scene, settings.clone());
        let (frame, ms, counted) = render_variant(scene_name, &variant_scene, options, renderer)?;
        let ref_scene = with_ao(scene, reference_settings(&settings));
        let score = |reference: &Scene| -> Result<(Vec<Option<f32>>, AoError), String> {
            let key = reference_key(reference);
            let Some((_, ref_ao, ref_depth)) = references.iter().find(|r| r.0 == key) else {
                return Err("internal error: a reference went missing".into());
            };
            let signed = signed_errors(&frame.ao, &frame.depth, ref_ao, ref_depth);
            let errors = abs_errors(&frame.ao, &frame.depth, ref_ao, ref_depth);
            match ao_error(&errors) {
                Some(error) => Ok((errors, error.pictured(&frame.ao, ref_ao, &signed, w, h))),
                None => Err(format!(
                    "{scene_name}: no pixel hits a surface, so there is nothing to score"
                )),
            }
        };
        let (errors, error) = score(&ref_scene)?;
        let (_, physical_error) = score(&with_ao(scene, physical_reference_settings(&settings)))?;
        let sdf_evals_per_pixel = counted.as_ref().map(|c| {
            let hits = c.depth.iter().filter(|d| d.is_finite()).count().max(1);
            c.sdf_evals.unwrap_or(0) as f64 / hits as f64
        });
        // The n-map from the sweep's renderer (both choose the same pipes, tests/gpu.rs).
        let pipe_map = match settings.target_error {
            Some(_) => Some(pipe_map(scene_name, &variant_scene, renderer)?),
            None => None,
        };
        let pipes = pipe_map.as_ref().map(|map| {
            let n = settings.samples.get() as f32;
            let taken: Vec<u32> = map
                .iter()
                .flatten()
                .map(|s| (s * n).round() as u32)
                .collect();
            let mean = taken.iter().sum::<u32>() as f64 / taken.len().max(1) as f64;
            (mean, taken.iter().copied().max().unwrap_or(0))
        });
        outcomes.push(Outcome {
            variant,
            family,
            samples: settings.samples.get(),
            radius: settings.radius.get(),
            error,
            physical_error,
            ms_per_frame: ms,
            sdf_evals_per_pixel,
            reference: ref_scene.ao.method.name().to_string(),
            ao: frame.ao,
            abs_error: errors,
            pipes_taken: pipes,
            pipe_map,
        });
        progress.advance(1);
    }
    progress.finish();
    Ok(Sweep {
        scene_name: scene_name.to_string(),
        width: w,
        height: h,
        renderer: renderer.name(),
        frames: options.frames,
        samples: options.samples.iter().map(|n| n.get()).collect(),
        outcomes,
        variants: total,
        references_computed,
    })
}

/// Every (family, radius, n) variant; a family without n gets one per radius.
fn variants(scene: &Scene, options: &Options) -> Result<Vec<(Family, AoSettings)>, String> {
    let mut variants: Vec<(Family, AoSettings)> = Vec::new();
    for family in &options.families {
        for &radius in &options.radii {
            let counts: Vec<SampleCount> = if family.cap_only {
                options
                    .samples
                    .iter()
                    .max_by_key(|n| n.get())
                    .into_iter()
                    .copied()
                    .collect()
            } else if family.uses_samples {
                options.samples.clone()
            } else {
                vec![scene.ao.samples]
            };
            for n in counts {
                let mut s = scene.ao.clone();
                s.radius = radius;
                s.samples = n;
                family.configure(&mut s)?;
                variants.push((family.clone(), s));
            }
        }
    }
    Ok(variants)
}

/// A reference's cache key, AO and depth.
type Reference = (String, Vec<f32>, Vec<f32>);

/// The references every variant is scored against, each computed once (on the CPU, in f64)
/// or read from the cache; and how many were computed.
fn references(
    scene: &Scene,
    variants: &[(Family, AoSettings)],
    options: &Options,
    progress: &dyn Progress,
) -> Result<(Vec<Reference>, usize), String> {
    let (w, h) = (scene.image.width(), scene.image.height());
    let mut references: Vec<Reference> = Vec::new();
    let mut missing: Vec<(String, Scene)> = Vec::new();
    for (_, s) in variants {
        for ref_scene in [
            with_ao(scene, reference_settings(s)),
            with_ao(scene, physical_reference_settings(s)),
        ] {
            let key = reference_key(&ref_scene);
            if references.iter().any(|r| r.0 == key) || missing.iter().any(|m| m.0 == key) {
                continue;
            }
            let path = options.cache_dir.join(format!("{key}.ref"));
            match std::fs::read(&path)
                .ok()
                .and_then(|b| decode_reference(&b, w, h))
            {
                Some((ao, depth)) => references.push((key, ao, depth)),
                None => missing.push((key, ref_scene)),
            }
        }
    }
    let references_computed = missing.len();
    if !missing.is_empty() {
        std::fs::create_dir_all(&options.cache_dir).map_err(|e| {
            format!(
                "cannot create the cache `{}`: {e}",
                options.cache_dir.display()
            )
        })?;
        progress.start(
            &format!("{} references", missing.len()),
            missing.len() as u64 * (w * h) as u64,
        );
        for (key, ref_scene) in missing {
            let frame = crate::cpu::render(&ref_scene, &|n| progress.advance(n));
            let path = options.cache_dir.join(format!("{key}.ref"));
            crate::output::write_atomic(&path, &encode_reference(&frame))
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
            references.push((key, frame.ao, frame.depth));
        }
        progress.finish();
    }

    Ok((references, references_computed))
}

/// A variant's frame, its milliseconds a frame (the median of `options.frames`), and the CPU
/// frame whose SDF evaluations were counted, where one was rendered.
fn render_variant(
    scene_name: &str,
    variant_scene: &Scene,
    options: &Options,
    renderer: &mut Renderer,
) -> Result<(Frame, f64, Option<Frame>), String> {
    // The CPU render counts the SDF evaluations of the estimator (the GPU cannot); a sweep
    // that does not count them renders on the CPU only when the CPU is its renderer.
    let start = Instant::now();
    let counted = (options.count_evals || matches!(renderer, Renderer::Cpu))
        .then(|| crate::cpu::render(variant_scene, &|_| {}));
    let first_cpu_ms = start.elapsed().as_secs_f64() * 1e3;
    let (frame, ms) = match (&mut *renderer, &counted) {
        (Renderer::Cpu, Some(first)) => {
            let mut times = vec![first_cpu_ms];
            for _ in 1..options.frames.max(1) {
                let t = Instant::now();
                crate::cpu::render(variant_scene, &|_| {});
                times.push(t.elapsed().as_secs_f64() * 1e3);
            }
            (first.clone(), median(times))
        }
        (Renderer::Cpu, None) => return Err("internal error: no CPU frame".into()),
        (Renderer::Gpu(gpu), _) => {
            let frame = pollster::block_on(gpu.render(scene_name, variant_scene))
                .map_err(|e| e.to_string())?;
            let (times, _) = pollster::block_on(gpu.time_passes(
                scene_name,
                variant_scene,
                options.frames as usize,
            ))
            .map_err(|e| e.to_string())?;
            // One frame is timed: an accumulating variant runs its AO pass once a frame.
            let frames = variant_scene.ao.accumulate.max(1) as f64;
            (frame, times.total() + (frames - 1.0) * times.ao)
        }
    };
    Ok((frame, ms, counted))
}

/// The share of the pipes each hit pixel took (the target-error mode's n-map), from the sweep's
/// renderer.
fn pipe_map(
    scene_name: &str,
    variant_scene: &Scene,
    renderer: &mut Renderer,
) -> Result<Vec<Option<f32>>, String> {
    let mut debug = variant_scene.clone();
    debug.ao.debug_pipes = true;
    let map = match renderer {
        Renderer::Cpu => crate::cpu::render(&debug, &|_| {}),
        Renderer::Gpu(gpu) => {
            pollster::block_on(gpu.render(scene_name, &debug)).map_err(|e| e.to_string())?
        }
    };
    Ok((0..map.ao.len())
        .map(|i| map.hit(i).then_some(map.ao[i]))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_published_vectors() {
        assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
    }

    #[test]
    fn cached_references_round_trip() {
        let frame = Frame {
            width: 2,
            height: 1,
            color: vec![[0.0; 3]; 2],
            ao: vec![0.25, 1.0],
            depth: vec![3.0, f32::INFINITY],
            non_finite: Default::default(),
            sdf_evals: None,
        };
        let bytes = encode_reference(&frame);
        let (ao, depth) = decode_reference(&bytes, 2, 1).unwrap();
        assert_eq!((ao, depth), (frame.ao.clone(), frame.depth.clone()));
        assert!(decode_reference(&bytes, 1, 2).is_none());
        assert!(decode_reference(&bytes[..bytes.len() - 1], 2, 1).is_none());
    }
}
