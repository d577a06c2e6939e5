//! The few wgpu calls every pass makes: a fullscreen pipeline, one recorded pass, buffers, and
//! reading textures back.

use std::sync::{Arc, Mutex};

use super::{GpuContext, GpuError};

/// A pipeline that draws one triangle over the viewport (`wgsl/fullscreen.wgsl`) and runs
/// `entry_point` of `module` for every pixel of `targets`.
pub(super) fn fullscreen_pipeline(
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
pub(super) fn draw_fullscreen(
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

pub(super) fn buffer_init(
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

pub(super) fn readback_buffer(device: &wgpu::Device, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Timestamp queries around a frame's passes: two a pass, resolved into a buffer that is read
/// back after the frame.
pub(super) struct Timestamps {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    passes: u32,
}

impl Timestamps {
    /// Queries for up to `passes` passes.
    pub(super) fn new(device: &wgpu::Device, passes: u32) -> Self {
        let bytes = 16 * u64::from(passes);
        Self {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * passes,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: bytes,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            readback: readback_buffer(device, bytes),
            passes,
        }
    }

    /// The writes that time pass `i`.
    pub(super) fn writes(&self, i: usize) -> wgpu::RenderPassTimestampWrites<'_> {
        wgpu::RenderPassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(2 * i as u32),
            end_of_pass_write_index: Some(2 * i as u32 + 1),
        }
    }

    /// Records the resolve and the copy to the read-back buffer, after the frame's passes.
    pub(super) fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..2 * self.passes, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, None);
    }

    /// Each of the first `n` passes' GPU milliseconds, once the submitted frame is done.
    pub(super) async fn read(&self, ctx: &GpuContext, n: usize) -> Result<Vec<f64>, GpuError> {
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&map_read(ctx, &self.readback).await?);
        let period = f64::from(ctx.queue.get_timestamp_period()) * 1e-6;
        Ok((0..n.min(self.passes as usize))
            .map(|i| ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * period)
            .collect())
    }
}

/// Copies a texture into a buffer with rows padded to wgpu's alignment; returns the buffer and
/// its padded row length.
pub(super) fn copy_texture(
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

pub(super) fn unpad(bytes: &[u8], w: u32, h: u32, bytes_per_pixel: u32, row: u32) -> Vec<u8> {
    // usize throughout: 16384 × 16384 × 16 bytes is 2^32.
    let line = w as usize * bytes_per_pixel as usize;
    let mut out = Vec::with_capacity(line * h as usize);
    for y in 0..h as usize {
        let start = y * row as usize;
        out.extend_from_slice(&bytes[start..start + line]);
    }
    out
}

pub(super) async fn map_read(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let mapped = Mapped::default();
    let slot = mapped.clone();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| slot.complete(r));
    // Natively the poll waits for the callback; on the web it returns at once, and the
    // callback comes from the browser's event loop, which the await below yields to.
    ctx.wait()?;
    if cfg!(not(target_arch = "wasm32")) && !mapped.is_complete() {
        return Err(GpuError::Wgpu(
            "reading back: the buffer was never mapped".into(),
        ));
    }
    match mapped.await {
        Ok(()) => {}
        Err(e) => return Err(GpuError::Wgpu(format!("reading back: {e}"))),
    }
    let bytes = buffer
        .get_mapped_range(..)
        .map_err(|e| GpuError::Wgpu(format!("reading back: {e}")))?
        .to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// The end of a `map_async`, as a future: ready once wgpu's callback has run. No thread and no
/// blocking: natively `Device::poll` has run the callback before the first poll of this
/// future; in a browser the callback wakes it from the event loop.
#[derive(Clone, Default)]
struct Mapped(Arc<Mutex<MapState>>);

#[derive(Default)]
struct MapState {
    result: Option<Result<(), wgpu::BufferAsyncError>>,
    waker: Option<std::task::Waker>,
}

impl Mapped {
    fn is_complete(&self) -> bool {
        self.0.lock().is_ok_and(|s| s.result.is_some())
    }

    fn complete(&self, r: Result<(), wgpu::BufferAsyncError>) {
        let mut state = self.0.lock().unwrap_or_else(|e| e.into_inner());
        state.result = Some(r);
        if let Some(w) = state.waker.take() {
            w.wake();
        }
    }
}

impl std::future::Future for Mapped {
    type Output = Result<(), wgpu::BufferAsyncError>;

    fn poll(
        self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<Self::Output> {
        let mut state = self.0.lock().unwrap_or_else(|e| e.into_inner());
        match state.result.take() {
            Some(r) => std::task::Poll::Ready(r),
            None => {
                state.waker = Some(cx.waker().clone());
                std::task::Poll::Pending
            }
        }
    }
}
