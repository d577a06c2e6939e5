//! Every shader the renderer can generate is valid WGSL, checked by naga on the CPU: every
//! scene in `scenes/`, every GPU method and every option, every pass.

mod common;

use sdf_vao::ao::{AoMethod, Axis, Membership, Normalization};
use sdf_vao::codegen::{Positions, Stage, assemble, validate};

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
        s.ao.derivative = sdf_vao::ao::Derivative::Analytic;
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
        s.ao.derivative = sdf_vao::ao::Derivative::Central;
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
