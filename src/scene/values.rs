//! Validated scene values: once constructed they cannot hold a bad value, and the constructor
//! says why a value was refused (tiny-skia's `NonZeroRect`, with a reason instead of `None`).

use glam::DVec3;

/// The largest magnitude a scene value may have: the renderers compute in f32, whose range
/// ends near 3.4e38, and products of two values must still fit.
pub const MAX_MAGNITUDE: f64 = 1e30;
/// The smallest length: reciprocals (of a scale, a smoothing width) must fit f32 too.
pub const MIN_LENGTH: f64 = 1e-30;

/// A finite length in `[MIN_LENGTH, MAX_MAGNITUDE]`.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct Length(f64);

impl Length {
    pub const ONE: Length = Length(1.0);

    pub fn new(x: f64) -> Result<Self, String> {
        if !(x.is_finite() && x > 0.0) {
            Err(format!(
                "must be finite and greater than 0, found {}",
                super::error::number(x)
            ))
        } else if !(MIN_LENGTH..=MAX_MAGNITUDE).contains(&x) {
            Err(format!(
                "must be between {MIN_LENGTH:e} and {MAX_MAGNITUDE:e} to fit the renderer's f32, found {}",
                super::error::number(x)
            ))
        } else {
            Ok(Self(x))
        }
    }

    pub fn get(self) -> f64 {
        self.0
    }
}

/// A unit vector, from any finite non-zero vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Direction(DVec3);

impl Direction {
    pub const Y: Direction = Direction(DVec3::Y);

    pub fn new(v: DVec3) -> Result<Self, String> {
        let len = v.length();
        if len.is_finite() && len > 1e-12 {
            Ok(Self(v / len))
        } else {
            Err("must be a non-zero vector".into())
        }
    }

    pub fn get(self) -> DVec3 {
        self.0
    }
}

/// A vector whose components are all finite and greater than 0 (half extents, periods).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent3(DVec3);

impl Extent3 {
    pub fn new(v: DVec3) -> Result<Self, String> {
        if v.is_finite() && v.min_element() > 0.0 {
            Ok(Self(v))
        } else {
            Err(format!(
                "every component must be finite and greater than 0, found {}",
                super::error::vector(v)
            ))
        }
    }

    pub fn get(self) -> DVec3 {
        self.0
    }
}

/// The sample count n of the volumetric and containment estimators, in `1..=MAX_SAMPLES`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleCount(u32);

impl SampleCount {
    /// The default n.
    pub const DEFAULT: SampleCount = SampleCount(8);

    pub fn new(n: u32) -> Result<Self, String> {
        if (1..=super::MAX_SAMPLES).contains(&n) {
            Ok(Self(n))
        } else {
            Err(format!(
                "{n} is out of range: it must be in 1..={}",
                super::MAX_SAMPLES
            ))
        }
    }

    pub fn get(self) -> u32 {
        self.0
    }
}

/// The target-error mode's E, strictly between 0 and 1: the one statement of its range, for
/// the parser, the flag and the manifest.
pub fn check_target_error(e: f64) -> Result<f64, String> {
    if e > 0.0 && e < 1.0 {
        Ok(e)
    } else {
        Err(format!("{e} must lie strictly between 0 and 1"))
    }
}

impl From<Length> for f64 {
    fn from(l: Length) -> f64 {
        l.0
    }
}

impl From<Direction> for DVec3 {
    fn from(d: Direction) -> DVec3 {
        d.0
    }
}

impl From<Extent3> for DVec3 {
    fn from(e: Extent3) -> DVec3 {
        e.0
    }
}

impl std::fmt::Display for Length {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::fmt::Display for SampleCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_refuse_bad_values() {
        assert!(
            Length::new(0.0).is_err()
                && Length::new(f64::NAN).is_err()
                && Length::new(f64::INFINITY).is_err()
        );
        assert_eq!(Length::new(2.0).unwrap().get(), 2.0);
        assert!(Direction::new(DVec3::ZERO).is_err());
        assert_eq!(
            Direction::new(DVec3::new(0.0, 3.0, 0.0)).unwrap().get(),
            DVec3::Y
        );
        assert!(Extent3::new(DVec3::new(1.0, 0.0, 1.0)).is_err());
        assert!(SampleCount::new(0).is_err() && SampleCount::new(1025).is_err());
    }
}
