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

/// A value in [0, 1] as the nearest 8-bit level.
pub fn quantize8(v: f32) -> u8 {
    (v * 255.0 + 0.5) as u8
}

fn quantize16(v: f32) -> u16 {
    (v * 65535.0 + 0.5) as u16
}

/// The folder a file at `path` is written in.
fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// The temporary of a write to `path` by process `pid`: `.NAME.PID-N.tmp` beside it.
fn temporary(path: &Path, pid: u32, n: u64) -> std::io::Result<std::path::PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other("the output path names no file"))?;
    Ok(folder(path).join(format!(".{}.{pid}-{n}.tmp", name.to_string_lossy())))
}

/// Whether `path` can be written, found before the work that makes its bytes: its folder
/// exists and takes a file (a temporary is created there and removed), and it is not a folder.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    if path.is_dir() {
        return Err(std::io::Error::other("it is a directory"));
    }
    let dir = folder(path);
    if !dir.is_dir() {
        return Err(std::io::Error::other(format!(
            "the folder `{}` does not exist",
            dir.display()
        )));
    }
    let probe = temporary(path, std::process::id(), u64::MAX)?;
    std::fs::File::create(&probe)?;
    std::fs::remove_file(&probe)
}

/// Removes the temporaries that earlier writes to `path` left when they were killed: those of
/// processes no longer running. Only Linux says which are (`/proc`); elsewhere none is touched.
fn sweep_stale_temporaries(path: &Path) {
    let (Some(name), Ok(entries)) = (path.file_name(), std::fs::read_dir(folder(path))) else {
        return;
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = file
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .and_then(|rest| rest.split_once('-'))
            .and_then(|(pid, n)| n.parse::<u64>().ok().and(pid.parse::<u32>().ok()))
        else {
            continue;
        };
        let running = pid == std::process::id()
            || !cfg!(target_os = "linux")
            || Path::new("/proc").join(pid.to_string()).exists();
        if !running {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// The writes in progress, whose temporaries an interrupted command removes. The program has
/// one ([`write_atomic`], [`remove_temporaries`]); a test makes its own, so that removing its
/// temporaries cannot touch another test's write.
struct Writes {
    in_flight: std::sync::Mutex<Vec<std::path::PathBuf>>,
}

static WRITES: Writes = Writes::new();

impl Writes {
    const fn new() -> Self {
        Writes {
            in_flight: std::sync::Mutex::new(Vec::new()),
        }
    }

    fn in_flight(&self) -> std::sync::MutexGuard<'_, Vec<std::path::PathBuf>> {
        self.in_flight.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn remove_temporaries(&self) {
        for tmp in self.in_flight().drain(..) {
            let _ = std::fs::remove_file(tmp);
        }
    }

    fn write_atomic(&self, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
        sweep_stale_temporaries(path);
        let tmp = temporary(path, std::process::id(), next_temporary())?;
        self.in_flight().push(tmp.clone());
        let result = (|| {
            let mut file = std::fs::File::create(&tmp)?;
            file.write_all(bytes)?;
            file.sync_all()?;
            std::fs::rename(&tmp, path)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        self.in_flight().retain(|t| *t != tmp);
        result
    }
}

/// A file written a piece at a time (an animation's encoder, or ffmpeg told its
/// [`AtomicFile::temporary`] path) into a temporary beside `path`, renamed over it by
/// [`AtomicFile::commit`]. Dropped uncommitted (an error, a failed encoder) it removes the
/// temporary, and an interrupted command removes it with the others
/// ([`remove_temporaries`]): a reader never sees a partial file.
pub struct AtomicFile {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    committed: bool,
}

impl AtomicFile {
    /// Reserves the temporary (no file is created: the writer creates it).
    pub fn new(path: &Path) -> std::io::Result<Self> {
        sweep_stale_temporaries(path);
        let tmp = temporary(path, std::process::id(), next_temporary())?;
        WRITES.in_flight().push(tmp.clone());
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            committed: false,
        })
    }

    /// Where the writer writes.
    pub fn temporary(&self) -> &Path {
        &self.tmp
    }

    /// Syncs the temporary and renames it over the path.
    pub fn commit(mut self) -> std::io::Result<()> {
        std::fs::File::open(&self.tmp)?.sync_all()?;
        std::fs::rename(&self.tmp, &self.path)?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
        WRITES.in_flight().retain(|t| *t != self.tmp);
    }
}

/// The process id and a counter name a temporary: two writers of one path never share one.
fn next_temporary() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// Removes the temporaries of the writes in progress: what a command does when it is
/// interrupted (SIGINT, SIGTERM) before it exits, so that no partial file is left.
pub fn remove_temporaries() {
    WRITES.remove_temporaries();
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed over it,
/// so a reader never sees a partial file and a failure leaves no file behind. Temporaries that
/// killed writers left at the same path are removed first.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    WRITES.write_atomic(path, bytes)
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

    /// A killed writer's temporary (of a process id that runs nothing) goes with the next write
    /// to the same path; a running writer's, and another file's, stay.
    #[test]
    #[cfg(target_os = "linux")]
    fn the_next_write_sweeps_up_a_killed_writers_temporary() {
        let dir = std::env::temp_dir().join(format!("sdf-vao-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("x.png");
        // Above the kernel's largest pid (2^22), so no process has it.
        let dead = temporary(&target, 4_194_305, 0).unwrap();
        let alive = temporary(&target, 1, 0).unwrap();
        let other = temporary(&dir.join("y.png"), 4_194_305, 0).unwrap();
        for f in [&dead, &alive, &other] {
            std::fs::write(f, b"partial").unwrap();
        }
        write_atomic(&target, b"abc").unwrap();
        assert!(!dead.exists(), "the killed writer's temporary is swept up");
        assert!(alive.exists() && other.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// An interrupted command removes the temporaries being written, and only those.
    #[test]
    fn remove_temporaries_removes_the_writes_in_progress() {
        let dir = std::env::temp_dir().join(format!("sdf-vao-flight-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // Its own registry: the program's is shared with the other tests' writes, running now.
        let writes = Writes::new();
        let tmp = temporary(&dir.join("x.png"), std::process::id(), 99).unwrap();
        std::fs::write(&tmp, b"partial").unwrap();
        writes.in_flight().push(tmp.clone());
        writes.write_atomic(&dir.join("y.png"), b"whole").unwrap();
        assert_eq!(
            writes.in_flight().len(),
            1,
            "a finished write is no longer tracked"
        );
        writes.remove_temporaries();
        assert!(!tmp.exists(), "the write in progress is removed");
        assert!(dir.join("y.png").exists(), "a finished write stays");
        assert!(writes.in_flight().is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_bad_output_path_is_found_before_the_work() {
        let dir = std::env::temp_dir().join(format!("sdf-vao-writable-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(check_writable(&dir.join("x.png")).is_ok());
        assert!(check_writable(&dir.join("missing/x.png")).is_err());
        assert!(check_writable(&dir).is_err(), "a folder is not a file");
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "the probe is removed"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
