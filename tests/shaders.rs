//! Every shader the renderer can generate is valid WGSL, checked by naga on the CPU: every
//! scene in `scenes/`, every GPU method and every option, every pass.

mod common;

use sdf_vao::codegen::{Positions, Stage, assemble, validate};
use sdf_vao::spec::{AoMethod, Axis, Membership, Normalization};

fn shipped_scenes() -> Vec<(String, sdf_vao::Scene)> {
    common::shipped_scenes()
}

#[test]
fn every_generated_shader_validates() {
    let mut checked = 0;
    for (name, scene) in shipped_scenes() {
        // `exact` too: its f32 twin is the viewer's reference.
        for method in AoMethod::ALL {
            for (normalization, axis, membership, interleave) in [
                (Normalization::Wis, Axis::Normal, Membership::Cubic, true),
                (
                    Normalization::Analytic,
                    Axis::View,
                    Membership::Exponential { tau: 2.0 },
                    false,
                ),
                (Normalization::Wis, Axis::View, Membership::Step, true),
            ] {
                let mut s = scene.clone();
                s.ao.method = method;
                s.ao.normalization = normalization;
                s.ao.axis = axis;
                s.ao.membership = membership;
                s.ao.interleave = interleave;
                for stage in Stage::ALL {
                    for positions in [Positions::Baked, Positions::Uniform] {
                        let wgsl = assemble(&s, stage, positions).source;
                        if let Err(e) = validate(&name, stage, &wgsl) {
                            panic!("{e}\n--- shader ---\n{wgsl}");
                        }
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked >= 8 * 4 * 3 * 4 * 2);
}

/// The volumetric AO pass with the analytic derivative evaluates each scene on dual numbers:
/// its shader validates, holds `map_dual` and the dual twin of each primitive the scene uses,
/// and no other shader carries dual code.
#[test]
fn dual_number_shaders_validate() {
    for (name, scene) in shipped_scenes() {
        let mut s = scene.clone();
        s.ao.method = AoMethod::Volumetric;
        s.ao.derivative = sdf_vao::spec::Derivative::Analytic;
        for stage in [Stage::Ao, Stage::AoPoints] {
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
        s.ao.derivative = sdf_vao::spec::Derivative::Central;
        assert!(
            !assemble(&s, Stage::Ao, Positions::Baked)
                .source
                .contains("Dual3")
        );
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

/// Every pipe model with each definition and derivative, Newton steps on the Taylor model, and
/// `exact` with each definition: the shaders validate on the thin-occluder scenes and the ones
/// with height fields and displacement.
#[test]
fn every_pipe_model_validates() {
    use sdf_vao::spec::{Derivative, PipeDefinition, PipeModel};
    for name in ["table.toml", "terrain.toml", "stones.toml"] {
        let scene = common::shipped(name);
        for definition in PipeDefinition::ALL {
            let mut s = scene.clone();
            s.ao.pipes = definition;
            s.ao.method = AoMethod::Exact;
            let wgsl = assemble(&s, Stage::AoPoints, Positions::Baked).source;
            validate(name, Stage::AoPoints, &wgsl).unwrap_or_else(|e| panic!("{e}"));
            s.ao.method = AoMethod::Volumetric;
            for model in PipeModel::ALL {
                for derivative in Derivative::ALL {
                    for newton in [0, 2] {
                        if newton > 0 && model != PipeModel::Taylor {
                            continue;
                        }
                        s.ao.pipe_model = model;
                        s.ao.derivative = derivative;
                        s.ao.newton_steps = newton;
                        let wgsl = assemble(&s, Stage::Ao, Positions::Uniform).source;
                        if let Err(e) = validate(name, Stage::Ao, &wgsl) {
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
    use sdf_vao::spec::{Derivative, PipeDefinition, PipeModel};
    let scene = common::shipped("showcase.toml");
    let wgsl = |f: &dyn Fn(&mut sdf_vao::scene::AoSettings)| {
        let mut s = scene.clone();
        s.ao = sdf_vao::scene::AoSettings {
            radius: scene.ao.radius,
            ..Default::default()
        };
        f(&mut s.ao);
        assemble(&s, Stage::Ao, Positions::Baked).source
    };
    let default = wgsl(&|_| {});
    for absent in [
        "NEWTON_STEPS",
        "PIPE_SEGMENTS",
        "PIPE_MARCH",
        "ADAPTIVE_MIN_SLOPE",
        "fn relief_at",
        "fn height_fields_free",
        "TARGET_ERROR",
        "pipe_standard_error",
        "UNIFORM_PIPES",
        "map_implicit(p + axis * delta)",
        "modes.y",
    ] {
        assert!(
            !default.contains(absent),
            "the default shader holds `{absent}`"
        );
    }
    assert!(default.contains("fn subdivide") && default.contains("const PIPE_DEPTH: u32 = 2u;"));
    assert!(default.contains("(*c).started") && default.contains("fn map_implicit_dual"));
    let taylor = wgsl(&|a| {
        a.pipe_model = PipeModel::Taylor;
        a.pipes = PipeDefinition::Volume;
        a.derivative = Derivative::Forward;
    });
    assert!(!taylor.contains("fn subdivide") && !taylor.contains("(*c).started"));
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
