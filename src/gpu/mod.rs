//! The GPU renderer: headless wgpu, one fragment pass per stage (raymarch → G-buffer, AO,
//! optional interleaving filter, shade), every shader validated by naga first.
//!
//! Nothing here touches the file system or blocks on its own: `render` is async, and the
//! only wait is wgpu's own `Device::poll`, which is a no-op on the web.

mod params;
mod present;

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::codegen::{self, ShaderError, Stage};
use crate::frame::Frame;
use crate::scene::Scene;
use crate::spec::AoParams;
use crate::spec::StepPolicy;

pub use params::{GpuParams, ray_buffer, sample_buffer};
pub use present::{Panels, Presenter};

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

/// Milliseconds per pass of one frame; `interleave` is 0 when the pass did not run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassTimes {
    pub raymarch: f64,
    pub ao: f64,
    pub interleave: f64,
    pub shade: f64,
}

impl PassTimes {
    pub fn total(&self) -> f64 {
        self.raymarch + self.ao + self.interleave + self.shade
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

/// f32 values travel as their bits in uint targets: exact, and renderable on GL and WebGPU,
/// which cannot render to float32 formats.
const GBUFFER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The AO pass's target: x = AO, yzw = the bent normal.
const AO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The probe's target: the AO only.
const POINT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// Bindings of each stage, as declared in its WGSL file.
fn stage_bindings(stage: Stage) -> &'static [(u32, Binding)] {
    use Binding::*;
    match stage {
        Stage::Raymarch => &[(0, Uniform), (10, Storage), (12, Uniform)],
        Stage::Ao => &[
            (0, Uniform),
            (1, Storage),
            (2, Texture),
            (3, Texture),
            (4, Storage),
            (10, Storage),
            (12, Uniform),
        ],
        Stage::Interleave => &[(0, Uniform), (2, Texture), (5, Texture)],
        Stage::Shade => &[
            (0, Uniform),
            (2, Texture),
            (3, Texture),
            (6, Texture),
            (7, Texture),
            (10, Storage),
            (11, Storage),
            (12, Uniform),
        ],
        Stage::AoPoints => &[
            (0, Uniform),
            (1, Storage),
            (4, Storage),
            (8, Storage),
            (10, Storage),
            (12, Uniform),
        ],
    }
}

#[derive(Clone, Copy)]
enum Binding {
    Uniform,
    Storage,
    Texture,
}

fn stage_targets(stage: Stage) -> &'static [wgpu::TextureFormat] {
    match stage {
        Stage::Raymarch => &[GBUFFER_FORMAT, GBUFFER_FORMAT, GBUFFER_FORMAT],
        Stage::Ao | Stage::Interleave => &[AO_FORMAT],
        Stage::AoPoints => &[POINT_FORMAT],
        Stage::Shade => &[GBUFFER_FORMAT],
    }
}

/// The renderer: a device and the pipelines it has built.
pub struct GpuRenderer {
    pub context: GpuContext,
    layouts: Arc<HashMap<Stage, wgpu::BindGroupLayout>>,
    pipelines: Pipelines,
    /// Where the shaders take the scene's positions from (`Positions::Baked` unless set).
    pub positions: codegen::Positions,
}

/// The pipelines built so far, by the hash of their WGSL and stage; shared with the
/// renderer's [`Preparer`]s.
#[derive(Clone)]
struct Pipelines {
    device: wgpu::Device,
    layouts: Arc<HashMap<Stage, wgpu::BindGroupLayout>>,
    built: Arc<Mutex<HashMap<u64, wgpu::RenderPipeline>>>,
}

impl Pipelines {
    fn key(source: &str, stage: Stage) -> u64 {
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        source.hash(&mut hasher);
        stage.hash(&mut hasher);
        hasher.finish()
    }

    fn get(&self, key: u64) -> Option<wgpu::RenderPipeline> {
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
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        let key = Self::key(source, stage);
        if let Some(p) = self.get(key) {
            return Ok(p);
        }
        // naga has the last word before the device: its errors are located and name the scene.
        codegen::validate(scene_name, stage, source).map_err(GpuError::Shader)?;
        let device = &self.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(stage.name()),
            source: wgpu::ShaderSource::Wgsl(std::borrow::Cow::Borrowed(source)),
        });
        let pipeline = fullscreen_pipeline(
            device,
            stage.name(),
            &self.layouts[&stage],
            &shader,
            stage.entry_point(),
            stage_targets(stage),
        );
        if let Some(e) = scope.pop().await {
            return Err(GpuError::Wgpu(format!(
                "building the {} pipeline: {e}",
                stage.name()
            )));
        }
        if let Ok(mut built) = self.built.lock() {
            built.insert(key, pipeline.clone());
        }
        Ok(pipeline)
    }
}

/// Builds a scene's pipelines into its renderer's cache from another thread: the viewer
/// compiles a reloaded scene's shaders while it keeps drawing the last one, and swaps when
/// they are ready.
#[derive(Clone)]
pub struct Preparer {
    pipelines: Pipelines,
    positions: codegen::Positions,
}

impl Preparer {
    /// Whether a frame of any of `scenes` needs a pipeline that is not cached yet.
    pub fn needs_building(&self, scenes: &[Scene]) -> bool {
        scenes.iter().any(|scene| {
            let scene = scene.camera_relative();
            frame_stages(&scene).into_iter().any(|stage| {
                let source = codegen::assemble(&scene, stage, self.positions).source;
                self.pipelines.get(Pipelines::key(&source, stage)).is_none()
            })
        })
    }

    /// Builds every pipeline a frame of each of `scenes` needs that is not cached yet.
    pub async fn prepare(&self, scene_name: &str, scenes: &[Scene]) -> Result<(), GpuError> {
        for scene in scenes {
            let scene = scene.camera_relative();
            for stage in frame_stages(&scene) {
                let source = codegen::assemble(&scene, stage, self.positions).source;
                self.pipelines
                    .get_or_build(scene_name, stage, &source)
                    .await?;
            }
        }
        Ok(())
    }
}

/// The passes of a frame of `scene`: the interleaving filter only where it interleaves.
fn frame_stages(scene: &Scene) -> Vec<Stage> {
    let filtered = AoParams::new(&scene.ao).interleave;
    Stage::FRAME
        .into_iter()
        .filter(|&s| s != Stage::Interleave || filtered)
        .collect()
}

/// A frame being rendered a band of rows at a time (`GpuRenderer::begin_banded`).
pub struct BandedFrame {
    name: String,
    /// The scene asked for, and the one rendered (without the interleaving filter).
    pub scene: Scene,
    rendered: Scene,
    targets: Option<Targets>,
    next_row: u32,
}

impl BandedFrame {
    /// The fraction of the rows rendered.
    pub fn progress(&self) -> f64 {
        self.next_row as f64 / self.scene.image.height() as f64
    }

    /// The finished frame (`None` before the first band).
    pub fn into_frame(self) -> Option<GpuFrame> {
        let t = self.targets?;
        Some(GpuFrame {
            width: self.scene.image.width(),
            height: self.scene.image.height(),
            color: t.color,
            ao: t.ao_raw,
            times: None,
        })
    }
}

/// A frame left on the GPU: the shaded colour and the AO (x; the bent normal in yzw), both
/// as f32 bits in `Rgba32Uint` textures (handles: cloning shares them).
#[derive(Clone)]
pub struct GpuFrame {
    pub width: u32,
    pub height: u32,
    pub color: wgpu::Texture,
    pub ao: wgpu::Texture,
    /// Each pass's GPU time, when it was timed with timestamp queries.
    pub times: Option<PassTimes>,
}

struct Targets {
    position: wgpu::Texture,
    normal: wgpu::Texture,
    albedo: wgpu::Texture,
    ao_raw: wgpu::Texture,
    ao_final: wgpu::Texture,
    color: wgpu::Texture,
}

impl GpuRenderer {
    pub fn new(context: GpuContext) -> Self {
        let mut layouts = HashMap::new();
        for stage in Stage::ALL {
            let entries: Vec<wgpu::BindGroupLayoutEntry> = stage_bindings(stage)
                .iter()
                .map(|&(binding, kind)| wgpu::BindGroupLayoutEntry {
                    binding,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: match kind {
                        Binding::Uniform => wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        Binding::Storage => wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Storage { read_only: true },
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        Binding::Texture => wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Uint,
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        },
                    },
                    count: None,
                })
                .collect();
            let layout =
                context
                    .device
                    .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                        label: Some(stage.name()),
                        entries: &entries,
                    });
            layouts.insert(stage, layout);
        }
        let layouts = Arc::new(layouts);
        Self {
            pipelines: Pipelines {
                device: context.device.clone(),
                layouts: layouts.clone(),
                built: Arc::new(Mutex::new(HashMap::new())),
            },
            context,
            layouts,
            positions: codegen::Positions::Baked,
        }
    }

    /// Number of distinct pipelines built so far.
    pub fn cached_pipelines(&self) -> usize {
        self.pipelines.len()
    }

    /// A handle that builds pipelines into this renderer's cache, from any thread.
    pub fn preparer(&self) -> Preparer {
        Preparer {
            pipelines: self.pipelines.clone(),
            positions: self.positions,
        }
    }

    /// The pipeline of `stage` for the structure of `scene` (built on first use) and the
    /// buffer of the scene's values that it reads.
    async fn pipeline(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        stage: Stage,
    ) -> Result<(wgpu::RenderPipeline, wgpu::Buffer), GpuError> {
        let codegen::Shader { source, values } = codegen::assemble(scene, stage, self.positions);
        let slots = values.slots.len().max(1);
        let limit = self.context.device.limits().max_uniform_buffer_binding_size as usize / 16;
        if slots > limit {
            return Err(GpuError::Unsupported(format!(
                "the scene has {slots} vec4 of values, more than this adapter's uniform buffers hold ({limit})"
            )));
        }
        let mut padded = values.slots;
        padded.resize(slots, [0.0; 4]);
        let values = buffer_init(
            &self.context.device,
            "scene values",
            bytemuck::cast_slice(&padded),
            wgpu::BufferUsages::UNIFORM,
        );
        let pipeline = self
            .pipelines
            .get_or_build(scene_name, stage, &source)
            .await?;
        Ok((pipeline, values))
    }

    /// Renders `scene` and reads the frame back. `scene_name` labels shader errors.
    pub async fn render(&mut self, scene_name: &str, scene: &Scene) -> Result<Frame, GpuError> {
        let (frame, _, _) = self.run(scene_name, scene, true, false).await?;
        frame.ok_or_else(|| GpuError::Wgpu("no frame was read back".into()))
    }

    /// Renders `scene` and leaves the frame on the GPU, for the viewer's composite
    /// (`present`). With `timed`, and timestamp queries on the adapter, each pass is timed.
    pub async fn render_on_gpu(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        timed: bool,
    ) -> Result<GpuFrame, GpuError> {
        let timed = timed && self.context.timestamps;
        let (_, times, t) = self.run(scene_name, scene, false, timed).await?;
        let filtered = AoParams::new(&scene.ao).interleave;
        Ok(GpuFrame {
            width: scene.image.width(),
            height: scene.image.height(),
            color: t.color,
            ao: if filtered { t.ao_final } else { t.ao_raw },
            times: timed.then_some(times),
        })
    }

    /// Renders `frames` frames and returns the median time of each pass.
    pub async fn time_passes(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        frames: usize,
    ) -> Result<(PassTimes, TimingSource), GpuError> {
        // The first frame compiles the driver's shaders; it is not timed.
        self.run(scene_name, scene, false, true).await?;
        let mut all = Vec::with_capacity(frames);
        for _ in 0..frames.max(1) {
            all.push(self.run(scene_name, scene, false, true).await?.1);
        }
        let median = |f: fn(&PassTimes) -> f64| {
            let mut v: Vec<f64> = all.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let times = PassTimes {
            raymarch: median(|t| t.raymarch),
            ao: median(|t| t.ao),
            interleave: median(|t| t.interleave),
            shade: median(|t| t.shade),
        };
        let source = if self.context.timestamps {
            TimingSource::Timestamps
        } else {
            TimingSource::WallClock
        };
        Ok((times, source))
    }

    /// The AO of `params.method` at each point (at most the adapter's largest texture side),
    /// evaluated by the same shader code as a frame's AO pass: the GPU twin of
    /// `cpu::ao_at_points`.
    pub async fn ao_at_points(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        params: &AoParams,
        points: &[crate::spec::AoPoint],
    ) -> Result<Vec<f32>, GpuError> {
        if params.method.is_screen_space() {
            return Err(GpuError::Unsupported(format!(
                "the {} method reads a frame's depth buffer and has no value at a lone point",
                params.method.name()
            )));
        }
        if !codegen::gpu_supports_settings(params.method, params.chords) {
            return Err(GpuError::Unsupported(format!(
                "the {} method with {} chords a side is a CPU-only f64 reference (the GPU's f32 twin takes at most {})",
                params.method.name(),
                params.chords,
                codegen::GPU_EXACT_MAX_CHORDS
            )));
        }
        let n = points.len() as u32;
        if n == 0 || n > self.context.max_texture_side {
            return Err(GpuError::Unsupported(format!(
                "{n} points: give 1 to {} at a time",
                self.context.max_texture_side
            )));
        }
        self.context.check_lost()?;
        let origin = scene.camera.position;
        let mut local = scene.camera_relative();
        // The shader is generated for the knobs it bakes in: the points' params, not the scene's.
        local.ao.method = params.method;
        local.ao.axis = params.axis;
        local.ao.derivative = params.derivative;
        local.ao.newton_steps = params.newton_steps;
        local.ao.pipes = params.pipes;
        local.ao.pipe_model = params.pipe_model;
        local.ao.pipe_steps =
            (params.pipe_model != crate::spec::PipeModel::Taylor).then_some(params.pipe_steps);
        local.ao.target_error = params.target_error.map(f64::from);
        local.ao.debug_pipes = params.debug_pipes;
        let (pipeline, values) = self.pipeline(scene_name, &local, Stage::AoPoints).await?;
        let device = &self.context.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let policy = StepPolicy::for_scene(&local);
        let uniform = buffer_init(
            device,
            "params",
            bytemuck::bytes_of(&GpuParams::new(&local, params, &policy)),
            wgpu::BufferUsages::UNIFORM,
        );
        let samples = buffer_init(
            device,
            "samples",
            bytemuck::cast_slice(&sample_buffer(params)),
            wgpu::BufferUsages::STORAGE,
        );
        let rays = buffer_init(
            device,
            "ray_dirs",
            bytemuck::cast_slice(&ray_buffer(params)),
            wgpu::BufferUsages::STORAGE,
        );
        let v4 = |v: glam::DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
        let probe: Vec<[[f32; 4]; 4]> = points
            .iter()
            .map(|p| {
                [
                    v4(p.position - origin),
                    v4(p.normal),
                    v4(p.view),
                    [p.rotation[0], p.rotation[1], 0.0, 0.0],
                ]
            })
            .collect();
        let probe = buffer_init(
            device,
            "probe points",
            bytemuck::cast_slice(&probe),
            wgpu::BufferUsages::STORAGE,
        );
        let heights = buffer_init(
            device,
            "heights",
            bytemuck::cast_slice(&codegen::height_buffer(scene)),
            wgpu::BufferUsages::STORAGE,
        );
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("probe ao"),
            size: wgpu::Extent3d {
                width: n,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: POINT_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ao_points"),
            layout: &self.layouts[&Stage::AoPoints],
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: samples.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: rays.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 8,
                    resource: probe.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 10,
                    resource: heights.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 12,
                    resource: values.as_entire_binding(),
                },
            ],
        });
        let view = target.create_view(&Default::default());
        let mut encoder = device.create_command_encoder(&Default::default());
        draw_fullscreen(
            &mut encoder,
            "ao_points",
            &[&view],
            &pipeline,
            &bind_group,
            None,
            None,
        );
        let (buffer, row) = copy_texture(device, &mut encoder, &target, n, 1, 4);
        self.context.queue.submit([encoder.finish()]);
        if let Some(e) = scope.pop().await {
            return Err(GpuError::Wgpu(e.to_string()));
        }
        let bytes = unpad(&map_read(&self.context, &buffer).await?, n, 1, 4, row);
        Ok(bytemuck::pod_collect_to_vec(&bytes))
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
    /// the interleaving filter, whose taps would cross the bands. On a software GPU the exact
    /// reference takes seconds, and the queue runs one submission at a time: the viewer
    /// renders its reference a band a frame, and keeps drawing meanwhile.
    pub fn begin_banded(&self, scene_name: &str, scene: &Scene) -> BandedFrame {
        let mut rendered = scene.clone();
        rendered.ao.interleave = false;
        BandedFrame {
            name: scene_name.to_string(),
            targets: None,
            next_row: 0,
            scene: scene.clone(),
            rendered,
        }
    }

    /// Renders the next `rows` rows of `banded` and waits for them; true once every row is done.
    pub async fn advance(&mut self, banded: &mut BandedFrame, rows: u32) -> Result<bool, GpuError> {
        let h = banded.scene.image.height();
        let band = banded.next_row..(banded.next_row + rows.max(1)).min(h);
        let targets = banded.targets.take();
        let (_, _, t) = self
            .run_into(
                &banded.name,
                &banded.rendered,
                false,
                false,
                targets,
                Some(band.clone()),
            )
            .await?;
        banded.targets = Some(t);
        banded.next_row = band.end;
        // Wait for the band, so that the caller can time it and size the next one.
        self.context.wait()?;
        Ok(banded.next_row >= h)
    }

    async fn run(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        read_back: bool,
        timed: bool,
    ) -> Result<(Option<Frame>, PassTimes, Targets), GpuError> {
        self.run_into(scene_name, scene, read_back, timed, None, None)
            .await
    }

    /// One frame's passes; into `targets` when given (else new ones), and only over `rows`
    /// when given (the rest of the targets is kept).
    async fn run_into(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        read_back: bool,
        timed: bool,
        targets: Option<Targets>,
        rows: Option<std::ops::Range<u32>>,
    ) -> Result<(Option<Frame>, PassTimes, Targets), GpuError> {
        if !codegen::gpu_supports_settings(scene.ao.method, scene.ao.chords) {
            return Err(GpuError::Unsupported(format!(
                "the {} method with {} chords a side is a CPU-only f64 reference (the GPU's f32 twin takes at most {}); use --backend cpu",
                scene.ao.method.name(),
                scene.ao.chords,
                codegen::GPU_EXACT_MAX_CHORDS
            )));
        }
        let (w, h) = (scene.image.width(), scene.image.height());
        let max = self.context.max_texture_side;
        if w > max || h > max {
            return Err(GpuError::Unsupported(format!(
                "{w}x{h} exceeds this adapter's largest texture side, {max}"
            )));
        }
        self.context.check_lost()?;
        // Camera-relative coordinates keep f32 precision far from the origin (docs/numerics.md).
        let scene = &scene.camera_relative();
        let ao = AoParams::new(&scene.ao);
        let policy = StepPolicy::for_scene(scene);
        let filtered = ao.interleave;
        let stages = frame_stages(scene);
        let mut keys = HashMap::new();
        for &stage in &stages {
            keys.insert(stage, self.pipeline(scene_name, scene, stage).await?);
        }

        let device = &self.context.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom_scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let uniform = buffer_init(
            device,
            "params",
            bytemuck::bytes_of(&GpuParams::new(scene, &ao, &policy)),
            wgpu::BufferUsages::UNIFORM,
        );
        let samples = buffer_init(
            device,
            "samples",
            bytemuck::cast_slice(&sample_buffer(&ao)),
            wgpu::BufferUsages::STORAGE,
        );
        let rays = buffer_init(
            device,
            "ray_dirs",
            bytemuck::cast_slice(&ray_buffer(&ao)),
            wgpu::BufferUsages::STORAGE,
        );
        let texture = |label: &str, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        };
        let t = targets.unwrap_or_else(|| Targets {
            position: texture("gbuffer position", GBUFFER_FORMAT),
            normal: texture("gbuffer normal", GBUFFER_FORMAT),
            albedo: texture("gbuffer albedo", GBUFFER_FORMAT),
            ao_raw: texture("ao raw", AO_FORMAT),
            ao_final: texture("ao filtered", AO_FORMAT),
            color: texture("color", GBUFFER_FORMAT),
        });
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let ao_for_shade = if filtered { &t.ao_final } else { &t.ao_raw };
        let heights = buffer_init(
            device,
            "heights",
            bytemuck::cast_slice(&codegen::height_buffer(scene)),
            wgpu::BufferUsages::STORAGE,
        );
        let environment = buffer_init(
            device,
            "environment",
            bytemuck::cast_slice(&params::environment_buffer(scene)),
            wgpu::BufferUsages::STORAGE,
        );
        let resources = |binding: u32| -> wgpu::BindingResource {
            match binding {
                0 => uniform.as_entire_binding(),
                1 => samples.as_entire_binding(),
                4 => rays.as_entire_binding(),
                10 => heights.as_entire_binding(),
                11 => environment.as_entire_binding(),
                _ => unreachable!("textures and values are bound per stage"),
            }
        };
        let views: HashMap<u32, wgpu::TextureView> = [
            (2, view(&t.position)),
            (3, view(&t.normal)),
            (5, view(&t.ao_raw)),
            (6, view(&t.albedo)),
            (7, view(ao_for_shade)),
        ]
        .into_iter()
        .collect();

        let query_set = (timed && self.context.timestamps).then(|| {
            device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 8,
            })
        });

        let mut wall = Vec::new();
        let mut encoder = device.create_command_encoder(&Default::default());
        for (i, &stage) in stages.iter().enumerate() {
            let entries: Vec<wgpu::BindGroupEntry> = stage_bindings(stage)
                .iter()
                .map(|&(binding, kind)| wgpu::BindGroupEntry {
                    binding,
                    resource: match kind {
                        Binding::Texture => wgpu::BindingResource::TextureView(&views[&binding]),
                        _ if binding == 12 => keys[&stage].1.as_entire_binding(),
                        _ => resources(binding),
                    },
                })
                .collect();
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(stage.name()),
                layout: &self.layouts[&stage],
                entries: &entries,
            });
            let outputs: Vec<wgpu::TextureView> = match stage {
                Stage::Raymarch => vec![view(&t.position), view(&t.normal), view(&t.albedo)],
                Stage::Ao => vec![view(&t.ao_raw)],
                Stage::Interleave => vec![view(&t.ao_final)],
                Stage::Shade => vec![view(&t.color)],
                Stage::AoPoints => unreachable!("not a pass of a frame"),
            };
            let timestamp_writes = query_set.as_ref().map(|q| wgpu::RenderPassTimestampWrites {
                query_set: q,
                beginning_of_pass_write_index: Some(2 * i as u32),
                end_of_pass_write_index: Some(2 * i as u32 + 1),
            });
            let outputs: Vec<&wgpu::TextureView> = outputs.iter().collect();
            draw_fullscreen(
                &mut encoder,
                stage.name(),
                &outputs,
                &keys[&stage].0,
                &bind_group,
                timestamp_writes,
                rows.clone().map(|r| (w, r)),
            );
            if timed && query_set.is_none() {
                let start = Instant::now();
                let done = std::mem::replace(
                    &mut encoder,
                    device.create_command_encoder(&Default::default()),
                );
                self.context.queue.submit([done.finish()]);
                self.context.wait()?;
                wall.push((stage, start.elapsed().as_secs_f64() * 1e3));
            }
        }

        let timestamp_readback = query_set.as_ref().map(|q| {
            let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 64,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let readback = readback_buffer(device, 64);
            encoder.resolve_query_set(q, 0..2 * stages.len() as u32, &resolve, 0);
            encoder.copy_buffer_to_buffer(&resolve, 0, &readback, 0, 64);
            readback
        });
        let readbacks = read_back.then(|| {
            [
                (&t.color, 16u32),
                (&t.ao_final, 16),
                (&t.ao_raw, 16),
                (&t.position, 16),
                (&t.normal, 16),
                (&t.albedo, 16),
            ]
            .map(|(tex, bpp)| copy_texture(device, &mut encoder, tex, w, h, bpp))
        });
        self.context.queue.submit([encoder.finish()]);
        if let Some(e) = oom_scope.pop().await {
            return Err(GpuError::Wgpu(e.to_string()));
        }
        if let Some(e) = scope.pop().await {
            return Err(GpuError::Wgpu(e.to_string()));
        }

        let mut times = PassTimes::default();
        if let Some(buf) = timestamp_readback {
            let ticks: Vec<u64> =
                bytemuck::cast_slice(&map_read(&self.context, &buf).await?).to_vec();
            let period = self.context.queue.get_timestamp_period() as f64 * 1e-6;
            for (i, &stage) in stages.iter().enumerate() {
                let ms = ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * period;
                set_time(&mut times, stage, ms);
            }
        } else {
            for (stage, ms) in wall {
                set_time(&mut times, stage, ms);
            }
        }
        let frame = match readbacks {
            None => None,
            Some([color, ao_final, ao_raw, position, normal, albedo]) => {
                let ctx = &self.context;
                let color = unpad(&map_read(ctx, &color.0).await?, w, h, 16, color.1);
                let raw = unpad(&map_read(ctx, &ao_raw.0).await?, w, h, 16, ao_raw.1);
                let ao_bytes = if filtered {
                    unpad(&map_read(ctx, &ao_final.0).await?, w, h, 16, ao_final.1)
                } else {
                    raw.clone()
                };
                let pos = unpad(&map_read(ctx, &position.0).await?, w, h, 16, position.1);
                let normal = unpad(&map_read(ctx, &normal.0).await?, w, h, 16, normal.1);
                let albedo = unpad(&map_read(ctx, &albedo.0).await?, w, h, 16, albedo.1);
                // Copied into typed vectors: a Vec<u8> need not be aligned for f32.
                let color: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&color);
                // The AO is each texel's first channel; the bent normal stays on the GPU.
                let first = |bytes: &[u8]| -> Vec<f32> {
                    let texels: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(bytes);
                    texels.iter().map(|t| t[0]).collect()
                };
                let ao_values: Vec<f32> = first(&ao_bytes);
                let raw: Vec<f32> = first(&raw);
                let pos: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&pos);
                let normal: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&normal);
                let albedo: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&albedo);
                use crate::frame::count_non_finite as count;
                let non_finite = crate::frame::NonFinite {
                    raymarch: (0..pos.len())
                        .filter(|&i| pos[i][3] >= 0.0)
                        .map(|i| count(pos[i].iter().chain(&normal[i]).chain(&albedo[i])))
                        .sum(),
                    ao: count(&raw),
                    interleave: if filtered { count(&ao_values) } else { 0 },
                    shade: count(color.iter().flat_map(|c| &c[..3])),
                };
                Some(Frame {
                    width: w,
                    height: h,
                    color: color.iter().map(|c| [c[0], c[1], c[2]]).collect(),
                    ao: ao_values,
                    depth: pos
                        .iter()
                        .map(|p| if p[3] < 0.0 { f32::INFINITY } else { p[3] })
                        .collect(),
                    non_finite,
                    sdf_evals: None,
                })
            }
        };
        Ok((frame, times, t))
    }
}

/// A pipeline that draws one triangle over the viewport (`wgsl/fullscreen.wgsl`) and runs
/// `entry_point` of `module` for every pixel of `targets`.
fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    module: &wgpu::ShaderModule,
    entry_point: &str,
    targets: &[wgpu::TextureFormat],
) -> wgpu::RenderPipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    let targets: Vec<Option<wgpu::ColorTargetState>> =
        targets.iter().map(|&format| Some(format.into())).collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_fullscreen"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(entry_point),
            compilation_options: Default::default(),
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Records one full-viewport pass of `pipeline` into `views`: cleared first, or, over `rows`
/// only, kept elsewhere.
fn draw_fullscreen(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    views: &[&wgpu::TextureView],
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites>,
    rows: Option<(u32, std::ops::Range<u32>)>,
) {
    let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = views
        .iter()
        .map(|view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: match rows {
                        Some(_) => wgpu::LoadOp::Load,
                        None => wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    },
                    store: wgpu::StoreOp::Store,
                },
            })
        })
        .collect();
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &attachments,
        depth_stencil_attachment: None,
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    if let Some((width, r)) = rows {
        pass.set_scissor_rect(0, r.start, width, r.end - r.start);
    }
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[]);
    pass.draw(0..3, 0..1);
}

fn set_time(times: &mut PassTimes, stage: Stage, ms: f64) {
    match stage {
        Stage::Raymarch => times.raymarch = ms,
        Stage::Ao => times.ao = ms,
        Stage::Interleave => times.interleave = ms,
        Stage::Shade => times.shade = ms,
        Stage::AoPoints => {}
    }
}

fn buffer_init(
    device: &wgpu::Device,
    label: &str,
    bytes: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytes,
        usage,
    })
}

fn readback_buffer(device: &wgpu::Device, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Copies a texture into a buffer with rows padded to wgpu's alignment; returns the buffer and
/// its padded row length.
fn copy_texture(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    w: u32,
    h: u32,
    bytes_per_pixel: u32,
) -> (wgpu::Buffer, u32) {
    let row = (w * bytes_per_pixel).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = readback_buffer(device, row as u64 * h as u64);
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    (buffer, row)
}

fn unpad(bytes: &[u8], w: u32, h: u32, bytes_per_pixel: u32, row: u32) -> Vec<u8> {
    // usize throughout: 16384 × 16384 × 16 bytes is 2^32.
    let line = w as usize * bytes_per_pixel as usize;
    let mut out = Vec::with_capacity(line * h as usize);
    for y in 0..h as usize {
        let start = y * row as usize;
        out.extend_from_slice(&bytes[start..start + line]);
    }
    out
}

async fn map_read(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let result: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>> = Arc::new(Mutex::new(None));
    let slot = result.clone();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        if let Ok(mut s) = slot.lock() {
            *s = Some(r);
        }
    });
    ctx.wait()?;
    let status = result.lock().ok().and_then(|mut s| s.take());
    match status {
        Some(Ok(())) => {}
        Some(Err(e)) => return Err(GpuError::Wgpu(format!("reading back: {e}"))),
        None => {
            return Err(GpuError::Wgpu(
                "reading back: the buffer was never mapped".into(),
            ));
        }
    }
    let bytes = buffer
        .get_mapped_range(..)
        .map_err(|e| GpuError::Wgpu(format!("reading back: {e}")))?
        .to_vec();
    buffer.unmap();
    Ok(bytes)
}
