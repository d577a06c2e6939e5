//! Runs `showcase.wgsl`, the hand-written single-pass shader of the showcase, on a GPU context:
//! the bench times it beside the project's passes, and `tests/gpu.rs` holds its image to the
//! project's, so that the two stay the same work.

use sdf_vao::contract::AoMethod;
use sdf_vao::gpu::GpuContext;

/// The AO the hand-written shader computes: `AO_MODE` in its WGSL.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HandAo {
    None,
    NormalMarch,
    /// The paper's volumetric AO, 8 Taylor pipes along the normal.
    Volumetric,
}

impl HandAo {
    pub fn code(self) -> u32 {
        match self {
            HandAo::None => 0,
            HandAo::NormalMarch => 1,
            HandAo::Volumetric => 2,
        }
    }

    /// The project's settings that compute the same AO: 8 Taylor pipes along the normal
    /// with WIS, one sample set for every pixel and no filter (the hand-written shader has
    /// neither rotations nor a filter).
    pub fn project_scene(self, scene: &sdf_vao::scene::Scene) -> sdf_vao::scene::Scene {
        let mut s = scene.clone();
        s.ao.method = match self {
            HandAo::None => AoMethod::None,
            HandAo::NormalMarch => AoMethod::NormalMarch,
            HandAo::Volumetric => AoMethod::Volumetric,
        };
        s.ao.samples = sdf_vao::scene::SampleCount::new(8).expect("8 is a sample count");
        s.ao.decorrelation = Some(sdf_vao::contract::Decorrelation::None);
        s.ao.denoise = Some(sdf_vao::contract::Denoise::None);
        s.ao.axis = sdf_vao::contract::Axis::Normal;
        s.ao.derivative = sdf_vao::contract::Derivative::Central;
        s.ao.set_pipe_model(sdf_vao::contract::PipeModel::Taylor);
        s
    }
}

/// The shader for one image size and AO: the file after its three constants.
pub fn source(width: u32, height: u32, ao: HandAo) -> String {
    format!(
        "const WIDTH: f32 = {width}.0;\nconst HEIGHT: f32 = {height}.0;\nconst AO_MODE: u32 = {}u;\n{}",
        ao.code(),
        include_str!("showcase.wgsl")
    )
}

/// The pipeline, its RGBA8 target and the timestamp queries of one size and AO.
pub struct Handwritten {
    pipeline: wgpu::RenderPipeline,
    target: wgpu::Texture,
    width: u32,
    height: u32,
    queries: Option<(wgpu::QuerySet, wgpu::Buffer, wgpu::Buffer)>,
}

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

impl Handwritten {
    pub fn new(ctx: &GpuContext, width: u32, height: u32, ao: HandAo) -> Self {
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("handwritten showcase"),
            source: wgpu::ShaderSource::Wgsl(source(width, height, ao).into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("handwritten showcase"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(FORMAT.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("handwritten target"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let queries = ctx.timestamps.then(|| {
            (
                device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: None,
                    ty: wgpu::QueryType::Timestamp,
                    count: 2,
                }),
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: None,
                    size: 16,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: None,
                    size: 16,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
            )
        });
        Self {
            pipeline,
            target,
            width,
            height,
            queries,
        }
    }

    /// Draws one frame and waits for it: its milliseconds, from timestamps where the adapter
    /// has them, else from submit to completion.
    pub fn draw(&self, ctx: &GpuContext) -> f64 {
        let view = self.target.create_view(&Default::default());
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("handwritten"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: self.queries.as_ref().map(|(q, _, _)| {
                    wgpu::RenderPassTimestampWrites {
                        query_set: q,
                        beginning_of_pass_write_index: Some(0),
                        end_of_pass_write_index: Some(1),
                    }
                }),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.draw(0..3, 0..1);
        }
        if let Some((q, resolve, readback)) = &self.queries {
            encoder.resolve_query_set(q, 0..2, resolve, 0);
            encoder.copy_buffer_to_buffer(resolve, 0, readback, 0, 16);
        }
        let start = std::time::Instant::now();
        ctx.queue.submit([encoder.finish()]);
        match &self.queries {
            Some((_, _, readback)) => {
                let bytes = read(ctx, readback);
                let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes);
                let period = ctx.queue.get_timestamp_period() as f64 * 1e-6;
                ticks[1].saturating_sub(ticks[0]) as f64 * period
            }
            None => {
                wait(ctx);
                start.elapsed().as_secs_f64() * 1e3
            }
        }
    }

    /// The last frame's sRGB codes, RGB row by row.
    pub fn pixels(&self, ctx: &GpuContext) -> Vec<u8> {
        let row = (4 * self.width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: row as u64 * self.height as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            self.target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
        ctx.queue.submit([encoder.finish()]);
        let bytes = read(ctx, &buffer);
        (0..self.height as usize)
            .flat_map(|y| {
                let line = &bytes[y * row as usize..][..4 * self.width as usize];
                line.chunks(4)
                    .flat_map(|p| [p[0], p[1], p[2]])
                    .collect::<Vec<u8>>()
            })
            .collect()
    }
}

fn wait(ctx: &GpuContext) {
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the device answers");
}

fn read(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Vec<u8> {
    buffer.map_async(wgpu::MapMode::Read, .., |r| r.expect("the buffer maps"));
    wait(ctx);
    let bytes = buffer.get_mapped_range(..).expect("mapped").to_vec();
    buffer.unmap();
    bytes
}

/// A project frame's colour as the same sRGB codes.
pub fn project_pixels(frame: &sdf_vao::Frame) -> Vec<u8> {
    frame
        .color
        .iter()
        .flat_map(|c| c.map(|v| (sdf_vao::output::srgb_encode(v) * 255.0).round() as u8))
        .collect()
}

/// The mean absolute difference of two images' codes, in 1/255.
pub fn mean_difference(a: &[u8], b: &[u8]) -> f64 {
    let sum: u64 = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x as i32 - y as i32).unsigned_abs() as u64)
        .sum();
    sum as f64 / a.len().max(1) as f64
}
