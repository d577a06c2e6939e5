//! The variants a sweep renders: families of one method with fixed options, swept over n and R.
//! The references each is scored against are `spec::reference`'s.

use crate::scene::AoSettings;
use crate::spec::{
    AoMethod, Axis, Decorrelation, Denoise, Derivative, Membership, Normalization, PipeDefinition,
    PipeModel, SampleSetKind,
};

/// A family of variants: one method with fixed options, swept over n and R.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Family {
    #[serde(with = "method_name")]
    pub method: AoMethod,
    /// The options that differ from the method's defaults, as `key=value` pairs.
    pub options: Vec<(String, String)>,
    /// Whether n means anything to the method (the 5-tap normal march has fixed taps).
    pub uses_samples: bool,
    /// Whether n is only the cap (the target-error mode): the family runs at the largest n.
    pub cap_only: bool,
}

impl Family {
    fn new(method: AoMethod, options: &[(&'static str, &str)]) -> Self {
        Self {
            method,
            options: options
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            uses_samples: method != AoMethod::NormalMarch,
            cap_only: options.iter().any(|(k, _)| *k == "target_error"),
        }
    }

    /// `key=value` pairs joined by `, `; empty for the method's defaults.
    pub fn options_text(&self) -> String {
        self.options
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The group the Pareto plots colour the family by: the pipe models, the patterns and
    /// filters, the target-error mode, the other volumetric knobs, the containment test, the
    /// baselines.
    pub fn group(&self) -> &'static str {
        let has = |key: &str| self.options.iter().any(|(k, _)| k == key);
        match self.method {
            AoMethod::Volumetric if has("target_error") => "volumetric, target error",
            AoMethod::Volumetric if has("decorrelation") || has("denoise") || has("accumulate") => {
                "volumetric, patterns and filters"
            }
            AoMethod::Volumetric if has("model") && !has("newton") => "volumetric, pipe models",
            AoMethod::Volumetric => "volumetric, other knobs",
            AoMethod::Containment | AoMethod::Raytraced => "containment and rays",
            _ => "baselines",
        }
    }

    /// `method` or `method (options)`.
    pub fn label(&self) -> String {
        if self.options.is_empty() {
            self.method.name().to_string()
        } else {
            format!("{} ({})", self.method.name(), self.options_text())
        }
    }

    /// Sets the family's method and options on `s`, whose radius and n the sweep has set.
    pub fn configure(&self, s: &mut AoSettings) {
        let d = AoSettings::default();
        s.method = self.method;
        s.decorrelation = d.decorrelation;
        s.denoise = d.denoise;
        s.accumulate = d.accumulate;
        s.sample_set = None;
        s.normalization = Normalization::Wis;
        if self.method == AoMethod::Volumetric {
            // The renderer's own defaults.
            s.relief_occlusion = d.relief_occlusion;
            s.normalization = d.normalization;
            s.axis = d.axis;
            s.newton_steps = d.newton_steps;
            s.derivative = d.derivative;
            s.sample_set = d.sample_set;
            s.pipes = d.pipes;
            s.pipe_model = d.pipe_model;
            s.pipe_steps = d.pipe_steps;
        }
        if self.method == AoMethod::Crytek {
            // Its definition: a rotation per pixel of a 4×4 tile, and the blur.
            s.decorrelation = Some(Decorrelation::Tile4);
            s.denoise = Some(Denoise::Box4);
        }
        for (key, value) in &self.options {
            set_option(s, key, value);
        }
        if self.method == AoMethod::Raytraced {
            // Its n is its rays.
            s.rays = s.samples.get();
        }
    }
}

/// An AO method by its name, in a shard's file.
mod method_name {
    use crate::spec::AoMethod;

    pub fn serialize<S: serde::Serializer>(m: &AoMethod, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(m.name())
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<AoMethod, D::Error> {
        let name: String = serde::Deserialize::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

/// One option of a family. The values are this module's own, so they always parse.
fn set_option(s: &mut AoSettings, key: &str, value: &str) {
    let on = value == "on";
    match key {
        "pipes" => s.pipes = value.parse().unwrap_or(s.pipes),
        "model" => s.set_pipe_model(value.parse().unwrap_or(s.pipe_model)),
        "steps" => s.pipe_steps = value.parse().ok(),
        "target_error" => s.target_error = value.parse().ok(),
        "normalization" => s.normalization = value.parse().unwrap_or(s.normalization),
        "axis" => s.axis = value.parse().unwrap_or(s.axis),
        "derivative" => s.derivative = value.parse().unwrap_or(s.derivative),
        "sample_set" => s.sample_set = value.parse().ok().or(s.sample_set),
        "newton" => s.newton_steps = value.parse().unwrap_or(s.newton_steps),
        "decorrelation" => s.decorrelation = value.parse().ok().or(s.decorrelation),
        "denoise" => s.denoise = value.parse().ok().or(s.denoise),
        "accumulate" => s.accumulate = value.parse().unwrap_or(s.accumulate),
        "relief_occlusion" => s.relief_occlusion = on,
        "membership" => {
            s.membership = match value {
                "step" => Membership::Step,
                "linear" => Membership::Linear,
                "sqrt" => Membership::Sqrt,
                "cubic" => Membership::Cubic,
                _ => Membership::Exponential {
                    tau: match s.membership {
                        Membership::Exponential { tau } => tau,
                        _ => 4.0 / s.radius.get(),
                    },
                },
            }
        }
        _ => {}
    }
}

/// The pipe models the sweep compares, with their budgets.
pub const MODELS: [(PipeModel, Option<u32>); 7] = [
    (PipeModel::Taylor, None),
    (PipeModel::Segments, Some(4)),
    (PipeModel::Certified, Some(1)),
    (PipeModel::Certified, Some(2)),
    (PipeModel::Certified, Some(3)),
    (PipeModel::Adaptive, Some(2)),
    (PipeModel::March, Some(6)),
];

/// The target errors the sweep calibrates (docs/speed-accuracy.md), each run at the sweep's
/// largest n as the cap.
pub const TARGET_ERRORS: [&str; 4] = ["0.005", "0.01", "0.02", "0.05"];

/// Every family, in report order: each pipe model for each definition (only `pipes` when
/// given), the other volumetric knobs on the default model, the containment test with each
/// membership, and the baselines.
pub fn families(pipes: Option<PipeDefinition>) -> Vec<Family> {
    use AoMethod::{Containment, Crytek, NormalMarch, Volumetric, ZBuffer};
    let definitions: Vec<PipeDefinition> = match pipes {
        Some(p) => vec![p],
        None => PipeDefinition::ALL.to_vec(),
    };
    let mut out = Vec::new();
    for &definition in &definitions {
        for (model, steps) in MODELS {
            let mut options = vec![("pipes", definition.name()), ("model", model.name())];
            let steps = steps.map(|k| k.to_string());
            if let Some(k) = &steps {
                options.push(("steps", k));
            }
            out.push(Family::new(Volumetric, &options));
        }
    }
    let default = pipes.unwrap_or(AoSettings::default().pipes).name();
    for knob in [
        [("normalization", Normalization::Analytic.name())],
        [("axis", Axis::View.name())],
        [("axis", Axis::Up.name())],
        [("relief_occlusion", "off")],
        [("derivative", Derivative::Central.name())],
        [("derivative", Derivative::Forward.name())],
        [("sample_set", SampleSetKind::Random.name())],
        [("sample_set", SampleSetKind::Spiral.name())],
    ] {
        let mut options = vec![("pipes", default)];
        options.extend(knob);
        out.push(Family::new(Volumetric, &options));
    }
    // How each pixel takes its samples, and what filters them: one set for all and no filter
    // (the estimator alone), the paper's interleaved sampling, the per-pixel pattern unfiltered
    // and under the paper's box, and 16 frames of the default accumulated.
    for pattern in [
        &[("decorrelation", "none"), ("denoise", "none")][..],
        &[("decorrelation", "tile4"), ("denoise", "box4")],
        &[("denoise", "none")],
        &[("denoise", "box4")],
        &[
            ("sample_set", SampleSetKind::Spiral.name()),
            ("denoise", "none"),
        ],
        &[("accumulate", "16")],
    ] {
        let mut options = vec![("pipes", default)];
        options.extend(pattern);
        out.push(Family::new(Volumetric, &options));
    }
    out.push(Family::new(
        Volumetric,
        &[("pipes", default), ("model", "taylor"), ("newton", "2")],
    ));
    for e in TARGET_ERRORS {
        out.push(Family::new(
            Volumetric,
            &[("pipes", default), ("target_error", e)],
        ));
    }
    for m in Membership::NAMES {
        out.push(Family::new(Containment, &[("membership", m)]));
    }
    out.push(Family::new(NormalMarch, &[]));
    out.push(Family::new(Crytek, &[]));
    out.push(Family::new(ZBuffer, &[]));
    out
}

/// The families of `sweep --pictures`, which chooses the pattern and the filter: the volumetric
/// estimator with one set for every pixel and no filter (the estimator alone), the paper's
/// interleaved sampling, the per-pixel pattern unfiltered, under the paper's box and under the
/// edge-aware filter, the last with the other sample sets (its default is the spiral), with 16
/// frames accumulated and in
/// the target-error mode; and the containment test and the ray tracer with the per-pixel
/// pattern and the edge-aware filter, the physical options at a like cost.
pub fn pictures(pipes: Option<PipeDefinition>) -> Vec<Family> {
    use AoMethod::{Containment, Raytraced, Volumetric};
    let default = pipes.unwrap_or(AoSettings::default().pipes).name();
    let per_pixel = ("decorrelation", Decorrelation::PerPixel.name());
    let edge_aware = ("denoise", Denoise::EdgeAware.name());
    let mut out: Vec<Family> = [
        &[("decorrelation", "none"), ("denoise", "none")][..],
        &[("decorrelation", "tile4"), ("denoise", "box4")],
        &[per_pixel, ("denoise", "none")],
        &[per_pixel, ("denoise", "box4")],
        &[per_pixel, edge_aware],
        &[per_pixel, edge_aware, ("sample_set", "poisson")],
        &[per_pixel, edge_aware, ("sample_set", "random")],
        &[per_pixel, edge_aware, ("accumulate", "16")],
        &[per_pixel, edge_aware, ("target_error", "0.01")],
    ]
    .iter()
    .map(|options| {
        let mut o = vec![("pipes", default)];
        o.extend_from_slice(options);
        Family::new(Volumetric, &o)
    })
    .collect();
    for method in [Containment, Raytraced] {
        out.push(Family::new(method, &[per_pixel, edge_aware]));
        out.push(Family::new(
            method,
            &[("decorrelation", "none"), ("denoise", "none")],
        ));
    }
    out
}

/// The methods a sweep can be asked for by name.
pub fn method_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = families(None).iter().map(|f| f.method.name()).collect();
    names.dedup();
    names
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{physical_reference_settings, reference_settings};

    /// The references ignore the estimators' knobs, so variants share them; the exact one
    /// follows the definition, the physical one nothing but the radius.
    #[test]
    fn variants_share_references() {
        let all = families(None);
        let configured = |f: &Family, n: u32| {
            let mut s = AoSettings {
                samples: crate::scene::SampleCount::new(n).expect("in range"),
                ..Default::default()
            };
            f.configure(&mut s);
            s
        };
        let volumetric: Vec<AoSettings> = all
            .iter()
            .filter(|f| f.method == AoMethod::Volumetric)
            .map(|f| configured(f, 3))
            .collect();
        for a in &volumetric {
            for b in &volumetric {
                assert_eq!(
                    reference_settings(a) == reference_settings(b),
                    a.pipes == b.pipes
                );
                assert_eq!(
                    physical_reference_settings(a),
                    physical_reference_settings(b)
                );
            }
        }
        let c = configured(&all[all.len() - 5], 8);
        assert_eq!(c.method, AoMethod::Containment);
        assert_eq!(reference_settings(&c).method, AoMethod::Raytraced);
        assert_eq!(reference_settings(&c).membership, c.membership);
        assert_eq!(
            physical_reference_settings(&c),
            physical_reference_settings(&volumetric[0])
        );
    }

    /// `--pipes` keeps only the families of that definition.
    #[test]
    fn a_definition_narrows_the_families() {
        for p in PipeDefinition::ALL {
            for f in families(Some(p)) {
                let mut s = AoSettings::default();
                f.configure(&mut s);
                if f.method == AoMethod::Volumetric {
                    assert_eq!(s.pipes, p, "{}", f.label());
                }
            }
        }
    }
}
