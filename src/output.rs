//! Encoding frames as PNG (8 or 16 bit, sRGB) or EXR (linear float), and writing files whole or
//! not at all.

use std::io::{Cursor, Write};
use std::path::Path;

use image::{ImageBuffer, ImageFormat, Luma, Rgb};

use crate::frame::Frame;

/// What to write of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Shaded colour; sRGB-encoded in PNG, linear in EXR.
    Color,
    /// The AO term as grey, unencoded (the value itself), 1 where the ray missed.
    AoOnly,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BitDepth {
    Eight,
    Sixteen,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileFormat {
    Png,
    Exr,
}

impl FileFormat {
    /// The format a file name asks for, by its extension.
    pub fn from_path(path: &Path) -> Result<Self, String> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("png") => Ok(FileFormat::Png),
            Some("exr") => Ok(FileFormat::Exr),
            _ => Err(format!(
                "cannot tell the image format of `{}`: use a .png or .exr name",
                path.display()
            )),
        }
    }
}

/// The sRGB transfer function, linear [0, 1] → encoded [0, 1].
pub fn srgb_encode(linear: f32) -> f32 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Encodes `frame` in memory.
pub fn encode(
    frame: &Frame,
    channel: Channel,
    format: FileFormat,
    depth: BitDepth,
) -> Result<Vec<u8>, String> {
    let (w, h) = (frame.width, frame.height);
    let mut bytes = Cursor::new(Vec::new());
    let linear: Vec<f32> = match channel {
        Channel::Color => frame.color.iter().flatten().copied().collect(),
        Channel::AoOnly => frame.ao.iter().flat_map(|&a| [a, a, a]).collect(),
    };
    let result = match format {
        FileFormat::Exr => ImageBuffer::<Rgb<f32>, _>::from_raw(w, h, linear)
            .ok_or("frame size mismatch")?
            .write_to(&mut bytes, ImageFormat::OpenExr),
        FileFormat::Png => {
            let encoded = |v: f32| match channel {
                Channel::Color => srgb_encode(v),
                Channel::AoOnly => v.clamp(0.0, 1.0),
            };
            match (channel, depth) {
                (Channel::AoOnly, BitDepth::Eight) => {
                    let px = frame.ao.iter().map(|&a| quantize8(encoded(a))).collect();
                    ImageBuffer::<Luma<u8>, Vec<u8>>::from_raw(w, h, px)
                        .ok_or("frame size mismatch")?
                        .write_to(&mut bytes, ImageFormat::Png)
                }
                (Channel::AoOnly, BitDepth::Sixteen) => {
                    let px = frame.ao.iter().map(|&a| quantize16(encoded(a))).collect();
                    ImageBuffer::<Luma<u16>, Vec<u16>>::from_raw(w, h, px)
                        .ok_or("frame size mismatch")?
                        .write_to(&mut bytes, ImageFormat::Png)
                }
                (Channel::Color, BitDepth::Eight) => {
                    let px = linear.iter().map(|&v| quantize8(encoded(v))).collect();
                    ImageBuffer::<Rgb<u8>, Vec<u8>>::from_raw(w, h, px)
                        .ok_or("frame size mismatch")?
                        .write_to(&mut bytes, ImageFormat::Png)
                }
                (Channel::Color, BitDepth::Sixteen) => {
                    let px = linear.iter().map(|&v| quantize16(encoded(v))).collect();
                    ImageBuffer::<Rgb<u16>, Vec<u16>>::from_raw(w, h, px)
                        .ok_or("frame size mismatch")?
                        .write_to(&mut bytes, ImageFormat::Png)
                }
            }
        }
    };
    result.map_err(|e| format!("cannot encode the image: {e}"))?;
    Ok(bytes.into_inner())
}

/// The 8-bit RGB pixels of `frame` exactly as an 8-bit PNG holds them (AO-only as grey).
pub fn rgb8(frame: &Frame, channel: Channel) -> Vec<u8> {
    match channel {
        Channel::Color => frame
            .color
            .iter()
            .flatten()
            .map(|&v| quantize8(srgb_encode(v)))
            .collect(),
        Channel::AoOnly => frame
            .ao
            .iter()
            .flat_map(|&a| [quantize8(a.clamp(0.0, 1.0)); 3])
            .collect(),
    }
}

fn quantize8(v: f32) -> u8 {
    (v * 255.0 + 0.5) as u8
}

fn quantize16(v: f32) -> u16 {
    (v * 65535.0 + 0.5) as u16
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed over it,
/// so a reader never sees a partial file and a failure leaves no file behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other("the output path names no file"))?;
    // The process id and a counter: two writers of one path never share a temporary file.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(
        ".{}.{}-{n}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_end_points_and_midtone() {
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
        // Linear 0.2140 is sRGB 0.5 (the standard's tabulated midpoint).
        assert!((srgb_encode(0.214_041) - 0.5).abs() < 1e-4);
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("sdf-vao-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("missing-subdir").join("x.png");
        assert!(write_atomic(&target, b"abc").is_err());
        let ok = dir.join("x.png");
        write_atomic(&ok, b"abc").unwrap();
        assert_eq!(std::fs::read(&ok).unwrap(), b"abc");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
