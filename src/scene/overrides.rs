//! Overrides of a scene's `[ao]` settings: one type that the command line, the regression
//! manifest, the sweep's families and the viewer's keys build, each count of its checked type with its range written once, and one
//! [`AoOverrides::apply`] that then checks, as the parser does, what depends on the rest of the
//! settings (a pipe model's budget, the accumulation a method can take).

use super::options::{
    AoMethod, Axis, Decorrelation, Denoise, Derivative, FreeLength, Membership, Normalization,
    PipeModel, SampleSetKind,
};
use super::{AoSettings, Length, MAX_CHORDS, MAX_RAYS, MIN_CHORDS, SampleCount};

/// Chords a side of the exact reference's grid, in [`MIN_CHORDS`]..=[`MAX_CHORDS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChordCount(u32);

impl ChordCount {
    pub fn new(k: u32) -> Result<Self, String> {
        if (MIN_CHORDS..=MAX_CHORDS).contains(&k) {
            Ok(Self(k))
        } else {
            Err(format!(
                "chords = {k} is out of range: it must be in {MIN_CHORDS}..={MAX_CHORDS}"
            ))
        }
    }

    pub fn get(self) -> u32 {
        self.0
    }
}

/// Rays a point of the ray-traced reference, in 1..=[`MAX_RAYS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RayCount(u32);

impl RayCount {
    pub fn new(k: u32) -> Result<Self, String> {
        if (1..=MAX_RAYS).contains(&k) {
            Ok(Self(k))
        } else {
            Err(format!(
                "rays = {k} is out of range: it must be in 1..={MAX_RAYS}"
            ))
        }
    }

    pub fn get(self) -> u32 {
        self.0
    }
}

/// Values that replace a scene's `[ao]` settings, each where it is given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AoOverrides {
    pub method: Option<AoMethod>,
    pub samples: Option<SampleCount>,
    pub radius: Option<Length>,
    pub rays: Option<RayCount>,
    pub chords: Option<ChordCount>,
    pub newton_steps: Option<u32>,
    pub derivative: Option<Derivative>,
    pub normalization: Option<Normalization>,
    pub axis: Option<Axis>,
    pub decorrelation: Option<Decorrelation>,
    pub denoise: Option<Denoise>,
    pub accumulate: Option<u32>,
    pub relief_occlusion: Option<bool>,
    pub sample_set: Option<SampleSetKind>,
    pub free_length: Option<FreeLength>,
    pub pipe_model: Option<PipeModel>,
    pub pipe_steps: Option<u32>,
    /// The target-error mode's E; `Some(None)` switches a scene's mode off.
    pub target_error: Option<Option<f64>>,
    pub membership: Option<Membership>,
}

impl AoOverrides {
    /// Sets each given value over `ao` (a new pipe model drops the old one's budget), then holds
    /// the result to the parser's checks of the pipe model's budget and of the accumulation.
    /// An error names the key it is about (`pipe_steps` or `accumulate`), so that the caller
    /// can say where the value came from: a flag, a manifest's case.
    pub fn apply(&self, ao: &mut AoSettings) -> Result<(), (&'static str, String)> {
        fn set<T: Copy>(slot: &mut T, value: Option<T>) {
            if let Some(v) = value {
                *slot = v;
            }
        }
        set(&mut ao.method, self.method);
        set(&mut ao.samples, self.samples);
        set(&mut ao.radius, self.radius);
        set(&mut ao.rays, self.rays.map(RayCount::get));
        set(&mut ao.chords, self.chords.map(ChordCount::get));
        set(&mut ao.newton_steps, self.newton_steps);
        set(&mut ao.derivative, self.derivative);
        set(&mut ao.normalization, self.normalization);
        set(&mut ao.axis, self.axis);
        set(&mut ao.accumulate, self.accumulate);
        set(&mut ao.relief_occlusion, self.relief_occlusion);
        set(&mut ao.free_length, self.free_length);
        if self.decorrelation.is_some() {
            ao.decorrelation = self.decorrelation;
        }
        if self.denoise.is_some() {
            ao.denoise = self.denoise;
        }
        if self.sample_set.is_some() {
            ao.sample_set = self.sample_set;
        }
        if let Some(m) = self.pipe_model {
            ao.set_pipe_model(m);
        }
        if self.pipe_steps.is_some() {
            ao.pipe_steps = self.pipe_steps;
        }
        if let Some(e) = self.target_error {
            ao.target_error = e;
        }
        set(&mut ao.membership, self.membership);
        ao.check_pipe_steps().map_err(|m| ("pipe_steps", m))?;
        ao.check_accumulate().map_err(|m| ("accumulate", m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ranges hold at both ends and just past them.
    #[test]
    fn counts_hold_their_ranges() {
        assert!(ChordCount::new(MIN_CHORDS).is_ok() && ChordCount::new(MAX_CHORDS).is_ok());
        assert!(ChordCount::new(MIN_CHORDS - 1).is_err());
        assert!(ChordCount::new(MAX_CHORDS + 1).is_err());
        assert!(RayCount::new(1).is_ok() && RayCount::new(MAX_RAYS).is_ok());
        assert!(RayCount::new(0).is_err() && RayCount::new(MAX_RAYS + 1).is_err());
    }

    /// Only what is given changes; a new pipe model drops the old budget; the checks that
    /// depend on other settings still run.
    #[test]
    fn apply_sets_what_is_given_and_checks_the_rest() {
        let mut ao = AoSettings {
            pipe_steps: Some(3),
            ..AoSettings::default()
        };
        let before = ao.clone();
        AoOverrides::default()
            .apply(&mut ao)
            .expect("nothing to change");
        assert_eq!(ao, before);
        let chords = AoOverrides {
            chords: Some(ChordCount::new(16).expect("in range")),
            ..AoOverrides::default()
        };
        chords.apply(&mut ao).expect("applies");
        assert_eq!((ao.chords, ao.method), (16, before.method));
        let march = AoOverrides {
            pipe_model: Some(PipeModel::March),
            ..AoOverrides::default()
        };
        march.apply(&mut ao).expect("applies");
        assert_eq!((ao.pipe_model, ao.pipe_steps), (PipeModel::March, None));
        let too_deep = AoOverrides {
            pipe_steps: Some(99),
            ..AoOverrides::default()
        };
        let (key, e) = too_deep.apply(&mut ao).expect_err("past march's budget");
        assert_eq!(key, "pipe_steps");
        assert!(e.starts_with("pipe_steps = 99 is out of range"), "{e}");
        let frames_of_exact = AoOverrides {
            method: Some(AoMethod::Exact),
            accumulate: Some(4),
            ..AoOverrides::default()
        };
        let (key, e) = frames_of_exact
            .apply(&mut AoSettings::default())
            .expect_err("exact has no samples to vary");
        assert_eq!(key, "accumulate");
        assert!(e.contains("no samples to vary"), "{e}");
    }
}
