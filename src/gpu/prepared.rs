//! A scene made ready for the GPU once: its AO parameters (the sample set's Lloyd relaxation),
//! pipelines, buffers, render targets and bind groups, built per scene structure, settings
//! and image size. A frame of it writes its uniforms and records its passes, nothing more:
//! a moving camera or a playing animation changes only the uniforms.

use std::sync::Arc;
use std::time::Instant;

use super::encode::Timestamps;
use super::reflect::{self, Resource};
use super::{
    GpuContext, GpuError, PassTimes, Pipelines, add_time, buffer_init, copy_texture,
    draw_fullscreen, map_read, params, unpad,
};
use crate::codegen::{self, Positions, Shader, Stage};
use crate::contract::{AoParams, StepPolicy};
use crate::frame::Frame;
use crate::scene::Scene;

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
        Stage::Ao | Stage::Interleave | Stage::Denoise { .. } => &[AO_FORMAT],
        Stage::AoPoints => &[POINT_FORMAT],
        Stage::Shade => &[GBUFFER_FORMAT],
        Stage::Fused => &[GBUFFER_FORMAT, AO_FORMAT, GBUFFER_FORMAT],
    }
}

/// The passes of a frame with these settings: the one fused pass where it can and `fuse` asks
/// for it, else those apart (`Stage::frame`).
pub(super) fn frame_stages(params: &AoParams, fuse: bool) -> Vec<Stage> {
    if fuse && Stage::fuses(params) {
        return vec![Stage::Fused];
    }
    Stage::frame(params)
}

/// What one frame of a scene hands the GPU: the camera-relative scene (f32 precision far
/// from the origin, docs/numerics.md), the contract of its AO settings, and each pass's shader
/// with its values.
pub(super) struct FrameInputs {
    pub scene: Scene,
    pub params: AoParams,
    pub shaders: Vec<(Stage, Shader)>,
}

impl FrameInputs {
    pub fn new(scene: &Scene, positions: Positions, fuse: bool) -> Self {
        let scene = scene.camera_relative();
        let params = AoParams::for_scene(&scene);
        let shaders = frame_stages(&params, fuse)
            .into_iter()
            .map(|stage| (stage, codegen::assemble(&scene, &params, stage, positions)))
            .collect();
        Self {
            scene,
            params,
            shaders,
        }
    }
}

/// The buffers every pass of a scene may bind, by their WGSL names.
pub(super) struct SceneBuffers {
    params: wgpu::Buffer,
    samples: wgpu::Buffer,
    pattern_rotations: wgpu::Buffer,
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
                bytemuck::bytes_of(&params::GpuParams::new(scene, ao, &policy, 0)),
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
            samples: storage("samples", bytemuck::cast_slice(&params::sample_buffer(ao))),
            pattern_rotations: storage(
                "pattern rotations",
                bytemuck::cast_slice(&params::pattern_buffer(ao)),
            ),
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

    /// Rewrites the uniform block for `scene` (its camera, lights and time), the frame index of
    /// `ao` and the frames already `accumulated`.
    pub fn write_params(
        &self,
        queue: &wgpu::Queue,
        scene: &Scene,
        ao: &AoParams,
        accumulated: u32,
    ) {
        let policy = StepPolicy::for_scene(scene);
        self.write_block(
            queue,
            &params::GpuParams::new(scene, ao, &policy, accumulated),
        );
    }

    pub fn write_block(&self, queue: &wgpu::Queue, block: &params::GpuParams) {
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(block));
    }

    pub fn resource(&self, name: &str) -> Option<Resource<'_>> {
        Some(Resource::Buffer(match name {
            "params" => &self.params,
            "samples" => &self.samples,
            "pattern_rotations" => &self.pattern_rotations,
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
    /// The filter's outputs, where the frame filters its AO: one, or two that the à-trous
    /// iterations write in turn, the last into the first ("ao final").
    pub ao_filtered: Vec<wgpu::Texture>,
    /// The accumulated frames, where they accumulate: the AO pass's last output.
    pub ao_history: Option<wgpu::Texture>,
    pub color: wgpu::Texture,
}

impl Targets {
    fn new(device: &wgpu::Device, w: u32, h: u32, stages: &[Stage], accumulates: bool) -> Self {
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
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        };
        let filters = stages.iter().filter(|s| s.filters()).count();
        Self {
            position: texture("gbuffer position", GBUFFER_FORMAT),
            normal: texture("gbuffer normal", GBUFFER_FORMAT),
            ao_raw: texture("ao raw", AO_FORMAT),
            ao_filtered: ["ao final", "ao filtered"]
                .iter()
                .take(filters.min(2))
                .map(|label| texture(label, AO_FORMAT))
                .collect(),
            ao_history: accumulates.then(|| texture("ao history", AO_FORMAT)),
            color: texture("color", GBUFFER_FORMAT),
        }
    }

    /// The AO target that shading reads: the last filter's output, else the AO pass's.
    pub fn ao_final(&self) -> &wgpu::Texture {
        self.ao_filtered.first().unwrap_or(&self.ao_raw)
    }

    /// The AO target the `k`-th of `filters` filter passes writes: the last writes "ao final".
    fn filter_output(&self, k: usize, filters: usize) -> &wgpu::Texture {
        &self.ao_filtered[(filters - 1 - k) % self.ao_filtered.len()]
    }

    /// The view pass `i` of `stages` reads as `name` in its WGSL: a filter's `ao_raw` is the AO
    /// it filters, the last filter's output or the AO pass's.
    fn input(&self, stages: &[Stage], i: usize, name: &str) -> Option<&wgpu::Texture> {
        let filters = stages.iter().filter(|s| s.filters()).count();
        let k = stages[..i].iter().filter(|s| s.filters()).count();
        Some(match name {
            "gbuf_position" => &self.position,
            "gbuf_normal" => &self.normal,
            "ao_raw" if stages[i].filters() && k > 0 => self.filter_output(k - 1, filters),
            "ao_raw" => &self.ao_raw,
            "ao_final" => self.ao_final(),
            "ao_history" => self.ao_history.as_ref()?,
            _ => return None,
        })
    }

    /// The targets pass `i` of `stages` writes, in `@location` order.
    fn outputs(&self, stages: &[Stage], i: usize) -> Vec<&wgpu::Texture> {
        let filters = stages.iter().filter(|s| s.filters()).count();
        let k = stages[..i].iter().filter(|s| s.filters()).count();
        match stages[i] {
            Stage::Raymarch => vec![&self.position, &self.normal],
            Stage::Ao => vec![&self.ao_raw],
            Stage::Interleave | Stage::Denoise { .. } => vec![self.filter_output(k, filters)],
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
    ao: AoParams,
    size: (u32, u32),
    sources: Vec<(Stage, String)>,
    heights: Vec<Arc<[f32]>>,
    environment: Option<Arc<[[f32; 3]]>>,
}

impl Fingerprint {
    fn of(inputs: &FrameInputs) -> Self {
        let scene = &inputs.scene;
        Self {
            ao: inputs.params.without_frame_index(),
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
        self.ao == inputs.params.without_frame_index()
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
    pub params: AoParams,
    buffers: SceneBuffers,
    pub(super) targets: Targets,
    passes: Vec<Pass>,
    timestamps: Option<Timestamps>,
    /// The uniform block last written, whose frame index and accumulation weight each
    /// accumulated frame of a draw rewrites.
    block: std::cell::Cell<params::GpuParams>,
}

/// The most passes a frame times with timestamp queries: the raymarch, the AO pass, three
/// filter iterations and shading, with room.
const TIMED_PASSES: u32 = 8;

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
        let ao = inputs.params.clone();
        let buffers = SceneBuffers::new(device, scene, &ao);
        let stages: Vec<Stage> = inputs.shaders.iter().map(|(s, _)| *s).collect();
        let targets = Targets::new(device, w, h, &stages, ao.accumulates());
        let mut passes = Vec::with_capacity(built.len());
        for (i, ((stage, shader), (_, pipeline))) in inputs.shaders.iter().zip(built).enumerate() {
            let values = values_buffer(ctx, shader)?;
            let views: Vec<(String, wgpu::TextureView)> = pipeline
                .slots
                .iter()
                .filter_map(|s| {
                    let t = targets.input(&stages, i, &s.name)?;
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
                .outputs(&stages, i)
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
        let timestamps = ctx
            .timestamps
            .then(|| Timestamps::new(device, TIMED_PASSES));
        if let Some(e) = oom_scope.pop().await {
            return Err(GpuError::Wgpu(e.to_string()));
        }
        if let Some(e) = scope.pop().await {
            return Err(GpuError::Wgpu(e.to_string()));
        }
        let policy = StepPolicy::for_scene(scene);
        Ok(Self {
            fingerprint: Fingerprint::of(inputs),
            name: scene_name.to_string(),
            block: std::cell::Cell::new(params::GpuParams::new(scene, &ao, &policy, 0)),
            params: ao,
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

    /// Rewrites the uniforms for `inputs`, which [`Self::fits`] (its frame index included).
    pub(super) fn write(&self, queue: &wgpu::Queue, inputs: &FrameInputs) {
        let policy = StepPolicy::for_scene(&inputs.scene);
        self.block.set(params::GpuParams::new(
            &inputs.scene,
            &inputs.params,
            &policy,
            0,
        ));
        self.buffers
            .write_params(queue, &inputs.scene, &inputs.params, 0);
        for (pass, (_, shader)) in self.passes.iter().zip(&inputs.shaders) {
            if !shader.values.slots.is_empty() {
                queue.write_buffer(&pass.values, 0, bytemuck::cast_slice(&shader.values.slots));
            }
        }
    }

    /// The AO target a frame's shading read: the filter's output where it filters.
    pub(super) fn ao_target(&self) -> &wgpu::Texture {
        self.targets.ao_final()
    }

    /// Records and submits the frame's passes, over `rows` only when given (the rest of the
    /// targets is kept); timed per pass with `timed`, and read back with `read_back`.
    /// `frames` are the accumulated frames to draw, from the frame index last written: the AO
    /// pass of frame k blends into the k frames before it; the G-buffer is marched before the
    /// first and the AO filtered and shaded after the last. A frame that does not accumulate
    /// is `0..1`.
    pub(super) async fn draw(
        &self,
        ctx: &GpuContext,
        read_back: bool,
        timed: bool,
        rows: Option<std::ops::Range<u32>>,
        frames: std::ops::Range<u32>,
    ) -> Result<(Option<Frame>, PassTimes), GpuError> {
        ctx.check_lost()?;
        let device = &ctx.device;
        let (w, h) = (self.fingerprint.size.0, self.fingerprint.size.1);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        // Timestamps time a draw of one frame; one of many accumulated frames is timed by
        // the wall clock, pass by pass.
        let single = frames.len() <= 1;
        let stamps = self.timestamps.as_ref().filter(|_| timed && single);
        let mut wall: Vec<(Stage, f64)> = Vec::new();
        let mut encoder = device.create_command_encoder(&Default::default());
        let base = self.block.get();
        let (first, last) = (frames.start, frames.end.max(frames.start + 1) - 1);
        let mut timed_index = 0;
        for k in first..=last {
            // Frame k takes the frame index written, moved on by its place in this draw, and
            // blends in with the weight of the k frames before it.
            if k > 0 {
                // A frame's uniforms take effect at its submission: submit the last one first.
                let done = std::mem::replace(
                    &mut encoder,
                    device.create_command_encoder(&Default::default()),
                );
                ctx.queue.submit([done.finish()]);
                let mut block = base;
                block.frame_index = base.frame_index.wrapping_add(k - first);
                block.frame_weight = crate::contract::accumulate_weight(k);
                self.buffers.write_block(&ctx.queue, &block);
            }
            for pass in &self.passes {
                let runs = match pass.stage {
                    Stage::Ao => true,
                    Stage::Raymarch | Stage::Fused => k == first,
                    _ => k == last,
                };
                if !runs {
                    continue;
                }
                let timestamp_writes = stamps.map(|t| t.writes(timed_index));
                timed_index += 1;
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
                if pass.stage == Stage::Ao
                    && let Some(history) = &self.targets.ao_history
                {
                    encoder.copy_texture_to_texture(
                        self.targets.ao_raw.as_image_copy(),
                        history.as_image_copy(),
                        self.targets.ao_raw.size(),
                    );
                }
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
            let ms = t.read(ctx, timed_index).await?;
            for (pass, ms) in self.passes.iter().zip(ms) {
                add_time(&mut times, pass.stage, ms);
            }
        } else {
            for (stage, ms) in wall {
                add_time(&mut times, stage, ms);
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
            denoise: if self.params.denoises() {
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
