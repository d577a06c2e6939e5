//! `probe`: the field and every AO method at one surface point, for checking numbers by hand.

use glam::DVec3;

use crate::contract::{AoMethod, AoParams, AoPoint, Axis, Normalization};
use crate::cpu::ao_at_points;
use crate::scene::Scene;
use crate::sdf::{Program, gradient};

/// What `sdf-vao probe` prints.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeReport {
    pub f: f64,
    pub gradient: DVec3,
    /// Volumetric AO, WIS, normal axis.
    pub volumetric: f64,
    /// Volumetric AO, analytic normalisation (Eq. 8), normal axis.
    pub volumetric_analytic: f64,
    /// Volumetric AO, WIS, pipes along the ray from the scene's camera.
    pub volumetric_view: f64,
    pub containment: f64,
    pub raytraced: f64,
    pub exact: f64,
    /// Quilez's 5-tap normal march (a baseline).
    pub normal_march: f64,
    /// The definition `volumetric*` and `exact` follow, and the pipe model and its budget.
    pub free_length: crate::contract::FreeLength,
    pub pipe_model: crate::contract::PipeModel,
    pub pipe_steps: u32,
    /// In the target-error mode: E, the pipes `volumetric` took and its standard error.
    pub target: Option<(f64, usize, f64)>,
}

/// Evaluates every method at `point` with unit `normal`, using the scene's `[ao]` settings
/// (radius, samples, membership, rays, chords). No pixel's pattern applies: the sample sets are
/// taken as they are (`decorrelation = "none"`).
pub fn probe(scene: &Scene, point: DVec3, normal: DVec3) -> ProbeReport {
    let program = Program::new(&scene.objects);
    let f = |p: DVec3| program.distance(p);
    let h = 1e-6 * (1.0 + point.length()).max(scene.camera.scale());
    let at = AoPoint {
        position: point,
        normal,
        view: (point - scene.camera.position).normalize_or(-normal),
        jitter: crate::contract::Jitter::NONE,
    };
    // The f32 estimators evaluate as the renderers do: camera-relative.
    let run = |method: AoMethod, normalization: Normalization, axis: Axis| {
        let mut settings = scene.ao.clone();
        settings.method = method;
        settings.normalization = normalization;
        settings.axis = axis;
        settings.decorrelation = Some(crate::contract::Decorrelation::None);
        let params = AoParams::of(&settings, &scene.objects);
        ao_at_points(scene, &params, &[at])[0] as f64
    };
    use AoMethod::*;
    // The references keep their f64 result; `ao_at` returns the renderer's f32.
    let radius = scene.ao.radius.get();
    let raytraced = crate::cpu::ao_raytraced(
        &f,
        point,
        normal,
        radius,
        scene.ao.membership,
        &crate::cpu::decorrelate::PixelRays::unturned(scene.ao.rays),
    );
    let exact = crate::cpu::ao_exact(
        &f,
        point,
        normal,
        radius,
        scene.ao.chords,
        scene.ao.free_length,
    );
    ProbeReport {
        f: f(point),
        gradient: gradient(f, point, h),
        volumetric: run(Volumetric, Normalization::Wis, Axis::Normal),
        volumetric_analytic: run(Volumetric, Normalization::Analytic, Axis::Normal),
        volumetric_view: run(Volumetric, Normalization::Wis, Axis::View),
        containment: run(Containment, Normalization::Wis, Axis::Normal),
        raytraced,
        exact,
        normal_march: run(NormalMarch, Normalization::Wis, Axis::Normal),
        free_length: scene.ao.free_length,
        pipe_model: scene.ao.pipe_model,
        pipe_steps: scene.ao.pipe_steps(),
        target: scene.ao.target_error.map(|e| {
            let mut settings = scene.ao.clone();
            settings.method = Volumetric;
            settings.normalization = Normalization::Wis;
            settings.axis = Axis::Normal;
            settings.decorrelation = Some(crate::contract::Decorrelation::None);
            let v = crate::cpu::volumetric_at_point(
                scene,
                &AoParams::of(&settings, &scene.objects),
                &at,
            );
            (e, v.pipes_taken, v.error_estimate as f64)
        }),
    }
}

impl ProbeReport {
    /// The JSON object of `probe --json`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "f": self.f,
            "gradient": [self.gradient.x, self.gradient.y, self.gradient.z],
            "pipes": self.free_length.name(),
            "pipe_model": self.pipe_model.name(),
            "pipe_steps": self.pipe_steps,
            "target_error": self.target.map(|(e, n, se)| serde_json::json!({
                "target": e, "pipes": n, "error_estimate": se,
            })),
            "ao": {
                "volumetric": self.volumetric,
                "volumetric_analytic": self.volumetric_analytic,
                "volumetric_view": self.volumetric_view,
                "containment": self.containment,
                "raytraced": self.raytraced,
                "exact": self.exact,
                "normal_march": self.normal_march,
            }
        })
    }
}
