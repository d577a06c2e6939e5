//! The AO at given points (the probe and the GPU-vs-CPU tests): the AO module's other entry
//! point, over the same scene buffers as a frame's AO pass.

use super::prepared::{POINT_FORMAT, SceneBuffers, values_buffer};
use super::reflect::{self, Resource};
use super::{GpuError, GpuRenderer, buffer_init, copy_texture, draw_fullscreen, map_read, unpad};
use crate::codegen::{self, Stage};
use crate::contract::{AoParams, AoPoint};
use crate::scene::Scene;

impl GpuRenderer {
    /// The AO of `params.method` at each point (at most the adapter's largest texture side),
    /// evaluated by the same shader code as a frame's AO pass: the GPU twin of
    /// `cpu::ao_at_points`.
    pub async fn ao_at_points(
        &mut self,
        scene_name: &str,
        scene: &Scene,
        params: &AoParams,
        points: &[AoPoint],
    ) -> Result<Vec<f32>, GpuError> {
        if params.method.is_screen_space() {
            return Err(GpuError::Unsupported(format!(
                "the {} method reads a frame's depth buffer and has no value at a lone point",
                params.method.name()
            )));
        }
        if let Some(why) = crate::contract::capability::gpu_refusal(params.method, params.chords) {
            return Err(GpuError::Unsupported(why));
        }
        let n = points.len() as u32;
        if n == 0 || n > self.context.max_texture_side {
            return Err(GpuError::Unsupported(format!(
                "{n} points: give 1 to {} at a time",
                self.context.max_texture_side
            )));
        }
        self.context.check_heights(scene)?;
        self.context.check_lost()?;
        let origin = scene.camera.position;
        let local = scene.camera_relative();
        // The shader is generated for the points' params, not the scene's.
        let shader = codegen::assemble(&local, params, Stage::AoPoints, self.positions);
        let pipeline = self
            .pipelines
            .get_or_build(scene_name, Stage::AoPoints, &shader.source)
            .await?;
        let device = &self.context.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let buffers = SceneBuffers::new(device, &local, params);
        let values = values_buffer(&self.context, &shader)?;
        let v4 = |v: glam::DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
        let probe: Vec<[[f32; 4]; 4]> = points
            .iter()
            .map(|p| {
                [
                    v4(p.position - origin),
                    v4(p.normal),
                    v4(p.view),
                    [
                        p.jitter.rotation[0],
                        p.jitter.rotation[1],
                        p.jitter.shift[0],
                        p.jitter.shift[1],
                    ],
                ]
            })
            .collect();
        let probe = buffer_init(
            device,
            "probe points",
            bytemuck::cast_slice(&probe),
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
        let bind_group = reflect::bind_group(
            device,
            Stage::AoPoints.name(),
            &pipeline.layout,
            &pipeline.slots,
            |name| match name {
                "scene_uniform" => Some(Resource::Buffer(&values)),
                "probe_points" => Some(Resource::Buffer(&probe)),
                _ => buffers.resource(name),
            },
        )
        .map_err(GpuError::Wgpu)?;
        let view = target.create_view(&Default::default());
        let mut encoder = device.create_command_encoder(&Default::default());
        draw_fullscreen(
            &mut encoder,
            Stage::AoPoints.name(),
            &[&view],
            &pipeline.pipeline,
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
}
