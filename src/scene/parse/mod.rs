//! TOML text → validated [`Scene`]. Every rejection carries the location of the offending key
//! or value (pbrt-style: unknown keys are errors, never silently ignored).

use std::ops::Range;

use glam::DVec3;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

mod object;
mod table;

use object::*;
use table::*;

use super::{
    AoSettings, Camera, CsgOp, Direction, Extent3, ImageSize, Length, Lighting, Object, Origin,
    Repeat, SampleCount, Scene, SceneError, Shape, Sun, Transform,
};
use crate::scene::error::{number, shown, vector};
use crate::scene::options::{AoMethod, Axis, Membership, Normalization};

/// Largest accepted image side, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Largest accepted sample count n.
pub const MAX_SAMPLES: u32 = 1024;
/// Deepest accepted nesting of `children`.
pub const MAX_NESTING: usize = 16;
/// Largest accepted ray count of the ray-traced reference.
pub const MAX_RAYS: u32 = 65536;
/// The exact reference's chords a side: at least 8, at most 1024 (1024² chords a point).
pub const MIN_CHORDS: u32 = 8;
pub const MAX_CHORDS: u32 = 1024;
const MAX_REPEAT: u32 = 1024;

type Span = Range<usize>;
type Result<T> = std::result::Result<T, SceneError>;

/// Reads the bytes of a file a scene refers to (a height map, an environment map) by the path
/// written in the scene; the error is a message for the user.
pub type Assets<'a> = &'a dyn Fn(&str) -> std::result::Result<Vec<u8>, String>;

/// Parses and validates a scene that refers to no other file.
pub fn parse(file: &str, text: &str) -> Result<Scene> {
    parse_with_assets(file, text, &|path: &str| {
        Err(format!(
            "this scene reads `{path}`, but it was parsed without access to files"
        ))
    })
}

/// What the parser reports while it bakes height maps from noise, for a progress bar: the
/// whole work first (samples times octaves, over every `noise` table), then the work done,
/// from rayon's threads.
pub trait BakeProgress: Sync {
    fn start(&self, total: u64);
    fn advance(&self, n: u64);
    /// Whether noise is baked at all. A caller that only validates (`sdf-vao check`) says no:
    /// each noise table is checked as ever and stands for a flat map, since what is valid never
    /// depends on the map's values.
    fn bakes(&self) -> bool {
        true
    }
}

/// Validation only: no progress and no bake ([`BakeProgress::bakes`]); the scene it gives has
/// flat maps in place of noise and is not for rendering.
pub struct ValidateOnly;

impl BakeProgress for ValidateOnly {
    fn start(&self, _: u64) {}
    fn advance(&self, _: u64) {}
    fn bakes(&self) -> bool {
        false
    }
}

/// Progress that nobody sees.
pub struct NoProgress;

impl BakeProgress for NoProgress {
    fn start(&self, _: u64) {}
    fn advance(&self, _: u64) {}
}

/// Parses and validates a scene; `assets` supplies the files it names (resolved however the
/// caller likes: next to the scene file on disk, or fetched in a browser).
pub fn parse_with_assets(file: &str, text: &str, assets: Assets) -> Result<Scene> {
    parse_with_progress(file, text, assets, &NoProgress)
}

/// [`parse_with_assets`], telling `progress` of the height maps it bakes.
pub fn parse_with_progress(
    file: &str,
    text: &str,
    assets: Assets,
    progress: &dyn BakeProgress,
) -> Result<Scene> {
    let ctx = Ctx {
        file,
        text,
        assets,
        progress,
    };
    let root = DeTable::parse(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let message = e.message().trim().replace('\n', "; ");
        ctx.err(span, format!("TOML syntax error: {message}"))
    })?;
    progress.start(bake_work(root.get_ref()));
    let root = Table {
        ctx: &ctx,
        map: root.get_ref(),
        span: 0..0,
        what: "the scene file".into(),
    };
    root.check_keys(&["camera", "image", "ao", "lighting", "object"])?;

    let camera = match root.table("camera")? {
        Some(t) => camera(&t)?,
        None => return Err(ctx.err(0..0, "missing table [camera]")),
    };
    let image = match root.table("image")? {
        Some(t) => image(&t)?,
        None => ImageSize {
            width: 320,
            height: 240,
        },
    };
    let mut origin = Origin::default();
    let ao = match root.table("ao")? {
        Some(t) => {
            for (key, value) in t.map.iter() {
                let place = ctx.err(value.span(), "");
                origin.record(format!("ao.{}", key.get_ref()), place);
            }
            ao(&t)?
        }
        None => AoSettings::default(),
    };
    let lighting = match root.table("lighting")? {
        Some(t) => lighting(&t, &camera)?,
        None => Lighting::default(),
    };
    let objects = match root.tables("object")? {
        Some((list, _)) if !list.is_empty() => list
            .iter()
            .map(|t| object(t, 1))
            .collect::<Result<Vec<_>>>()?,
        Some((_, span)) => {
            return Err(ctx.err(
                span,
                "`object` is empty: a scene needs at least one [[object]]",
            ));
        }
        None => return Err(ctx.err(0..0, "the scene has no [[object]]")),
    };
    Ok(Scene {
        camera,
        image,
        ao,
        lighting,
        objects,
        origin,
    })
}

struct Ctx<'s> {
    file: &'s str,
    text: &'s str,
    assets: Assets<'s>,
    progress: &'s dyn BakeProgress,
}

/// The work of baking every `noise` table under `table` ([`HeightMap::fbm_work`]), with the
/// defaults where a value is missing and the validator's clamps; the validator rejects the
/// rest later.
///
/// [`HeightMap::fbm_work`]: crate::heightmap::HeightMap::fbm_work
fn bake_work(table: &DeTable<'_>) -> u64 {
    fn value_work(key: &str, v: &DeValue<'_>) -> u64 {
        match v {
            DeValue::Table(t) if key == "noise" => {
                let d = crate::heightmap::Fbm::default();
                let int = |k: &str, lo: f64, hi: f64, default: u32| {
                    t.get(k)
                        .and_then(|v| number_of(v.get_ref()))
                        .map_or(default, |x| x.clamp(lo, hi) as u32)
                };
                let fbm = crate::heightmap::Fbm {
                    octaves: int("octaves", 1.0, 12.0, d.octaves),
                    resolution: int(
                        "resolution",
                        2.0,
                        crate::heightmap::MAX_SIDE as f64,
                        d.resolution,
                    ),
                    ..d
                };
                crate::heightmap::HeightMap::fbm_work(&fbm)
            }
            DeValue::Table(t) => bake_work(t),
            DeValue::Array(items) => items.iter().map(|i| value_work("", i.get_ref())).sum(),
            _ => 0,
        }
    }
    table
        .iter()
        .map(|(k, v)| value_work(k.get_ref(), v.get_ref()))
        .sum()
}

impl Ctx<'_> {
    fn err(&self, span: Span, message: impl Into<String>) -> SceneError {
        SceneError::at(self.file, self.text, span, message)
    }
}

fn camera(t: &Table) -> Result<Camera> {
    t.check_keys(&["position", "look_at", "up", "fov_y"])?;
    let position = t.req("position", t.point("position")?)?;
    let (look_at, look_span) = t.req("look_at", t.vec3("look_at")?)?;
    let up = t.direction("up")?.unwrap_or(Direction::Y);
    let fov_y = match t.number("fov_y")? {
        Some((f, span)) if f <= 0.0 || f >= 180.0 => {
            return Err(t.err(
                span,
                format!("`fov_y` = {f} is out of range: it must be in (0, 180) degrees"),
            ));
        }
        Some((f, _)) => f,
        None => 45.0,
    };
    let view = look_at - position;
    if view.length() < 1e-9 * (1.0 + position.length()) {
        return Err(t.err(look_span, "`look_at` must differ from `position`"));
    }
    if view.normalize().cross(up.get()).length() < 1e-6 {
        return Err(t.err(
            look_span,
            "the view direction is parallel to `up`: set `up` to another direction",
        ));
    }
    Ok(Camera {
        position,
        look_at,
        up,
        fov_y,
    })
}

fn image(t: &Table) -> Result<ImageSize> {
    t.check_keys(&["width", "height"])?;
    let width = t.req("width", t.u32_in("width", 1, MAX_IMAGE_SIDE)?)?;
    let height = t.req("height", t.u32_in("height", 1, MAX_IMAGE_SIDE)?)?;
    Ok(ImageSize { width, height })
}

fn ao(t: &Table) -> Result<AoSettings> {
    if let Some(span) = t.key_span("interleave") {
        return Err(t.err(
            span,
            "`interleave` is now two keys: the paper's interleaved sampling is `decorrelation = \"tile4\"` with `denoise = \"box4\"`",
        ));
    }
    t.check_keys(&[
        "method",
        "radius",
        "samples",
        "membership",
        "tau",
        "normalization",
        "axis",
        "decorrelation",
        "denoise",
        "accumulate",
        "rays",
        "chords",
        "seed",
        "newton_steps",
        "derivative",
        "sample_set",
        "relief_occlusion",
        "pipes",
        "pipe_model",
        "pipe_steps",
        "target_error",
    ])?;
    let d = AoSettings::default();
    let methods = AoMethod::ALL.map(AoMethod::name);
    let method = t
        .choice("method", &methods)?
        .map_or(d.method, |i| AoMethod::ALL[i]);
    let tau = t.positive("tau")?;
    let membership = match t.choice("membership", &Membership::NAMES)? {
        None => d.membership,
        Some(0) => Membership::Step,
        Some(1) => Membership::Linear,
        Some(2) => Membership::Sqrt,
        Some(3) => Membership::Cubic,
        Some(_) => Membership::Exponential {
            tau: tau.map_or(1.0, Length::get),
        },
    };
    if tau.is_some() && !matches!(membership, Membership::Exponential { .. }) {
        let span = t.key_span("tau").unwrap_or(0..0);
        return Err(t.err(span, "`tau` is only used with membership = \"exponential\""));
    }
    let settings = AoSettings {
        method,
        radius: t.positive("radius")?.unwrap_or(d.radius),
        samples: match t.u32_in("samples", 1, MAX_SAMPLES)? {
            None => d.samples,
            Some(n) => SampleCount::new(n).map_err(|m| {
                t.err(
                    t.key_span("samples").unwrap_or(0..0),
                    format!("`samples` = {m}"),
                )
            })?,
        },
        membership,
        normalization: match t.choice("normalization", &Normalization::NAMES)? {
            None => d.normalization,
            Some(0) => Normalization::Wis,
            Some(_) => Normalization::Analytic,
        },
        axis: match t.choice("axis", &Axis::NAMES)? {
            None => d.axis,
            Some(0) => Axis::View,
            Some(1) => Axis::Normal,
            Some(_) => Axis::Up,
        },
        decorrelation: t
            .choice(
                "decorrelation",
                &crate::scene::options::Decorrelation::NAMES,
            )?
            .map(|i| crate::scene::options::Decorrelation::ALL[i])
            .or(d.decorrelation),
        denoise: t
            .choice("denoise", &crate::scene::options::Denoise::NAMES)?
            .map(|i| crate::scene::options::Denoise::ALL[i]),
        accumulate: t
            .u32_in("accumulate", 1, crate::scene::options::MAX_ACCUMULATE)?
            .unwrap_or(d.accumulate),
        frame_index: 0,
        rays: t.u32_in("rays", 1, MAX_RAYS)?.unwrap_or(d.rays),
        chords: t
            .u32_in("chords", MIN_CHORDS, MAX_CHORDS)?
            .unwrap_or(d.chords),
        seed: t
            .integer("seed", 0, u32::MAX as u64)?
            .map_or(d.seed, |(s, _)| s),
        newton_steps: t
            .u32_in("newton_steps", 0, crate::scene::options::MAX_NEWTON_STEPS)?
            .unwrap_or(d.newton_steps),
        derivative: match t.choice("derivative", &crate::scene::options::Derivative::NAMES)? {
            None => d.derivative,
            Some(0) => crate::scene::options::Derivative::Central,
            Some(1) => crate::scene::options::Derivative::Forward,
            Some(_) => crate::scene::options::Derivative::Analytic,
        },
        sample_set: t
            .choice("sample_set", &crate::scene::options::SampleSetKind::NAMES)?
            .map(|i| crate::scene::options::SampleSetKind::ALL[i])
            .or(d.sample_set),
        relief_occlusion: t.bool("relief_occlusion")?.unwrap_or(d.relief_occlusion),
        free_length: t
            .choice("pipes", &crate::scene::options::FreeLength::NAMES)?
            .map_or(d.free_length, |i| crate::scene::options::FreeLength::ALL[i]),
        pipe_model: t
            .choice("pipe_model", &crate::scene::options::PipeModel::NAMES)?
            .map_or(d.pipe_model, |i| crate::scene::options::PipeModel::ALL[i]),
        pipe_steps: t.u32_in("pipe_steps", 0, crate::scene::options::MAX_PIPE_MARCH)?,
        target_error: match t.number("target_error")? {
            None => None,
            Some((e, span)) => Some(
                crate::scene::check_target_error(e)
                    .map_err(|m| t.err(span, format!("`target_error` = {m}")))?,
            ),
        },
        debug_pipes: false,
    };
    if let Err(message) = settings.check_pipe_steps() {
        let span = t.key_span("pipe_steps").unwrap_or(0..0);
        return Err(t.err(span, message));
    }
    if let Err(message) = settings.check_accumulate() {
        let span = t.key_span("accumulate").unwrap_or(0..0);
        return Err(t.err(span, message));
    }
    Ok(settings)
}

fn lighting(t: &Table, camera: &Camera) -> Result<Lighting> {
    t.check_keys(&[
        "preset",
        "sky",
        "sun",
        "environment",
        "environment_intensity",
        "bent_normal",
    ])?;
    let preset = t
        .choice("preset", &crate::scene::LightingPreset::NAMES)?
        .map(|i| crate::scene::LightingPreset::ALL[i]);
    let intensity = t.positive("environment_intensity")?.map(|i| i.get() as f32);
    let environment = match t.string("environment")? {
        None => {
            if let Some(span) = t.key_span("environment_intensity") {
                return Err(t.err(span, "`environment_intensity` needs an `environment`"));
            }
            None
        }
        Some((path, span)) => {
            let bytes = (t.ctx.assets)(path)
                .map_err(|e| t.err(span.clone(), format!("cannot read `{}`: {e}", shown(path))))?;
            let env = crate::environment::Environment::decode(&bytes)
                .map_err(|e| t.err(span, format!("`{}`: {e}", shown(path))))?;
            Some(match intensity {
                Some(k) => env.scaled(k),
                None => env,
            })
        }
    };
    let bent_normal = t.bool("bent_normal")?.unwrap_or(false);
    if bent_normal && environment.is_none() {
        let span = t.key_span("bent_normal").unwrap_or(t.span.clone());
        return Err(t.err(
            span,
            "`bent_normal` lights by the environment's irradiance: it needs an `environment`",
        ));
    }
    let sun = match t.table("sun")? {
        None => preset.map(|p| p.key(camera)),
        Some(s) => {
            s.check_keys(&["direction", "color", "angle"])?;
            let angle = match s.number("angle")? {
                None => 0.0,
                Some((a, _)) if (0.0..=crate::scene::MAX_SUN_ANGLE).contains(&a) => a,
                Some((a, span)) => {
                    return Err(s.err(
                        span,
                        format!(
                            "`angle` is the sun's angular diameter in degrees, in [0, {}]; \
                             found {}",
                            crate::scene::MAX_SUN_ANGLE,
                            crate::scene::error::number(a)
                        ),
                    ));
                }
            };
            Some(Sun {
                direction: s.req("direction", s.direction("direction")?)?,
                color: s.color("color", 1e4)?.unwrap_or([1.0; 3]),
                angle,
            })
        }
    };
    Ok(Lighting {
        sky: t
            .color("sky", 1e4)?
            .unwrap_or(preset.map_or([1.0; 3], |p| p.fill())),
        sun,
        environment,
        bent_normal,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bake's progress: its total is every noise table's samples times octaves (here
    /// 33² · 3 and the defaults' 257² · 5, written out from the table below), and the work
    /// reported done adds up to it.
    #[test]
    fn baking_reports_its_whole_work_and_then_all_of_it() {
        use std::sync::atomic::{AtomicU64, Ordering};
        struct Count(AtomicU64, AtomicU64);
        impl BakeProgress for Count {
            fn start(&self, total: u64) {
                self.0.store(total, Ordering::Relaxed);
            }
            fn advance(&self, n: u64) {
                self.1.fetch_add(n, Ordering::Relaxed);
            }
        }
        let text = "[camera]\nposition = [0.0, 2.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[[object]]\ntype = \"heightfield\"\nsize = [4.0, 4.0]\nheight = 1.0\nnoise = { octaves = 3, resolution = 33 }\n\n[[object]]\ntype = \"sphere\"\nradius = 0.5\ndisplace = { noise = {}, amplitude = 0.05, tile = 1.0 }\n";
        let count = Count(AtomicU64::new(0), AtomicU64::new(0));
        let none = |_: &str| -> std::result::Result<Vec<u8>, String> { Err("no files".into()) };
        parse_with_progress("bake.toml", text, &none, &count).expect("parses");
        let want = 33 * 33 * 3 + 257 * 257 * 5;
        assert_eq!(count.0.load(Ordering::Relaxed), want);
        assert_eq!(count.1.load(Ordering::Relaxed), want);
    }

    /// Validation without the bake: a 4096² noise map of 12 octaves is not baked (no work is
    /// reported done), the scene still parses, and an error inside a noise table is still
    /// found and located.
    #[test]
    fn validation_checks_noise_without_baking_it() {
        use std::sync::atomic::{AtomicU64, Ordering};
        struct Checking(AtomicU64);
        impl BakeProgress for Checking {
            fn start(&self, _: u64) {}
            fn advance(&self, n: u64) {
                self.0.fetch_add(n, Ordering::Relaxed);
            }
            fn bakes(&self) -> bool {
                false
            }
        }
        let scene = |noise: &str| {
            format!(
                "[camera]\nposition = [0.0, 2.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[[object]]\ntype = \"heightfield\"\nsize = [4.0, 4.0]\nheight = 1.0\nnoise = {{ {noise} }}\n"
            )
        };
        let none = |_: &str| -> std::result::Result<Vec<u8>, String> { Err("no files".into()) };
        let checking = Checking(AtomicU64::new(0));
        let big = scene("octaves = 12, resolution = 4096");
        parse_with_progress("check.toml", &big, &none, &checking).expect("parses");
        assert_eq!(checking.0.load(Ordering::Relaxed), 0, "nothing baked");
        let bad = scene("octaves = 12, resolution = 4096, gain = 2.0");
        let e = parse_with_progress("check.toml", &bad, &none, &checking)
            .expect_err("gain past 1")
            .to_string();
        assert!(e.starts_with("check.toml:9:44:"), "{e}");
        assert!(e.contains("must not exceed 1"), "{e}");
    }

    /// The scene keeps where its `[ao]` keys were written: a refusal after parsing is located
    /// like a parse error. The same settings on other lines are still the same scene.
    #[test]
    fn ao_keys_keep_their_location() {
        let text = "[camera]\nposition = [0.0, 2.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[ao]\nmethod = \"exact\"\nchords = 64\n\n[[object]]\ntype = \"sphere\"\nradius = 0.5\n";
        let scene = parse("a.toml", text).expect("parses");
        let e = scene
            .origin
            .locate("ao.chords", "too many")
            .expect("written");
        assert_eq!((e.line, e.column, e.caret_len), (7, 10, 2));
        assert_eq!(e.to_string().lines().next(), Some("a.toml:7:10: too many"));
        assert!(
            scene.origin.locate("ao.radius", "x").is_none(),
            "not written"
        );
        let moved = parse("b.toml", &text.replace("[ao]", "\n\n[ao]")).expect("parses");
        assert_eq!(moved, scene);
        assert_eq!(
            format!("{moved:?}"),
            format!("{scene:?}"),
            "the cache key's text"
        );
        assert_eq!(
            moved.origin.locate("ao.chords", "x").map(|e| e.line),
            Some(9)
        );
        // Each object keeps the place of its `type`, moved with it.
        let at = |s: &Scene| s.objects[0].place.locate("x").map(|e| (e.line, e.column));
        assert_eq!((at(&scene), at(&moved)), (Some((10, 8)), Some((12, 8))));
        assert!(
            Object::plain(Shape::Plane {
                normal: Direction::Y,
                offset: 0.0
            })
            .place
            .locate("x")
            .is_none()
        );
    }

    /// `preset = "studio"`: a camera on +z looking at the origin gets its key from the upper
    /// left on its own side (40° up: y = sin 40°; 45° round: x = -z) and the cool fill as sky;
    /// a `sky` or `sun` the file gives wins over the preset's.
    #[test]
    fn the_studio_preset_lights_from_the_cameras_left_shoulder() {
        let with = |lighting: &str| {
            parse(
                "p.toml",
                &format!("[camera]\nposition = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[lighting]\n{lighting}\n\n[[object]]\ntype = \"sphere\"\nradius = 0.5\n"),
            )
            .expect("parses")
            .lighting
        };
        let studio = with("preset = \"studio\"");
        let sun = studio.sun.expect("a key light");
        let d = sun.direction.get();
        assert!((d.y - 40f64.to_radians().sin()).abs() < 1e-12, "{d}");
        assert!(d.x < 0.0 && (d.x + d.z).abs() < 1e-12, "{d}");
        assert!(sun.angle > 0.0 && studio.sky != [1.0; 3]);
        let own = with(
            "preset = \"studio\"\nsky = [1.0, 0.0, 0.0]\nsun = { direction = [0.0, 1.0, 0.0] }",
        );
        assert_eq!(own.sky, [1.0, 0.0, 0.0]);
        assert_eq!(own.sun.map(|s| s.direction.get()), Some(DVec3::Y));
        let e = parse("p.toml", "[camera]\nposition = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n[lighting]\npreset = \"stuido\"\n[[object]]\ntype = \"sphere\"\nradius = 0.5\n")
            .expect_err("a misspelt preset");
        assert!(e.to_string().contains("studio"), "{e}");
    }

    const CORE: &str = r#"
[camera]
position = [0.0, 1.5, 4.0]
look_at = [0.0, 0.5, 0.0]
fov_y = 45.0

[image]
width = 320
height = 240

[ao]
method = "volumetric"
radius = 1.0
samples = 8

[[object]]
type = "plane"
normal = [0.0, 1.0, 0.0]
offset = 0.0

[[object]]
type = "sphere"
center = [0.0, 0.5, 0.0]
radius = 0.5

[[object]]
type = "box"
center = [1.5, 0.5, 0.0]
half_extents = [0.5, 0.5, 0.5]
"#;

    #[test]
    fn core_example_parses() {
        let s = parse("core.toml", CORE).expect("valid");
        assert_eq!(s.objects.len(), 3);
        assert_eq!(
            s.image,
            ImageSize {
                width: 320,
                height: 240
            }
        );
        assert_eq!(s.ao.samples.get(), 8);
        assert!(matches!(s.objects[1].shape, Shape::Sphere { radius, .. } if radius.get() == 0.5));
    }

    #[test]
    fn unknown_key_points_at_the_key() {
        let text = CORE.replace("radius = 0.5", "radus = 0.5");
        let e = parse("s.toml", &text).unwrap_err();
        assert!(e.message.contains("did you mean `radius`"), "{e}");
        assert_eq!(e.line_text, "radus = 0.5");
        assert_eq!(e.column, 1);
    }

    #[test]
    fn integers_in_every_radix_and_with_underscores() {
        assert_eq!(parse_integer("1_024"), Some(1024));
        assert_eq!(parse_integer("0x10"), Some(16));
        assert_eq!(parse_integer("-0b11"), Some(-3));
        assert_eq!(parse_integer("+7"), Some(7));
    }
}
