//! The texel of the AO targets: the CPU twin of `wgsl/ao_texel.wgsl`. The AO pass writes it,
//! the filters and the accumulation read and write it: the AO, the view depth z of the surface
//! point (−1 for a miss), and the unit normal and the bent normal,
//! each octahedral in two snorm16 (Cigolle et al. 2014, "A Survey of Efficient Representations
//! for Independent Unit Vectors").

use glam::{Vec2, Vec3};

/// One texel, unpacked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoTexel {
    pub ao: f32,
    pub z: f32,
    pub normal: Vec3,
    pub bent: Vec3,
}

impl AoTexel {
    /// The texel of a miss: open, no surface.
    pub const MISS: AoTexel = AoTexel {
        ao: 1.0,
        z: -1.0,
        normal: Vec3::ZERO,
        bent: Vec3::ZERO,
    };

    /// As stored: the normals through their 16-bit octahedral code, as a pass after the one
    /// that wrote it reads them.
    pub fn stored(self) -> Self {
        Self {
            normal: oct_decode(oct_encode(self.normal)),
            bent: oct_decode(oct_encode(self.bent)),
            ..self
        }
    }
}

/// WGSL's `pack2x16snorm`: ⌊0.5 + 32767 clamp(v, −1, 1)⌋ of each, the first in the low bits.
pub fn pack2x16snorm(v: Vec2) -> u32 {
    let q = |x: f32| ((0.5 + 32767.0 * x.clamp(-1.0, 1.0)).floor() as i32 as i16 as u16) as u32;
    q(v.x) | (q(v.y) << 16)
}

/// WGSL's `unpack2x16snorm`: max(i / 32767, −1) of each 16-bit signed half.
pub fn unpack2x16snorm(e: u32) -> Vec2 {
    let f = |h: u32| ((h as u16 as i16) as f32 / 32767.0).max(-1.0);
    Vec2::new(f(e & 0xffff), f(e >> 16))
}

fn sign_not_zero(v: Vec2) -> Vec2 {
    Vec2::new(
        if v.x >= 0.0 { 1.0 } else { -1.0 },
        if v.y >= 0.0 { 1.0 } else { -1.0 },
    )
}

/// A direction as two snorm16 on the octahedron; the zero vector as +z.
pub fn oct_encode(n: Vec3) -> u32 {
    let l1 = n.x.abs() + n.y.abs() + n.z.abs();
    if l1 == 0.0 {
        return pack2x16snorm(Vec2::ZERO);
    }
    let p = Vec2::new(n.x, n.y) / l1;
    let q = if n.z < 0.0 {
        (Vec2::ONE - Vec2::new(p.y.abs(), p.x.abs())) * sign_not_zero(p)
    } else {
        p
    };
    pack2x16snorm(q)
}

pub fn oct_decode(e: u32) -> Vec3 {
    let p = unpack2x16snorm(e);
    let z = 1.0 - p.x.abs() - p.y.abs();
    let q = if z < 0.0 {
        (Vec2::ONE - Vec2::new(p.y.abs(), p.x.abs())) * sign_not_zero(p)
    } else {
        p
    };
    Vec3::new(q.x, q.y, z).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every direction comes back within the code's resolution: 16 bits over the octahedron's
    /// square of side 2 is a step of 3e-5, which the fold stretches by up to 2 (measured 6.1e-5
    /// rad at worst over 10 000 Fibonacci directions); the axes come back exactly.
    #[test]
    fn directions_round_trip() {
        let n = 10_000;
        let mut worst = 0.0f32;
        for i in 0..n {
            let z = 1.0 - (2 * i + 1) as f32 / n as f32;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f32 * std::f32::consts::PI * (3.0 - 5f32.sqrt());
            let d = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            // The chord between unit vectors, in f64: the angle, where it is this small.
            worst =
                worst.max((oct_decode(oct_encode(d)).as_dvec3() - d.as_dvec3()).length() as f32);
        }
        assert!(worst < 1e-4, "{worst}");
        for axis in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
            assert_eq!(oct_decode(oct_encode(axis)), axis);
        }
    }

    /// The packing is WGSL's: 1 is 32767 in the low half, −1 is −32767 in the high one.
    #[test]
    fn snorm_packing_is_wgsl_s() {
        assert_eq!(pack2x16snorm(Vec2::new(1.0, -1.0)), 0x8001_7fff);
        assert_eq!(unpack2x16snorm(0x8001_7fff), Vec2::new(1.0, -1.0));
        assert_eq!(unpack2x16snorm(0x8000_0000).y, -1.0);
    }
}
