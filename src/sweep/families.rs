//! The variants a sweep renders: families of one method with fixed options, swept over n and R.
//! The references each is scored against are `contract::reference`'s.

use crate::contract::{
    AoMethod, Axis, Decorrelation, Denoise, Derivative, FreeLength, Membership, Normalization,
    PipeModel, SampleSetKind,
};
use crate::scene::{AoOverrides, AoSettings, RayCount};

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

    /// Sets the family's method and options on `s`, whose radius and n the sweep has set: the
    /// method's own defaults first, then the family's options as overrides, through the one
    /// [`AoOverrides::apply`] with its checks.
    pub fn configure(&self, s: &mut AoSettings) -> Result<(), String> {
        let d = AoSettings::default();
        s.decorrelation = d.decorrelation;
        s.denoise = d.denoise;
        s.sample_set = None;
        let mut base = AoOverrides {
            method: Some(self.method),
            accumulate: Some(d.accumulate),
            normalization: Some(Normalization::Wis),
            ..AoOverrides::default()
        };
        match self.method {
            AoMethod::Volumetric => {
                // The renderer's own defaults.
                s.sample_set = d.sample_set;
                s.pipe_steps = d.pipe_steps;
                base = AoOverrides {
                    relief_occlusion: Some(d.relief_occlusion),
                    normalization: Some(d.normalization),
                    axis: Some(d.axis),
                    newton_steps: Some(d.newton_steps),
                    derivative: Some(d.derivative),
                    free_length: Some(d.free_length),
                    pipe_model: Some(d.pipe_model),
                    ..base
                };
            }
            // Its definition: a rotation per pixel of a 4×4 tile, and the blur.
            AoMethod::Crytek => {
                base.decorrelation = Some(Decorrelation::Tile4);
                base.denoise = Some(Denoise::Box4);
            }
            _ => {}
        }
        base.apply(s).map_err(|(_, m)| m)?;
        let mut options = self.overrides(s);
        if self.method == AoMethod::Raytraced {
            // Its n is its rays.
            options.rays = Some(RayCount::new(s.samples.get())?);
        }
        options
            .apply(s)
            .map_err(|(_, m)| format!("{}: {m}", self.label()))
    }

    /// The family's options as overrides of `s` (whose radius an exponential membership's
    /// default rate follows). The values are this module's own, so they always parse.
    fn overrides(&self, s: &AoSettings) -> AoOverrides {
        let mut o = AoOverrides::default();
        for (key, value) in &self.options {
            let value = value.as_str();
            match key.as_str() {
                "pipes" => o.free_length = value.parse().ok(),
                "model" => o.pipe_model = value.parse().ok(),
                "steps" => o.pipe_steps = value.parse().ok(),
                "target_error" => o.target_error = Some(value.parse().ok()),
                "normalization" => o.normalization = value.parse().ok(),
                "axis" => o.axis = value.parse().ok(),
                "derivative" => o.derivative = value.parse().ok(),
                "sample_set" => o.sample_set = value.parse().ok(),
                "newton" => o.newton_steps = value.parse().ok(),
                "decorrelation" => o.decorrelation = value.parse().ok(),
                "denoise" => o.denoise = value.parse().ok(),
                "accumulate" => o.accumulate = value.parse().ok(),
                "relief_occlusion" => o.relief_occlusion = Some(value == "on"),
                "membership" => o.membership = Some(membership(value, s)),
                _ => {}
            }
        }
        o
    }
}

/// A membership function by name; the exponential keeps `s`'s rate, or takes 4/R.
fn membership(name: &str, s: &AoSettings) -> Membership {
    match name {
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

/// An AO method by its name, in a shard's file.
mod method_name {
    use crate::contract::AoMethod;

    pub fn serialize<S: serde::Serializer>(m: &AoMethod, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(m.name())
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<AoMethod, D::Error> {
        let name: String = serde::Deserialize::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

/// The pipe models the sweep compares, with their budgets.
pub const MODELS: [(PipeModel, Option<u32>); 7] = [
    (PipeModel::Taylor, None),
    (PipeModel::Segments, Some(4)),
    (PipeModel::Certified, Some(1)),
    (PipeModel::Certified, Some(2)),
    (PipeModel::Certified, Some(3)),
    (PipeModel::Refined, Some(32)),
    (PipeModel::March, Some(6)),
];

/// The target errors the sweep calibrates (docs/speed-accuracy.md), each run at the sweep's
/// largest n as the cap.
pub const TARGET_ERRORS: [&str; 4] = ["0.005", "0.01", "0.02", "0.05"];

/// Every family, in report order: each pipe model for each definition (only `free_length` when
/// given), the other volumetric knobs on the default model, the containment test with each
/// membership, and the baselines.
pub fn families(free_length: Option<FreeLength>) -> Vec<Family> {
    use AoMethod::{Containment, Crytek, NormalMarch, Volumetric, ZBuffer};
    let definitions: Vec<FreeLength> = match free_length {
        Some(p) => vec![p],
        None => FreeLength::ALL.to_vec(),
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
    let default = free_length
        .unwrap_or(AoSettings::default().free_length)
        .name();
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
pub fn pictures(free_length: Option<FreeLength>) -> Vec<Family> {
    use AoMethod::{Containment, Raytraced, Volumetric};
    let default = free_length
        .unwrap_or(AoSettings::default().free_length)
        .name();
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
    use crate::contract::{physical_reference_settings, reference_settings};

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
            f.configure(&mut s).expect("the sweep's families configure");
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
                    a.free_length == b.free_length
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
        for p in FreeLength::ALL {
            for f in families(Some(p)) {
                let mut s = AoSettings::default();
                f.configure(&mut s).expect("the sweep's families configure");
                if f.method == AoMethod::Volumetric {
                    assert_eq!(s.free_length, p, "{}", f.label());
                }
            }
        }
    }
}
