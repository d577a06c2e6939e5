//! Forward-mode dual numbers over f32: the analytic ∂f/∂z of the volumetric estimator.
//!
//! A [`Dual`] carries a value and its derivative along one direction; evaluating the scene's
//! distance function (generic over [`Real`]) on a [`DualVec`] point `(p, a)` gives f(p) and
//! a · ∇f(p) in one pass. The GPU twin is `wgsl/dual.wgsl` with the `*_dual.wgsl` primitives,
//! written separately by hand; kinks pick the same branch on both: `min` and `max` keep their
//! first argument on a tie, `abs` and `sqrt` have derivative 0 at 0.

use std::ops::{Add, Div, Mul, Neg, Sub};

use glam::{DVec3, Vec3};

use crate::numeric::{Real, Scalar, Vector};

#[derive(Clone, Copy, Debug)]
pub struct Dual {
    /// The value.
    pub v: f32,
    /// Its derivative.
    pub d: f32,
}

impl Dual {
    pub fn new(v: f32, d: f32) -> Self {
        Self { v, d }
    }
}

/// Ordered and compared by value, as a kink's branch is chosen.
impl PartialEq for Dual {
    #[inline(always)]
    fn eq(&self, o: &Self) -> bool {
        self.v == o.v
    }
}

impl PartialOrd for Dual {
    #[inline(always)]
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        self.v.partial_cmp(&o.v)
    }
}

impl Add for Dual {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.v + o.v, self.d + o.d)
    }
}

impl Sub for Dual {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.v - o.v, self.d - o.d)
    }
}

impl Mul for Dual {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::new(self.v * o.v, self.v * o.d + self.d * o.v)
    }
}

impl Div for Dual {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Self::new(self.v / o.v, (self.d * o.v - self.v * o.d) / (o.v * o.v))
    }
}

impl Neg for Dual {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.v, -self.d)
    }
}

impl Scalar for Dual {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self.v as f64
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        self.v.is_nan()
    }
}

impl Real for Dual {
    #[inline(always)]
    fn lit(x: impl Into<f64>) -> Self {
        Self::new(x.into() as f32, 0.0)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        Self::new(s, if s > 0.0 { 0.5 * self.d / s } else { 0.0 })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        if self.v < 0.0 { -self } else { self }
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if self.v >= o.v { self } else { o }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        if self.v <= o.v { self } else { o }
    }
    #[inline(always)]
    fn floor(self) -> Self {
        Self::new(self.v.floor(), 0.0)
    }
    #[inline(always)]
    fn select_lt(a: Self, b: Self, then: Self, other: Self) -> Self {
        if a.v < b.v { then } else { other }
    }
    #[inline(always)]
    fn lookup(a: Self, b: Self, table: impl Fn(f64, f64) -> f64) -> Self {
        Self::lit(table(a.v as f64, b.v as f64))
    }
}

/// A point and its derivative along the direction of differentiation.
#[derive(Clone, Copy, Debug)]
pub struct DualVec {
    pub x: Dual,
    pub y: Dual,
    pub z: Dual,
}

impl DualVec {
    /// The point `p`, differentiated along `direction`.
    pub fn along(p: Vec3, direction: Vec3) -> Self {
        Self {
            x: Dual::new(p.x, direction.x),
            y: Dual::new(p.y, direction.y),
            z: Dual::new(p.z, direction.z),
        }
    }
}

impl Add for DualVec {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for DualVec {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Mul<Dual> for DualVec {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: Dual) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

impl Neg for DualVec {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

impl Vector for DualVec {
    type S = Dual;
    #[inline(always)]
    fn new(x: Dual, y: Dual, z: Dual) -> Self {
        Self { x, y, z }
    }
    #[inline(always)]
    fn lit(v: impl Into<DVec3>) -> Self {
        let v: DVec3 = v.into();
        Self::new(Dual::lit(v.x), Dual::lit(v.y), Dual::lit(v.z))
    }
    #[inline(always)]
    fn x(self) -> Dual {
        self.x
    }
    #[inline(always)]
    fn y(self) -> Dual {
        self.y
    }
    #[inline(always)]
    fn z(self) -> Dual {
        self.z
    }
    #[inline(always)]
    fn dot(self, o: Self) -> Dual {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
}
