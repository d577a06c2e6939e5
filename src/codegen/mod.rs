//! WGSL for one scene: the small scene-specific part (`map`, `material`, `ao_estimate`)
//! generated from the validated scene, and the assembly of each pass's shader from the
//! hand-written files in `wgsl/`, in a fixed order and with only the library functions the
//! scene uses. Every assembled shader is validated by naga before a device sees it.

use std::fmt::Write as _;

use crate::contract::{
    AoMethod, AoParams, Axis, Decorrelation, Denoise, Derivative, FreeLength, PipeModel,
};
use crate::scene::{CsgOp, DEFAULT_ALBEDO, Length, Object, Scene, Shape};

mod generator;
mod library;
mod scene_part;

use generator::*;
use library::*;
use scene_part::*;
pub use scene_part::{Values, height_buffer};

/// The render passes, each one shader module.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Raymarch into the G-buffer.
    Raymarch,
    /// The AO estimator.
    Ao,
    /// The 4×4 box filter of interleaved sampling (`denoise = "box4"`).
    Interleave,
    /// One iteration of the edge-aware à-trous filter, its taps `step` pixels apart.
    Denoise { step: u32 },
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
    pub const ALL: [Stage; 7] = [
        Stage::Raymarch,
        Stage::Ao,
        Stage::Interleave,
        Stage::Denoise { step: 1 },
        Stage::Shade,
        Stage::AoPoints,
        Stage::Fused,
    ];

    /// Whether a frame with these settings can run as the one [`Stage::Fused`] pass: its AO
    /// reads neither the depth buffer (Crytek, the z-buffer VAO), nor a filter's neighbours, nor
    /// the frames accumulated before it.
    pub fn fuses(params: &AoParams) -> bool {
        !params.method.is_screen_space() && !params.denoises() && !params.accumulates()
    }

    /// The passes of one frame with these settings, in order, where they run apart: the AO
    /// pass's filter, if any (the box, or the à-trous iterations), between the AO pass and
    /// shading.
    pub fn frame(params: &AoParams) -> Vec<Stage> {
        let mut stages = vec![Stage::Raymarch, Stage::Ao];
        match params.denoise {
            Denoise::None => {}
            Denoise::Box4 => stages.push(Stage::Interleave),
            Denoise::EdgeAware => stages
                .extend((0..params.edge_aware.iterations).map(|i| Stage::Denoise { step: 1 << i })),
        }
        stages.push(Stage::Shade);
        stages
    }

    /// Whether the stage filters the AO term (reads the last AO target and writes the next).
    pub fn filters(self) -> bool {
        matches!(self, Stage::Interleave | Stage::Denoise { .. })
    }

    pub fn name(self) -> &'static str {
        match self {
            Stage::Raymarch => "raymarch",
            Stage::Ao => "ao",
            Stage::Interleave => "interleave",
            Stage::Denoise { .. } => "denoise",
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
            Stage::Denoise { .. } => "fs_denoise",
            Stage::Shade => "fs_shade",
            Stage::AoPoints => "fs_ao_points",
            Stage::Fused => "fs_fused",
        }
    }
}

/// Whether the pass evaluates the scene on dual numbers: the volumetric AO pass with the
/// analytic derivative, for a pipe model that takes slopes (`march` takes values only).
fn needs_dual(params: &AoParams, stage: Stage) -> bool {
    matches!(stage, Stage::Ao | Stage::AoPoints | Stage::Fused)
        && params.method == AoMethod::Volumetric
        && params.derivative == Derivative::Analytic
        && params.pipe_model != PipeModel::March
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

/// The whole WGSL of one pass for `scene`'s geometry and lighting with the AO estimator that
/// `params` describes: the contract ([`AoParams::for_scene`]) is the only door by which the
/// AO settings reach the shader.
pub fn assemble(scene: &Scene, params: &AoParams, stage: Stage, positions: Positions) -> Shader {
    let mut out = format!(
        "{FULLSCREEN}\n{}\n{COMMON}",
        crate::contract::codes::wgsl_consts()
    );
    let mut values = Values::default();
    let needs_scene = !stage.filters();
    let dual = needs_dual(params, stage);
    if needs_scene {
        let used = library_used(&scene.objects, dual);
        for file in LIBRARY.iter().filter(|f| used.contains(&f.name)) {
            out.push('\n');
            out.push_str(file.source);
        }
        out.push('\n');
        let volumetric = matches!(stage, Stage::Ao | Stage::AoPoints | Stage::Fused)
            && params.method == AoMethod::Volumetric;
        let (part, v) = scene_part(scene, params, dual, volumetric, positions);
        out.push_str(&part);
        values = v;
    }
    // The surface projection and the sky the scene needs, and only those (the Newton steps
    // of a bound, an environment map's lookups).
    let projection = if crate::contract::policy::bound_floor(scene) < 1.0 {
        PROJECTION_BOUND
    } else {
        PROJECTION_DISTANCE
    };
    let sky = if scene.lighting.environment.is_some() {
        ENVIRONMENT
    } else {
        SKY
    };
    let stage_files: Vec<&str> = match stage {
        Stage::Raymarch => vec![RAYMARCH, projection],
        Stage::Ao | Stage::AoPoints => {
            let store = if params.accumulates() {
                ACCUMULATE
            } else {
                AO_STORE
            };
            [
                vec![GBUFFER, AO_TEXEL],
                ao_files(scene, params, dual),
                vec![store],
            ]
            .concat()
        }
        Stage::Interleave => vec![AO_TEXEL, INTERLEAVE],
        Stage::Denoise { .. } => vec![AO_TEXEL, DENOISE],
        Stage::Shade => vec![RAYMARCH, projection, GBUFFER, AO_TEXEL, SHADE, sky],
        Stage::Fused => [
            vec![RAYMARCH, projection, GBUFFER, AO_TEXEL],
            ao_files(scene, params, dual),
            vec![AO_STORE, SHADE, sky, FUSED],
        ]
        .concat(),
    };
    for s in stage_files {
        out.push('\n');
        out.push_str(s);
    }
    if matches!(stage, Stage::Shade | Stage::Fused) {
        out.push('\n');
        out.push_str(&sun_light(scene));
    }
    if matches!(stage, Stage::Ao | Stage::AoPoints | Stage::Fused) {
        out.push('\n');
        out.push_str(&ao_estimate(params));
    }
    if let Stage::Denoise { step } = stage {
        let _ = write!(
            out,
            "\n// This iteration's step (contract::EdgeAware).\nconst DENOISE_STEP: i32 = {step};\n"
        );
    }
    Shader {
        source: out,
        values,
    }
}

/// `sun_light`, the sun's share at a point that shade.wgsl lights by: none where the sun is
/// behind the surface, else the soft shadow with the sun's angle baked in where it has one
/// (`soft_shadow.wgsl`, only then), else the hard one (`hard_shadow.wgsl`); without a sun, no
/// shadow ray at all.
/// CPU twin: `cpu::raymarch::sun_light`.
fn sun_light(scene: &Scene) -> String {
    let head = "fn sun_light(x: vec3<f32>, n: vec3<f32>) -> f32 {\n";
    let facing = "    let to_sun = params.sun_direction.xyz;\n    if dot(n, to_sun) <= 0.0 {\n        return 0.0;\n    }\n";
    match &scene.lighting.sun {
        Some(sun) if sun.angle > 0.0 => format!(
            "{SOFT_SHADOW}\n// The sun's disk is {}° across (sun.angle).\n{head}{facing}    return sun_penumbra(x, n, to_sun, {});\n}}\n",
            sun.angle,
            lit(sun.tan_radius())
        ),
        Some(_) => {
            format!("{HARD_SHADOW}\n{head}{facing}    return sun_visibility(x, n, to_sun);\n}}\n")
        }
        None => format!("// The scene has no sun.\n{head}    return 0.0;\n}}\n"),
    }
}

/// The stage files of the AO pass for the scene's method and settings: only the derivative,
/// pipe model, definition and factors they use, and the pixel's pattern and samples.
fn ao_files(scene: &Scene, params: &AoParams, dual: bool) -> Vec<&'static str> {
    let pattern = if params.method.is_sampled() {
        params.decorrelation
    } else {
        Decorrelation::None
    };
    let mut files = vec![match pattern {
        Decorrelation::None => PATTERN_NONE,
        Decorrelation::Tile4 => PATTERN_TILE4,
        Decorrelation::PerPixel => PATTERN_PER_PIXEL,
    }];
    if params.method.is_sampled() {
        files.push(if pattern == Decorrelation::PerPixel {
            SAMPLES_SHIFTED
        } else {
            SAMPLES_TURNED
        });
    }
    files.extend(estimator_files(scene, params, dual));
    files
}

/// The estimator's own files.
fn estimator_files(scene: &Scene, params: &AoParams, dual: bool) -> Vec<&'static str> {
    let ao = params;
    let definition = match ao.free_length {
        FreeLength::Volume => CHORD_VOLUME,
        FreeLength::FirstHit => CHORD_FIRST_HIT,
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
            if relief_is_a_factor(scene, params) {
                files.push(AO_RELIEF);
            }
            files.extend([CHORD, definition]);
            files.extend(match ao.pipe_model {
                PipeModel::Taylor if ao.newton_steps > 0 => vec![PIPE_NEWTON, PIPE_WHOLE],
                PipeModel::Taylor => vec![PIPE_TAYLOR, PIPE_WHOLE],
                PipeModel::Segments => vec![PIPE_SEGMENTS, PIPE_WHOLE],
                PipeModel::Certified => vec![SUBDIVIDE, PIPE_CERTIFIED],
                PipeModel::Refined => vec![SUBDIVIDE, PIPE_REFINED],
                PipeModel::March => vec![PIPE_MARCH, PIPE_WHOLE],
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
fn relief_is_a_factor(scene: &Scene, params: &AoParams) -> bool {
    params.relief_occlusion && scene.objects.iter().any(|o| o.is_relief_factor())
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
        let scene = crate::scene::parse(
            "t.toml",
            "[camera]\nposition = [0.0, 1.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[[object]]\ntype = \"torus\"\nmajor_radius = 1.0\nminor_radius = 0.3\nrotate = [0.0, 10.0, 0.0]\nspin = { axis = [0.0, 1.0, 0.0], speed = 30.0 }\n[[object]]\ntype = \"sphere\"\nradius = 0.5\ncenter = [2.0, 0.0, 0.0]\n",
        )
        .unwrap();
        let mut moved = scene.at_time(1.5);
        moved.camera.position += glam::DVec3::new(0.3, -0.2, 4.0);
        for stage in Stage::ALL {
            let params = AoParams::for_scene(&scene);
            let a = assemble(&scene.camera_relative(), &params, stage, Positions::Uniform);
            let b = assemble(&moved.camera_relative(), &params, stage, Positions::Uniform);
            assert_eq!(a.source, b.source, "{stage:?}");
            if !stage.filters() {
                assert_ne!(a.values, b.values, "{stage:?}: the values carry the change");
            }
        }
    }

    #[test]
    fn only_used_library_functions_are_included() {
        let scene = crate::scene::parse(
            "t.toml",
            "[camera]\nposition = [0.0, 1.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[[object]]\ntype = \"round_box\"\nhalf_extents = [1.0, 1.0, 1.0]\nradius = 0.1\n",
        )
        .unwrap();
        let params = AoParams::for_scene(&scene);
        let wgsl = assemble(&scene, &params, Stage::Raymarch, Positions::Baked).source;
        assert!(wgsl.contains("fn sd_round_box") && wgsl.contains("fn sd_box"));
        assert!(!wgsl.contains("fn sd_sphere") && !wgsl.contains("fn op_smooth_union"));
        validate("t.toml", Stage::Raymarch, &wgsl).expect("valid");
    }
}
