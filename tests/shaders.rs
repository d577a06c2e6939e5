//! Every shader the renderer can generate is valid WGSL, checked by naga on the CPU: every
//! scene in `scenes/`, every GPU method and every option, every pass.

mod common;

use sdf_vao::codegen::{Positions, Shader, Stage, validate};
use sdf_vao::contract::{
    AoMethod, AoParams, Axis, Decorrelation, Denoise, Membership, Normalization,
};

/// The shader of `stage` for `s` with the contract of its own settings.
fn assemble(s: &sdf_vao::scene::Scene, stage: Stage, positions: Positions) -> Shader {
    sdf_vao::codegen::assemble(s, &AoParams::for_scene(s), stage, positions)
}

/// Validates `wgsl` and writes it as SPIR-V, as wgpu's Vulkan backend does: naga's validator
/// accepts some shaders its SPIR-V writer panics on (a pointer to a struct's field passed to a
/// function, gfx-rs/wgpu#4540), which the GL backend, and so a GL-only machine, never meets.
fn check(name: &str, stage: Stage, wgsl: &str) -> Result<(), String> {
    let (module, info) = validate(name, stage, wgsl).map_err(|e| e.to_string())?;
    let options = naga::back::spv::Options::default();
    std::panic::catch_unwind(|| naga::back::spv::write_vec(&module, &info, &options, None))
        .map_err(|panic| {
            let why = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("a panic");
            format!(
                "{name}, {}: naga's SPIR-V writer panicked: {why}",
                stage.name()
            )
        })?
        .map(|_| ())
        .map_err(|e| format!("{name}, {}: SPIR-V: {e}", stage.name()))
}

fn shipped_scenes() -> Vec<(String, sdf_vao::scene::Scene)> {
    common::shipped_scenes()
}

#[test]
fn every_generated_shader_validates() {
    let mut checked = 0;
    for (name, scene) in shipped_scenes() {
        // `exact` too: its f32 twin is the viewer's reference.
        for method in AoMethod::ALL {
            for (normalization, axis, membership, decorrelation, accumulate) in [
                (
                    Normalization::Wis,
                    Axis::Normal,
                    Membership::Cubic,
                    Decorrelation::PerPixel,
                    4,
                ),
                (
                    Normalization::Analytic,
                    Axis::View,
                    Membership::Exponential { tau: 2.0 },
                    Decorrelation::None,
                    1,
                ),
                (
                    Normalization::Wis,
                    Axis::View,
                    Membership::Step,
                    Decorrelation::Tile4,
                    1,
                ),
            ] {
                let mut s = scene.clone();
                s.ao.method = method;
                s.ao.normalization = normalization;
                s.ao.axis = axis;
                s.ao.membership = membership;
                s.ao.decorrelation = Some(decorrelation);
                s.ao.denoise = Some(if accumulate > 1 {
                    Denoise::EdgeAware
                } else {
                    Denoise::Box4
                });
                s.ao.accumulate = if method.is_sampled() { accumulate } else { 1 };
                for stage in Stage::ALL {
                    for positions in [Positions::Baked, Positions::Uniform] {
                        let wgsl = assemble(&s, stage, positions).source;
                        if let Err(e) = check(&name, stage, &wgsl) {
                            panic!("{e}\n--- shader ---\n{wgsl}");
                        }
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked >= 8 * 3 * 15 * 7 * 2);
}

/// The volumetric AO pass with the analytic derivative evaluates each scene on dual numbers:
/// its shader (and the fused frame's, which holds it) validates, holds `map_dual` and the dual
/// twin of each primitive the scene uses, and no other shader carries dual code.
#[test]
fn dual_number_shaders_validate() {
    for (name, scene) in shipped_scenes() {
        let mut s = scene.clone();
        s.ao.method = AoMethod::Volumetric;
        s.ao.derivative = sdf_vao::contract::Derivative::Analytic;
        for stage in [Stage::Ao, Stage::AoPoints, Stage::Fused] {
            let wgsl = assemble(&s, stage, Positions::Uniform).source;
            if let Err(e) = validate(&name, stage, &wgsl) {
                panic!("{e}\n--- shader ---\n{wgsl}");
            }
            assert!(wgsl.contains("fn map_implicit_dual") && wgsl.contains("fn value_and_slope"));
            for prim in [
                "sphere",
                "box",
                "torus",
                "capsule",
                "cylinder",
                "capped_cone",
            ] {
                assert_eq!(
                    wgsl.contains(&format!("fn sd_{prim}(")),
                    wgsl.contains(&format!("fn sd_{prim}_dual(")),
                    "{name}: sd_{prim} and its twin come together"
                );
            }
        }
        assert!(
            !assemble(&s, Stage::Raymarch, Positions::Baked)
                .source
                .contains("Dual3")
        );
        s.ao.derivative = sdf_vao::contract::Derivative::Central;
        for stage in [Stage::Ao, Stage::Fused] {
            assert!(
                !assemble(&s, stage, Positions::Baked)
                    .source
                    .contains("Dual3")
            );
        }
    }
}

/// The viewer's composite validates too.
#[test]
fn the_present_shader_validates() {
    let source = sdf_vao::codegen::present_shader();
    if let Err(e) = sdf_vao::codegen::validate_present(&source) {
        panic!("{e}");
    }
}

/// A naga error names the scene and the stage and carries naga's located message.
#[test]
fn naga_errors_are_located() {
    let err = validate("broken.toml", Stage::Shade, "fn f() -> f32 { return 1u; }").unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("broken.toml") && text.contains("shade"),
        "{text}"
    );
    assert!(text.contains("shade.wgsl:1:"), "naga's location: {text}");
}

/// Every pipe model with each definition and derivative, with and without a target error,
/// Newton steps on the Taylor model, and `exact` with each definition: the shaders validate, and
/// write as SPIR-V, on the thin-occluder scenes and the ones with height fields and displacement.
#[test]
fn every_pipe_model_validates() {
    use sdf_vao::contract::{Derivative, FreeLength, PipeModel};
    for name in ["table.toml", "terrain.toml", "stones.toml"] {
        let scene = common::shipped(name);
        for definition in FreeLength::ALL {
            let mut s = scene.clone();
            s.ao.free_length = definition;
            s.ao.method = AoMethod::Exact;
            let wgsl = assemble(&s, Stage::AoPoints, Positions::Baked).source;
            validate(name, Stage::AoPoints, &wgsl).unwrap_or_else(|e| panic!("{e}"));
            s.ao.method = AoMethod::Volumetric;
            for model in PipeModel::ALL {
                for (derivative, target_error) in Derivative::ALL
                    .into_iter()
                    .flat_map(|d| [(d, None), (d, Some(0.02))])
                {
                    for newton in [0, 2] {
                        if newton > 0 && model != PipeModel::Taylor {
                            continue;
                        }
                        s.ao.pipe_model = model;
                        s.ao.derivative = derivative;
                        s.ao.newton_steps = newton;
                        s.ao.target_error = target_error;
                        let wgsl = assemble(&s, Stage::Ao, Positions::Uniform).source;
                        if let Err(e) = check(name, Stage::Ao, &wgsl) {
                            panic!("{model:?} {derivative:?} {definition:?}: {e}");
                        }
                    }
                }
            }
        }
    }
}

/// Code for a feature that is switched off is not generated: the default volumetric shader of a
/// scene without height fields or displacement holds only the certified model, the first-hit
/// count and the dual-number derivative, and the shader of each other choice holds only its own.
#[test]
fn only_the_chosen_knobs_are_generated() {
    use sdf_vao::contract::{Derivative, FreeLength, PipeModel};
    let scene = common::shipped("showcase.toml");
    let settings = |f: &dyn Fn(&mut sdf_vao::scene::AoSettings)| {
        let mut s = scene.clone();
        s.ao = sdf_vao::scene::AoSettings {
            radius: scene.ao.radius,
            ..Default::default()
        };
        f(&mut s.ao);
        s
    };
    let wgsl = |f: &dyn Fn(&mut sdf_vao::scene::AoSettings)| {
        assemble(&settings(f), Stage::Ao, Positions::Baked).source
    };
    let default = wgsl(&|_| {});
    // A frame without a filter is one fused pass; it holds the AO pass's code and no more knobs.
    let fused = assemble(&settings(&|_| {}), Stage::Fused, Positions::Baked).source;
    for absent in [
        "NEWTON_STEPS",
        "PIPE_SEGMENTS",
        "PIPE_MARCH",
        "fn relief_at",
        "fn height_fields_free",
        "TARGET_ERROR",
        "pipe_standard_error",
        "UNIFORM_PIPES",
        "map_implicit(p + axis * delta)",
        "ao_history",
    ] {
        assert!(
            !default.contains(absent) && !fused.contains(absent),
            "the default shader holds `{absent}`"
        );
    }
    assert!(default.contains("fn walk_node") && default.contains("const PIPE_BUDGET: u32 = 32u;"));
    // The pattern: the per-pixel jitter and shifted samples; one set for all has neither the
    // jitter's curve nor the shifts; the tile only its rotations; accumulation alone reads the
    // history.
    let per_pixel = wgsl(&|a| a.decorrelation = Some(Decorrelation::PerPixel));
    assert!(per_pixel.contains("fn hilbert_index") && per_pixel.contains("fract(s.area"));
    let shared = wgsl(&|a| a.decorrelation = Some(Decorrelation::None));
    let tile = wgsl(&|a| a.decorrelation = Some(Decorrelation::Tile4));
    for (wgsl, name) in [(&shared, "none"), (&tile, "tile4")] {
        assert!(
            !wgsl.contains("fn hilbert_index")
                && !wgsl.contains("pattern_rotations")
                && !wgsl.contains("fract(s.area"),
            "decorrelation = {name}"
        );
    }
    assert!(tile.contains("params.rotations[") && !shared.contains("params.rotations["));
    let accumulated = wgsl(&|a| {
        a.decorrelation = Some(Decorrelation::PerPixel);
        a.accumulate = 8;
    });
    assert!(accumulated.contains("ao_history") && accumulated.contains("params.frame_weight"));
    for (denoise, stages) in [
        (Denoise::None, 3),
        (Denoise::Box4, 4),
        (
            Denoise::EdgeAware,
            2 + sdf_vao::contract::EDGE_AWARE_ITERATIONS as usize + 1,
        ),
    ] {
        let s = settings(&|a| a.denoise = Some(denoise));
        let frame = Stage::frame(&AoParams::for_scene(&s));
        assert_eq!(frame.len(), stages, "{denoise:?}: {frame:?}");
        assert_eq!(frame.iter().filter(|s| s.filters()).count(), stages - 3);
    }
    assert!(default.contains("(*c).started") && default.contains("fn map_implicit_dual"));
    let taylor = wgsl(&|a| {
        a.pipe_model = PipeModel::Taylor;
        a.free_length = FreeLength::Volume;
        a.derivative = Derivative::Forward;
    });
    assert!(!taylor.contains("fn leaf_piece") && !taylor.contains("(*c).started"));
    assert!(!taylor.contains("Dual3") && !taylor.contains("NEWTON_STEPS"));
    let target = wgsl(&|a| a.target_error = Some(0.02));
    assert!(
        target.contains("const TARGET_ERROR: f32 = 0.02;")
            && target.contains("fn pipe_error_estimate")
            && target.contains("const UNIFORM_PIPES: f32 = 0.0001;")
    );
    let name = "showcase.toml";
    validate(name, Stage::Ao, &target).unwrap_or_else(|e| panic!("{e}"));
    // The march takes values only: no dual-number scene even with the default derivative.
    let march = wgsl(&|a| a.pipe_model = PipeModel::March);
    assert!(!march.contains("Dual3") && march.contains("const PIPE_MARCH: u32 = 6u;"));
    let newton = wgsl(&|a| {
        a.pipe_model = PipeModel::Taylor;
        a.newton_steps = 3;
    });
    assert!(newton.contains("const NEWTON_STEPS: u32 = 3u;"));
    // Height fields and reliefs bring their factors, and only then.
    let stones = common::shipped("stones.toml");
    let mut s = stones.clone();
    s.ao.method = AoMethod::Volumetric;
    assert!(
        assemble(&s, Stage::Ao, Positions::Baked)
            .source
            .contains("fn relief_at")
    );
    s.ao.relief_occlusion = false;
    assert!(
        !assemble(&s, Stage::Ao, Positions::Baked)
            .source
            .contains("fn relief_at")
    );
}

/// The frame's shading holds only the lighting and the surface projection the scene has: no
/// environment lookups without an environment map, no shadow ray without a sun, and the Newton
/// steps of the projection only where the field is a bound. Each shader validates.
#[test]
fn only_the_scenes_lighting_and_projection_are_generated() {
    let frame = |name: &str| {
        [Stage::Shade, Stage::Fused].map(|stage| {
            let wgsl = assemble(&common::shipped(name), stage, Positions::Baked).source;
            validate(name, stage, &wgsl).unwrap_or_else(|e| panic!("{e}"));
            wgsl
        })
    };
    let projection_steps = "BOUND_PROJECTION_STEPS; i++";
    // A distance field under a sun and a sky: the hard shadow, one projection step.
    for wgsl in frame("showcase.toml") {
        assert!(wgsl.contains("fn sun_visibility") && wgsl.contains("return sun_visibility("));
        for absent in [
            "environment_pixels",
            "fn env_irradiance",
            "fn sh9",
            projection_steps,
        ] {
            assert!(
                !wgsl.contains(absent),
                "the showcase's frame holds `{absent}`"
            );
        }
    }
    // An environment map brings its lookups.
    for wgsl in frame("showcase_env.toml") {
        assert!(wgsl.contains("fn env_irradiance") && wgsl.contains("return env_radiance(dir)"));
    }
    // No sun: no shadow ray of either kind.
    for wgsl in frame("cornell.toml") {
        assert!(!wgsl.contains("fn sun_visibility") && !wgsl.contains("fn sun_penumbra"));
    }
    // A displaced surface is a bound: Newton steps project onto it.
    for wgsl in frame("stones.toml") {
        assert!(wgsl.contains(projection_steps));
    }
    let raymarch = assemble(
        &common::shipped("stones.toml"),
        Stage::Raymarch,
        Positions::Baked,
    );
    assert!(raymarch.source.contains(projection_steps));
}

/// The soft shadow's march is generated only for a sun with an angle, and each displacement
/// projection's code only where an object uses it; the shaders with them validate.
#[test]
fn soft_shadows_and_projections_are_generated_only_when_used() {
    let mut scene = common::shipped("stones.toml");
    let source = |s: &sdf_vao::scene::Scene, stage| assemble(s, stage, Positions::Baked).source;
    for stage in [Stage::Shade, Stage::Fused] {
        assert!(!source(&scene, stage).contains("fn sun_penumbra"));
    }
    // The floor is planar (a plane has no box), the stones triplanar.
    let stones = source(&scene, Stage::Fused);
    assert!(stones.contains("fn relief_height_triplanar(") && stones.contains("fn relief_height("));
    if let Some(sun) = scene.lighting.sun.as_mut() {
        sun.angle = 4.0;
    }
    for stage in [Stage::Shade, Stage::Fused] {
        let wgsl = source(&scene, stage);
        assert!(
            wgsl.contains("return sun_penumbra(x, n, to_sun, 0.03492"),
            "{wgsl}"
        );
        validate("stones.toml", stage, &wgsl).unwrap_or_else(|e| panic!("{e}"));
    }
    for o in &mut scene.objects {
        if let Some(d) = o.displace.as_mut() {
            d.projection = sdf_vao::scene::Projection::Planar;
        }
    }
    let planar = source(&scene, Stage::Fused);
    assert!(planar.contains("fn relief_height(") && !planar.contains("triplanar"));
}

/// A struct's members as naga lays them out in WGSL's uniform address space: names and byte
/// offsets, and the struct's size.
fn naga_layout(module: &naga::Module, name: &str) -> (Vec<(String, usize)>, usize) {
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in the module"))
        .1;
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    let fields = members
        .iter()
        .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
        .collect();
    (fields, *span as usize)
}

fn rust_layout(fields: &[(&str, usize)]) -> Vec<(String, usize)> {
    fields.iter().map(|(n, o)| (n.to_string(), *o)).collect()
}

/// The Rust twins of the uniform blocks have the WGSL structs' fields, in order, at the
/// offsets and with the size naga gives them: a field added on one side only, or a vec3 that
/// WGSL pads to 16 bytes, fails here rather than as a garbled frame.
#[test]
fn uniform_blocks_match_nagas_layout() {
    use sdf_vao::gpu::{GpuParams, GpuSample, PresentParams};
    let scene = common::shipped("sphere_on_plane.toml");
    for stage in Stage::ALL {
        let wgsl = assemble(&scene, stage, Positions::Baked).source;
        let (module, _) = validate("sphere_on_plane.toml", stage, &wgsl).expect("valid");
        if matches!(stage, Stage::Ao | Stage::AoPoints | Stage::Fused) {
            let (fields, size) = naga_layout(&module, "Sample");
            let rust: Vec<(String, usize)> = rust_layout(GpuSample::FIELDS)
                .into_iter()
                .filter(|(n, _)| !n.starts_with("pad"))
                .collect();
            assert_eq!(fields, rust, "{stage:?}: struct Sample");
            assert_eq!(size, std::mem::size_of::<GpuSample>(), "{stage:?}");
        }
        let (fields, size) = naga_layout(&module, "Params");
        assert_eq!(fields, rust_layout(GpuParams::FIELDS), "{stage:?}");
        assert_eq!(size, std::mem::size_of::<GpuParams>(), "{stage:?}");
    }
    let present = sdf_vao::codegen::present_shader();
    let (module, _) = sdf_vao::codegen::validate_present(&present).expect("valid");
    let (fields, size) = naga_layout(&module, "PresentParams");
    assert_eq!(fields, rust_layout(PresentParams::FIELDS));
    assert_eq!(size, std::mem::size_of::<PresentParams>());
}

/// Every pass binds group 0 from one set of resources, so a WGSL name is one resource: across
/// every pass of every shipped scene it has one binding number, and no two names share one.
/// The renderer builds its layouts from these reflected bindings (`gpu::used_bindings`); this
/// holds the WGSL files to one numbering.
#[test]
fn a_binding_name_has_one_number_in_every_pass() {
    use std::collections::BTreeMap;
    let mut numbers: BTreeMap<String, u32> = BTreeMap::new();
    let mut seen_kinds = std::collections::BTreeSet::new();
    for (name, scene) in shipped_scenes() {
        for method in AoMethod::ALL {
            let mut s = scene.clone();
            s.ao.method = method;
            s.ao.decorrelation = Some(Decorrelation::PerPixel);
            s.ao.accumulate = if method.is_sampled() { 2 } else { 1 };
            for stage in Stage::ALL {
                let wgsl = assemble(&s, stage, Positions::Uniform).source;
                let (module, info) = validate(&name, stage, &wgsl).expect("valid");
                let slots = sdf_vao::gpu::used_bindings(
                    &module,
                    &info,
                    &["vs_fullscreen", stage.entry_point()],
                )
                .expect("bindable");
                assert!(!slots.is_empty(), "{name} {stage:?} binds nothing");
                for slot in slots {
                    seen_kinds.insert(format!("{:?}", slot.kind));
                    let n = *numbers.entry(slot.name.clone()).or_insert(slot.binding);
                    assert_eq!(n, slot.binding, "{name} {stage:?}: {}", slot.name);
                }
            }
        }
    }
    let mut by_number: BTreeMap<u32, &str> = BTreeMap::new();
    for (name, n) in &numbers {
        if let Some(other) = by_number.insert(*n, name) {
            panic!("{name} and {other} share binding {n}");
        }
    }
    // The uniform block, the scene's values, storage buffers and the G-buffer's uint textures.
    assert_eq!(seen_kinds.len(), 3, "{seen_kinds:?}");
    for expected in [
        "params",
        "scene_uniform",
        "samples",
        "gbuf_position",
        "probe_points",
    ] {
        assert!(numbers.contains_key(expected), "{expected}: {numbers:?}");
    }
}

/// The mode codes are emitted as WGSL constants that the shaders compare with: no number
/// stands for a normalization or a membership in the WGSL files, and the constants are the
/// codes the uniform block carries.
#[test]
fn mode_codes_are_emitted_constants() {
    use sdf_vao::contract::codes;
    let consts = codes::wgsl_consts();
    for n in [Normalization::Wis, Normalization::Analytic] {
        let line = format!(
            "const NORMALIZATION_{}: u32 = {}u;",
            n.name().to_ascii_uppercase(),
            codes::normalization_code(n)
        );
        assert!(consts.contains(&line), "{line}\n{consts}");
    }
    // Distinct codes: a shader could not tell two modes apart otherwise.
    let members = [
        Membership::Step,
        Membership::Linear,
        Membership::Sqrt,
        Membership::Cubic,
        Membership::Exponential { tau: 1.0 },
    ];
    let mut seen: Vec<u32> = members.iter().map(|&m| codes::membership_code(m)).collect();
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), members.len());
    for file in ["wgsl/pipes.wgsl", "wgsl/ao_raytraced.wgsl"] {
        let text = std::fs::read_to_string(file).expect("readable");
        for needle in [
            "modes.x == 0u",
            "modes.x == 1u",
            "kind == 4u",
            "case 0u",
            "case 1u",
        ] {
            assert!(!text.contains(needle), "{file} holds `{needle}`");
        }
    }
}
