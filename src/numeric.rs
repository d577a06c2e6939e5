//! The leaf numerics every layer above builds on: the scalar and vector traits that let one
//! formula serve the `f32` mirror of the GPU (`glam::Vec3`) and the `f64` references
//! (`glam::DVec3`), and a seedable generator. Dual numbers and packets of lanes, which
//! implement the same traits, are in [`crate::dual`] and [`crate::lanes`].
//!
//! [`Real`] is what a distance formula may do: arithmetic, and a choice per value
//! ([`Real::select_lt`]) in place of a branch, so that a packet of points takes each lane's
//! own. [`Scalar`] adds the order and the conversion that only one value at a time has.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

use glam::{DVec3, Vec3};

/// A floating-point number, or a packet of them lane by lane: `f32` for the GPU mirror, `f64`
/// for references, [`crate::dual::Dual`] for derivatives, [`crate::lanes::Lanes`] of either.
pub trait Real:
    Copy
    + Debug
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + 'static
{
    fn lit(x: impl Into<f64>) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn max(self, other: Self) -> Self;
    fn min(self, other: Self) -> Self;
    fn floor(self) -> Self;
    fn clamp(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
    /// `if a < b { then } else { other }`, lane by lane: a branch of a formula.
    fn select_lt(a: Self, b: Self, then: Self, other: Self) -> Self;
    /// A constant (no derivative) read from a table at the values `(a, b)`, lane by lane: a
    /// height map's sample at a cell's index.
    fn lookup(a: Self, b: Self, table: impl Fn(f64, f64) -> f64) -> Self;
}

/// One value at a time: ordered, and convertible to f64.
pub trait Scalar: Real + PartialOrd {
    fn to_f64(self) -> f64;
    fn is_nan(self) -> bool;
    /// `floor`, bitwise, from adds and compares that vectorise: below 2^m (m the mantissa's
    /// bits) `(|x| + 2^m) − 2^m` rounds |x| to a whole number exactly; with x's sign back, one
    /// less where that rounded up. At and beyond 2^m (and for NaN) x is whole already.
    fn floor_by_rounding(self) -> Self {
        self.floor()
    }
}

/// A 3-vector over a [`Real`].
pub trait Vector:
    Copy
    + Debug
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<<Self as Vector>::S, Output = Self>
    + Neg<Output = Self>
    + 'static
{
    type S: Real;
    fn new(x: Self::S, y: Self::S, z: Self::S) -> Self;
    fn lit(v: impl Into<DVec3>) -> Self;
    fn to_dvec3(self) -> DVec3
    where
        Self::S: Scalar,
    {
        DVec3::new(self.x().to_f64(), self.y().to_f64(), self.z().to_f64())
    }
    fn x(self) -> Self::S;
    fn y(self) -> Self::S;
    fn z(self) -> Self::S;
    fn dot(self, other: Self) -> Self::S;
    #[inline]
    fn length(self) -> Self::S {
        self.dot(self).sqrt()
    }
    #[inline]
    fn abs(self) -> Self {
        Self::new(self.x().abs(), self.y().abs(), self.z().abs())
    }
    #[inline]
    fn max_v(self, other: Self) -> Self {
        Self::new(
            self.x().max(other.x()),
            self.y().max(other.y()),
            self.z().max(other.z()),
        )
    }
    #[inline]
    fn max_element(self) -> Self::S {
        self.x().max(self.y()).max(self.z())
    }
    #[inline]
    fn splat(s: Self::S) -> Self {
        Self::new(s, s, s)
    }
}

macro_rules! impl_real_vector {
    ($s:ty, $v:ty) => {
        impl Real for $s {
            #[inline]
            fn lit(x: impl Into<f64>) -> Self {
                x.into() as $s
            }
            #[inline]
            fn sqrt(self) -> Self {
                <$s>::sqrt(self)
            }
            #[inline]
            fn abs(self) -> Self {
                <$s>::abs(self)
            }
            #[inline]
            fn max(self, o: Self) -> Self {
                <$s>::max(self, o)
            }
            #[inline]
            fn min(self, o: Self) -> Self {
                <$s>::min(self, o)
            }
            #[inline]
            fn floor(self) -> Self {
                <$s>::floor(self)
            }
            #[inline]
            fn select_lt(a: Self, b: Self, then: Self, other: Self) -> Self {
                if a < b { then } else { other }
            }
            #[inline]
            fn lookup(a: Self, b: Self, table: impl Fn(f64, f64) -> f64) -> Self {
                table(a as f64, b as f64) as $s
            }
        }
        impl Scalar for $s {
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$s>::is_nan(self)
            }
            #[inline(always)]
            fn floor_by_rounding(self) -> Self {
                let big = ((1u64 << (<$s>::MANTISSA_DIGITS - 1)) as $s);
                let a = self.abs();
                let rounded = ((a + big) - big).copysign(self);
                let floor = if rounded > self {
                    rounded - 1.0
                } else {
                    rounded
                };
                if a < big { floor } else { self }
            }
        }
        impl Vector for $v {
            type S = $s;
            #[inline]
            fn new(x: $s, y: $s, z: $s) -> Self {
                <$v>::new(x, y, z)
            }
            #[inline]
            fn lit(v: impl Into<DVec3>) -> Self {
                let v: DVec3 = v.into();
                <$v>::new(v.x as $s, v.y as $s, v.z as $s)
            }
            #[inline]
            fn x(self) -> $s {
                self.x
            }
            #[inline]
            fn y(self) -> $s {
                self.y
            }
            #[inline]
            fn z(self) -> $s {
                self.z
            }
            #[inline]
            fn dot(self, o: Self) -> $s {
                <$v>::dot(self, o)
            }
        }
    };
}
impl_real_vector!(f32, Vec3);
impl_real_vector!(f64, DVec3);

/// A right-handed orthonormal frame `(t, b)` completing the unit vector `n`, without branches
/// on near-zero components (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
pub fn tangent_frame<V: Vector>(n: V) -> (V, V)
where
    V::S: Scalar,
{
    let one = V::S::lit(1.0);
    let sign = if n.z() >= V::S::lit(0.0) { one } else { -one };
    let a = -one / (sign + n.z());
    let b = n.x() * n.y() * a;
    (
        V::new(one + sign * n.x() * n.x() * a, sign * b, -sign * n.x()),
        V::new(b, sign + n.y() * n.y() * a, -n.y()),
    )
}

/// A small, fast, seedable generator (Steele et al.'s SplitMix64).
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vector floor is bitwise the library's, in f32 and f64: at halves (where the rounding
    /// ties to even), either side of 2^m, at signed zeros, infinities, NaN, subnormals, and at
    /// random values of every magnitude.
    #[test]
    fn floor_by_rounding_is_floor() {
        let mut rng = SplitMix64(23);
        let mut values = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            1e-310,
            -1e-310,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
        ];
        for m in [23, 52] {
            let big = (1u64 << m) as f64;
            values.extend([big, -big, big - 0.5, -(big - 0.5), big + 1.0, big - 1.0]);
        }
        for _ in 0..100_000 {
            let magnitude = 2f64.powi((rng.next_u64() % 80) as i32 - 20);
            values.push((rng.next_f64() * 2.0 - 1.0) * magnitude);
        }
        for x in values {
            let want = x.floor();
            let got = x.floor_by_rounding();
            assert!(
                got.to_bits() == want.to_bits() || (x.is_nan() && got.is_nan()),
                "{x}"
            );
            let x = x as f32;
            let (want, got) = (x.floor(), x.floor_by_rounding());
            assert!(
                got.to_bits() == want.to_bits() || (x.is_nan() && got.is_nan()),
                "{x}"
            );
        }
    }

    /// The frame is orthonormal and right-handed, t × b = n, for the poles (n = −z is where
    /// the branch-free form switches sign) and 1000 random directions, within f64 rounding.
    #[test]
    fn tangent_frame_is_orthonormal_and_right_handed() {
        let mut rng = SplitMix64(29);
        let mut normals = vec![DVec3::Z, -DVec3::Z, DVec3::X, DVec3::new(0.0, 1e-9, -1.0)];
        for _ in 0..1000 {
            let v = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 2.0 - 1.0;
            if v.length() > 1e-3 {
                normals.push(v.normalize());
            }
        }
        for n in normals {
            let n = n.normalize();
            let (t, b) = tangent_frame(n);
            for (x, want) in [
                (t.dot(n), 0.0),
                (b.dot(n), 0.0),
                (t.dot(b), 0.0),
                (t.length(), 1.0),
                (b.length(), 1.0),
            ] {
                assert!((x - want).abs() < 1e-12, "{n:?}: {x} against {want}");
            }
            assert!(
                (t.cross(b) - n).length() < 1e-12,
                "{n:?}: t × b = {:?}",
                t.cross(b)
            );
        }
    }
}
