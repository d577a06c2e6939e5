//! Animated files: `render --time-range T0:T1 --fps F -o anim.gif | .apng | .mp4 | .webm`
//! renders each frame and hands it to one encoder, and `join-frames 'f-%04d.png' --fps F -o
//! anim.mp4` joins the PNG frames of a sharded run. GIF and APNG are encoded in-process
//! (`sdf_vao::animation`); MP4 (H.264) and WebM (VP9) by ffmpeg, fed raw RGB on its stdin.
//! The file is written whole or not at all: the encoder writes a temporary that is renamed
//! only once every frame is in.

use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sdf_vao::animation::{AnimationFormat, ApngSink, FrameSink, GifSink, fps_ratio};
use sdf_vao::output::AtomicFile;

use super::Failure;

/// The way out where ffmpeg is missing, said with the refusal.
const WITHOUT_FFMPEG: &str = "write PNG frames instead (-o frame-%04d.png) and join them where ffmpeg is, with `sdf-vao join-frames 'frame-%04d.png' --fps F -o anim.mp4`, or write .gif or .apng, which need no ffmpeg";

/// Refuses, before any work, an animation whose format needs an ffmpeg that is not on PATH.
pub(crate) fn check_encoder(format: AnimationFormat, out: &Path) -> Result<(), Failure> {
    if !format.needs_ffmpeg() {
        return Ok(());
    }
    let found = Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if found {
        Ok(())
    } else {
        Err(Failure::input(format!(
            "`{}` is {}, which ffmpeg encodes, and there is no ffmpeg on PATH: {WITHOUT_FFMPEG}",
            out.display(),
            format.extension().to_uppercase()
        )))
    }
}

/// An animation being written: its encoder and the temporary it writes.
pub(crate) struct Animation {
    sink: Box<dyn FrameSink>,
    file: AtomicFile,
    out: PathBuf,
    bar: ProgressBar,
}

impl Animation {
    /// Opens the encoder of `out`'s format for `frames` frames of `width`×`height` at `fps`.
    pub(crate) fn create(
        out: &Path,
        format: AnimationFormat,
        (width, height): (u32, u32),
        frames: usize,
        fps: f64,
        quiet: bool,
    ) -> Result<Self, Failure> {
        let cannot = |e: &dyn std::fmt::Display| cannot_write(out, e);
        let file = AtomicFile::new(out).map_err(|e| cannot(&e))?;
        let sink: Box<dyn FrameSink> = match format {
            AnimationFormat::Gif | AnimationFormat::Apng => {
                let writer = BufWriter::new(
                    std::fs::File::create(file.temporary()).map_err(|e| cannot(&e))?,
                );
                if format == AnimationFormat::Gif {
                    Box::new(
                        GifSink::new(writer, width, height, frames, fps).map_err(|e| cannot(&e))?,
                    )
                } else {
                    Box::new(
                        ApngSink::new(writer, width, height, frames, fps)
                            .map_err(|e| cannot(&e))?,
                    )
                }
            }
            AnimationFormat::Mp4 | AnimationFormat::Webm => Box::new(
                Ffmpeg::spawn(format, file.temporary(), (width, height), fps)
                    .map_err(|e| cannot(&e))?,
            ),
        };
        let bar = if !quiet && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            let bar =
                ProgressBar::with_draw_target(Some(frames as u64), ProgressDrawTarget::stderr());
            if let Ok(style) =
                ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames, {eta} left")
            {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_message(out.display().to_string());
            bar
        } else {
            ProgressBar::hidden()
        };
        Ok(Self {
            sink,
            file,
            out: out.to_path_buf(),
            bar,
        })
    }

    /// Encodes the next frame, 8-bit RGB.
    pub(crate) fn frame(&mut self, rgb: &[u8]) -> Result<(), Failure> {
        self.sink
            .frame(rgb)
            .map_err(|e| cannot_write(&self.out, &e))?;
        self.bar.inc(1);
        Ok(())
    }

    /// Finishes the encoder and puts the file in place.
    pub(crate) fn finish(self) -> Result<(), Failure> {
        self.bar.finish_and_clear();
        self.sink
            .finish()
            .map_err(|e| cannot_write(&self.out, &e))?;
        self.file.commit().map_err(|e| cannot_write(&self.out, &e))
    }
}

/// A failure to write the animation `out`: the run's, not the input's.
fn cannot_write(out: &Path, e: &dyn std::fmt::Display) -> Failure {
    Failure::runtime(format!("cannot write `{}`: {e}", out.display()))
}

/// ffmpeg encoding raw RGB frames from its stdin into `out`, its container named, since the
/// temporary's extension is not the format's.
struct Ffmpeg {
    child: Child,
    stdin: Option<BufWriter<ChildStdin>>,
    /// What ffmpeg said on stderr, drained by a thread so that it never blocks on a full pipe.
    stderr: Option<std::thread::JoinHandle<String>>,
}

impl Ffmpeg {
    fn spawn(
        format: AnimationFormat,
        out: &Path,
        (width, height): (u32, u32),
        fps: f64,
    ) -> std::io::Result<Self> {
        // The rate as ffmpeg's rational where it is one, so the container's timing is exact.
        let rate = fps_ratio(fps).map_or(format!("{fps}"), |(f, s)| format!("{f}/{s}"));
        let mut command = Command::new("ffmpeg");
        command.args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"]);
        command.args(["-f", "rawvideo", "-pix_fmt", "rgb24"]);
        command.args([
            "-s",
            &format!("{width}x{height}"),
            "-framerate",
            &rate,
            "-i",
            "pipe:0",
        ]);
        // 4:2:0 chroma needs even sides: an odd one gains a row or column, the frame kept whole.
        command.args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]);
        match format {
            AnimationFormat::Mp4 => command.args([
                "-c:v",
                "libx264",
                "-preset",
                "medium",
                "-crf",
                "18",
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
                "-f",
                "mp4",
            ]),
            _ => command.args([
                "-c:v",
                "libvpx-vp9",
                "-crf",
                "32",
                "-b:v",
                "0",
                "-deadline",
                "good",
                "-cpu-used",
                "4",
                "-row-mt",
                "1",
                "-pix_fmt",
                "yuv420p",
                "-f",
                "webm",
            ]),
        };
        command.arg(out);
        let mut child = command
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()?;
        let stdin = child.stdin.take().map(BufWriter::new);
        let stderr = child.stderr.take().map(|mut e| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = e.read_to_string(&mut text);
                text
            })
        });
        Ok(Self {
            child,
            stdin,
            stderr,
        })
    }

    /// ffmpeg's exit and what it said, after its stdin is closed.
    fn wait(&mut self) -> Result<(), String> {
        self.stdin = None;
        let status = self.child.wait().map_err(|e| format!("ffmpeg: {e}"))?;
        let said = self
            .stderr
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default();
        if status.success() {
            Ok(())
        } else {
            Err(format!("ffmpeg failed ({status}): {}", said.trim()))
        }
    }
}

impl FrameSink for Ffmpeg {
    fn frame(&mut self, rgb: &[u8]) -> Result<(), String> {
        let written = match self.stdin.as_mut() {
            Some(stdin) => stdin.write_all(rgb),
            None => Err(std::io::Error::other("ffmpeg's input is closed")),
        };
        match written {
            Ok(()) => Ok(()),
            // ffmpeg stopped reading: its own message says why.
            Err(e) => Err(self.wait().err().unwrap_or_else(|| format!("ffmpeg: {e}"))),
        }
    }

    fn finish(mut self: Box<Self>) -> Result<(), String> {
        let flushed = self.stdin.take().map_or(Ok(()), |mut stdin| stdin.flush());
        // Where ffmpeg stopped reading, its own message says why.
        self.wait()?;
        flushed.map_err(|e| format!("ffmpeg: {e}"))
    }
}

impl Drop for Ffmpeg {
    fn drop(&mut self) {
        // An animation abandoned mid-stream: ffmpeg stops, and its output is the temporary's.
        self.stdin = None;
        if matches!(self.child.try_wait(), Ok(None)) {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

/// `join-frames`: the PNG frames of a sequence, as one animated file.
#[derive(Args)]
pub(crate) struct JoinArgs {
    /// The frames' path with its number, as `render -o` wrote them: frames/f-%04d.png.
    pattern: PathBuf,
    /// Frames a second of the animation.
    #[arg(long, default_value_t = 24.0, value_parser = super::parse_fps)]
    fps: f64,
    /// The animation: .gif, .apng, .mp4 or .webm (the last two need ffmpeg).
    #[arg(short, long)]
    output: PathBuf,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

pub(crate) fn join_frames(args: JoinArgs) -> Result<(), Failure> {
    let format = animation_format(&args.output)?;
    check_encoder(format, &args.output)?;
    sdf_vao::output::check_writable(&args.output)
        .map_err(|e| Failure::input(format!("cannot write `{}`: {e}", args.output.display())))?;
    let paths = numbered_frames(&args.pattern)?;
    let first = read_frame(&paths[0])?;
    let size = (first.width(), first.height());
    let mut animation = Animation::create(
        &args.output,
        format,
        size,
        paths.len(),
        args.fps,
        args.quiet,
    )?;
    animation.frame(first.as_raw())?;
    for path in &paths[1..] {
        let frame = read_frame(path)?;
        if (frame.width(), frame.height()) != size {
            return Err(Failure::input(format!(
                "`{}` is {}x{}, where the first frame is {}x{}",
                path.display(),
                frame.width(),
                frame.height(),
                size.0,
                size.1
            )));
        }
        animation.frame(frame.as_raw())?;
    }
    animation.finish()?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({} frames, {}x{}, {} fps)",
            args.output.display(),
            paths.len(),
            size.0,
            size.1,
            args.fps
        );
    }
    Ok(())
}

/// The animation format of `out`, or the input error that names the formats.
pub(crate) fn animation_format(out: &Path) -> Result<AnimationFormat, Failure> {
    AnimationFormat::from_path(out).ok_or_else(|| {
        Failure::input(format!(
            "`{}` is not an animation: give -o a .gif, .apng, .mp4 or .webm",
            out.display()
        ))
    })
}

fn read_frame(path: &Path) -> Result<image::RgbImage, Failure> {
    image::open(path)
        .map(|i| i.to_rgb8())
        .map_err(|e| Failure::input(format!("cannot read frame `{}`: {e}", path.display())))
}

/// The frames `pattern` names, 0 to the highest number found in its folder, every one present:
/// a missing number (a shard that did not finish) is an input error that names it.
fn numbered_frames(pattern: &Path) -> Result<Vec<PathBuf>, Failure> {
    let (folder, prefix, suffix) = split_pattern(pattern).map_err(Failure::input)?;
    let entries = std::fs::read_dir(&folder).map_err(|e| {
        Failure::input(format!(
            "cannot read the folder `{}`: {e}",
            folder.display()
        ))
    })?;
    let numbers: std::collections::BTreeSet<usize> = entries
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let digits = name.strip_prefix(&prefix)?.strip_suffix(&suffix)?;
            (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
                .then(|| digits.parse().ok())
                .flatten()
        })
        .collect();
    let Some(&last) = numbers.last() else {
        return Err(Failure::input(format!(
            "no frames match `{}`",
            pattern.display()
        )));
    };
    if let Some(missing) = (0..=last).find(|k| !numbers.contains(k)) {
        let path = super::sequence::frame_path(pattern, missing).map_err(Failure::input)?;
        return Err(Failure::input(format!(
            "frame {missing} (`{}`) is missing of frames 0..={last}: has every shard finished?",
            path.display()
        )));
    }
    (0..=last)
        .map(|k| super::sequence::frame_path(pattern, k).map_err(Failure::input))
        .collect()
}

/// A frame pattern's folder and the file name's text before and after its number.
fn split_pattern(pattern: &Path) -> Result<(PathBuf, String, String), String> {
    // The pattern is checked by formatting it once.
    super::sequence::frame_path(pattern, 0)?;
    let folder = pattern
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let name = pattern
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| format!("`{}` names no file", pattern.display()))?;
    let start = name.find('%').ok_or_else(|| {
        format!(
            "the frame number of `{}` is not in its file name",
            pattern.display()
        )
    })?;
    let end = start + name[start..].find('d').unwrap_or(0) + 1;
    Ok((folder, name[..start].to_string(), name[end..].to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_split_around_the_number() {
        let (folder, prefix, suffix) =
            split_pattern(Path::new("out/f-%04d.png")).expect("a pattern");
        assert_eq!(
            (folder, prefix.as_str(), suffix.as_str()),
            (PathBuf::from("out"), "f-", ".png")
        );
        assert!(split_pattern(Path::new("out%d/f.png")).is_err());
    }
}
