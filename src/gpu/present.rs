//! The viewer's composite on the GPU (`wgsl/present.wgsl`; CPU twin `present::present`): it
//! draws rendered frames, left on the GPU, straight into the window's surface with the HUD
//! over them, and into an RGBA8 texture when a screenshot is asked for.

use std::collections::HashMap;

use super::encode::Timestamps;
use super::reflect::{self, BindingSlot, Resource, used_bindings};
use super::{
    GpuContext, GpuError, GpuFrame, buffer_init, copy_texture, draw_fullscreen,
    fullscreen_pipeline, map_read, unpad,
};
use crate::present::Composite;

super::params::uniform_block! {
    /// `struct PresentParams` of `wgsl/present.wgsl` (tests/shaders.rs holds it to naga's).
    #[repr(C)]
    #[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
    pub struct PresentParams {
        pub size: [u32; 4],
        pub modes: [u32; 4],
        pub heat: [f32; 4],
    }
}

/// The composite's pipelines (one per target format), the magma table and the HUD texture.
pub struct Presenter {
    layout: wgpu::BindGroupLayout,
    slots: Vec<BindingSlot>,
    module: wgpu::ShaderModule,
    pipelines: HashMap<wgpu::TextureFormat, wgpu::RenderPipeline>,
    magma: wgpu::Buffer,
    /// The HUD's texture, its size, and the rectangles (x, y, width, height) its last bands
    /// covered.
    hud: Option<(wgpu::Texture, u32, u32, Vec<[u32; 4]>)>,
    /// Where the adapter has timestamp queries: the composite's GPU time, for the viewer's
    /// frame − passes figure (the composite is a full-window pass on a software GPU).
    timestamps: Option<Timestamps>,
}

/// The frames one composite draws.
pub struct Panels<'a> {
    pub left: &'a GpuFrame,
    /// The right half's frame in compare mode (the left one's otherwise).
    pub right: Option<&'a GpuFrame>,
    /// The reference whose AO the heat maps compare with.
    pub reference: Option<&'a GpuFrame>,
}

impl Presenter {
    pub fn new(context: &GpuContext) -> Result<Self, GpuError> {
        let source = crate::codegen::present_shader();
        let (naga_module, info) =
            crate::codegen::validate_present(&source).map_err(GpuError::Shader)?;
        let slots = used_bindings(&naga_module, &info, &["vs_fullscreen", "fs_present"])
            .map_err(|e| GpuError::Wgpu(format!("the present pass: {e}")))?;
        let device = &context.device;
        let layout = reflect::layout(device, "present", &slots);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("present"),
            source: wgpu::ShaderSource::Wgsl(std::borrow::Cow::Owned(source)),
        });
        let table: Vec<[f32; 4]> = crate::magma::magma()
            .iter()
            .map(|c| {
                [
                    c[0] as f32 / 255.0,
                    c[1] as f32 / 255.0,
                    c[2] as f32 / 255.0,
                    1.0,
                ]
            })
            .collect();
        let magma = buffer_init(
            device,
            "magma",
            bytemuck::cast_slice(&table),
            wgpu::BufferUsages::STORAGE,
        );
        Ok(Self {
            layout,
            slots,
            module,
            pipelines: HashMap::new(),
            magma,
            hud: None,
            timestamps: context.timestamps.then(|| Timestamps::new(device, 1)),
        })
    }

    /// Uploads the HUD (`present::draw_hud`): its bands, and transparent pixels over the last
    /// upload's bands that these do not rewrite. The texture, of the window's size, is
    /// made (transparent) when that size changes.
    pub fn set_hud(&mut self, context: &GpuContext, hud: &crate::present::HudImage) {
        let (width, height) = (hud.width, hud.height);
        let stale = !matches!(&self.hud, Some((_, w, h, _)) if (*w, *h) == (width, height));
        if stale {
            let texture = context.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("hud"),
                size: extent(width, height),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            self.hud = Some((texture, width, height, Vec::new()));
        }
        let Some((texture, _, _, drawn)) = &mut self.hud else {
            return;
        };
        let write = |[x, y, w, rows]: [u32; 4], rgba: &[u8]| {
            context.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                rgba,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * w),
                    rows_per_image: Some(rows),
                },
                extent(w, rows),
            );
        };
        let now: Vec<[u32; 4]> = hud
            .bands
            .iter()
            .map(|b| [b.x, b.y, b.width, b.height])
            .collect();
        for &r in drawn.iter().filter(|r| !now.contains(r)) {
            write(r, &vec![0; 4 * r[2] as usize * r[3] as usize]);
        }
        for (band, &r) in hud.bands.iter().zip(&now) {
            write(r, &band.rgba);
        }
        *drawn = now;
    }

    fn pipeline(
        &mut self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
    ) -> wgpu::RenderPipeline {
        self.pipelines
            .entry(format)
            .or_insert_with(|| {
                fullscreen_pipeline(
                    device,
                    "present",
                    &self.layout,
                    &self.module,
                    "fs_present",
                    &[format],
                )
            })
            .clone()
    }

    /// Draws the composite into `target` (of `format`, the frames' size) and submits it. With
    /// `timed`, where the adapter has timestamp queries, waits for it and returns its GPU ms.
    pub async fn draw(
        &mut self,
        context: &GpuContext,
        panels: &Panels<'_>,
        layout: &Composite,
        target: &wgpu::TextureView,
        format: wgpu::TextureFormat,
        timed: bool,
    ) -> Result<Option<f64>, GpuError> {
        let device = &context.device;
        let (w, h) = (panels.left.width, panels.left.height);
        if !matches!(&self.hud, Some((_, hw, hh, _)) if (*hw, *hh) == (w, h)) {
            let clear = crate::present::HudImage {
                width: w,
                height: h,
                bands: Vec::new(),
            };
            self.set_hud(context, &clear);
        }
        let pipeline = self.pipeline(device, format);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let params = PresentParams {
            size: [w, h, layout.split.unwrap_or(w), format.is_srgb() as u32],
            modes: [
                layout.left.id(),
                layout.right.id(),
                panels.reference.is_some() as u32,
                0,
            ],
            heat: [layout.heat_scale, 0.0, 0.0, 0.0],
        };
        let uniform = buffer_init(
            device,
            "present params",
            bytemuck::bytes_of(&params),
            wgpu::BufferUsages::UNIFORM,
        );
        let right = panels.right.unwrap_or(panels.left);
        let reference = panels.reference.unwrap_or(panels.left);
        let Some((hud, _, _, _)) = &self.hud else {
            return Err(GpuError::Wgpu("the HUD texture is missing".into()));
        };
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let views = [
            ("left_color", view(&panels.left.color)),
            ("left_ao", view(&panels.left.ao)),
            ("right_color", view(&right.color)),
            ("right_ao", view(&right.ao)),
            ("reference_ao", view(&reference.ao)),
            ("hud", view(hud)),
        ];
        let bind_group = reflect::bind_group(
            device,
            "present",
            &self.layout,
            &self.slots,
            |name| match name {
                "present" => Some(Resource::Buffer(&uniform)),
                "magma" => Some(Resource::Buffer(&self.magma)),
                _ => views
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| Resource::Texture(v)),
            },
        )
        .map_err(GpuError::Wgpu)?;
        let stamps = self.timestamps.as_ref().filter(|_| timed);
        let mut encoder = device.create_command_encoder(&Default::default());
        draw_fullscreen(
            &mut encoder,
            "present",
            &[target],
            &pipeline,
            &bind_group,
            stamps.map(|t| t.writes(0)),
            None,
        );
        if let Some(t) = stamps {
            t.resolve(&mut encoder);
        }
        context.queue.submit([encoder.finish()]);
        if let Some(e) = scope.pop().await {
            return Err(GpuError::Wgpu(format!("drawing the composite: {e}")));
        }
        match stamps {
            Some(t) => Ok(t.read(context, 1).await?.first().copied()),
            None => Ok(None),
        }
    }

    /// The composite as 8-bit RGB rows: drawn into an RGBA8 texture and read back (screenshots).
    pub async fn read_back(
        &mut self,
        context: &GpuContext,
        panels: &Panels<'_>,
        layout: &Composite,
    ) -> Result<Vec<u8>, GpuError> {
        let (w, h) = (panels.left.width, panels.left.height);
        let format = wgpu::TextureFormat::Rgba8Unorm;
        let texture = context.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("screenshot"),
            size: extent(w, h),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        self.draw(
            context,
            panels,
            layout,
            &texture.create_view(&Default::default()),
            format,
            false,
        )
        .await?;
        let mut encoder = context.device.create_command_encoder(&Default::default());
        let (buffer, row) = copy_texture(&context.device, &mut encoder, &texture, w, h, 4);
        context.queue.submit([encoder.finish()]);
        let rgba = unpad(&map_read(context, &buffer).await?, w, h, 4, row);
        Ok(rgba
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect())
    }
}

fn extent(width: u32, height: u32) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    }
}
