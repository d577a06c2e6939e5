//! WGSL for one scene: the small scene-specific part (`map`, `material`, `ao_estimate`)
//! generated from the validated scene, and the assembly of each pass's shader from the
//! hand-written files in `wgsl/`, in a fixed order and with only the library functions the
//! scene uses. Every assembled shader is validated by naga before a device sees it.

use std::fmt::Write as _;

use crate::scene::{CsgOp, DEFAULT_ALBEDO, Length, Object, Scene, Shape};
use crate::spec::{AoMethod, Axis, Derivative, PipeDefinition, PipeModel};

/// One library file: its name, its text, and the library files it calls.
struct LibraryFile {
    name: &'static str,
    source: &'static str,
    needs: &'static [&'static str],
}

/// The SDF library, in the order it is assembled.
const LIBRARY: &[LibraryFile] = &[
    LibraryFile {
        name: "sdf_plane",
        source: include_str!("../wgsl/sdf_plane.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_sphere",
        source: include_str!("../wgsl/sdf_sphere.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_box",
        source: include_str!("../wgsl/sdf_box.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_round_box",
        source: include_str!("../wgsl/sdf_round_box.wgsl"),
        needs: &["sdf_box"],
    },
    LibraryFile {
        name: "sdf_torus",
        source: include_str!("../wgsl/sdf_torus.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_capsule",
        source: include_str!("../wgsl/sdf_capsule.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_cylinder",
        source: include_str!("../wgsl/sdf_cylinder.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_capped_cone",
        source: include_str!("../wgsl/sdf_capped_cone.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_smooth",
        source: include_str!("../wgsl/sdf_smooth.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_repeat",
        source: include_str!("../wgsl/sdf_repeat.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "heights",
        source: include_str!("../wgsl/heights.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_heightfield",
        source: include_str!("../wgsl/sdf_heightfield.wgsl"),
        needs: &["heights", "sdf_box"],
    },
    LibraryFile {
        name: "sdf_displace",
        source: include_str!("../wgsl/sdf_displace.wgsl"),
        needs: &["heights"],
    },
    // The dual-number twins, for the analytic derivative only.
    LibraryFile {
        name: "heights_dual",
        source: include_str!("../wgsl/heights_dual.wgsl"),
        needs: &["heights", "dual"],
    },
    LibraryFile {
        name: "sdf_heightfield_dual",
        source: include_str!("../wgsl/sdf_heightfield_dual.wgsl"),
        needs: &["heights_dual", "sdf_box_dual", "dual"],
    },
    LibraryFile {
        name: "sdf_displace_dual",
        source: include_str!("../wgsl/sdf_displace_dual.wgsl"),
        needs: &["heights_dual", "dual"],
    },
    LibraryFile {
        name: "dual",
        source: include_str!("../wgsl/dual.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_plane_dual",
        source: include_str!("../wgsl/sdf_plane_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_sphere_dual",
        source: include_str!("../wgsl/sdf_sphere_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_box_dual",
        source: include_str!("../wgsl/sdf_box_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_round_box_dual",
        source: include_str!("../wgsl/sdf_round_box_dual.wgsl"),
        needs: &["sdf_box_dual", "dual"],
    },
    LibraryFile {
        name: "sdf_torus_dual",
        source: include_str!("../wgsl/sdf_torus_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_capsule_dual",
        source: include_str!("../wgsl/sdf_capsule_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_cylinder_dual",
        source: include_str!("../wgsl/sdf_cylinder_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_capped_cone_dual",
        source: include_str!("../wgsl/sdf_capped_cone_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_smooth_dual",
        source: include_str!("../wgsl/sdf_smooth_dual.wgsl"),
        needs: &["dual"],
    },
];

const FULLSCREEN: &str = include_str!("../wgsl/fullscreen.wgsl");
const COMMON: &str = include_str!("../wgsl/common.wgsl");
const PRESENT: &str = include_str!("../wgsl/present.wgsl");
const RAYMARCH: &str = include_str!("../wgsl/raymarch.wgsl");
const AO_PASS: &str = include_str!("../wgsl/ao_pass.wgsl");
const AO_VOLUMETRIC: &str = include_str!("../wgsl/ao_volumetric.wgsl");
const AO_CONTAINMENT: &str = include_str!("../wgsl/ao_containment.wgsl");
const AO_RAYTRACED: &str = include_str!("../wgsl/ao_raytraced.wgsl");
const AO_EXACT: &str = include_str!("../wgsl/ao_exact.wgsl");
const AO_NORMAL_MARCH: &str = include_str!("../wgsl/ao_normal_march.wgsl");
const AO_CRYTEK: &str = include_str!("../wgsl/ao_crytek.wgsl");
const AO_ZBUFFER: &str = include_str!("../wgsl/ao_zbuffer.wgsl");
const SLOPE_CENTRAL: &str = include_str!("../wgsl/slope_central.wgsl");
const SLOPE_FORWARD: &str = include_str!("../wgsl/slope_forward.wgsl");
const SLOPE_DUAL: &str = include_str!("../wgsl/slope_dual.wgsl");
const CHORD: &str = include_str!("../wgsl/chord.wgsl");
const CHORD_VOLUME: &str = include_str!("../wgsl/chord_volume.wgsl");
const CHORD_FIRST_HIT: &str = include_str!("../wgsl/chord_first_hit.wgsl");
const PIPE_TAYLOR: &str = include_str!("../wgsl/pipe_taylor.wgsl");
const PIPE_NEWTON: &str = include_str!("../wgsl/pipe_newton.wgsl");
const PIPE_SEGMENTS: &str = include_str!("../wgsl/pipe_segments.wgsl");
const PIPE_CERTIFIED: &str = include_str!("../wgsl/pipe_certified.wgsl");
const PIPE_ADAPTIVE: &str = include_str!("../wgsl/pipe_adaptive.wgsl");
const SUBDIVIDE: &str = include_str!("../wgsl/subdivide.wgsl");
const PIPES_FIXED: &str = include_str!("../wgsl/pipes_fixed.wgsl");
const PIPES_TARGET: &str = include_str!("../wgsl/pipes_target.wgsl");
const PIPE_MARCH: &str = include_str!("../wgsl/pipe_march.wgsl");
const AO_RELIEF: &str = include_str!("../wgsl/ao_relief.wgsl");
const AO_HEIGHTFIELD: &str = include_str!("../wgsl/ao_heightfield.wgsl");
const PIPES: &str = include_str!("../wgsl/pipes.wgsl");
const DEPTH_BUFFER: &str = include_str!("../wgsl/depth_buffer.wgsl");
const INTERLEAVE: &str = include_str!("../wgsl/interleave.wgsl");
const SHADE: &str = include_str!("../wgsl/shade.wgsl");
const GBUFFER: &str = include_str!("../wgsl/gbuffer.wgsl");
const FUSED: &str = include_str!("../wgsl/fused.wgsl");

/// The render passes, each one shader module.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Raymarch into the G-buffer.
    Raymarch,
    /// The AO estimator.
    Ao,
    /// The interleaving filter.
    Interleave,
    /// Compose and shade.
    Shade,
    /// The AO estimator at given points (the probe): the AO module's other entry point.
    AoPoints,
    /// Raymarch, AO and shade in one pass, where no pixel's AO reads another's
    /// ([`Stage::fuses`]).
    Fused,
}

impl Stage {
    /// Every shader entry, for validation.
    pub const ALL: [Stage; 6] = [
        Stage::Raymarch,
        Stage::Ao,
        Stage::Interleave,
        Stage::Shade,
        Stage::AoPoints,
        Stage::Fused,
    ];
    /// The passes of one frame, in order, where they run apart.
    pub const FRAME: [Stage; 4] = [Stage::Raymarch, Stage::Ao, Stage::Interleave, Stage::Shade];

    /// Whether a frame with these settings can run as the one [`Stage::Fused`] pass: its AO
    /// reads neither the depth buffer (Crytek, the z-buffer VAO) nor the interleaving
    /// filter's neighbours.
    pub fn fuses(ao: &crate::scene::AoSettings) -> bool {
        !ao.method.is_screen_space() && !ao.method.interleaves(ao.interleave)
    }

    pub fn name(self) -> &'static str {
        match self {
            Stage::Raymarch => "raymarch",
            Stage::Ao => "ao",
            Stage::Interleave => "interleave",
            Stage::Shade => "shade",
            Stage::AoPoints => "ao_points",
            Stage::Fused => "fused",
        }
    }

    pub fn entry_point(self) -> &'static str {
        match self {
            Stage::Raymarch => "fs_raymarch",
            Stage::Ao => "fs_ao",
            Stage::Interleave => "fs_interleave",
            Stage::Shade => "fs_shade",
            Stage::AoPoints => "fs_ao_points",
            Stage::Fused => "fs_fused",
        }
    }
}

/// The AO methods the GPU renders with their default settings. `exact` is the CPU's f64 ground
/// truth; the GPU has an f32 twin of it for the viewer's reference, with at most
/// [`GPU_EXACT_MAX_CHORDS`] chords a side ([`gpu_supports_settings`]).
pub fn gpu_supports(method: AoMethod) -> bool {
    method != AoMethod::Exact
}

/// The most chords a side of the GPU's exact reference (`wgsl/ao_exact.wgsl`): 16² chords of at
/// most 64 steps stay within llvmpipe's budget of 65535 iterations a loop (docs/numerics.md).
pub const GPU_EXACT_MAX_CHORDS: u32 = 16;

/// Whether the GPU renders these settings: every method but `exact` (the default's 64² chords
/// are the CPU's), and `exact` with at most [`GPU_EXACT_MAX_CHORDS`] chords a side.
pub fn gpu_supports_settings(method: AoMethod, chords: u32) -> bool {
    gpu_supports(method) || chords <= GPU_EXACT_MAX_CHORDS
}

/// Whether the pass evaluates the scene on dual numbers: the volumetric AO pass with the
/// analytic derivative, for a pipe model that takes slopes (`march` takes values only).
fn needs_dual(scene: &Scene, stage: Stage) -> bool {
    matches!(stage, Stage::Ao | Stage::AoPoints | Stage::Fused)
        && scene.ao.method == AoMethod::Volumetric
        && scene.ao.derivative == Derivative::Analytic
        && scene.ao.pipe_model != PipeModel::March
}

/// Where the generated WGSL takes the scene's positions from (`Values`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Positions {
    /// Literals: the fastest shader, rebuilt for each camera and time (offline renders).
    #[default]
    Baked,
    /// The `scene_values` uniform: one shader for every camera and time (the viewer).
    Uniform,
}

/// One pass's shader: its WGSL, which depends on the scene's structure only, and the values
/// of its `scene_values` uniform.
#[derive(Clone, Debug, PartialEq)]
pub struct Shader {
    pub source: String,
    pub values: Values,
}

/// The whole WGSL of one pass for `scene` with its `[ao]` method.
pub fn assemble(scene: &Scene, stage: Stage, positions: Positions) -> Shader {
    let mut out = format!(
        "{FULLSCREEN}\n{}\n{COMMON}",
        crate::spec::codes::wgsl_consts()
    );
    let mut values = Values::default();
    let needs_scene = stage != Stage::Interleave;
    let dual = needs_dual(scene, stage);
    if needs_scene {
        let used = library_used(&scene.objects, dual);
        for file in LIBRARY.iter().filter(|f| used.contains(&f.name)) {
            out.push('\n');
            out.push_str(file.source);
        }
        out.push('\n');
        let volumetric = matches!(stage, Stage::Ao | Stage::AoPoints | Stage::Fused)
            && scene.ao.method == AoMethod::Volumetric;
        let (part, v) = scene_part(scene, dual, volumetric, positions);
        out.push_str(&part);
        values = v;
    }
    let stage_files: Vec<&str> = match stage {
        Stage::Raymarch => vec![RAYMARCH],
        Stage::Ao | Stage::AoPoints => [vec![GBUFFER], ao_files(scene, dual)].concat(),
        Stage::Interleave => vec![INTERLEAVE],
        Stage::Shade => vec![RAYMARCH, GBUFFER, SHADE],
        Stage::Fused => [
            vec![RAYMARCH, GBUFFER],
            ao_files(scene, dual),
            vec![SHADE, FUSED],
        ]
        .concat(),
    };
    for s in stage_files {
        out.push('\n');
        out.push_str(s);
    }
    if matches!(stage, Stage::Ao | Stage::AoPoints | Stage::Fused) {
        out.push('\n');
        out.push_str(&ao_estimate(scene));
    }
    Shader {
        source: out,
        values,
    }
}

/// The stage files of the AO pass for the scene's method and settings: only the derivative,
/// pipe model, definition and factors they use.
fn ao_files(scene: &Scene, dual: bool) -> Vec<&'static str> {
    let ao = &scene.ao;
    let definition = match ao.pipes {
        PipeDefinition::Volume => CHORD_VOLUME,
        PipeDefinition::FirstHit => CHORD_FIRST_HIT,
    };
    match ao.method {
        AoMethod::Volumetric => {
            let slope = match (dual, ao.derivative) {
                (true, _) => SLOPE_DUAL,
                (false, Derivative::Forward) => SLOPE_FORWARD,
                (false, _) => SLOPE_CENTRAL,
            };
            let mut files = vec![slope, PIPES];
            if scene.objects.iter().any(|o| o.is_height_field_factor()) {
                files.push(AO_HEIGHTFIELD);
            }
            if relief_is_a_factor(scene) {
                files.push(AO_RELIEF);
            }
            files.extend([CHORD, definition]);
            files.extend(match ao.pipe_model {
                PipeModel::Taylor if ao.newton_steps > 0 => vec![PIPE_NEWTON],
                PipeModel::Taylor => vec![PIPE_TAYLOR],
                PipeModel::Segments => vec![PIPE_SEGMENTS],
                PipeModel::Certified => vec![SUBDIVIDE, PIPE_CERTIFIED],
                PipeModel::Adaptive => vec![SUBDIVIDE, PIPE_ADAPTIVE],
                PipeModel::March => vec![PIPE_MARCH],
            });
            files.push(if ao.target_error.is_some() {
                PIPES_TARGET
            } else {
                PIPES_FIXED
            });
            files.extend([AO_VOLUMETRIC, AO_PASS]);
            files
        }
        AoMethod::Containment => vec![AO_CONTAINMENT, AO_PASS],
        AoMethod::Raytraced => vec![AO_RAYTRACED, AO_PASS],
        AoMethod::NormalMarch => vec![AO_NORMAL_MARCH, AO_PASS],
        AoMethod::Crytek => vec![DEPTH_BUFFER, AO_CRYTEK, AO_PASS],
        AoMethod::ZBuffer => vec![DEPTH_BUFFER, PIPES, AO_ZBUFFER, AO_PASS],
        AoMethod::Exact => vec![CHORD, definition, AO_EXACT, AO_PASS],
        AoMethod::None => vec![AO_PASS],
    }
}

/// Whether displaced objects carry their own relief factor in the volumetric estimator.
fn relief_is_a_factor(scene: &Scene) -> bool {
    scene.ao.relief_occlusion && scene.objects.iter().any(|o| o.is_relief_factor())
}

/// A naga error in an assembled shader, with the scene, the stage and naga's located text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShaderError {
    pub scene: String,
    pub stage: &'static str,
    pub message: String,
}

impl std::fmt::Display for ShaderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the {} shader generated for {} is invalid (a bug in sdf-vao, please report it):\n{}",
            self.stage, self.scene, self.message
        )
    }
}

impl std::error::Error for ShaderError {}

/// Parses and validates `source` with naga, as every shader is before it reaches wgpu.
pub fn validate(
    scene_name: &str,
    stage: Stage,
    source: &str,
) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    validate_named(scene_name, stage.name(), source)
}

/// The viewer's composite shader, which no scene changes: `wgsl/present.wgsl` after the
/// shared vertex stage.
pub fn present_shader() -> String {
    format!(
        "{FULLSCREEN}\n{}\n{PRESENT}",
        crate::present::Show::wgsl_consts()
    )
}

/// Validates the viewer's composite shader.
pub fn validate_present(
    source: &str,
) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    validate_named("the viewer", "present", source)
}

fn validate_named(
    scene_name: &str,
    stage: &'static str,
    source: &str,
) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    let path = format!("{stage}.wgsl");
    let err = |message: String| ShaderError {
        scene: scene_name.to_string(),
        stage,
        message,
    };
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| err(e.emit_to_string_with_path(source, &path)))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| err(e.emit_to_string_with_path(source, &path)))?;
    Ok((module, info))
}

/// Which library files the objects need, with their dependencies, and with their dual-number
/// twins when `dual`.
fn library_used(objects: &[Object], dual: bool) -> Vec<&'static str> {
    fn visit(o: &Object, used: &mut Vec<&'static str>) {
        let mut add = |name: &'static str| {
            if !used.contains(&name) {
                used.push(name);
            }
        };
        if o.repeat.is_some() {
            add("sdf_repeat");
        }
        if o.displace.is_some() {
            add("sdf_displace");
        }
        match &o.shape {
            Shape::Plane { .. } => add("sdf_plane"),
            Shape::Sphere { .. } => add("sdf_sphere"),
            Shape::Box { .. } => add("sdf_box"),
            Shape::RoundBox { .. } => add("sdf_round_box"),
            Shape::Torus { .. } => add("sdf_torus"),
            Shape::Capsule { .. } => add("sdf_capsule"),
            Shape::Cylinder { .. } => add("sdf_cylinder"),
            Shape::Cone { .. } => add("sdf_capped_cone"),
            Shape::Heightfield(_) => add("sdf_heightfield"),
            Shape::Csg { children, k, .. } => {
                if k.is_some() {
                    add("sdf_smooth");
                }
                for c in children {
                    visit(c, used);
                }
            }
        }
    }
    let mut used = Vec::new();
    for o in objects {
        visit(o, &mut used);
    }
    if dual {
        let twins: Vec<&'static str> = used
            .iter()
            .filter_map(|name| {
                LIBRARY
                    .iter()
                    .find(|f| f.name.strip_suffix("_dual") == Some(name))
                    .map(|f| f.name)
            })
            .collect();
        used.extend(twins);
        used.push("dual");
    }
    let mut i = 0;
    while i < used.len() {
        if let Some(file) = LIBRARY.iter().find(|f| f.name == used[i]) {
            for dep in file.needs {
                if !used.contains(dep) {
                    used.push(dep);
                }
            }
        }
        i += 1;
    }
    used
}

/// An f32 literal that naga parses back to the same f32 the CPU mirror uses.
fn lit(x: impl Into<f64>) -> String {
    let v = x.into() as f32;
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

fn vec3(v: impl Into<glam::DVec3>) -> String {
    let v: glam::DVec3 = v.into();
    format!("vec3<f32>({}, {}, {})", lit(v.x), lit(v.y), lit(v.z))
}

/// The scene's positions, in the order the generated code reads them from the `scene_values`
/// uniform (binding 12): each vector in the xyz of a slot of its own, scalars four to a slot.
/// They are the numbers that the camera-relative shift and the animation change (translations,
/// rotations, centres, end points and plane offsets), so that a moving camera or a playing
/// scene reuses its pipelines and uploads new values, and the albedos. The shapes' sizes stay literals, which
/// the shader compiler folds: on lavapipe, reading every number from the uniform made a frame
/// 1.4 times slower.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values {
    /// With `Positions::Baked`, nothing is stored: the numbers are written as literals.
    baked: bool,
    pub slots: Vec<[f32; 4]>,
    /// The slot that scalars are filling, and its next lane.
    open: Option<(usize, usize)>,
}

impl Values {
    /// Stores `x` as the f32 the CPU mirror rounds it to; returns the WGSL that reads it.
    fn scalar(&mut self, x: impl Into<f64>) -> String {
        if self.baked {
            return lit(x);
        }
        let (slot, lane) = match self.open {
            Some((slot, lane)) if lane < 4 => (slot, lane),
            _ => {
                self.slots.push([0.0; 4]);
                (self.slots.len() - 1, 0)
            }
        };
        self.slots[slot][lane] = x.into() as f32;
        self.open = Some((slot, lane + 1));
        format!("scene_values[{slot}].{}", ["x", "y", "z", "w"][lane])
    }

    fn vec3(&mut self, v: impl Into<glam::DVec3>) -> String {
        let v: glam::DVec3 = v.into();
        if self.baked {
            return vec3(v);
        }
        self.slots.push([v.x as f32, v.y as f32, v.z as f32, 0.0]);
        format!("scene_values[{}].xyz", self.slots.len() - 1)
    }

    /// An albedo: read once per pixel, so a value costs nothing and a colour edit rebuilds no
    /// pipeline.
    fn rgb(&mut self, a: [f32; 3]) -> String {
        self.vec3(glam::DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64))
    }

    /// The declaration of the uniform these values fill (a binding cannot be empty).
    fn declaration(&self) -> String {
        format!(
            "// The scene's numbers (codegen::Values), uploaded each frame, and copied once per\n// invocation into private memory, where the compiler can keep a small scene's in registers.\n@group(0) @binding(12) var<uniform> scene_uniform: array<vec4<f32>, {n}>;\nvar<private> scene_values: array<vec4<f32>, {n}>;\n\nfn load_scene_values() {{\n    scene_values = scene_uniform;\n}}\n\n",
            n = self.slots.len().max(1)
        )
    }
}

/// The arguments after the point of `sd_heightfield` for `hf`, whose samples start at
/// `offset` in the `heights` buffer.
fn heightfield_args(hf: &crate::scene::Heightfield, offset: u32) -> String {
    format!(
        "vec2<f32>({}, {}), {}, {}, {}, {offset}u, vec2<u32>({}u, {}u)",
        lit(hf.size[0].get()),
        lit(hf.size[1].get()),
        lit(hf.height.get()),
        lit(hf.depth.get()),
        lit(1.0 / (1.0 + hf.lipschitz * hf.lipschitz).sqrt()),
        hf.map.width,
        hf.map.height
    )
}

/// The arguments after the point of `relief_height` for `dp`, whose samples start at `offset`.
fn displace_args(dp: &crate::scene::Displace, offset: u32) -> String {
    format!(
        "{}, {}, {offset}u, vec2<u32>({}u, {}u)",
        lit(dp.amplitude.get()),
        lit(dp.tile.get()),
        dp.map.width,
        dp.map.height
    )
}

/// The `heights` storage buffer: every height map's samples (height fields, then each
/// object's displacement), in the order the generated code addresses them (children before
/// their parent, in order), or one 0 when there are none (a binding cannot be empty).
pub fn height_buffer(scene: &Scene) -> Vec<f32> {
    fn visit(o: &Object, out: &mut Vec<f32>) {
        match &o.shape {
            Shape::Csg { children, .. } => children.iter().for_each(|c| visit(c, out)),
            Shape::Heightfield(hf) => out.extend_from_slice(&hf.map.samples),
            _ => {}
        }
        if let Some(dp) = &o.displace {
            out.extend_from_slice(&dp.map.samples);
        }
    }
    let mut out = Vec::new();
    scene.objects.iter().for_each(|o| visit(o, &mut out));
    if out.is_empty() {
        out.push(0.0);
    }
    out
}

/// `map`, `material` and one function per object, in the order of the CPU evaluator, and the
/// values they read.
fn scene_part(
    scene: &Scene,
    dual: bool,
    volumetric: bool,
    positions: Positions,
) -> (String, Values) {
    let mut generator = Generator {
        out: String::new(),
        next: 0,
        dual,
        height_offset: 0,
        height_offsets: Vec::new(),
        values: Values {
            baked: positions == Positions::Baked,
            ..Values::default()
        },
    };
    let mut top = Vec::new();
    for o in &scene.objects {
        top.push(generator.object(o, DEFAULT_ALBEDO));
    }
    let mut out = String::from("// Generated from the scene by src/codegen.rs.\n\n");
    out.push_str(&generator.out);
    out.push_str("fn map(p: vec3<f32>) -> f32 {\n");
    let _ = writeln!(out, "    var d = obj_{}(p);", top[0]);
    for id in &top[1..] {
        let _ = writeln!(out, "    d = min(d, obj_{id}(p));");
    }
    out.push_str("    return d;\n}\n\n");
    out.push_str("fn material(p: vec3<f32>) -> vec3<f32> {\n");
    let _ = writeln!(out, "    var best = mat_{}(p);", top[0]);
    for id in &top[1..] {
        let _ = writeln!(
            out,
            "    let m_{id} = mat_{id}(p);\n    if m_{id}.w < best.w {{\n        best = m_{id};\n    }}"
        );
    }
    out.push_str("    return best.xyz;\n}\n");
    if volumetric {
        out.push_str(&volumetric_factors(scene, &top, &mut generator, dual));
    }
    let values = generator.values;
    (format!("{}{out}", values.declaration()), values)
}

/// For the volumetric estimator: `map_implicit` (and `map_implicit_dual`), the distance to the
/// top-level objects it steps by Taylor, and `height_fields_free`, the part of a pipe's chord
/// that its height-field factors leave (the CPU twin splits them in `cpu::Occluders`).
fn volumetric_factors(
    scene: &Scene,
    top: &[usize],
    generator: &mut Generator,
    dual: bool,
) -> String {
    let relief = relief_is_a_factor(scene);
    // Top-level index i is relief id i + 1 (0: none), as `cpu::ao_relief::relief_at` finds it.
    let (factors, implicit): (Vec<_>, Vec<_>) = scene
        .objects
        .iter()
        .zip(top)
        .enumerate()
        .map(|(i, (o, id))| (i, o, id))
        .partition(|(_, o, _)| o.is_height_field_factor());
    let factors: Vec<(&Object, &usize)> = factors.into_iter().map(|(_, o, id)| (o, id)).collect();
    // One term of map_implicit: the object, or its base where it is the shaded relief.
    let term = |i: usize, o: &Object, id: usize, suffix: &str, arg: &str, min: &str| -> String {
        if relief && o.is_relief_factor() {
            format!(
                "    if relief_own == {}u {{\n        d = {min}(d, obj_{id}_base{suffix}({arg}));\n    }} else {{\n        d = {min}(d, obj_{id}{suffix}({arg}));\n    }}\n",
                i + 1
            )
        } else {
            format!("    d = {min}(d, obj_{id}{suffix}({arg}));\n")
        }
    };
    let mut out = String::from(
        "\n// The objects the volumetric estimator steps by Taylor (cpu::Occluders); the shaded\n// relief object (relief_own, ao_relief.wgsl) by its base.\nfn map_implicit(p: vec3<f32>) -> f32 {\n",
    );
    if implicit.is_empty() {
        out.push_str("    return 3.0e38;\n}\n");
    } else {
        out.push_str("    var d = 3.0e38;\n");
        for (i, o, id) in &implicit {
            out.push_str(&term(*i, o, **id, "", "p", "min"));
        }
        out.push_str("    return d;\n}\n");
    }
    if dual {
        out.push_str("\n// map_implicit and its derivative along `axis`, on dual numbers (dual.wgsl).\nfn map_implicit_dual(p: vec3<f32>, axis: vec3<f32>) -> vec2<f32> {\n    let q = Dual3(p, axis);\n");
        if implicit.is_empty() {
            out.push_str("    return vec2<f32>(3.0e38, 0.0);\n}\n");
        } else {
            out.push_str("    var d = vec2<f32>(3.0e38, 0.0);\n");
            for (i, o, id) in &implicit {
                out.push_str(&term(*i, o, **id, "_dual", "q", "d_min"));
            }
            out.push_str("    return d;\n}\n");
        }
    }
    if relief {
        out.push_str(&relief_dispatch(scene, top));
    }
    let mut body = String::new();
    for (o, id) in &factors {
        let Shape::Heightfield(hf) = &o.shape else {
            continue;
        };
        let offset = generator
            .height_offsets
            .iter()
            .find(|(i, _)| i == *id)
            .map_or(0, |(_, at)| *at);
        let t = &o.transform;
        let mut f = format!(
            "\nfn height_field_free_{id}(q: vec3<f32>, axis: vec3<f32>, h: f32, delta: f32) -> vec2<f32> {{\n    var p = q - {};\n    var a = axis;\n",
            generator.values.vec3(t.translate)
        );
        let [r0, r1, r2] = t.inverse_rotation_rows;
        let _ = writeln!(
            f,
            "    p = vec3<f32>(dot({0}, p), dot({1}, p), dot({2}, p));\n    a = vec3<f32>(dot({0}, a), dot({1}, a), dot({2}, a));",
            generator.values.vec3(r0),
            generator.values.vec3(r1),
            generator.values.vec3(r2)
        );
        let args = heightfield_args(hf, offset);
        if t.scale == Length::ONE {
            let _ = writeln!(
                f,
                "    return heightfield_free(p, a, h, delta, {args});\n}}"
            );
        } else {
            let inv = lit(1.0 / t.scale.get());
            let _ = writeln!(
                f,
                "    return heightfield_free(p * {inv}, a, h * {inv}, delta * {inv}, {args}) * {};\n}}",
                lit(t.scale.get())
            );
        }
        out.push_str(&f);
        let _ = writeln!(
            body,
            "    let f_{id} = height_field_free_{id}(q, axis, h, delta);\n    free = vec2<f32>(max(free.x, f_{id}.x), min(free.y, f_{id}.y));"
        );
    }
    if !factors.is_empty() {
        let _ = write!(
            out,
            "\n// The part of a pipe's chord [-h, h] that the height-field factors leave (ao_heightfield.wgsl).\nfn height_fields_free(q: vec3<f32>, axis: vec3<f32>, h: f32, delta: f32) -> vec2<f32> {{\n    var free = vec2<f32>(-h, h);\n{body}    return free;\n}}\n"
        );
    }
    out.push_str(&chord_factors(!factors.is_empty(), relief));
    out
}

/// `chord_factors_at(x)`, the per-point set-up of the other factors (the shaded point's
/// relief), and `chord_clip`, the free interval they leave of a chord: whole when the scene has
/// neither height fields nor reliefs.
fn chord_factors(height_fields: bool, relief: bool) -> String {
    let mut out = String::from(
        "\n// The other factors of the product of characteristic functions (cpu::Occluders).\n",
    );
    if relief {
        out.push_str("var<private> shaded_relief: Relief;\n\nfn chord_factors_at(x: vec3<f32>) {\n    shaded_relief = relief_at(x, difference_step(x));\n    relief_own = shaded_relief.id;\n}\n");
    } else {
        out.push_str("fn chord_factors_at(x: vec3<f32>) {}\n");
    }
    out.push_str("\nfn chord_clip(q: vec3<f32>, axis: vec3<f32>, h: f32) -> vec2<f32> {\n");
    match (height_fields, relief) {
        (false, false) => out.push_str("    return vec2<f32>(-h, h);\n}\n"),
        _ => {
            out.push_str("    let delta = difference_step(q);\n    var clip = vec2<f32>(-h, h);\n");
            if height_fields {
                out.push_str("    clip = height_fields_free(q, axis, h, delta);\n");
            }
            if relief {
                out.push_str("    let own = relief_free(shaded_relief, q, axis, h, delta);\n    clip = vec2<f32>(max(clip.x, own.x), min(clip.y, own.y));\n");
            }
            out.push_str("    return clip;\n}\n");
        }
    }
    out
}

/// The relief dispatch of ao_relief.wgsl: which displaced object is nearest, and its base
/// distance and relief height by id.
fn relief_dispatch(scene: &Scene, top: &[usize]) -> String {
    let mut object = String::from(
        "\n// The relief id at x: the nearest top-level object's, 0 unless it is displaced.\nfn relief_object(x: vec3<f32>) -> u32 {\n",
    );
    let mut base = String::from(
        "\nfn relief_base_distance(id: u32, p: vec3<f32>) -> f32 {\n    switch id {\n",
    );
    let mut height =
        String::from("\nfn relief_height_at(id: u32, p: vec3<f32>) -> f32 {\n    switch id {\n");
    for (i, (o, id)) in scene.objects.iter().zip(top).enumerate() {
        let rid = if o.is_relief_factor() { i + 1 } else { 0 };
        if i == 0 {
            let _ = writeln!(object, "    var best = obj_{id}(x);\n    var id = {rid}u;");
        } else {
            let _ = writeln!(
                object,
                "    let d_{i} = obj_{id}(x);\n    if d_{i} < best {{\n        best = d_{i};\n        id = {rid}u;\n    }}"
            );
        }
        if o.is_relief_factor() {
            let _ = writeln!(
                base,
                "        case {rid}u: {{\n            return obj_{id}_base(p);\n        }}"
            );
            let _ = writeln!(
                height,
                "        case {rid}u: {{\n            return relief_height_{id}(p);\n        }}"
            );
        }
    }
    object.push_str("    return id;\n}\n");
    for f in [&mut base, &mut height] {
        f.push_str("        default: {\n            return 0.0;\n        }\n    }\n}\n");
    }
    object + &base + &height
}

/// `ao_estimate`, which calls the scene's AO method, and the constants of its knobs.
fn ao_estimate(scene: &Scene) -> String {
    let ao = &scene.ao;
    let mut constants = String::new();
    let debug_call: String;
    let call: &str = match ao.method {
        AoMethod::Volumetric => {
            let (name, steps) = match ao.pipe_model {
                PipeModel::Taylor => ("NEWTON_STEPS", ao.newton_steps),
                PipeModel::Segments => ("PIPE_SEGMENTS", ao.pipe_steps()),
                PipeModel::Certified | PipeModel::Adaptive => ("PIPE_DEPTH", ao.pipe_steps()),
                PipeModel::March => ("PIPE_MARCH", ao.pipe_steps()),
            };
            if ao.pipe_model != PipeModel::Taylor || ao.newton_steps > 0 {
                let _ = writeln!(constants, "const {name}: u32 = {steps}u;");
            }
            if let Some(e) = ao.target_error {
                let _ = writeln!(
                    constants,
                    "const TARGET_ERROR: f32 = {};\nconst TARGET_BATCH: u32 = {}u;\nconst UNIFORM_PIPES: f32 = {};",
                    lit(e),
                    crate::spec::TARGET_BATCH,
                    lit(crate::spec::UNIFORM_PIPES)
                );
            }
            if ao.pipe_model == PipeModel::Adaptive {
                let _ = writeln!(
                    constants,
                    "const ADAPTIVE_MIN_SLOPE: f32 = {};",
                    lit(crate::spec::ADAPTIVE_MIN_SLOPE)
                );
            }
            let axis = match ao.axis {
                Axis::View => "view",
                Axis::Normal => "normal",
                Axis::Up => "vec3<f32>(0.0, 1.0, 0.0)",
            };
            debug_call = if ao.debug_pipes {
                format!(
                    "_ = ao_volumetric(x, normal, {axis}, rotation);\n    return vec4<f32>(f32(pipes_taken) / f32(params.counts.y), normal);"
                )
            } else {
                format!("return ao_volumetric(x, normal, {axis}, rotation);")
            };
            &debug_call
        }
        AoMethod::Containment => "return vec4<f32>(ao_containment(x, normal, rotation), normal);",
        AoMethod::Raytraced => "return vec4<f32>(ao_raytraced(x, normal), normal);",
        AoMethod::NormalMarch => "return vec4<f32>(ao_normal_march(x, normal), normal);",
        AoMethod::Crytek => "return vec4<f32>(ao_crytek(x, view, rotation), normal);",
        AoMethod::ZBuffer => "return vec4<f32>(ao_zbuffer(x, normal, view, rotation), normal);",
        AoMethod::Exact => "return vec4<f32>(ao_exact(x, normal), normal);",
        AoMethod::None => "return vec4<f32>(1.0, normal);",
    };
    format!(
        "// Generated by src/codegen.rs: the knobs of the scene's AO method, the method, and the bent\n// normal (the normal where the method gives none).\n{constants}fn ao_estimate(x: vec3<f32>, normal: vec3<f32>, view: vec3<f32>, rotation: vec2<f32>) -> vec4<f32> {{\n    {call}\n}}\n"
    )
}

struct Generator {
    out: String,
    next: usize,
    /// Also emit `obj_N_dual`, each object's distance on dual numbers.
    dual: bool,
    /// Where the next height field's samples start in the `heights` buffer.
    height_offset: u32,
    /// Each height field's object id and where its samples start.
    height_offsets: Vec<(usize, u32)>,
    values: Values,
}

impl Generator {
    /// Emits `obj_N` (distance) and `mat_N` (albedo, distance) for `o` and its children, and
    /// returns N. `inherited` is the albedo of the enclosing object.
    fn object(&mut self, o: &Object, inherited: [f32; 3]) -> usize {
        let id = self.next;
        self.next += 1;
        let albedo = o.albedo.unwrap_or(inherited);
        let children: Vec<usize> = match &o.shape {
            Shape::Csg { children, .. } => {
                children.iter().map(|c| self.object(c, albedo)).collect()
            }
            _ => Vec::new(),
        };
        // Height fields take their samples' place in the `heights` buffer in visiting order,
        // the order of `height_buffer`.
        let heights_at = self.height_offset;
        if let Shape::Heightfield(hf) = &o.shape {
            self.height_offsets.push((id, heights_at));
            self.height_offset += hf.map.width * hf.map.height;
        }
        let displace_at = self.height_offset;
        if let Some(dp) = &o.displace {
            self.height_offset += dp.map.width * dp.map.height;
        }
        let t = &o.transform;
        let mut local = String::from("    var q = p;\n");
        if t.translate != glam::DVec3::ZERO {
            let _ = writeln!(local, "    q = q - {};", self.values.vec3(t.translate));
        }
        let [r0, r1, r2] = t.inverse_rotation_rows;
        if [r0, r1, r2] != [glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z] {
            let _ = writeln!(
                local,
                "    q = vec3<f32>(dot({}, q), dot({}, q), dot({}, q));",
                self.values.vec3(r0),
                self.values.vec3(r1),
                self.values.vec3(r2)
            );
        }
        if t.scale != Length::ONE {
            let _ = writeln!(local, "    q = q * {};", lit(1.0 / t.scale.get()));
        }
        if let Some(r) = &o.repeat {
            let count = glam::DVec3::new(r.count[0] as f64, r.count[1] as f64, r.count[2] as f64);
            let _ = writeln!(
                local,
                "    q = op_repeat(q, {}, {});",
                vec3(r.period),
                vec3(count)
            );
        }
        let shape = match &o.shape {
            Shape::Plane { normal, offset } => {
                format!(
                    "sd_plane(q, {}, {})",
                    vec3(*normal),
                    self.values.scalar(*offset)
                )
            }
            Shape::Sphere { center, radius } => {
                format!(
                    "sd_sphere(q - {}, {})",
                    self.values.vec3(*center),
                    lit(*radius)
                )
            }
            Shape::Box {
                center,
                half_extents,
            } => {
                format!(
                    "sd_box(q - {}, {})",
                    self.values.vec3(*center),
                    vec3(*half_extents)
                )
            }
            Shape::RoundBox {
                center,
                half_extents,
                radius,
            } => format!(
                "sd_round_box(q - {}, {}, {})",
                self.values.vec3(*center),
                vec3(*half_extents),
                lit(*radius)
            ),
            Shape::Torus {
                center,
                major_radius,
                minor_radius,
            } => format!(
                "sd_torus(q - {}, {}, {})",
                self.values.vec3(*center),
                lit(*major_radius),
                lit(*minor_radius)
            ),
            Shape::Capsule { a, b, radius } => {
                format!(
                    "sd_capsule(q, {}, {}, {})",
                    self.values.vec3(*a),
                    self.values.vec3(*b),
                    lit(*radius)
                )
            }
            Shape::Cylinder {
                center,
                radius,
                height,
            } => format!(
                "sd_cylinder(q - {}, {}, {})",
                self.values.vec3(*center),
                lit(*radius),
                lit(0.5 * height.get())
            ),
            Shape::Cone {
                center,
                height,
                radius_bottom,
                radius_top,
            } => format!(
                "sd_capped_cone(q - {}, {}, {}, {})",
                self.values.vec3(*center),
                lit(0.5 * height.get()),
                lit(*radius_bottom),
                lit(*radius_top)
            ),
            Shape::Heightfield(hf) => {
                format!("sd_heightfield(q, {})", heightfield_args(hf, heights_at))
            }
            Shape::Csg { op, k, .. } => {
                let mut expr = format!("obj_{}(q)", children[0]);
                for c in &children[1..] {
                    let f = match (op, k) {
                        (CsgOp::Union, None) => "min".to_string(),
                        (CsgOp::Intersection, None) => "max".to_string(),
                        (CsgOp::Difference, None) => {
                            expr = format!("max({expr}, -obj_{c}(q))");
                            continue;
                        }
                        (CsgOp::Union, Some(_)) => "op_smooth_union".to_string(),
                        (CsgOp::Intersection, Some(_)) => "op_smooth_intersection".to_string(),
                        (CsgOp::Difference, Some(_)) => "op_smooth_difference".to_string(),
                    };
                    expr = match k {
                        Some(k) => format!("{f}({expr}, obj_{c}(q), {})", lit(*k)),
                        None => format!("{f}({expr}, obj_{c}(q))"),
                    };
                }
                expr
            }
        };
        let mut finish = String::new();
        if let Some(r) = o.round {
            let _ = writeln!(finish, "    d = d - {};", lit(r));
        }
        if let Some(s) = o.shell {
            let _ = writeln!(finish, "    d = abs(d) - {};", lit(s));
        }
        let scale = if t.scale != Length::ONE {
            format!(" * {}", lit(t.scale))
        } else {
            String::new()
        };
        if let Some(dp) = &o.displace {
            // The base surface (for the relief factor) and the displaced one.
            let _ = write!(
                self.out,
                "fn obj_{id}_base(p: vec3<f32>) -> f32 {{\n{local}    var d = {shape};\n{finish}    return d{scale};\n}}\n\n"
            );
            let _ = write!(
                self.out,
                "fn relief_height_{id}(p: vec3<f32>) -> f32 {{\n{local}    return relief_height(q, {}){scale};\n}}\n\n",
                displace_args(dp, displace_at)
            );
            let _ = writeln!(
                finish,
                "    d = (d - relief_height(q, {})) * {};",
                displace_args(dp, displace_at),
                lit(dp.inv_bound())
            );
        }
        let _ = write!(
            self.out,
            "fn obj_{id}(p: vec3<f32>) -> f32 {{\n{local}    var d = {shape};\n{finish}    return d{scale};\n}}\n\n"
        );
        if self.dual {
            self.object_dual(id, o, &children, heights_at, displace_at);
        }
        // The surface of a union belongs to its nearest child; of an intersection or a
        // difference, to its first child (as `sdf::scene_material`).
        let body = match &o.shape {
            Shape::Csg {
                op: CsgOp::Union, ..
            } => {
                let mut s = format!("{local}    var best = mat_{}(q);\n", children[0]);
                for c in &children[1..] {
                    let _ = writeln!(
                        s,
                        "    let m_{c} = mat_{c}(q);\n    if m_{c}.w < best.w {{\n        best = m_{c};\n    }}"
                    );
                }
                let _ = writeln!(s, "    return vec4<f32>(best.xyz, obj_{id}(p));");
                s
            }
            Shape::Csg { children: kids, .. } => {
                let first = kids.first().and_then(|c| c.albedo).unwrap_or(albedo);
                format!(
                    "    return vec4<f32>({}, obj_{id}(p));\n",
                    self.values.rgb(first)
                )
            }
            _ => format!(
                "    return vec4<f32>({}, obj_{id}(p));\n",
                self.values.rgb(albedo)
            ),
        };
        let _ = write!(
            self.out,
            "fn mat_{id}(p: vec3<f32>) -> vec4<f32> {{\n{body}}}\n\n"
        );
        id
    }
}

impl Generator {
    /// Emits `obj_N_dual`: object N's distance on dual numbers, the same steps as `obj_N`
    /// with the dual.wgsl operations (`children` are the ids of its CSG children).
    fn object_dual(
        &mut self,
        id: usize,
        o: &Object,
        children: &[usize],
        heights_at: u32,
        displace_at: u32,
    ) {
        let t = &o.transform;
        let mut local = String::from("    var q = p;\n");
        if t.translate != glam::DVec3::ZERO {
            let _ = writeln!(
                local,
                "    q = d3_sub(q, {});",
                self.values.vec3(t.translate)
            );
        }
        let [r0, r1, r2] = t.inverse_rotation_rows;
        if [r0, r1, r2] != [glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z] {
            let _ = writeln!(
                local,
                "    q = d3_rotate(q, {}, {}, {});",
                self.values.vec3(r0),
                self.values.vec3(r1),
                self.values.vec3(r2)
            );
        }
        if t.scale != Length::ONE {
            let _ = writeln!(local, "    q = d3_scale(q, {});", lit(1.0 / t.scale.get()));
        }
        if let Some(r) = &o.repeat {
            let count = glam::DVec3::new(r.count[0] as f64, r.count[1] as f64, r.count[2] as f64);
            // Repetition shifts the point piecewise: the derivative passes through.
            let _ = writeln!(
                local,
                "    q = Dual3(op_repeat(q.v, {}, {}), q.d);",
                vec3(r.period),
                vec3(count)
            );
        }
        let mut at = |c: &glam::DVec3| format!("d3_sub(q, {})", self.values.vec3(*c));
        let shape = match &o.shape {
            Shape::Plane { normal, offset } => {
                format!(
                    "sd_plane_dual(q, {}, {})",
                    vec3(*normal),
                    self.values.scalar(*offset)
                )
            }
            Shape::Sphere { center, radius } => {
                format!("sd_sphere_dual({}, {})", at(center), lit(*radius))
            }
            Shape::Box {
                center,
                half_extents,
            } => format!("sd_box_dual({}, {})", at(center), vec3(*half_extents)),
            Shape::RoundBox {
                center,
                half_extents,
                radius,
            } => format!(
                "sd_round_box_dual({}, {}, {})",
                at(center),
                vec3(*half_extents),
                lit(*radius)
            ),
            Shape::Torus {
                center,
                major_radius,
                minor_radius,
            } => format!(
                "sd_torus_dual({}, {}, {})",
                at(center),
                lit(*major_radius),
                lit(*minor_radius)
            ),
            Shape::Capsule { a, b, radius } => format!(
                "sd_capsule_dual(q, {}, {}, {})",
                self.values.vec3(*a),
                self.values.vec3(*b),
                lit(*radius)
            ),
            Shape::Cylinder {
                center,
                radius,
                height,
            } => format!(
                "sd_cylinder_dual({}, {}, {})",
                at(center),
                lit(*radius),
                lit(0.5 * height.get())
            ),
            Shape::Cone {
                center,
                height,
                radius_bottom,
                radius_top,
            } => format!(
                "sd_capped_cone_dual({}, {}, {}, {})",
                at(center),
                lit(0.5 * height.get()),
                lit(*radius_bottom),
                lit(*radius_top)
            ),
            Shape::Heightfield(hf) => {
                format!(
                    "sd_heightfield_dual(q, {})",
                    heightfield_args(hf, heights_at)
                )
            }
            Shape::Csg { op, k, .. } => {
                let mut expr = format!("obj_{}_dual(q)", children[0]);
                for c in &children[1..] {
                    expr = match (op, k) {
                        (CsgOp::Union, None) => format!("d_min({expr}, obj_{c}_dual(q))"),
                        (CsgOp::Intersection, None) => format!("d_max({expr}, obj_{c}_dual(q))"),
                        (CsgOp::Difference, None) => format!("d_max({expr}, -obj_{c}_dual(q))"),
                        (op, Some(k)) => {
                            let f = match op {
                                CsgOp::Union => "op_smooth_union_dual",
                                CsgOp::Intersection => "op_smooth_intersection_dual",
                                CsgOp::Difference => "op_smooth_difference_dual",
                            };
                            format!("{f}({expr}, obj_{c}_dual(q), {})", lit(*k))
                        }
                    };
                }
                expr
            }
        };
        let mut finish = String::new();
        if let Some(r) = o.round {
            let _ = writeln!(finish, "    d = d - d_const({});", lit(r));
        }
        if let Some(s) = o.shell {
            let _ = writeln!(finish, "    d = d_abs(d) - d_const({});", lit(s));
        }
        let scale = if t.scale != Length::ONE {
            format!(" * {}", lit(t.scale))
        } else {
            String::new()
        };
        if let Some(dp) = &o.displace {
            let _ = write!(
                self.out,
                "fn obj_{id}_base_dual(p: Dual3) -> vec2<f32> {{\n{local}    var d = {shape};\n{finish}    return d{scale};\n}}\n\n"
            );
            let _ = writeln!(
                finish,
                "    d = (d - relief_height_dual(q, {})) * {};",
                displace_args(dp, displace_at),
                lit(dp.inv_bound())
            );
        }
        let _ = write!(
            self.out,
            "fn obj_{id}_dual(p: Dual3) -> vec2<f32> {{\n{local}    var d = {shape};\n{finish}    return d{scale};\n}}\n\n"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_pack_scalars_four_to_a_slot_and_vectors_alone() {
        let mut v = Values::default();
        assert_eq!(v.scalar(0.1), "scene_values[0].x");
        assert_eq!(
            v.vec3(glam::DVec3::new(1.0, 2.0, 3.0)),
            "scene_values[1].xyz"
        );
        for lane in ["y", "z", "w"] {
            assert_eq!(v.scalar(2.5), format!("scene_values[0].{lane}"));
        }
        assert_eq!(v.scalar(-7.0), "scene_values[2].x");
        assert_eq!(v.slots[0], [0.1f64 as f32, 2.5, 2.5, 2.5]);
        assert_eq!(v.slots[1], [1.0, 2.0, 3.0, 0.0]);
    }

    #[test]
    fn moving_the_camera_or_playing_time_keeps_the_wgsl() {
        let scene = crate::parse(
            "t.toml",
            "[camera]\nposition = [0.0, 1.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[[object]]\ntype = \"torus\"\nmajor_radius = 1.0\nminor_radius = 0.3\nrotate = [0.0, 10.0, 0.0]\nspin = { axis = [0.0, 1.0, 0.0], speed = 30.0 }\n[[object]]\ntype = \"sphere\"\nradius = 0.5\ncenter = [2.0, 0.0, 0.0]\n",
        )
        .unwrap();
        let mut moved = scene.at_time(1.5);
        moved.camera.position += glam::DVec3::new(0.3, -0.2, 4.0);
        for stage in Stage::ALL {
            let a = assemble(&scene.camera_relative(), stage, Positions::Uniform);
            let b = assemble(&moved.camera_relative(), stage, Positions::Uniform);
            assert_eq!(a.source, b.source, "{stage:?}");
            if stage != Stage::Interleave {
                assert_ne!(a.values, b.values, "{stage:?}: the values carry the change");
            }
        }
    }

    #[test]
    fn only_used_library_functions_are_included() {
        let scene = crate::parse(
            "t.toml",
            "[camera]\nposition = [0.0, 1.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[[object]]\ntype = \"round_box\"\nhalf_extents = [1.0, 1.0, 1.0]\nradius = 0.1\n",
        )
        .unwrap();
        let wgsl = assemble(&scene, Stage::Raymarch, Positions::Baked).source;
        assert!(wgsl.contains("fn sd_round_box") && wgsl.contains("fn sd_box"));
        assert!(!wgsl.contains("fn sd_sphere") && !wgsl.contains("fn op_smooth_union"));
        validate("t.toml", Stage::Raymarch, &wgsl).expect("valid");
    }
}
