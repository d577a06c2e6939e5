//! Environment lighting: an equirectangular radiance map, its diffuse irradiance as 9
//! spherical-harmonic coefficients (Ramamoorthi and Hanrahan 2001), computed once on load.
//! Decoding takes bytes, not paths.
//!
//! Directions map to the image as u = 1/2 + φ / 2π, v = θ / π, with θ from +y (up) and
//! φ = atan2(x, −z): the image centre looks along −z, the top row straight up.

use std::f64::consts::PI;
use std::sync::Arc;

use glam::Vec3;

/// The largest side the renderer keeps of an environment map: larger ones are box-filtered
/// down (the background is seen through a few hundred pixels; the irradiance uses the whole
/// map before it is reduced).
pub const KEPT_WIDTH: u32 = 512;

#[derive(Clone)]
pub struct Environment {
    pub width: u32,
    pub height: u32,
    /// Linear radiance, row-major, at most [`KEPT_WIDTH`] wide.
    pub pixels: Arc<[[f32; 3]]>,
    /// Irradiance over π per SH basis function: the diffuse radiance of a white surface with
    /// normal n is Σ sh[i] Y_i(n).
    pub sh: [[f32; 3]; 9],
}

impl PartialEq for Environment {
    fn eq(&self, o: &Self) -> bool {
        (self.width, self.height, self.sh) == (o.width, o.height, o.sh) && self.pixels == o.pixels
    }
}

impl std::fmt::Debug for Environment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Environment({}x{}, sh {:?})",
            self.width, self.height, self.sh
        )
    }
}

/// The 9 real SH basis functions of bands 0 to 2 at unit direction d.
pub fn sh9(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// The convolution of each band with the clamped cosine, over π (Â_l / π).
const BAND_WEIGHT: [f64; 9] = [
    1.0,
    2.0 / 3.0,
    2.0 / 3.0,
    2.0 / 3.0,
    0.25,
    0.25,
    0.25,
    0.25,
    0.25,
];

/// The unit direction of pixel centre (i, j) of a `width`×`height` equirectangular map.
pub fn pixel_direction(i: u32, j: u32, width: u32, height: u32) -> glam::DVec3 {
    let theta = PI * (j as f64 + 0.5) / height as f64;
    let phi = 2.0 * PI * ((i as f64 + 0.5) / width as f64 - 0.5);
    glam::DVec3::new(
        theta.sin() * phi.sin(),
        theta.cos(),
        -theta.sin() * phi.cos(),
    )
}

/// sRGB-encoded 8- and 16-bit images hold display values; the renderer works in linear light.
fn srgb_decode(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

impl Environment {
    /// Decodes a PNG (sRGB), Radiance `.hdr` or OpenEXR map (linear), by its content.
    pub fn decode(bytes: &[u8]) -> Result<Self, String> {
        let format =
            image::guess_format(bytes).map_err(|e| format!("not a readable image: {e}"))?;
        let img = image::load_from_memory_with_format(bytes, format)
            .map_err(|e| format!("not a readable image: {e}"))?;
        let linear_already = matches!(
            format,
            image::ImageFormat::Hdr | image::ImageFormat::OpenExr
        );
        let (w, h) = (img.width(), img.height());
        if w < 2 || h < 1 || w > 16384 || h > 8192 {
            return Err(format!(
                "the environment map is {w}x{h}; give 2x1 to 16384x8192"
            ));
        }
        let rgb = img.into_rgb32f();
        let pixels: Vec<[f32; 3]> = rgb
            .pixels()
            .map(|p| {
                let c = p.0.map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 });
                if linear_already {
                    c
                } else {
                    c.map(srgb_decode)
                }
            })
            .collect();
        Ok(Self::from_linear(w, h, &pixels))
    }

    /// From linear radiance, `width`×`height` row-major.
    pub fn from_linear(width: u32, height: u32, pixels: &[[f32; 3]]) -> Self {
        // Project onto the SH basis: Σ L(d) Y_i(d) dω over pixel solid angles.
        let mut coeff = [[0.0f64; 3]; 9];
        let d_phi_theta = (2.0 * PI / width as f64) * (PI / height as f64);
        for j in 0..height {
            let theta = PI * (j as f64 + 0.5) / height as f64;
            let d_omega = d_phi_theta * theta.sin();
            for i in 0..width {
                let d = pixel_direction(i, j, width, height).as_vec3();
                let y = sh9(d);
                let l = pixels[(j * width + i) as usize];
                for (k, yk) in y.iter().enumerate() {
                    for c in 0..3 {
                        coeff[k][c] += l[c] as f64 * *yk as f64 * d_omega;
                    }
                }
            }
        }
        let mut sh = [[0.0f32; 3]; 9];
        for k in 0..9 {
            for c in 0..3 {
                sh[k][c] = (coeff[k][c] * BAND_WEIGHT[k]) as f32;
            }
        }
        // Keep a box-filtered copy at most KEPT_WIDTH wide for the background.
        let factor = width.div_ceil(KEPT_WIDTH).max(1);
        let (kw, kh) = (width / factor, (height / factor).max(1));
        let mut kept = Vec::with_capacity((kw * kh) as usize);
        for j in 0..kh {
            for i in 0..kw {
                let mut sum = [0.0f32; 3];
                for dj in 0..factor.min(height) {
                    for di in 0..factor {
                        let p = pixels[((j * factor + dj).min(height - 1) * width + i * factor + di)
                            as usize];
                        for c in 0..3 {
                            sum[c] += p[c];
                        }
                    }
                }
                let n = (factor * factor.min(height)) as f32;
                kept.push(sum.map(|s| s / n));
            }
        }
        Self {
            width: kw,
            height: kh,
            pixels: kept.into(),
            sh,
        }
    }

    /// The same map with its radiance multiplied by `k`.
    pub fn scaled(&self, k: f32) -> Self {
        Self {
            width: self.width,
            height: self.height,
            pixels: self.pixels.iter().map(|p| p.map(|c| c * k)).collect(),
            sh: self.sh.map(|c| c.map(|v| v * k)),
        }
    }

    /// The diffuse radiance of a white surface with unit normal n: irradiance / π, ≥ 0. CPU twin
    /// of `env_irradiance` in `wgsl/shade.wgsl`.
    pub fn irradiance(&self, n: Vec3) -> [f32; 3] {
        let y = sh9(n);
        let mut e = [0.0f32; 3];
        for (sh, yk) in self.sh.iter().zip(y) {
            for (ec, s) in e.iter_mut().zip(sh) {
                *ec += s * yk;
            }
        }
        e.map(|v| v.max(0.0))
    }

    /// The radiance seen along unit direction d: the nearest kept pixel. CPU twin of
    /// `env_radiance` in `wgsl/shade.wgsl`.
    pub fn radiance(&self, d: Vec3) -> [f32; 3] {
        let phi = d.x.atan2(-d.z);
        let theta = d.y.clamp(-1.0, 1.0).acos();
        let u = 0.5 + phi / (2.0 * std::f32::consts::PI);
        let v = theta / std::f32::consts::PI;
        let i = ((u * self.width as f32) as u32).min(self.width - 1);
        let j = ((v * self.height as f32) as u32).min(self.height - 1);
        self.pixels[(j * self.width + i) as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A uniform environment of radiance 1 lights a white surface to radiance 1 from every side.
    #[test]
    fn uniform_environment_gives_its_radiance() {
        let env = Environment::from_linear(64, 32, &vec![[1.0; 3]; 64 * 32]);
        for n in [
            Vec3::Y,
            Vec3::X,
            -Vec3::Z,
            Vec3::new(0.3, -0.8, 0.5).normalize(),
        ] {
            let e = env.irradiance(n);
            // The midpoint rule over 64×32 pixels integrates Y_00 to 3e-4.
            assert!(e.iter().all(|v| (v - 1.0).abs() < 1e-3), "{n}: {e:?}");
        }
        assert_eq!(env.radiance(Vec3::Y), [1.0; 3]);
    }

    /// A sky of radiance 1 above the horizon and 0 below: the irradiance over π at a normal
    /// tilted α from up is (1 + cos α) / 2 exactly. The 9-term expansion leaves out bands 4 and
    /// up, whose largest term here is 5/64 ≈ 0.078 at most: measured within 0.04.
    #[test]
    fn half_sky_irradiance_matches_the_closed_form() {
        let (w, h) = (256, 128);
        let pixels: Vec<[f32; 3]> = (0..h)
            .flat_map(|j| (0..w).map(move |_| if j < h / 2 { [1.0; 3] } else { [0.0; 3] }))
            .collect();
        let env = Environment::from_linear(w, h, &pixels);
        for alpha in [0.0f32, 0.5, 1.0, 1.5, 2.0, 3.0] {
            let n = Vec3::new(alpha.sin(), alpha.cos(), 0.0);
            let e = env.irradiance(n)[0];
            let closed = (1.0 + alpha.cos()) / 2.0;
            assert!((e - closed).abs() < 0.04, "α = {alpha}: {e} vs {closed}");
        }
        // Straight up sees the sky, straight down the ground.
        assert_eq!(env.radiance(Vec3::Y), [1.0; 3]);
        assert_eq!(env.radiance(-Vec3::Y), [0.0; 3]);
    }

    /// Radiance .hdr and OpenEXR maps decode as linear radiance (no sRGB curve), PNG as sRGB.
    #[test]
    fn hdr_exr_and_png_decode_to_linear_radiance() {
        let img = image::Rgb32FImage::from_pixel(16, 8, image::Rgb([2.0, 0.5, 0.25]));
        for format in [image::ImageFormat::Hdr, image::ImageFormat::OpenExr] {
            let mut bytes = std::io::Cursor::new(Vec::new());
            image::DynamicImage::ImageRgb32F(img.clone())
                .write_to(&mut bytes, format)
                .unwrap();
            let env = Environment::decode(bytes.get_ref()).unwrap();
            let e = env.irradiance(Vec3::Y);
            // RGBE keeps 8 bits of mantissa: 2/256 relative; the 16×8 midpoint rule 1e-2.
            for (got, want) in e.iter().zip([2.0, 0.5, 0.25]) {
                assert!((got - want).abs() < 0.02 * want, "{format:?}: {e:?}");
            }
        }
        let mut bytes = std::io::Cursor::new(Vec::new());
        image::RgbImage::from_pixel(16, 8, image::Rgb([188, 188, 188]))
            .write_to(&mut bytes, image::ImageFormat::Png)
            .unwrap();
        let env = Environment::decode(bytes.get_ref()).unwrap();
        assert!(
            (env.radiance(Vec3::Y)[0] - 0.5029).abs() < 1e-3,
            "sRGB 188 is linear 0.503"
        );
        assert!(Environment::decode(b"nope").is_err());
    }

    /// The direction convention: the image centre looks along −z, a quarter to the right +x.
    #[test]
    fn pixel_directions_follow_the_convention() {
        let d = pixel_direction(50, 25, 100, 51);
        assert!(
            (d - glam::DVec3::new(0.0, 0.0, -1.0)).length() < 0.07,
            "{d}"
        );
        let d = pixel_direction(75, 25, 100, 51);
        assert!((d - glam::DVec3::X).length() < 0.07, "{d}");
    }
}
