//! The bindings of a pipeline, read from naga's module of its WGSL. Binding numbers are
//! written once, in `wgsl/*.wgsl`; Rust names a resource by its WGSL variable, and the bind
//! group layouts are built from what the entry points use.

use naga::valid::ModuleInfo;

/// What kind of resource a binding is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BindingKind {
    Uniform,
    /// A read-only storage buffer.
    Storage,
    /// A `texture_2d<u32>` (the G-buffer and AO targets hold f32 bits).
    UintTexture,
    /// A `texture_2d<f32>`, read with `textureLoad` (the HUD).
    FloatTexture,
}

/// One resource of a pipeline: its WGSL name, its `@binding` (all in group 0) and its kind.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct BindingSlot {
    pub name: String,
    pub binding: u32,
    pub kind: BindingKind,
}

/// The group-0 resources that `entry_points` of `module` use, by binding number. A variable
/// declared by a shared file but used by another stage's entry point is left out, as wgpu's
/// layouts require.
pub fn used_bindings(
    module: &naga::Module,
    info: &ModuleInfo,
    entry_points: &[&str],
) -> Result<Vec<BindingSlot>, String> {
    let mut indices = Vec::new();
    for name in entry_points {
        let index = module
            .entry_points
            .iter()
            .position(|e| e.name == *name)
            .ok_or_else(|| format!("the shader has no entry point `{name}`"))?;
        indices.push(index);
    }
    let mut slots = Vec::new();
    for (handle, var) in module.global_variables.iter() {
        let Some(binding) = &var.binding else {
            continue;
        };
        if indices
            .iter()
            .all(|&i| info.get_entry_point(i)[handle].is_empty())
        {
            continue;
        }
        let name = var.name.clone().unwrap_or_default();
        if binding.group != 0 {
            return Err(format!(
                "`{name}` is in group {}; every pass binds group 0 only",
                binding.group
            ));
        }
        let kind = match (var.space, &module.types[var.ty].inner) {
            (naga::AddressSpace::Uniform, _) => BindingKind::Uniform,
            (naga::AddressSpace::Storage { access }, _)
                if !access.contains(naga::StorageAccess::STORE) =>
            {
                BindingKind::Storage
            }
            (
                naga::AddressSpace::Handle,
                naga::TypeInner::Image {
                    dim: naga::ImageDimension::D2,
                    arrayed: false,
                    class: naga::ImageClass::Sampled { kind, multi: false },
                },
            ) => match kind {
                naga::ScalarKind::Uint => BindingKind::UintTexture,
                naga::ScalarKind::Float => BindingKind::FloatTexture,
                other => {
                    return Err(format!(
                        "`{name}` is a texture of {other:?}, which no pass binds"
                    ));
                }
            },
            (space, _) => {
                return Err(format!(
                    "`{name}` is a {space:?} binding, which no pass binds"
                ));
            }
        };
        slots.push(BindingSlot {
            name,
            binding: binding.binding,
            kind,
        });
    }
    slots.sort_by_key(|s| s.binding);
    Ok(slots)
}

/// The bind group layout of `slots`, visible to the fragment stage.
pub fn layout(device: &wgpu::Device, label: &str, slots: &[BindingSlot]) -> wgpu::BindGroupLayout {
    let texture = |sample_type| wgpu::BindingType::Texture {
        sample_type,
        view_dimension: wgpu::TextureViewDimension::D2,
        multisampled: false,
    };
    let buffer = |ty| wgpu::BindingType::Buffer {
        ty,
        has_dynamic_offset: false,
        min_binding_size: None,
    };
    let entries: Vec<wgpu::BindGroupLayoutEntry> = slots
        .iter()
        .map(|s| wgpu::BindGroupLayoutEntry {
            binding: s.binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: match s.kind {
                BindingKind::Uniform => buffer(wgpu::BufferBindingType::Uniform),
                BindingKind::Storage => {
                    buffer(wgpu::BufferBindingType::Storage { read_only: true })
                }
                BindingKind::UintTexture => texture(wgpu::TextureSampleType::Uint),
                BindingKind::FloatTexture => {
                    texture(wgpu::TextureSampleType::Float { filterable: false })
                }
            },
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
}

/// A resource a pass binds, by what it is rather than where.
pub enum Resource<'a> {
    Buffer(&'a wgpu::Buffer),
    Texture(&'a wgpu::TextureView),
}

/// The bind group of `slots`, each taken from `resource` by its WGSL name; a name it does
/// not know is an error that names it.
pub fn bind_group<'a>(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    slots: &[BindingSlot],
    resource: impl Fn(&str) -> Option<Resource<'a>>,
) -> Result<wgpu::BindGroup, String> {
    let mut entries = Vec::with_capacity(slots.len());
    for s in slots {
        let r = resource(&s.name).ok_or_else(|| {
            format!(
                "the {label} pass binds `{}`, which nothing provides",
                s.name
            )
        })?;
        entries.push(wgpu::BindGroupEntry {
            binding: s.binding,
            resource: match r {
                Resource::Buffer(b) => b.as_entire_binding(),
                Resource::Texture(v) => wgpu::BindingResource::TextureView(v),
            },
        });
    }
    Ok(device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    }))
}
