//! A scene made ready for the GPU once: its AO parameters (the sample set's Lloyd relaxation),
//! pipelines, buffers, render targets and bind groups, built per scene structure, settings
//! and image size. A frame of it writes its uniforms and records its passes, nothing more:
//! a moving camera or a playing animation changes only the uniforms.

use std::sync::Arc;
use std::time::Instant;

use super::encode::Timestamps;
use super::reflect::{self, Resource};
use super::{
    GpuContext, GpuError, PassTimes, Pipelines, buffer_init, copy_texture, draw_fullscreen,
    map_read, params, set_time, unpad,
};
use crate::codegen::{self, Positions, Shader, Stage};
use crate::frame::Frame;
use crate::scene::{AoSettings, Scene};
use crate::spec::{AoParams, StepPolicy};

/// f32 values travel as their bits in uint targets: exact, and renderable on GL and WebGPU,
/// which cannot render to float32 formats.
pub(super) const GBUFFER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The AO pass's target: x = AO, yzw = the bent normal.
pub(super) const AO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The probe's target: the AO only.
pub(super) const POINT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// The colour targets each stage writes, in `@location` order.
pub(super) fn stage_targets(stage: Stage) -> &'static [wgpu::TextureFormat] {
    match stage {
        Stage::Raymarch => &[GBUFFER_FORMAT, GBUFFER_FORMAT],
        Stage::Ao | Stage::Interleave => &[AO_FORMAT],
        Stage::AoPoints => &[POINT_FORMAT],
        Stage::Shade => &[GBUFFER_FORMAT],
        Stage::Fused => &[GBUFFER_FORMAT, AO_FORMAT, GBUFFER_FORMAT],
    }
}

/// The passes of a frame with these settings: the one fused pass where it can and `fuse` asks
/// for it, else the four apart, with the interleaving filter only where it interleaves.
pub(super) fn frame_stages(settings: &AoSettings, fuse: bool) -> Vec<Stage> {
    if fuse && Stage::fuses(settings) {
        return vec![Stage::Fused];
    }
    let filtered = settings.method.interleaves(settings.interleave);
    Stage::FRAME
        .into_iter()
        .filter(|&s| s != Stage::Interleave || filtered)
        .collect()
}

/// What one frame of a scene hands the GPU: the camera-relative scene (f32 precision far
/// from the origin, docs/numerics.md) and each pass's shader with its values.
pub(super) struct FrameInputs {
    pub scene: Scene,
    pub shaders: Vec<(Stage, Shader)>,
}

impl FrameInputs {
    pub fn new(scene: &Scene, positions: Positions, fuse: bool) -> Self {
        let scene = scene.camera_relative();
        let shaders = frame_stages(&scene.ao, fuse)
            .into_iter()
            .map(|stage| (stage, codegen::assemble(&scene, stage, positions)))
            .collect();
        Self { scene, shaders }
    }
}

/// The buffers every pass of a scene may bind, by their WGSL names.
pub(super) struct SceneBuffers {
    params: wgpu::Buffer,
    samples: wgpu::Buffer,
    ray_dirs: wgpu::Buffer,
    heights: wgpu::Buffer,
    environment_pixels: wgpu::Buffer,
}

impl SceneBuffers {
    /// `scene` is camera-relative; `params` holds the uniform block's values until the next
    /// [`Self::write_params`].
    pub fn new(device: &wgpu::Device, scene: &Scene, ao: &AoParams) -> Self {
        let policy = StepPolicy::for_scene(scene);
        let storage =
            |label, bytes: &[u8]| buffer_init(device, label, bytes, wgpu::BufferUsages::STORAGE);
        Self {
            params: buffer_init(
                device,
                "params",
                bytemuck::bytes_of(&params::GpuParams::new(scene, ao, &policy)),
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
            samples: storage("samples", bytemuck::cast_slice(&params::sample_buffer(ao))),
            ray_dirs: storage("ray_dirs", bytemuck::cast_slice(&params::ray_buffer(ao))),
            heights: storage(
                "heights",
                bytemuck::cast_slice(&codegen::height_buffer(scene)),
            ),
            environment_pixels: storage(
                "environment",
                bytemuck::cast_slice(&params::environment_buffer(scene)),
            ),
        }
    }

    /// Rewrites the uniform block for `scene` (its camera, lights and time).
    pub fn write_params(&self, queue: &wgpu::Queue, scene: &Scene, ao: &AoParams) {
        let policy = StepPolicy::for_scene(scene);
        let block = params::GpuParams::new(scene, ao, &policy);
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&block));
    }

    pub fn resource(&self, name: &str) -> Option<Resource<'_>> {
        Some(Resource::Buffer(match name {
            "params" => &self.params,
            "samples" => &self.samples,
            "ray_dirs" => &self.ray_dirs,
            "heights" => &self.heights,
            "environment_pixels" => &self.environment_pixels,
            _ => return None,
        }))
    }
}

/// The `scene_uniform` buffer of one pass: its shader's values, padded to one vec4 at least
/// (a binding cannot be empty), refused where the adapter's uniform buffers are smaller.
pub(super) fn values_buffer(ctx: &GpuContext, shader: &Shader) -> Result<wgpu::Buffer, GpuError> {
    let slots = shader.values.slots.len().max(1);
    let limit = ctx.device.limits().max_uniform_buffer_binding_size as usize / 16;
    if slots > limit {
        return Err(GpuError::Unsupported(format!(
            "the scene has {slots} vec4 of values, more than this adapter's uniform buffers hold ({limit})"
        )));
    }
    let mut padded = shader.values.slots.clone();
    padded.resize(slots, [0.0; 4]);
    Ok(buffer_init(
        &ctx.device,
        "scene values",
        bytemuck::cast_slice(&padded),
        wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    ))
}

/// A frame's render targets.
pub(super) struct Targets {
    pub position: wgpu::Texture,
    pub normal: wgpu::Texture,
    pub ao_raw: wgpu::Texture,
    pub ao_final: wgpu::Texture,
    pub color: wgpu::Texture,
}

impl Targets {
    fn new(device: &wgpu::Device, w: u32, h: u32) -> Self {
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
        Self {
            position: texture("gbuffer position", GBUFFER_FORMAT),
            normal: texture("gbuffer normal", GBUFFER_FORMAT),
            ao_raw: texture("ao raw", AO_FORMAT),
            ao_final: texture("ao filtered", AO_FORMAT),
            color: texture("color", GBUFFER_FORMAT),
        }
    }

    /// The view a pass reads as `name` in its WGSL.
    fn input(&self, name: &str, filtered: bool) -> Option<&wgpu::Texture> {
        Some(match name {
            "gbuf_position" => &self.position,
            "gbuf_normal" => &self.normal,
            "ao_raw" => &self.ao_raw,
            "ao_final" if filtered => &self.ao_final,
            "ao_final" => &self.ao_raw,
            _ => return None,
        })
    }

    /// The targets `stage` writes, in `@location` order.
    fn outputs(&self, stage: Stage) -> Vec<&wgpu::Texture> {
        match stage {
            Stage::Raymarch => vec![&self.position, &self.normal],
            Stage::Ao => vec![&self.ao_raw],
            Stage::Interleave => vec![&self.ao_final],
            Stage::Shade => vec![&self.color],
            Stage::Fused => vec![&self.color, &self.ao_raw, &self.position],
            Stage::AoPoints => Vec::new(),
        }
    }
}

/// What decides everything a prepared scene holds but its uniforms: the AO settings, the
/// image size, each pass's WGSL, and the scene's height maps and environment map (the same
/// loaded assets, compared by identity).
struct Fingerprint {
    ao: AoSettings,
    size: (u32, u32),
    sources: Vec<(Stage, String)>,
    heights: Vec<Arc<[f32]>>,
    environment: Option<Arc<[[f32; 3]]>>,
}

impl Fingerprint {
    fn of(inputs: &FrameInputs) -> Self {
        let scene = &inputs.scene;
        Self {
            ao: scene.ao.clone(),
            size: (scene.image.width(), scene.image.height()),
            sources: inputs
                .shaders
                .iter()
                .map(|(stage, s)| (*stage, s.source.clone()))
                .collect(),
            heights: height_maps(scene),
            environment: scene
                .lighting
                .environment
                .as_ref()
                .map(|e| e.pixels.clone()),
        }
    }

    fn matches(&self, inputs: &FrameInputs) -> bool {
        let other = &inputs.scene;
        let heights = height_maps(other);
        self.ao == other.ao
            && self.size == (other.image.width(), other.image.height())
            && self.sources.len() == inputs.shaders.len()
            && self
                .sources
                .iter()
                .zip(&inputs.shaders)
                .all(|((s, a), (t, b))| s == t && *a == b.source)
            && self.heights.len() == heights.len()
            && self
                .heights
                .iter()
                .zip(&heights)
                .all(|(a, b)| Arc::ptr_eq(a, b))
            && match (&self.environment, &other.lighting.environment) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, &b.pixels),
                _ => false,
            }
    }
}

/// The samples of every height map the scene reads, shared with the scene (compared by identity).
fn height_maps(scene: &Scene) -> Vec<Arc<[f32]>> {
    scene
        .height_maps()
        .iter()
        .map(|m| m.samples.clone())
        .collect()
}

/// One pass of a prepared frame.
struct Pass {
    stage: Stage,
    pipeline: wgpu::RenderPipeline,
    values: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    outputs: Vec<wgpu::TextureView>,
}

/// A scene ready to render (see the module's doc).
pub struct PreparedScene {
    fingerprint: Fingerprint,
    name: String,
    /// The parameters of the scene's `[ao]`, built once.
    pub ao: AoParams,
    buffers: SceneBuffers,
    pub(super) targets: Targets,
    passes: Vec<Pass>,
    timestamps: Option<Timestamps>,
}

impl PreparedScene {
    /// Builds everything a frame of `inputs` needs; `scene_name` labels shader errors.
    pub(super) async fn new(
        ctx: &GpuContext,
        pipelines: &Pipelines,
        scene_name: &str,
        inputs: &FrameInputs,
    ) -> Result<Self, GpuError> {
        let scene = &inputs.scene;
        let (w, h) = (scene.image.width(), scene.image.height());
        let mut built = Vec::with_capacity(inputs.shaders.len());
        for (stage, shader) in &inputs.shaders {
            built.push((
                *stage,
                pipelines
                    .get_or_build(scene_name, *stage, &shader.source)
                    .await?,
            ));
        }
        let device = &ctx.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom_scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let ao = AoParams::new(&scene.ao);
        let buffers = SceneBuffers::new(device, scene, &ao);
        let targets = Targets::new(device, w, h);
        let filtered = ao.interleave;
        let mut passes = Vec::with_capacity(built.len());
        for ((stage, shader), (_, pipeline)) in inputs.shaders.iter().zip(built) {
            let values = values_buffer(ctx, shader)?;
            let views: Vec<(String, wgpu::TextureView)> = pipeline
                .slots
                .iter()
                .filter_map(|s| {
                    let t = targets.input(&s.name, filtered)?;
                    Some((s.name.clone(), t.create_view(&Default::default())))
                })
                .collect();
            let bind_group = reflect::bind_group(
                device,
                stage.name(),
                &pipeline.layout,
                &pipeline.slots,
                |name| match name {
                    "scene_uniform" => Some(Resource::Buffer(&values)),
                    _ => buffers.resource(name).or_else(|| {
                        views
                            .iter()
                            .find(|(n, _)| n == name)
                            .map(|(_, v)| Resource::Texture(v))
                    }),
                },
            )
            .map_err(GpuError::Wgpu)?;
            let outputs = targets
                .outputs(*stage)
                .into_iter()
                .map(|t| t.create_view(&Default::default()))
                .collect();
            passes.push(Pass {
                stage: *stage,
                pipeline: pipeline.pipeline,
                values,
                bind_group,
                outputs,
            });
        }
        // Two queries a pass, at most four passes.
        let timestamps = ctx.timestamps.then(|| Timestamps::new(device, 4));
        if let Some(e) = oom_scope.pop().await {
            return Err(GpuError::Wgpu(e.to_string()));
        }
        if let Some(e) = scope.pop().await {
            return Err(GpuError::Wgpu(e.to_string()));
        }
        Ok(Self {
            fingerprint: Fingerprint::of(inputs),
            name: scene_name.to_string(),
            ao,
            buffers,
            targets,
            passes,
            timestamps,
        })
    }

    /// Whether a frame of `inputs` can be drawn by this preparation, its uniforms rewritten.
    pub(super) fn fits(&self, scene_name: &str, inputs: &FrameInputs) -> bool {
        self.name == scene_name && self.fingerprint.matches(inputs)
    }

    /// Rewrites the uniforms for `inputs`, which [`Self::fits`].
    pub(super) fn write(&self, queue: &wgpu::Queue, inputs: &FrameInputs) {
        self.buffers.write_params(queue, &inputs.scene, &self.ao);
        for (pass, (_, shader)) in self.passes.iter().zip(&inputs.shaders) {
            if !shader.values.slots.is_empty() {
                queue.write_buffer(&pass.values, 0, bytemuck::cast_slice(&shader.values.slots));
            }
        }
    }

    /// The AO target a frame's shading read: the filtered one where it interleaves.
    pub(super) fn ao_target(&self) -> &wgpu::Texture {
        if self.ao.interleave {
            &self.targets.ao_final
        } else {
            &self.targets.ao_raw
        }
    }

    /// Records and submits the frame's passes, over `rows` only when given (the rest of the
    /// targets is kept); timed per pass with `timed`, and read back with `read_back`.
    pub(super) async fn draw(
        &self,
        ctx: &GpuContext,
        read_back: bool,
        timed: bool,
        rows: Option<std::ops::Range<u32>>,
    ) -> Result<(Option<Frame>, PassTimes), GpuError> {
        ctx.check_lost()?;
        let device = &ctx.device;
        let (w, h) = (self.fingerprint.size.0, self.fingerprint.size.1);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let stamps = self.timestamps.as_ref().filter(|_| timed);
        let mut wall = Vec::new();
        let mut encoder = device.create_command_encoder(&Default::default());
        for (i, pass) in self.passes.iter().enumerate() {
            let timestamp_writes = stamps.map(|t| t.writes(i));
            let outputs: Vec<&wgpu::TextureView> = pass.outputs.iter().collect();
            draw_fullscreen(
                &mut encoder,
                pass.stage.name(),
                &outputs,
                &pass.pipeline,
                &pass.bind_group,
                timestamp_writes,
                rows.clone().map(|r| (w, r)),
            );
            if timed && stamps.is_none() {
                let start = Instant::now();
                let done = std::mem::replace(
                    &mut encoder,
                    device.create_command_encoder(&Default::default()),
                );
                ctx.queue.submit([done.finish()]);
                ctx.wait()?;
                wall.push((pass.stage, start.elapsed().as_secs_f64() * 1e3));
            }
        }
        if let Some(t) = stamps {
            t.resolve(&mut encoder);
        }
        let t = &self.targets;
        let readbacks = read_back.then(|| {
            [
                self.ao_target(),
                &t.ao_raw,
                &t.color,
                &t.position,
                &t.normal,
            ]
            .map(|tex| copy_texture(device, &mut encoder, tex, w, h, 16))
        });
        ctx.queue.submit([encoder.finish()]);
        if let Some(e) = scope.pop().await {
            return Err(GpuError::Wgpu(e.to_string()));
        }
        let mut times = PassTimes::default();
        if let Some(t) = stamps {
            let ms = t.read(ctx, self.passes.len()).await?;
            for (pass, ms) in self.passes.iter().zip(ms) {
                set_time(&mut times, pass.stage, ms);
            }
        } else {
            for (stage, ms) in wall {
                set_time(&mut times, stage, ms);
            }
        }
        let frame = match readbacks {
            None => None,
            Some(buffers) => {
                let mut texels: Vec<Vec<[f32; 4]>> = Vec::with_capacity(buffers.len());
                // Each staging buffer is dropped once read, so that at most one is alive beside
                // the texels (the memory estimate, cli::budget).
                for (buffer, row) in buffers {
                    let bytes = unpad(&map_read(ctx, &buffer).await?, w, h, 16, row);
                    // Copied into typed vectors: a Vec<u8> need not be aligned for f32.
                    texels.push(bytemuck::pod_collect_to_vec(&bytes));
                }
                Some(self.frame_of(w, h, &texels))
            }
        };
        Ok((frame, times))
    }

    /// The frame read back from the AO, raw AO, colour, position and normal targets.
    fn frame_of(&self, w: u32, h: u32, texels: &[Vec<[f32; 4]>]) -> Frame {
        let [ao, raw, color, pos, normal] = texels else {
            unreachable!("draw reads five targets back")
        };
        // The AO is each texel's first channel; the bent normal stays on the GPU.
        let first = |t: &[[f32; 4]]| -> Vec<f32> { t.iter().map(|t| t[0]).collect() };
        let ao_values = first(ao);
        use crate::frame::count_non_finite as count;
        let non_finite = crate::frame::NonFinite {
            raymarch: (0..pos.len())
                .filter(|&i| pos[i][3] >= 0.0)
                .map(|i| count(pos[i].iter().chain(&normal[i])))
                .sum(),
            ao: count(&first(raw)),
            interleave: if self.ao.interleave {
                count(&ao_values)
            } else {
                0
            },
            shade: count(color.iter().flat_map(|c| &c[..3])),
        };
        Frame {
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
        }
    }
}
