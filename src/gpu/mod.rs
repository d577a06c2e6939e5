//! The GPU renderer: headless wgpu, one fragment pass per stage (raymarch → G-buffer, AO,
//! optional interleaving filter, shade), every shader validated by naga first.
//!
//! Nothing here touches the file system or blocks on its own: `render` is async, and the
//! only wait is wgpu's own `Device::poll`, which is a no-op on the web.

mod encode;
mod params;
mod points;
mod prepared;
mod present;
mod reflect;

use prepared::{AO_FORMAT, GBUFFER_FORMAT, POINT_FORMAT};
use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::{Arc, Mutex};

use crate::codegen::{self, ShaderError, Stage};
use crate::frame::Frame;
use crate::scene::Scene;
use encode::{buffer_init, copy_texture, draw_fullscreen, fullscreen_pipeline, map_read, unpad};
use prepared::FrameInputs;

pub use params::{GpuParams, GpuSample, pattern_buffer, ray_buffer, sample_buffer};
pub use prepared::PreparedScene;
pub use present::{Panels, PresentParams, Presenter};
pub use reflect::{BindingKind, BindingSlot, used_bindings};

/// Why the GPU path could not render.
#[derive(Debug)]
pub enum GpuError {
    /// No adapter for the requested backends.
    NoAdapter(String),
    Device(String),
    Shader(ShaderError),
    /// A wgpu validation or out-of-memory error, caught by an error scope.
    Wgpu(String),
    DeviceLost(String),
    /// The scene asks for something this backend does not do.
    Unsupported(String),
}

impl std::fmt::Display for GpuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GpuError::NoAdapter(m) => write!(f, "no GPU adapter: {m}"),
            GpuError::Device(m) => write!(f, "cannot open the GPU device: {m}"),
            GpuError::Shader(e) => write!(f, "{e}"),
            GpuError::Wgpu(m) => write!(f, "GPU error: {m}"),
            GpuError::DeviceLost(m) => write!(f, "the GPU device was lost: {m}"),
            GpuError::Unsupported(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for GpuError {}

/// The backends to use: those `WGPU_BACKEND` names, else every one wgpu has.
pub fn backends_from_env() -> wgpu::Backends {
    wgpu::Backends::all().with_env()
}

/// Every adapter wgpu finds on `backends`.
pub async fn list_adapters(backends: wgpu::Backends) -> Vec<wgpu::AdapterInfo> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    instance
        .enumerate_adapters(backends)
        .await
        .into_iter()
        .map(|a| a.get_info())
        .collect()
}

/// An open device, with what the renderer needs to know about it.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Whether passes can be timed with timestamp queries.
    pub timestamps: bool,
    pub max_texture_side: u32,
    lost: Arc<Mutex<Option<String>>>,
}

impl GpuContext {
    /// Opens the first adapter on `backends`.
    pub async fn new(backends: wgpu::Backends) -> Result<Self, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions::default())
            .await
            .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        Self::from_adapter(adapter).await
    }

    /// Opens a device on an adapter the caller chose (the viewer's, which must present to its
    /// window's surface).
    pub async fn from_adapter(adapter: wgpu::Adapter) -> Result<Self, GpuError> {
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let limits = adapter.limits();
        let features = if timestamps {
            wgpu::Features::TIMESTAMP_QUERY
        } else {
            wgpu::Features::empty()
        };
        for format in [GBUFFER_FORMAT, AO_FORMAT, POINT_FORMAT] {
            let usages = adapter.get_texture_format_features(format).allowed_usages;
            if !usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT) {
                return Err(GpuError::Unsupported(format!(
                    "the adapter {} cannot render to {format:?}, which the G-buffer needs",
                    adapter.get_info().name
                )));
            }
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("sdf-vao"),
                required_features: features,
                required_limits: limits.clone(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Device(e.to_string()))?;
        let lost = Arc::new(Mutex::new(None));
        let lost_writer = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut slot) = lost_writer.lock() {
                *slot = Some(format!("{reason:?}: {message}"));
            }
        });
        Ok(Self {
            device,
            queue,
            info: adapter.get_info(),
            timestamps,
            max_texture_side: limits.max_texture_dimension_2d,
            lost,
        })
    }

    /// Refuses a scene whose height maps this device cannot bind, located at the object of
    /// the largest ([`contract::capability::heights_refusal`](crate::contract::capability::heights_refusal)).
    fn check_heights(&self, scene: &Scene) -> Result<(), GpuError> {
        let limit = self.device.limits().max_storage_buffer_binding_size;
        match crate::contract::capability::heights_refusal(scene, limit) {
            Some(why) => Err(GpuError::Unsupported(why)),
            None => Ok(()),
        }
    }

    fn check_lost(&self) -> Result<(), GpuError> {
        match self.lost.lock().ok().and_then(|s| s.clone()) {
            Some(m) => Err(GpuError::DeviceLost(m)),
            None => Ok(()),
        }
    }

    fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::DeviceLost(e.to_string()))?;
        self.check_lost()
    }
}

/// Milliseconds per pass of one frame; 0 for a pass that did not run: `interleave` without
/// the filter, `fused` for a frame of separate passes, and the other four for a fused one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassTimes {
    pub raymarch: f64,
    pub ao: f64,
    /// The AO filter's passes: the box, or every à-trous iteration.
    pub denoise: f64,
    pub shade: f64,
    pub fused: f64,
}

impl PassTimes {
    pub fn total(&self) -> f64 {
        self.raymarch + self.ao + self.denoise + self.shade + self.fused
    }

    /// Each pass's name (as `Stage::name`) and time, the ones that ran.
    pub fn passes(&self) -> Vec<(&'static str, f64)> {
        [
            ("raymarch", self.raymarch),
            ("ao", self.ao),
            ("denoise", self.denoise),
            ("shade", self.shade),
            ("fused", self.fused),
        ]
        .into_iter()
        .filter(|&(_, ms)| ms > 0.0)
        .collect()
    }
}

/// How the passes were timed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingSource {
    /// GPU timestamp queries.
    Timestamps,
    /// Wall time from submit to completion of each pass, submitted one by one.
    WallClock,
}

/// The renderer: a device, the pipelines it has built and the scenes it has prepared.
pub struct GpuRenderer {
    pub context: GpuContext,
    pipelines: Pipelines,
    /// The scenes prepared most recently, the newest last.
    prepared: Vec<PreparedScene>,
    preparations: usize,
    /// Where the shaders take the scene's positions from (`Positions::Baked` unless set).
    pub positions: codegen::Positions,
    /// Whether a frame that can runs as one pass (`Stage::Fused`; on unless set). Off, every
    /// frame runs its passes apart, so that each is timed (the sweep's and the bench's
    /// per-pass tables).
    pub fuse: bool,
}

/// How many prepared scenes a renderer keeps: the viewer draws two a frame (its halves in
/// compare mode), and each holds a frame's five targets.
const PREPARED_KEPT: usize = 2;

/// A pipeline and the bindings its entry points use, with their layout (from naga's
/// reflection of its WGSL, `reflect`).
#[derive(Clone)]
struct BuiltPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    slots: Arc<[reflect::BindingSlot]>,
}

/// The pipelines built so far, by the hash of their WGSL and stage; shared with the
/// renderer's [`Preparer`]s.
#[derive(Clone)]
struct Pipelines {
    device: wgpu::Device,
    built: Arc<Mutex<HashMap<u64, BuiltPipeline>>>,
}

impl Pipelines {
    fn key(source: &str, stage: Stage) -> u64 {
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        source.hash(&mut hasher);
        stage.hash(&mut hasher);
        hasher.finish()
    }

    fn get(&self, key: u64) -> Option<BuiltPipeline> {
        self.built.lock().ok()?.get(&key).cloned()
    }

    fn len(&self) -> usize {
        self.built.lock().map_or(0, |b| b.len())
    }

    /// The pipeline of `stage` running `source`, built (after naga's validation) unless cached.
    async fn get_or_build(
        &self,
        scene_name: &str,
        stage: Stage,
        source: &str,
    ) -> Result<BuiltPipeline, GpuError> {
        let key = Self::key(source, stage);
        if let Some(p) = self.get(key) {
            return Ok(p);
        }
        // naga has the last word before the device: its errors are located and name the scene.
        let (module, info) =
            codegen::validate(scene_name, stage, source).map_err(GpuError::Shader)?;
        let slots = reflect::used_bindings(&module, &info, &["vs_fullscreen", stage.entry_point()])
            .map_err(|e| GpuError::Wgpu(format!("the {} pass: {e}", stage.name())))?;
        let device = &self.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let layout = reflect::layout(device, stage.name(), &slots);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(stage.name()),
            source: wgpu::ShaderSource::Wgsl(std::borrow::Cow::Borrowed(source)),
        });
        let pipeline = fullscreen_pipeline(
            device,
            stage.name(),
            &layout,
            &shader,
            stage.entry_point(),
            prepared::stage_targets(stage),
        );
        if let Some(e) = scope.pop().await {
            return Err(GpuError::Wgpu(format!(
                "building the {} pipeline: {e}",
                stage.name()
            )));
        }
        let built = BuiltPipeline {
            pipeline,
            layout,
            slots: slots.into(),
        };
        if let Ok(mut cache) = self.built.lock() {
            cache.insert(key, built.clone());
        }
        Ok(built)
    }
}

/// Builds a scene's pipelines into its renderer's cache from another thread: the viewer
/// compiles a reloaded scene's shaders while it keeps drawing the last one, and swaps when
/// they are ready.
#[derive(Clone)]
pub struct Preparer {
    pipelines: Pipelines,
    positions: codegen::Positions,
    fuse: bool,
}

impl Preparer {
    /// Whether a frame of any of `scenes` needs a pipeline that is not cached yet.
    pub fn needs_building(&self, scenes: &[Scene]) -> bool {
        scenes.iter().any(|scene| {
            FrameInputs::new(scene, self.positions, self.fuse)
                .shaders
                .iter()
                .any(|(stage, s)| {
                    self.pipelines
                        .get(Pipelines::key(&s.source, *stage))
                        .is_none()
                })
        })
    }

    /// Builds every pipeline a frame of each of `scenes` needs that is not cached yet.
    pub async fn prepare(&self, scene_name: &str, scenes: &[Scene]) -> Result<(), GpuError> {
        for scene in scenes {
            for (stage, s) in FrameInputs::new(scene, self.positions, self.fuse).shaders {
                self.pipelines
                    .get_or_build(scene_name, stage, &s.source)
                    .await?;
            }
        }
        Ok(())
    }
}

/// A frame being rendered a band of rows at a time (`GpuRenderer::begin_banded`), into a
/// preparation of its own.
pub struct BandedFrame {
    name: String,
    /// The scene asked for, and the one rendered (without a filter of its AO).
    pub scene: Scene,
    rendered: Scene,
    prepared: Option<PreparedScene>,
    next_row: u32,
}

impl BandedFrame {
    /// The fraction of the rows rendered.
    pub fn progress(&self) -> f64 {
        self.next_row as f64 / self.scene.image.height() as f64
    }

    /// The finished frame (`None` before the first band).
    pub fn into_frame(self) -> Option<GpuFrame> {
        let p = self.prepared?;
        Some(GpuFrame {
            width: self.scene.image.width(),
            height: self.scene.image.height(),
            color: p.targets.color.clone(),
            ao: p.ao_target().clone(),
            times: None,
        })
    }
}

/// A frame left on the GPU: the shaded colour and the AO (x; the bent normal in yzw), both
/// as f32 bits in `Rgba32Uint` textures. They are handles to the targets of the scene's
/// preparation, which the next frame of a scene that fits it draws over.
#[derive(Clone)]
pub struct GpuFrame {
    pub width: u32,
    pub height: u32,
    pub color: wgpu::Texture,
    pub ao: wgpu::Texture,
    /// Each pass's GPU time, when it was timed with timestamp queries.
    pub times: Option<PassTimes>,
}

impl GpuRenderer {
    pub fn new(context: GpuContext) -> Self {
        Self {
            pipelines: Pipelines {
                device: context.device.clone(),
                built: Arc::new(Mutex::new(HashMap::new())),
            },
            context,
            prepared: Vec::new(),
            preparations: 0,
            positions: codegen::Positions::Baked,
            fuse: true,
        }
    }

    /// Number of distinct pipelines built so far.
    pub fn cached_pipelines(&self) -> usize {
        self.pipelines.len()
    }

    /// Number of scene preparations built so far (kept or dropped): a frame that fits the
    /// last preparation builds none.
    pub fn preparations(&self) -> usize {
        self.preparations
    }

    /// A handle that builds pipelines into this renderer's cache, from any thread.
    pub fn preparer(&self) -> Preparer {
        Preparer {
            pipelines: self.pipelines.clone(),
            positions: self.positions,
            fuse: self.fuse,
        }
    }

    /// Refuses what this adapter cannot render, before anything is built.
    fn check_supported(&self, scene: &Scene) -> Result<(), GpuError> {
        let params = crate::contract::AoParams::for_scene(scene);
        if let Some(why) = crate::contract::capability::gpu_refusal(params.method, params.chords) {
            return Err(GpuError::Unsupported(format!("{why}; use --backend cpu")));
        }
        self.context.check_heights(scene)?;
        let (w, h) = (scene.image.width(), scene.image.height());
        let max = self.context.max_texture_side;
        if w > max || h > max {
            return Err(GpuError::Unsupported(format!(
                "{w}x{h} exceeds this adapter's largest texture side, {max}"
            )));
        }
        self.context.check_lost()
    }

    /// The preparation a frame of `scene` draws with, its uniforms written for this frame:
    /// a kept one that fits, or a new one (which pushes out the oldest).
    async fn prepare_frame(
        &mut self,
        scene_name: &str,
        scene: &Scene,
    ) -> Result<(&GpuContext, &PreparedScene), GpuError> {
        self.check_supported(scene)?;
        let inputs = FrameInputs::new(scene, self.positions, self.fuse);
        let index = match self
            .prepared
            .iter()
            .position(|p| p.fits(scene_name, &inputs))
        {
            Some(i) => i,
            None => {
                let p =
                    PreparedScene::new(&self.context, &self.pipelines, scene_name, &inputs).await?;
                self.preparations += 1;
                if self.prepared.len() >= PREPARED_KEPT {
                    self.prepared.remove(0);
                }
                self.prepared.push(p);
                self.prepared.len() - 1
            }
        };
        let prepared = &self.prepared[index];
        prepared.write(&self.context.queue, &inputs);
        Ok((&self.context, prepared))
    }

    /// Renders `scene`, its `accumulate` frames averaged, and reads the frame back.
    /// `scene_name` labels shader errors.
    pub async fn render(&mut self, scene_name: &str, scene: &Scene) -> Result<Frame, GpuError> {
        let (context, prepared) = self.prepare_frame(scene_name, scene).await?;
        let frames = 0..prepared.params.accumulate;
        let (frame, _) = prepared.draw(context, true, false, None, frames).await?;
        frame.ok_or_else(|| GpuError::Wgpu("no frame was read back".into()))
    }

    /// Renders `scene`, its `accumulate` frames averaged, and leaves the frame on the GPU, for
    /// the viewer's composite (`present`). With `timed`, and timestamp queries on the adapter,
    /// each pass is timed.
    pub async fn render_on_gpu(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        timed: bool,
    ) -> Result<GpuFrame, GpuError> {
        let frames = 0..crate::contract::AoParams::for_scene(scene).accumulate;
        self.render_frames_on_gpu(scene_name, scene, timed, frames)
            .await
    }

    /// Renders accumulated frame `k` of `scene` (which accumulates), blended into the k frames
    /// before it that the last draws of the same preparation left, and leaves the frame on the
    /// GPU: the viewer's picture, which improves while nothing moves. Its frame index is the
    /// scene's; the viewer sets it to `k`, so that its k-th picture is an offline render's
    /// `accumulate = k + 1`.
    pub async fn render_accumulating_on_gpu(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        timed: bool,
        k: u32,
    ) -> Result<GpuFrame, GpuError> {
        self.render_frames_on_gpu(scene_name, scene, timed, k..k + 1)
            .await
    }

    async fn render_frames_on_gpu(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        timed: bool,
        frames: std::ops::Range<u32>,
    ) -> Result<GpuFrame, GpuError> {
        let timed = timed && self.context.timestamps;
        let (context, prepared) = self.prepare_frame(scene_name, scene).await?;
        let (_, times) = prepared.draw(context, false, timed, None, frames).await?;
        Ok(GpuFrame {
            width: scene.image.width(),
            height: scene.image.height(),
            color: prepared.targets.color.clone(),
            ao: prepared.ao_target().clone(),
            times: timed.then_some(times),
        })
    }

    /// Renders `frames` frames and returns the median time of each pass: of one frame, whose
    /// AO pass an accumulating scene runs `accumulate` times.
    pub async fn time_passes(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        frames: usize,
    ) -> Result<(PassTimes, TimingSource), GpuError> {
        let (context, prepared) = self.prepare_frame(scene_name, scene).await?;
        // The first frame compiles the driver's shaders; it is not timed.
        prepared.draw(context, false, true, None, 0..1).await?;
        let mut all = Vec::with_capacity(frames);
        for _ in 0..frames.max(1) {
            all.push(prepared.draw(context, false, true, None, 0..1).await?.1);
        }
        let median = |f: fn(&PassTimes) -> f64| {
            let mut v: Vec<f64> = all.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let times = PassTimes {
            raymarch: median(|t| t.raymarch),
            ao: median(|t| t.ao),
            denoise: median(|t| t.denoise),
            fused: median(|t| t.fused),
            shade: median(|t| t.shade),
        };
        let source = if self.context.timestamps {
            TimingSource::Timestamps
        } else {
            TimingSource::WallClock
        };
        Ok((times, source))
    }

    /// The AO of a frame left on the GPU, read back (tests and screenshots).
    pub async fn read_ao(&self, frame: &GpuFrame) -> Result<Vec<f32>, GpuError> {
        let (w, h) = (frame.width, frame.height);
        let device = &self.context.device;
        let mut encoder = device.create_command_encoder(&Default::default());
        let (buffer, row) = copy_texture(device, &mut encoder, &frame.ao, w, h, 16);
        self.context.queue.submit([encoder.finish()]);
        let bytes = unpad(&map_read(&self.context, &buffer).await?, w, h, 16, row);
        let texels: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
        Ok(texels.iter().map(|t| t[0]).collect())
    }

    /// Starts `scene` as a frame rendered a band of rows at a time ([`Self::advance`]), without
    /// a filter of its AO, whose taps would cross the bands. On a software GPU the exact
    /// reference takes seconds, and the queue runs one submission at a time: the viewer
    /// renders its reference a band a frame, and keeps drawing meanwhile.
    pub fn begin_banded(&self, scene_name: &str, scene: &Scene) -> BandedFrame {
        let rendered = crate::contract::unfiltered(scene);
        BandedFrame {
            name: scene_name.to_string(),
            prepared: None,
            next_row: 0,
            scene: scene.clone(),
            rendered,
        }
    }

    /// Renders the next `rows` rows of `banded` and waits for them; true once every row is done.
    pub async fn advance(&mut self, banded: &mut BandedFrame, rows: u32) -> Result<bool, GpuError> {
        let h = banded.scene.image.height();
        let band = banded.next_row..(banded.next_row + rows.max(1)).min(h);
        if banded.prepared.is_none() {
            self.check_supported(&banded.rendered)?;
            let inputs = FrameInputs::new(&banded.rendered, self.positions, self.fuse);
            let p =
                PreparedScene::new(&self.context, &self.pipelines, &banded.name, &inputs).await?;
            self.preparations += 1;
            banded.prepared = Some(p);
        }
        if let Some(p) = &banded.prepared {
            p.draw(&self.context, false, false, Some(band.clone()), 0..1)
                .await?;
        }
        banded.next_row = band.end;
        // Wait for the band, so that the caller can time it and size the next one.
        self.context.wait()?;
        Ok(banded.next_row >= h)
    }
}

/// Adds a pass's time to its stage's (the filter's iterations, and a draw's accumulated AO
/// passes, sum).
fn add_time(times: &mut PassTimes, stage: Stage, ms: f64) {
    match stage {
        Stage::Raymarch => times.raymarch += ms,
        Stage::Ao => times.ao += ms,
        Stage::Interleave | Stage::Denoise { .. } => times.denoise += ms,
        Stage::Shade => times.shade += ms,
        Stage::Fused => times.fused += ms,
        Stage::AoPoints => {}
    }
}
