//! Packets of `N` values evaluated lane by lane: the CPU's SIMD.
//!
//! [`Lanes`] implements [`Real`] and [`LanesVec`] implements [`Vector`], so the scene's
//! distance (`sdf::Program::distance`, generic over both) evaluates `N` points in one walk of
//! the IR: the walk's dispatch is paid once a packet, and each operation is a loop over `N`
//! lanes that LLVM turns into vector instructions (structure of arrays: a vector's `x` lanes are
//! one array). Every lane computes exactly what the scalar type computes for its point, in the
//! same order, so a packet's results are bitwise the scalar ones; `tests` below hold this.
//! The drivers that keep the lanes busy are in `cpu::packets`.

use std::ops::{Add, Div, Mul, Neg, Sub};

use glam::DVec3;

use crate::numeric::{Real, Scalar, Vector};

/// `N` values of the scalar `S`, one per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<S, const N: usize>(pub [S; N]);

impl<S: Copy, const N: usize> Lanes<S, N> {
    /// Every lane `s`.
    #[inline]
    pub fn splat(s: S) -> Self {
        Self([s; N])
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<S: Scalar, const N: usize> $trait for Lanes<S, N> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Self(std::array::from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<S: Scalar, const N: usize> Neg for Lanes<S, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0.map(|x| -x))
    }
}

impl<S: Scalar, const N: usize> Real for Lanes<S, N> {
    #[inline(always)]
    fn lit(x: impl Into<f64>) -> Self {
        Self::splat(S::lit(x))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(self.0.map(S::sqrt))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self(self.0.map(S::abs))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i].max(o.0[i])))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i].min(o.0[i])))
    }
    /// Without SSE4.1's `roundps` (x86-64's baseline has none) a lane's `floor` is a libm
    /// call; [`Scalar::floor_by_rounding`] is the same function in vector arithmetic.
    #[inline(always)]
    fn floor(self) -> Self {
        Self(self.0.map(S::floor_by_rounding))
    }
    #[inline(always)]
    fn select_lt(a: Self, b: Self, then: Self, other: Self) -> Self {
        Self(std::array::from_fn(|i| {
            S::select_lt(a.0[i], b.0[i], then.0[i], other.0[i])
        }))
    }
    #[inline(always)]
    fn lookup(a: Self, b: Self, table: impl Fn(f64, f64) -> f64) -> Self {
        Self(std::array::from_fn(|i| S::lookup(a.0[i], b.0[i], &table)))
    }
}

/// `N` points, as three packets of coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LanesVec<S, const N: usize> {
    pub x: Lanes<S, N>,
    pub y: Lanes<S, N>,
    pub z: Lanes<S, N>,
}

impl<S: Scalar, const N: usize> LanesVec<S, N> {
    /// The packet of the scalar points `points`, lane i the i-th.
    #[inline]
    pub fn gather<V: Vector<S = S>>(points: &[V; N]) -> Self {
        Self {
            x: Lanes(std::array::from_fn(|i| points[i].x())),
            y: Lanes(std::array::from_fn(|i| points[i].y())),
            z: Lanes(std::array::from_fn(|i| points[i].z())),
        }
    }

    /// Sets lane i's point.
    #[inline]
    pub fn set_lane<V: Vector<S = S>>(&mut self, i: usize, p: V) {
        (self.x.0[i], self.y.0[i], self.z.0[i]) = (p.x(), p.y(), p.z());
    }

    /// Lane i's point.
    #[inline]
    pub fn lane<V: Vector<S = S>>(&self, i: usize) -> V {
        V::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }
}

impl<S: Scalar, const N: usize> Add for LanesVec<S, N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<S: Scalar, const N: usize> Sub for LanesVec<S, N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<S: Scalar, const N: usize> Mul<Lanes<S, N>> for LanesVec<S, N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: Lanes<S, N>) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

impl<S: Scalar, const N: usize> Neg for LanesVec<S, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

impl<S: Scalar, const N: usize> Vector for LanesVec<S, N> {
    type S = Lanes<S, N>;
    #[inline(always)]
    fn new(x: Self::S, y: Self::S, z: Self::S) -> Self {
        Self { x, y, z }
    }
    #[inline(always)]
    fn lit(v: impl Into<DVec3>) -> Self {
        let v: DVec3 = v.into();
        Self::new(Real::lit(v.x), Real::lit(v.y), Real::lit(v.z))
    }
    #[inline(always)]
    fn x(self) -> Self::S {
        self.x
    }
    #[inline(always)]
    fn y(self) -> Self::S {
        self.y
    }
    #[inline(always)]
    fn z(self) -> Self::S {
        self.z
    }
    /// In glam's order, (x x' + y y') + z z', as the scalar vectors take it.
    #[inline(always)]
    fn dot(self, o: Self) -> Self::S {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    fn length(self) -> Self::S {
        self.dot(self).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::SplitMix64;
    use glam::Vec3;

    /// Every operation of the traits, lane by lane, is bitwise the scalar one: on random
    /// values, on ties (min and max keep their first argument's sign of zero as the scalar
    /// does) and on NaN, where f32::min and max return the other argument.
    #[test]
    fn each_lane_is_the_scalar_operation() {
        let mut rng = SplitMix64(3);
        let mut value = || match rng.next_u64() % 8 {
            0 => 0.0,
            1 => -0.0,
            2 => f32::NAN,
            3 => 1.0,
            _ => (rng.next_f64() * 8.0 - 4.0) as f32,
        };
        for _ in 0..2000 {
            let a: [f32; 8] = std::array::from_fn(|_| value());
            let b: [f32; 8] = std::array::from_fn(|_| value());
            let (la, lb) = (Lanes(a), Lanes(b));
            type Both = (
                fn(f32, f32) -> f32,
                fn(Lanes<f32, 8>, Lanes<f32, 8>) -> Lanes<f32, 8>,
            );
            let ops: [Both; 9] = [
                (|x, y| x + y, |x, y| x + y),
                (|x, y| x - y, |x, y| x - y),
                (|x, y| x * y, |x, y| x * y),
                (|x, y| x / y, |x, y| x / y),
                (|x, y| x.min(y), |x, y| x.min(y)),
                (|x, y| x.max(y), |x, y| x.max(y)),
                (|x, _| x.sqrt(), |x, _| x.sqrt()),
                (|x, _| x.floor(), |x, _| x.floor()),
                (
                    |x, y| Real::select_lt(x, y, -x, x.abs()),
                    |x, y| Real::select_lt(x, y, -x, x.abs()),
                ),
            ];
            for (k, (scalar, lanes)) in ops.iter().enumerate() {
                let got = lanes(la, lb);
                for i in 0..8 {
                    let want = scalar(a[i], b[i]);
                    assert_eq!(
                        got.0[i].to_bits(),
                        want.to_bits(),
                        "op {k} lane {i}: {} {}",
                        a[i],
                        b[i]
                    );
                }
            }
        }
    }

    /// A gathered packet's dot product and length are the scalar vectors', lane by lane.
    #[test]
    fn gathered_vectors_keep_their_lanes() {
        let mut rng = SplitMix64(5);
        let mut r = || (rng.next_f64() * 4.0 - 2.0) as f32;
        let points: [Vec3; 8] = std::array::from_fn(|_| Vec3::new(r(), r(), r()));
        let other: [Vec3; 8] = std::array::from_fn(|_| Vec3::new(r(), r(), r()));
        let (p, o) = (LanesVec::gather(&points), LanesVec::gather(&other));
        for i in 0..8 {
            assert_eq!(p.lane::<Vec3>(i), points[i]);
            assert_eq!(p.dot(o).0[i].to_bits(), points[i].dot(other[i]).to_bits());
            assert_eq!(
                Vector::length(p).0[i].to_bits(),
                Vector::length(points[i]).to_bits()
            );
        }
    }
}
