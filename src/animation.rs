//! Animated output: a sequence's frames as one file (`render --time-range … -o anim.gif`).
//! GIF and APNG are encoded here, in-process, one frame at a time, so that a long animation
//! holds one frame in memory; MP4 and WebM are ffmpeg's, which the command line feeds raw RGB
//! frames (`src/cli/animation.rs`). The timing follows the fps exactly where the format can
//! state it, and never drifts where it cannot (GIF counts centiseconds).

use std::io::Write;
use std::path::Path;

/// A file format of a whole animation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnimationFormat {
    Gif,
    Apng,
    Mp4,
    Webm,
}

impl AnimationFormat {
    pub const ALL: [Self; 4] = [Self::Gif, Self::Apng, Self::Mp4, Self::Webm];

    /// The format a path's extension names (`.gif`, `.apng`, `.mp4`, `.webm`, any case).
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::ALL.into_iter().find(|f| f.extension() == ext)
    }

    pub fn extension(self) -> &'static str {
        match self {
            Self::Gif => "gif",
            Self::Apng => "apng",
            Self::Mp4 => "mp4",
            Self::Webm => "webm",
        }
    }

    /// Whether ffmpeg encodes it (MP4's H.264, WebM's VP9); GIF and APNG are encoded here.
    pub fn needs_ffmpeg(self) -> bool {
        matches!(self, Self::Mp4 | Self::Webm)
    }
}

/// The frame rate as whole numbers `frames / seconds`, where `fps` is one whose denominator is
/// at most 1000 and whose numerator fits 16 bits (24 = 24/1, 29.97 = 2997/100, 23.976 =
/// 23976/1000), so that a format with a rational delay states it exactly; `None` otherwise.
pub fn fps_ratio(fps: f64) -> Option<(u32, u32)> {
    (1..=1000u32).find_map(|seconds| {
        let frames = fps * f64::from(seconds);
        let whole = frames.round();
        ((frames - whole).abs() <= 1e-9 * frames.max(1.0) && (1.0..=65535.0).contains(&whole)).then(
            || {
                let frames = whole as u32;
                let g = gcd(frames, seconds);
                (frames / g, seconds / g)
            },
        )
    })
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// Each of `frames` frames' delay in ticks of 1/`ticks_per_second` s: frame k ends at
/// round((k + 1) · ticks_per_second / fps) ticks, so that no delay is more than one tick off
/// 1/fps and the total never drifts from frames/fps by more than half a tick.
pub fn frame_delays(frames: usize, fps: f64, ticks_per_second: u32) -> Vec<u32> {
    let end = |k: usize| (k as f64 * f64::from(ticks_per_second) / fps).round() as u64;
    (0..frames)
        .map(|k| (end(k + 1) - end(k)).min(u64::from(u32::MAX)) as u32)
        .collect()
}

/// What an animation's frames are written to, one 8-bit RGB frame (row-major, no padding)
/// at a time, then finished: the file is whole only after [`FrameSink::finish`].
pub trait FrameSink {
    fn frame(&mut self, rgb: &[u8]) -> Result<(), String>;
    fn finish(self: Box<Self>) -> Result<(), String>;
}

/// A writer that keeps its first error for after its owner is gone: the GIF encoder writes its
/// trailer as it is dropped, ignoring errors, and a failed trailer or last flush must still
/// fail the file.
struct Latched<W: Write> {
    inner: W,
    error: std::rc::Rc<std::cell::RefCell<Option<String>>>,
}

impl<W: Write> Latched<W> {
    fn keep<T>(&self, result: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &result {
            self.error.borrow_mut().get_or_insert_with(|| e.to_string());
        }
        result
    }
}

impl<W: Write> Write for Latched<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let result = self.inner.write(buf);
        self.keep(result)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let result = self.inner.flush();
        self.keep(result)
    }
}

impl<W: Write> Drop for Latched<W> {
    fn drop(&mut self) {
        let result = self.inner.flush();
        let _ = self.keep(result);
    }
}

/// An animated GIF, looping: each frame quantised to its own 256 colours (NeuQuant at the gif
/// crate's recommended speed, 10), its delay in centiseconds by [`frame_delays`].
pub struct GifSink<W: Write> {
    encoder: image::codecs::gif::GifEncoder<Latched<W>>,
    error: std::rc::Rc<std::cell::RefCell<Option<String>>>,
    size: (u32, u32),
    delays: Vec<u32>,
    next: usize,
}

impl<W: Write> GifSink<W> {
    pub fn new(out: W, width: u32, height: u32, frames: usize, fps: f64) -> Result<Self, String> {
        let error = std::rc::Rc::default();
        let out = Latched {
            inner: out,
            error: std::rc::Rc::clone(&error),
        };
        let mut encoder = image::codecs::gif::GifEncoder::new_with_speed(out, 10);
        encoder
            .set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| format!("GIF: {e}"))?;
        Ok(Self {
            encoder,
            error,
            size: (width, height),
            delays: frame_delays(frames, fps, 100),
            next: 0,
        })
    }
}

impl<W: Write> FrameSink for GifSink<W> {
    fn frame(&mut self, rgb: &[u8]) -> Result<(), String> {
        let (w, h) = self.size;
        let centiseconds = *self
            .delays
            .get(self.next)
            .ok_or("GIF: more frames than announced")?;
        let rgba: Vec<u8> = rgb
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect();
        let image = image::RgbaImage::from_raw(w, h, rgba).ok_or("GIF: a frame of another size")?;
        let delay = image::Delay::from_numer_denom_ms(10 * centiseconds, 1);
        self.encoder
            .encode_frame(image::Frame::from_parts(image, 0, 0, delay))
            .map_err(|e| format!("GIF: {e}"))?;
        self.next += 1;
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), String> {
        if self.next != self.delays.len() {
            return Err(format!(
                "GIF: {} of {} frames written",
                self.next,
                self.delays.len()
            ));
        }
        // Dropping the encoder writes the trailer and flushes; the latch keeps any error.
        let Self { encoder, error, .. } = *self;
        drop(encoder);
        match error.borrow_mut().take() {
            Some(e) => Err(format!("GIF: {e}")),
            None => Ok(()),
        }
    }
}

/// An animated PNG, looping, 8-bit RGB. Where the fps is a ratio [`fps_ratio`] finds, every
/// frame's delay is exactly seconds/frames; otherwise each frame's is in milliseconds by
/// [`frame_delays`].
pub struct ApngSink<W: Write> {
    writer: png::Writer<W>,
    /// Per-frame delays in milliseconds, where the fps has no exact ratio.
    delays: Option<Vec<u32>>,
    frames: usize,
    next: usize,
}

impl<W: Write> ApngSink<W> {
    pub fn new(out: W, width: u32, height: u32, frames: usize, fps: f64) -> Result<Self, String> {
        let err = |e: png::EncodingError| format!("APNG: {e}");
        let count = u32::try_from(frames).map_err(|_| "APNG: too many frames".to_string())?;
        let mut encoder = png::Encoder::new(out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_animated(count, 0).map_err(err)?;
        let delays = match fps_ratio(fps) {
            Some((f, s)) if f <= 65535 && s <= 65535 => {
                encoder.set_frame_delay(s as u16, f as u16).map_err(err)?;
                None
            }
            _ => Some(frame_delays(frames, fps, 1000)),
        };
        Ok(Self {
            writer: encoder.write_header().map_err(err)?,
            delays,
            frames,
            next: 0,
        })
    }
}

impl<W: Write> FrameSink for ApngSink<W> {
    fn frame(&mut self, rgb: &[u8]) -> Result<(), String> {
        let err = |e: png::EncodingError| format!("APNG: {e}");
        if self.next >= self.frames {
            return Err("APNG: more frames than announced".into());
        }
        if let Some(ms) = self.delays.as_ref().and_then(|d| d.get(self.next)) {
            let ms = u16::try_from(*ms).map_err(|_| "APNG: a frame longer than 65 s")?;
            self.writer.set_frame_delay(ms, 1000).map_err(err)?;
        }
        self.writer.write_image_data(rgb).map_err(err)?;
        self.next += 1;
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), String> {
        if self.next != self.frames {
            return Err(format!(
                "APNG: {} of {} frames written",
                self.next, self.frames
            ));
        }
        self.writer.finish().map_err(|e| format!("APNG: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 24 fps in centiseconds: 100/24 = 4.1667, so the delays run 4, 4, 5, 4, 4, 4, … and every
    /// sixth frame ends on a whole 25 cs, exactly where 1/24 s per frame puts it.
    #[test]
    fn delays_never_drift() {
        let d = frame_delays(48, 24.0, 100);
        assert!(d.iter().all(|&c| c == 4 || c == 5), "{d:?}");
        for k in (6..=48).step_by(6) {
            assert_eq!(d[..k].iter().sum::<u32>() as usize, k * 100 / 24);
        }
        assert_eq!(frame_delays(10, 25.0, 100), vec![4; 10]);
    }

    /// Rates a video states as ratios, found; one that is none within 1/1000, refused.
    #[test]
    fn rates_as_ratios() {
        assert_eq!(fps_ratio(24.0), Some((24, 1)));
        assert_eq!(fps_ratio(29.97), Some((2997, 100)));
        assert_eq!(fps_ratio(23.976), Some((2997, 125)));
        assert_eq!(fps_ratio(0.5), Some((1, 2)));
        assert_eq!(fps_ratio(std::f64::consts::PI), None);
    }

    /// A writer that fails once `room` bytes are in.
    struct Full(usize);

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if buf.len() > self.0 {
                return Err(std::io::Error::other("no space left"));
            }
            self.0 -= buf.len();
            Ok(buf.len())
        }

        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    /// A GIF whose last bytes (the trailer, written as the encoder drops) do not fit fails at
    /// `finish`, so the file is not put in place; with room, it finishes.
    #[test]
    fn a_failed_trailer_fails_the_gif() {
        let frame = vec![128u8; 4 * 4 * 3];
        let encode = |room: usize| {
            let mut gif = Box::new(GifSink::new(Full(room), 4, 4, 1, 10.0).expect("a header"));
            gif.frame(&frame).and_then(|()| gif.finish())
        };
        let mut size = Vec::new();
        let mut gif = Box::new(GifSink::new(&mut size, 4, 4, 1, 10.0).expect("a header"));
        gif.frame(&frame).expect("a frame");
        gif.finish().expect("fits");
        assert_eq!(size.last(), Some(&0x3b), "the GIF trailer");
        assert!(encode(size.len()).is_ok());
        let e = encode(size.len() - 1).expect_err("one byte short");
        assert!(e.contains("no space left"), "{e}");
    }

    #[test]
    fn formats_by_extension() {
        assert_eq!(
            AnimationFormat::from_path(Path::new("a/b.GIF")),
            Some(AnimationFormat::Gif)
        );
        assert_eq!(AnimationFormat::from_path(Path::new("f-%04d.png")), None);
        assert!(AnimationFormat::Webm.needs_ffmpeg() && !AnimationFormat::Apng.needs_ffmpeg());
    }
}
