//! Headless image regression: a suite of scene files with golden PNGs, rendered on each backend
//! and compared with stated metrics and tolerances. Goldens are CPU renders, so they do not
//! depend on any GPU's rounding; GPU renders are held to tolerances measured on lavapipe.
//!
//! A suite is a directory with a `regress.toml` manifest (format in `docs/regress.md`); each
//! case's golden is `<name>.png` beside it. A missing golden fails unless blessing is asked for.

pub mod metrics;
mod report;
mod shards;

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::output::{self, Channel};
use crate::scene::{AoOverrides, ChordCount, ImageSize, Length, RayCount, SampleCount, Scene};
use metrics::{Metrics, Rgb8};

pub use report::{junit_xml, table};
pub use shards::{merge, write_shard};

/// A suite that cannot be run: exit code 2.
#[derive(Debug)]
pub struct SuiteError(pub String);

impl std::fmt::Display for SuiteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SuiteError {}

/// Limits a case's images must meet. Differences are per channel in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    pub max_abs: f64,
    pub rmse: f64,
    /// A pixel counts as different when its largest channel difference exceeds this.
    pub pixel_threshold: f64,
    /// The largest fraction of pixels allowed over `pixel_threshold`.
    pub max_fraction: f64,
    pub flip_mean: f64,
}

impl Tolerance {
    /// The CPU against its own goldens: renders are deterministic, so nothing may change
    /// (measured: two renders are byte-identical, `tests/cli.rs`).
    pub const CPU: Tolerance = Tolerance {
        max_abs: 0.0,
        rmse: 0.0,
        pixel_threshold: 0.0,
        max_fraction: 0.0,
        flip_mean: 0.0,
    };

    /// A GPU against the CPU's goldens. Measured over the project's suite (`tests/regress/`,
    /// 40 GPU cases each): on llvmpipe GL and on lavapipe Vulkan the worst was max_abs 1/255,
    /// RMSE 7e-5, no pixel over 2/255, FLIP mean 6e-5. At 160×120 the
    /// GPU-vs-CPU test (`tests/gpu.rs`) saw one ray of 64 flip (0.0156, 4/255). The limits
    /// sit above those, and far below a real change (AO moved by 0.05 on 10% of the pixels
    /// gives RMSE 0.016); the reasoning is in docs/regress.md.
    pub const GPU: Tolerance = Tolerance {
        max_abs: 8.0 / 255.0,
        rmse: 0.002,
        pixel_threshold: 2.0 / 255.0,
        // The GPU issue's own bound: 99.5% of the pixels within 2/255.
        max_fraction: 0.005,
        flip_mean: 0.001,
    };

    fn admits(&self, m: &Metrics) -> bool {
        m.max_abs <= self.max_abs
            && m.rmse <= self.rmse
            && m.over_fraction <= self.max_fraction
            && m.flip_mean <= self.flip_mean
    }
}

#[derive(Deserialize, Default, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct PartialTolerance {
    max_abs: Option<f64>,
    rmse: Option<f64>,
    pixel_threshold: Option<f64>,
    max_fraction: Option<f64>,
    flip_mean: Option<f64>,
}

impl Tolerances {
    fn check(&self) -> Result<(), String> {
        [self.cpu, self.gpu]
            .iter()
            .flatten()
            .try_for_each(PartialTolerance::check)
    }
}

impl PartialTolerance {
    /// Each limit given is a finite number ≥ 0 (a fraction at most 1).
    fn check(&self) -> Result<(), String> {
        let limits = [
            ("max_abs", self.max_abs),
            ("rmse", self.rmse),
            ("pixel_threshold", self.pixel_threshold),
            ("max_fraction", self.max_fraction),
            ("flip_mean", self.flip_mean),
        ];
        for (name, value) in limits {
            if let Some(v) = value
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(format!(
                    "tolerance {name} = {v} must be a finite number ≥ 0"
                ));
            }
        }
        match self.max_fraction {
            Some(f) if f > 1.0 => Err(format!("tolerance max_fraction = {f} is over 1")),
            _ => Ok(()),
        }
    }

    fn over(self, base: Tolerance) -> Tolerance {
        Tolerance {
            max_abs: self.max_abs.unwrap_or(base.max_abs),
            rmse: self.rmse.unwrap_or(base.rmse),
            pixel_threshold: self.pixel_threshold.unwrap_or(base.pixel_threshold),
            max_fraction: self.max_fraction.unwrap_or(base.max_fraction),
            flip_mean: self.flip_mean.unwrap_or(base.flip_mean),
        }
    }
}

#[derive(Deserialize, Default, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct Tolerances {
    cpu: Option<PartialTolerance>,
    gpu: Option<PartialTolerance>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    tolerance: Option<toml::Spanned<Tolerances>>,
    case: Vec<CaseToml>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseToml {
    /// Spanned: a case's errors point at its name.
    name: toml::Spanned<String>,
    scene: String,
    method: Option<String>,
    samples: Option<u32>,
    radius: Option<f64>,
    size: Option<[u32; 2]>,
    rays: Option<u32>,
    chords: Option<u32>,
    pipes: Option<String>,
    pipe_model: Option<String>,
    pipe_steps: Option<u32>,
    ao_only: Option<bool>,
    backends: Option<Vec<String>>,
    tolerance: Option<toml::Spanned<Tolerances>>,
}

impl CaseToml {
    /// The case's overrides of its scene's settings.
    fn apply(&self, scene: &mut Scene) -> Result<(), String> {
        if let Some([w, h]) = self.size {
            scene.image = ImageSize::new(w, h)?;
        }
        fn parsed<T: std::str::FromStr<Err = String>>(
            key: &str,
            v: &Option<String>,
        ) -> Result<Option<T>, String> {
            v.as_deref()
                .map(|v| v.parse().map_err(|e| format!("{key}: {e}")))
                .transpose()
        }
        let overrides = AoOverrides {
            method: parsed("method", &self.method)?,
            samples: self
                .samples
                .map(|n| SampleCount::new(n).map_err(|m| format!("samples {m}")))
                .transpose()?,
            radius: self
                .radius
                .map(|r| Length::new(r).map_err(|m| format!("radius {m}")))
                .transpose()?,
            rays: self.rays.map(RayCount::new).transpose()?,
            chords: self.chords.map(ChordCount::new).transpose()?,
            free_length: parsed("pipes", &self.pipes)?,
            pipe_model: parsed("pipe_model", &self.pipe_model)?,
            pipe_steps: self.pipe_steps,
            ..AoOverrides::default()
        };
        overrides.apply(&mut scene.ao).map_err(|(_, m)| m)
    }
}

/// Which kind of renderer a result came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    Cpu,
    Vulkan,
    Gl,
    /// Whatever `WGPU_BACKEND` (or wgpu's default order) picks.
    Gpu,
}

impl Backend {
    pub fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Vulkan => "vulkan",
            Backend::Gl => "gl",
            Backend::Gpu => "gpu",
        }
    }

    fn wgpu(self) -> Option<wgpu::Backends> {
        match self {
            Backend::Cpu => None,
            Backend::Vulkan => Some(wgpu::Backends::VULKAN),
            Backend::Gl => Some(wgpu::Backends::GL),
            Backend::Gpu => Some(crate::gpu::backends_from_env()),
        }
    }
}

/// One case of a suite, validated.
#[derive(Clone, Debug)]
pub struct Case {
    /// Its place in the manifest, which a shard of the suite keeps.
    pub index: usize,
    pub name: String,
    pub scene_path: PathBuf,
    pub scene: Scene,
    pub channel: Channel,
    /// Whether the case runs on GPU backends (`backends` in the manifest).
    pub gpu: bool,
    pub cpu: bool,
    pub cpu_tolerance: Tolerance,
    pub gpu_tolerance: Tolerance,
}

impl Case {
    /// Its work, relative: pixels, times the method's cost per pixel (measured roughly on
    /// the project's suite; only the order matters to the split).
    fn cost(&self) -> f64 {
        use crate::contract::AoMethod as M;
        let per_pixel = match self.scene.ao.method {
            M::Exact => 64.0,
            M::Raytraced => 8.0,
            M::Volumetric => 4.0,
            M::Containment => 2.0,
            _ => 1.0,
        };
        self.scene.image.width() as f64 * self.scene.image.height() as f64 * per_pixel
    }
}

/// A loaded suite.
#[derive(Clone, Debug)]
pub struct Suite {
    pub dir: PathBuf,
    pub cases: Vec<Case>,
}

impl Suite {
    /// Reads `dir/regress.toml` and every scene it names.
    pub fn load(dir: &Path) -> Result<Suite, SuiteError> {
        let manifest_path = dir.join("regress.toml");
        let file = manifest_path.display().to_string();
        let bytes = crate::files::read_regular(&manifest_path)
            .map_err(|e| SuiteError(format!("cannot read {file}: {e}")))?;
        let text = crate::files::utf8(&file, bytes).map_err(|e| SuiteError(e.to_string()))?;
        let located = |span: std::ops::Range<usize>, m: String| {
            SuiteError(crate::scene::SceneError::at(&file, &text, span, m).to_string())
        };
        let manifest: Manifest = toml::from_str(&text).map_err(|e| {
            let message = e.message().trim().replace('\n', "; ");
            located(e.span().unwrap_or(0..0), message)
        })?;
        let base = match &manifest.tolerance {
            Some(t) => {
                t.get_ref().check().map_err(|m| located(t.span(), m))?;
                *t.get_ref()
            }
            None => Tolerances::default(),
        };
        let mut cases = Vec::new();
        for c in manifest.case {
            let span = c.name.span();
            let bad =
                |m: String| located(span.clone(), format!("case `{}`: {m}", c.name.get_ref()));
            let name = c.name.get_ref();
            if name.is_empty()
                || !name
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
            {
                return Err(bad("a name is letters, digits, '-' and '_' only".into()));
            }
            if cases.iter().any(|k: &Case| &k.name == name) {
                return Err(bad("the name is used twice".into()));
            }
            let scene_path = dir.join(&c.scene);
            let mut scene = crate::files::load_scene(&scene_path).map_err(|e| match e {
                crate::files::LoadError::Read(m) => bad(m),
                crate::files::LoadError::Scene(e) => SuiteError(e.to_string()),
            })?;
            c.apply(&mut scene).map_err(bad)?;
            let backends = c
                .backends
                .clone()
                .unwrap_or_else(|| vec!["cpu".into(), "gpu".into()]);
            for b in &backends {
                if b != "cpu" && b != "gpu" {
                    return Err(bad(format!(
                        "unknown backend \"{b}\": use \"cpu\" or \"gpu\""
                    )));
                }
            }
            let runs_on_cpu = backends.iter().any(|b| b == "cpu");
            let runs_on_gpu = backends.iter().any(|b| b == "gpu")
                && crate::contract::capability::gpu_supports(scene.ao.method);
            if !runs_on_cpu && !runs_on_gpu {
                return Err(bad(format!(
                    "it runs nowhere: {} has no GPU estimator, and `backends` leaves out \"cpu\"",
                    scene.ao.method.name()
                )));
            }
            let own = match &c.tolerance {
                Some(t) => {
                    t.get_ref()
                        .check()
                        .map_err(|m| located(t.span(), format!("case `{name}`: {m}")))?;
                    *t.get_ref()
                }
                None => Tolerances::default(),
            };
            let tolerance =
                |case: Option<PartialTolerance>, suite: Option<PartialTolerance>, default| {
                    case.unwrap_or_default()
                        .over(suite.unwrap_or_default().over(default))
                };
            cases.push(Case {
                index: cases.len(),
                name: name.clone(),
                scene_path,
                gpu: backends.iter().any(|b| b == "gpu")
                    && crate::contract::capability::gpu_supports(scene.ao.method),
                cpu: backends.iter().any(|b| b == "cpu"),
                scene,
                channel: if c.ao_only.unwrap_or(false) {
                    Channel::AoOnly
                } else {
                    Channel::Color
                },
                cpu_tolerance: tolerance(own.cpu, base.cpu, Tolerance::CPU),
                gpu_tolerance: tolerance(own.gpu, base.gpu, Tolerance::GPU),
            });
        }
        if cases.is_empty() {
            return Err(located(0..0, "the suite has no [[case]]".into()));
        }
        Ok(Suite {
            dir: dir.to_path_buf(),
            cases,
        })
    }

    /// Shard `shard` of the suite: its cases balanced by their work, an image's pixels times
    /// its method's cost.
    pub fn shard(&self, shard: crate::shard::Shard) -> Suite {
        let costs: Vec<f64> = self.cases.iter().map(Case::cost).collect();
        Suite {
            dir: self.dir.clone(),
            cases: shard
                .pick(&costs)
                .into_iter()
                .map(|i| self.cases[i].clone())
                .collect(),
        }
    }

    fn golden_path(&self, case: &Case) -> PathBuf {
        self.dir.join(format!("{}.png", case.name))
    }
}

/// How to run a suite.
#[derive(Clone, Debug)]
pub struct Options {
    pub backends: Vec<Backend>,
    /// Rewrite the goldens of the cases whose CPU render changed (or that have none).
    pub bless: bool,
    /// Where failures leave their pictures.
    pub out_dir: PathBuf,
    /// Threads for the CPU cases.
    pub jobs: usize,
}

/// The result of one case on one backend.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Outcome {
    /// The case's index in the suite ([`Case::index`]).
    pub index: usize,
    pub case: String,
    /// A failure to write a blessed golden, which comes before the comparisons.
    pub blessing: bool,
    pub backend: Backend,
    pub metrics: Option<Metrics>,
    /// Why it failed, if it did.
    pub failure: Option<String>,
    pub seconds: f64,
    /// Pictures written for a failure.
    pub pictures: Vec<PathBuf>,
}

impl Outcome {
    pub fn passed(&self) -> bool {
        self.failure.is_none()
    }
}

/// Everything a run did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub outcomes: Vec<Outcome>,
    /// Goldens written by blessing, with "new" or "changed".
    pub blessed: Vec<(String, &'static str)>,
    /// Backends asked for but without an adapter, with the reason.
    pub skipped: Vec<(Backend, String)>,
}

impl Report {
    pub fn passed(&self) -> bool {
        self.outcomes.iter().all(Outcome::passed)
    }
}

fn rgb8_of(frame: &crate::Frame, channel: Channel) -> Rgb8 {
    Rgb8::new(frame.width, frame.height, output::rgb8(frame, channel))
}

fn read_golden(path: &Path) -> Result<Rgb8, String> {
    let img =
        image::open(path).map_err(|e| format!("cannot read golden {}: {e}", path.display()))?;
    let rgb = img.to_rgb8();
    Ok(Rgb8::new(rgb.width(), rgb.height(), rgb.into_raw()))
}

fn write_png(path: &Path, img: &Rgb8) -> Result<(), String> {
    let buf = image::RgbImage::from_raw(img.width, img.height, img.data.clone())
        .ok_or("image size mismatch")?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    buf.write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    output::write_atomic(path, bytes.get_ref())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Runs `suite`: blesses if asked, then renders every case on every backend and compares.
pub fn run(suite: &Suite, options: &Options) -> Result<Report, SuiteError> {
    let mut report = Report::default();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| SuiteError(format!("cannot start {} threads: {e}", options.jobs)))?;

    let cpu_wanted = options.backends.contains(&Backend::Cpu) || options.bless;
    let cpu_renders: Vec<Option<(Rgb8, f64)>> = pool.install(|| {
        suite
            .cases
            .par_iter()
            .map(|case| {
                // Goldens are CPU renders, so blessing renders GPU-only cases on the CPU too.
                (options.bless || (cpu_wanted && case.cpu)).then(|| {
                    let start = Instant::now();
                    let frame = crate::cpu::render(&case.scene, &|_| {});
                    (rgb8_of(&frame, case.channel), start.elapsed().as_secs_f64())
                })
            })
            .collect()
    });

    if options.bless {
        for (case, render) in suite.cases.iter().zip(&cpu_renders) {
            let Some((img, seconds)) = render else {
                continue;
            };
            let path = suite.golden_path(case);
            let status = if !path.exists() {
                Some("new")
            } else {
                match read_golden(&path) {
                    Err(_) => Some("unreadable, rewritten"),
                    Ok(old) if old != *img => Some("changed"),
                    Ok(_) => None,
                }
            };
            let Some(status) = status else { continue };
            // A golden that cannot be written is that case's failure; the others go on.
            match write_png(&path, img) {
                Ok(()) => report.blessed.push((case.name.clone(), status)),
                Err(e) => report.outcomes.push(Outcome {
                    index: case.index,
                    case: case.name.clone(),
                    blessing: true,
                    backend: Backend::Cpu,
                    metrics: None,
                    failure: Some(format!("blessing failed: {e}")),
                    seconds: *seconds,
                    pictures: Vec::new(),
                }),
            }
        }
    }

    if options.backends.contains(&Backend::Cpu) {
        for (case, render) in suite.cases.iter().zip(&cpu_renders) {
            if let (true, Some((img, seconds))) = (case.cpu, render) {
                report
                    .outcomes
                    .push(judge(suite, case, Backend::Cpu, img, *seconds, options));
            }
        }
    }

    for &backend in options.backends.iter().filter(|b| **b != Backend::Cpu) {
        let Some(wgpu_backends) = backend.wgpu() else {
            continue;
        };
        let context = match pollster::block_on(crate::gpu::GpuContext::new(wgpu_backends)) {
            Ok(c) => c,
            Err(e) => {
                report.skipped.push((backend, e.to_string()));
                continue;
            }
        };
        let mut renderer = crate::gpu::GpuRenderer::new(context);
        for case in suite.cases.iter().filter(|c| c.gpu) {
            let start = Instant::now();
            let rendered = pollster::block_on(
                renderer.render(&case.scene_path.display().to_string(), &case.scene),
            );
            let seconds = start.elapsed().as_secs_f64();
            report.outcomes.push(match rendered {
                Ok(frame) => judge(
                    suite,
                    case,
                    backend,
                    &rgb8_of(&frame, case.channel),
                    seconds,
                    options,
                ),
                Err(e) => Outcome {
                    index: case.index,
                    case: case.name.clone(),
                    blessing: false,
                    backend,
                    metrics: None,
                    failure: Some(e.to_string()),
                    seconds,
                    pictures: Vec::new(),
                },
            });
        }
    }
    Ok(report)
}

/// Compares one render with its golden and, on failure, writes the pictures.
fn judge(
    suite: &Suite,
    case: &Case,
    backend: Backend,
    actual: &Rgb8,
    seconds: f64,
    options: &Options,
) -> Outcome {
    let tolerance = if backend == Backend::Cpu {
        case.cpu_tolerance
    } else {
        case.gpu_tolerance
    };
    let mut outcome = Outcome {
        index: case.index,
        case: case.name.clone(),
        blessing: false,
        backend,
        metrics: None,
        failure: None,
        seconds,
        pictures: Vec::new(),
    };
    let golden_path = suite.golden_path(case);
    let golden = match read_golden(&golden_path) {
        Ok(g) => Some(g),
        Err(_) if !golden_path.exists() => {
            outcome.failure = Some(format!(
                "no golden {} (run with --bless to write it)",
                golden_path.display()
            ));
            None
        }
        Err(e) => {
            outcome.failure = Some(e);
            None
        }
    };
    if let Some(golden) = &golden {
        match metrics::compare(golden, actual, tolerance.pixel_threshold) {
            Err(e) => outcome.failure = Some(e),
            Ok(m) => {
                outcome.metrics = Some(m);
                if !tolerance.admits(&m) {
                    outcome.failure = Some(format!(
                        "over tolerance: max_abs {:.4} (≤ {:.4}), rmse {:.5} (≤ {:.5}), over {:.4} (≤ {:.4}), flip {:.5} (≤ {:.5})",
                        m.max_abs,
                        tolerance.max_abs,
                        m.rmse,
                        tolerance.rmse,
                        m.over_fraction,
                        tolerance.max_fraction,
                        m.flip_mean,
                        tolerance.flip_mean
                    ));
                }
            }
        }
    }
    if outcome.failure.is_some() {
        outcome.pictures = write_failure_pictures(options, case, backend, golden.as_ref(), actual);
    }
    outcome
}

fn write_failure_pictures(
    options: &Options,
    case: &Case,
    backend: Backend,
    golden: Option<&Rgb8>,
    actual: &Rgb8,
) -> Vec<PathBuf> {
    let mut written = Vec::new();
    if std::fs::create_dir_all(&options.out_dir).is_err() {
        return written;
    }
    let stem = format!("{}-{}", case.name, backend.name());
    let mut pictures = vec![("actual", actual.clone())];
    if let Some(g) = golden.filter(|g| (g.width, g.height) == (actual.width, actual.height)) {
        let heat = metrics::heat_map(g, actual);
        pictures.push(("golden", g.clone()));
        pictures.push(("side", metrics::side_by_side(g, actual, &heat)));
        pictures.push(("diff", heat));
    }
    for (kind, img) in pictures {
        let path = options.out_dir.join(format!("{stem}-{kind}.png"));
        if write_png(&path, &img).is_ok() {
            written.push(path);
        }
    }
    written
}
