//! `render --time-range … -o anim.gif | .apng | .mp4 | .webm` and `join-frames`: each file
//! decoded by a decoder independent of the encoder (the image crate's GIF and APNG decoders,
//! ffprobe for MP4 and WebM where it is installed), its frame count, size and timing checked;
//! and the refusals: no ffmpeg, an ffmpeg that fails mid-stream, a shard, a missing frame.

mod common;

use common::{run_cli, temp_dir};
use image::AnimationDecoder;
use std::path::Path;

/// A box spinning a quarter turn a second, small enough for the CPU backend: 32×24, 6 frames
/// at 12 fps (0.5 s).
const SCENE: &str = r#"[camera]
position = [0.0, 1.5, 3.0]
look_at = [0.0, 0.0, 0.0]

[image]
width = 32
height = 24

[ao]
samples = 4

[[object]]
type = "plane"
normal = [0.0, 1.0, 0.0]
offset = -0.5

[[object]]
type = "box"
half_extents = [0.5, 0.5, 0.2]
spin = { axis = [0.0, 1.0, 0.0], speed = 90.0 }
"#;

const FRAMES: usize = 6;

fn render(dir: &Path, out: &str, extra: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let scene = dir.join("spin.toml");
    std::fs::write(&scene, SCENE).expect("write the scene");
    let out = dir.join(out);
    let mut args = vec![
        "render",
        scene.to_str().expect("a UTF-8 path"),
        "--backend",
        "cpu",
        "--time-range",
        "0:0.5",
        "--fps",
        "12",
        "-q",
        "-o",
        out.to_str().expect("a UTF-8 path"),
    ];
    args.extend_from_slice(extra);
    run_cli(&args, env)
}

fn ok(o: &std::process::Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The decoded frames' pixels (RGBA) and delays in ms, as (numerator, denominator).
fn decoded(frames: Vec<image::Frame>) -> Vec<(image::RgbaImage, (u32, u32))> {
    frames
        .into_iter()
        .map(|f| {
            let delay = f.delay().numer_denom_ms();
            (f.into_buffer(), delay)
        })
        .collect()
}

/// No temporaries left beside the output.
fn only_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("the folder")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The APNG's frames are the PNG frames' pixels, each shown exactly 1/12 s; the GIF's are the
/// same pixels (these frames have few colours), each shown 8 or 9 centiseconds and 0.5 s in
/// all.
#[test]
fn gif_and_apng_hold_every_frame_at_its_time() {
    let dir = temp_dir("animated");
    ok(&render(&dir, "anim.apng", &[], &[]));
    ok(&render(&dir, "anim.gif", &[], &[]));
    ok(&render(&dir, "f-%02d.png", &[], &[]));
    let file = |n: &str| std::io::BufReader::new(std::fs::File::open(dir.join(n)).expect(n));
    let apng = image::codecs::png::PngDecoder::new(file("anim.apng"))
        .expect("a PNG")
        .apng()
        .expect("animated");
    let apng = decoded(apng.into_frames().collect_frames().expect("APNG frames"));
    assert_eq!(apng.len(), FRAMES);
    for (k, (pixels, (n, d))) in apng.iter().enumerate() {
        assert_eq!(
            u64::from(*n) * 12,
            u64::from(*d) * 1000,
            "frame {k}: {n}/{d} ms"
        );
        let png = image::open(dir.join(format!("f-{k:02}.png")))
            .expect("the PNG frame")
            .to_rgba8();
        assert!(pixels == &png, "APNG frame {k} differs from its PNG frame");
    }
    assert!(apng[0].0 != apng[FRAMES - 1].0, "the box turns");
    let gif = image::codecs::gif::GifDecoder::new(file("anim.gif")).expect("a GIF");
    let gif = decoded(gif.into_frames().collect_frames().expect("GIF frames"));
    assert_eq!(gif.len(), FRAMES);
    let mut total_ms = 0;
    for (k, ((pixels, (n, d)), (reference, _))) in gif.iter().zip(&apng).enumerate() {
        assert_eq!(pixels.dimensions(), (32, 24));
        let ms = n / d;
        assert!(
            (ms == 80 || ms == 90) && n % d == 0,
            "frame {k}: {n}/{d} ms"
        );
        total_ms += ms;
        // A frame of at most 256 colours has an exact palette, so the GIF holds the same
        // pixels (neighbouring frames differ by 0.2 to 0.9 levels a channel on average).
        let colours: std::collections::BTreeSet<&[u8]> = reference.as_raw().chunks(4).collect();
        assert!(
            colours.len() <= 256,
            "frame {k} has {} colours",
            colours.len()
        );
        assert!(pixels == reference, "GIF frame {k} differs from the APNG's");
    }
    assert_eq!(total_ms, 500);
    std::fs::remove_dir_all(dir).ok();
}

/// MP4 and WebM through ffmpeg: ffprobe counts the frames and reads the size and rate.
#[test]
fn mp4_and_webm_through_ffmpeg() {
    let probe = std::process::Command::new("ffprobe")
        .arg("-version")
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        common::skips::record(
            "needing ffmpeg",
            "mp4_and_webm_through_ffmpeg",
            "no ffprobe on PATH",
        );
        return;
    }
    let dir = temp_dir("video");
    for name in ["anim.mp4", "anim.webm"] {
        ok(&render(&dir, name, &[], &[]));
        let o = std::process::Command::new("ffprobe")
            .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
            .args([
                "-show_entries",
                "stream=nb_read_frames,width,height,r_frame_rate",
            ])
            .args(["-of", "default=noprint_wrappers=1"])
            .arg(dir.join(name))
            .output()
            .expect("ffprobe runs");
        let text = String::from_utf8_lossy(&o.stdout);
        for want in [
            "width=32",
            "height=24",
            "r_frame_rate=12/1",
            "nb_read_frames=6",
        ] {
            assert!(text.lines().any(|l| l == want), "{name}: {want} in\n{text}");
        }
    }
    assert_eq!(only_files(&dir), ["anim.mp4", "anim.webm", "spin.toml"]);
    std::fs::remove_dir_all(dir).ok();
}

/// Without ffmpeg, MP4 is refused before any frame is rendered (exit 2), with the ways out;
/// an ffmpeg that fails mid-stream leaves neither the file nor a temporary.
#[test]
fn a_missing_or_failing_ffmpeg_leaves_nothing() {
    let dir = temp_dir("no-ffmpeg");
    let empty = dir.join("bin-empty");
    std::fs::create_dir_all(&empty).expect("a folder");
    let o = render(
        &dir,
        "anim.mp4",
        &[],
        &[("PATH", empty.to_str().expect("UTF-8"))],
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no ffmpeg on PATH"), "{stderr}");
    assert!(
        stderr.contains("frame-%04d.png") && stderr.contains(".gif"),
        "{stderr}"
    );
    // A stand-in that answers -version, then reads a little of the frames, writes a partial
    // file where it was told and fails.
    let fake = dir.join("bin-fake");
    std::fs::create_dir_all(&fake).expect("a folder");
    let script = fake.join("ffmpeg");
    std::fs::write(
        &script,
        "#!/bin/sh\n[ \"$1\" = -version ] && exit 0\nhead -c 100 >/dev/null\nfor last; do :; done\necho partial > \"$last\"\necho 'encoder exploded' >&2\nexit 1\n",
    )
    .expect("the script");
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).expect("executable");
    let path = format!("{}:/usr/bin:/bin", fake.display());
    let o = render(&dir, "anim.mp4", &[], &[("PATH", &path)]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("encoder exploded"), "{stderr}");
    assert_eq!(only_files(&dir), ["bin-empty", "bin-fake", "spin.toml"]);
    std::fs::remove_dir_all(dir).ok();
}

/// A sharded run writes PNG frames (an animated -o with --shard is refused), and join-frames
/// makes of them the animation the unsharded run writes, byte for byte; a missing frame is
/// named.
#[test]
fn sharded_frames_join_into_the_same_animation() {
    let dir = temp_dir("join");
    let o = render(&dir, "anim.apng", &["--shard", "0/2"], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("join-frames"));
    for shard in ["0/2", "1/2"] {
        ok(&render(&dir, "f-%04d.png", &["--shard", shard], &[]));
    }
    ok(&render(&dir, "whole.apng", &[], &[]));
    let pattern = dir.join("f-%04d.png");
    let joined = dir.join("joined.apng");
    let join = |out: &Path| {
        run_cli(
            &[
                "join-frames",
                pattern.to_str().expect("UTF-8"),
                "--fps",
                "12",
                "-q",
                "-o",
                out.to_str().expect("UTF-8"),
            ],
            &[],
        )
    };
    ok(&join(&joined));
    assert!(
        std::fs::read(&joined).expect("joined")
            == std::fs::read(dir.join("whole.apng")).expect("whole"),
        "the joined APNG differs from the unsharded one"
    );
    std::fs::remove_file(dir.join("f-0003.png")).expect("a frame");
    let o = join(&dir.join("gap.apng"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("frame 3") && stderr.contains("f-0003.png"),
        "{stderr}"
    );
    assert!(!dir.join("gap.apng").exists());
    std::fs::remove_dir_all(dir).ok();
}

/// An -o that is neither a frame pattern nor an animation is refused before any work, with
/// both ways to write a sequence.
#[test]
fn an_unknown_extension_names_the_formats() {
    let dir = temp_dir("unknown-extension");
    let o = render(&dir, "anim.avi", &[], &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("%04d") && stderr.contains(".gif, .apng, .mp4 or .webm"),
        "{stderr}"
    );
    assert_eq!(only_files(&dir), ["spin.toml"]);
    std::fs::remove_dir_all(dir).ok();
}
