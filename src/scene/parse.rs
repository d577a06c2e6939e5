//! TOML text → validated [`Scene`]. Every rejection carries the location of the offending key
//! or value (pbrt-style: unknown keys are errors, never silently ignored).

use std::ops::Range;

use glam::DVec3;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::{
    AoSettings, Camera, CsgOp, Direction, Extent3, ImageSize, Length, Lighting, Object, Repeat,
    SampleCount, Scene, SceneError, Shape, Sun, Transform,
};
use crate::scene::options::{AoMethod, Axis, Membership, Normalization};

/// Largest accepted image side, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Largest accepted sample count n.
pub const MAX_SAMPLES: u32 = 1024;
/// Deepest accepted nesting of `children`.
pub const MAX_NESTING: usize = 16;
/// Largest accepted ray count of the ray-traced reference.
pub const MAX_RAYS: u32 = 65536;
const MAX_CHORDS: u32 = 1024;
const MAX_REPEAT: u32 = 1024;

type Span = Range<usize>;
type Result<T> = std::result::Result<T, SceneError>;

/// Parses and validates a scene. `file` names the source in error messages; nothing is read
/// from the file system.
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

/// Parses and validates a scene; `assets` supplies the files it names (resolved however the
/// caller likes: next to the scene file on disk, or fetched in a browser).
pub fn parse_with_assets(file: &str, text: &str, assets: Assets) -> Result<Scene> {
    let ctx = Ctx { file, text, assets };
    let root = DeTable::parse(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let message = e.message().trim().replace('\n', "; ");
        ctx.err(span, format!("TOML syntax error: {message}"))
    })?;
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
    let ao = match root.table("ao")? {
        Some(t) => ao(&t)?,
        None => AoSettings::default(),
    };
    let lighting = match root.table("lighting")? {
        Some(t) => lighting(&t)?,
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
    })
}

struct Ctx<'s> {
    file: &'s str,
    text: &'s str,
    assets: Assets<'s>,
}

impl Ctx<'_> {
    fn err(&self, span: Span, message: impl Into<String>) -> SceneError {
        SceneError::at(self.file, self.text, span, message)
    }
}

/// A TOML table being read, with what it is called in messages.
struct Table<'a, 'i> {
    ctx: &'a Ctx<'a>,
    map: &'a DeTable<'i>,
    /// Where a "missing key" error points: the table's header or inline braces.
    span: Span,
    what: String,
}

impl<'a, 'i> Table<'a, 'i> {
    fn err(&self, span: Span, message: impl Into<String>) -> SceneError {
        self.ctx.err(span, message)
    }

    /// Rejects keys outside `allowed`, suggesting the nearest allowed one.
    fn check_keys(&self, allowed: &[&str]) -> Result<()> {
        for (key, _) in self.map.iter() {
            let name: &str = key.get_ref();
            if !allowed.contains(&name) {
                let mut msg = format!("unknown key `{name}` in {}", self.what);
                if let Some(best) = did_you_mean(name, allowed) {
                    msg.push_str(&format!("; did you mean `{best}`?"));
                } else {
                    msg.push_str(&format!("; expected one of: {}", allowed.join(", ")));
                }
                return Err(self.err(key.span(), msg));
            }
        }
        Ok(())
    }

    fn get(&self, key: &str) -> Option<&'a Spanned<DeValue<'i>>> {
        self.map.get(key)
    }

    fn missing(&self, key: &str) -> SceneError {
        self.err(
            self.span.clone(),
            format!("missing key `{key}` in {}", self.what),
        )
    }

    fn wrong_type(&self, key: &str, v: &Spanned<DeValue<'_>>, expected: &str) -> SceneError {
        self.err(
            v.span(),
            format!(
                "`{key}` must be {expected}, found {}",
                v.get_ref().type_str()
            ),
        )
    }

    fn number(&self, key: &str) -> Result<Option<(f64, Span)>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let x = number_of(v.get_ref()).ok_or_else(|| self.wrong_type(key, v, "a number"))?;
        if !x.is_finite() {
            return Err(self.err(v.span(), format!("`{key}` must be finite, found {x}")));
        }
        if x.abs() > super::MAX_MAGNITUDE {
            return Err(self.err(v.span(), too_large(key, x)));
        }
        Ok(Some((x, v.span())))
    }

    fn finite(&self, key: &str) -> Result<Option<f64>> {
        Ok(self.number(key)?.map(|(x, _)| x))
    }

    fn positive(&self, key: &str) -> Result<Option<Length>> {
        match self.number(key)? {
            None => Ok(None),
            Some((x, span)) if x <= 0.0 => {
                Err(self.err(span, format!("`{key}` must be greater than 0, found {x}")))
            }
            Some((x, span)) => Length::new(x)
                .map(Some)
                .map_err(|m| self.err(span, format!("`{key}` {m}"))),
        }
    }

    fn req<T>(&self, key: &str, v: Option<T>) -> Result<T> {
        v.ok_or_else(|| self.missing(key))
    }

    fn integer(&self, key: &str, lo: u64, hi: u64) -> Result<Option<(u64, Span)>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let DeValue::Integer(i) = v.get_ref() else {
            return Err(self.wrong_type(key, v, "an integer"));
        };
        let n = parse_integer(&i.to_string());
        match n {
            Some(n) if n >= lo as i128 && n <= hi as i128 => Ok(Some((n as u64, v.span()))),
            _ => Err(self.err(
                v.span(),
                format!("`{key}` = {i} is out of range: it must be in {lo}..={hi}"),
            )),
        }
    }

    fn u32_in(&self, key: &str, lo: u32, hi: u32) -> Result<Option<u32>> {
        Ok(self
            .integer(key, lo as u64, hi as u64)?
            .map(|(n, _)| n as u32))
    }

    fn bool(&self, key: &str) -> Result<Option<bool>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::Boolean(b) => Ok(Some(*b)),
                _ => Err(self.wrong_type(key, v, "true or false")),
            },
        }
    }

    fn array_of_numbers(&self, key: &str, len: usize) -> Result<Option<(Vec<f64>, Span)>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let expected = format!("an array of {len} numbers");
        let DeValue::Array(items) = v.get_ref() else {
            return Err(self.wrong_type(key, v, &expected));
        };
        if items.len() != len {
            return Err(self.err(
                v.span(),
                format!("`{key}` must be {expected}, found {} elements", items.len()),
            ));
        }
        let mut out = Vec::with_capacity(len);
        for item in items {
            let x = number_of(item.get_ref()).ok_or_else(|| {
                self.err(
                    item.span(),
                    format!(
                        "`{key}` must be {expected}, found an element of type {}",
                        item.get_ref().type_str()
                    ),
                )
            })?;
            if !x.is_finite() {
                return Err(self.err(item.span(), format!("`{key}` must be finite, found {x}")));
            }
            if x.abs() > super::MAX_MAGNITUDE {
                return Err(self.err(item.span(), too_large(key, x)));
            }
            out.push(x);
        }
        Ok(Some((out, v.span())))
    }

    fn vec3(&self, key: &str) -> Result<Option<(DVec3, Span)>> {
        Ok(self
            .array_of_numbers(key, 3)?
            .map(|(v, span)| (DVec3::new(v[0], v[1], v[2]), span)))
    }

    fn point(&self, key: &str) -> Result<Option<DVec3>> {
        Ok(self.vec3(key)?.map(|(v, _)| v))
    }

    /// A non-zero vector, normalised.
    fn direction(&self, key: &str) -> Result<Option<Direction>> {
        match self.vec3(key)? {
            None => Ok(None),
            Some((v, span)) => Direction::new(v)
                .map(Some)
                .map_err(|m| self.err(span, format!("`{key}` {m}"))),
        }
    }

    fn positive_vec3(&self, key: &str) -> Result<Option<Extent3>> {
        match self.vec3(key)? {
            None => Ok(None),
            Some((v, span)) => Extent3::new(v).map(Some).map_err(|_| {
                self.err(
                    span,
                    format!("every component of `{key}` must be greater than 0, found {v}"),
                )
            }),
        }
    }

    /// A colour with components in `[0, max]`.
    fn color(&self, key: &str, max: f64) -> Result<Option<[f32; 3]>> {
        match self.vec3(key)? {
            None => Ok(None),
            Some((v, span)) => {
                if v.min_element() < 0.0 || v.max_element() > max {
                    return Err(self.err(
                        span,
                        format!("every component of `{key}` must be in [0, {max}], found {v}"),
                    ));
                }
                Ok(Some([v.x as f32, v.y as f32, v.z as f32]))
            }
        }
    }

    fn string(&self, key: &str) -> Result<Option<(&'a str, Span)>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::String(s) => Ok(Some((s.as_ref(), v.span()))),
                _ => Err(self.wrong_type(key, v, "a string")),
            },
        }
    }

    /// One of `names`, by index.
    fn choice(&self, key: &str, names: &[&str]) -> Result<Option<usize>> {
        let Some((s, span)) = self.string(key)? else {
            return Ok(None);
        };
        if let Some(i) = names.iter().position(|n| *n == s) {
            return Ok(Some(i));
        }
        let mut msg = format!("unknown {key} \"{s}\"");
        match did_you_mean(s, names) {
            Some(best) => msg.push_str(&format!("; did you mean \"{best}\"?")),
            None => msg.push_str(&format!("; expected one of: {}", names.join(", "))),
        }
        Err(self.err(span, msg))
    }

    fn table(&self, key: &str) -> Result<Option<Table<'a, 'i>>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let DeValue::Table(map) = v.get_ref() else {
            return Err(self.wrong_type(key, v, "a table"));
        };
        Ok(Some(Table {
            ctx: self.ctx,
            map,
            span: self.key_span(key).unwrap_or_else(|| v.span()),
            what: format!("[{key}]"),
        }))
    }

    /// An array of tables (`[[key]]` or `key = [{...}, ...]`), and the array's span.
    fn tables(&self, key: &str) -> Result<Option<(Vec<Table<'a, 'i>>, Span)>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let DeValue::Array(items) = v.get_ref() else {
            return Err(self.wrong_type(key, v, "an array of tables"));
        };
        let mut out = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let DeValue::Table(map) = item.get_ref() else {
                return Err(self.err(
                    item.span(),
                    format!(
                        "every element of `{key}` must be a table, found {}",
                        item.get_ref().type_str()
                    ),
                ));
            };
            out.push(Table {
                ctx: self.ctx,
                map,
                span: item.span(),
                what: format!("{key} #{}", i + 1),
            });
        }
        Ok(Some((out, self.key_span(key).unwrap_or_else(|| v.span()))))
    }

    fn key_span(&self, key: &str) -> Option<Span> {
        self.map
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == key)
            .map(|(k, _)| k.span())
    }
}

fn too_large(key: &str, x: f64) -> String {
    format!(
        "`{key}` = {x:e} is out of range: magnitudes above {:e} do not fit the renderer's f32",
        super::MAX_MAGNITUDE
    )
}

fn number_of(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => Some(f.to_string().replace('_', "").parse().unwrap_or(f64::NAN)),
        DeValue::Integer(i) => parse_integer(&i.to_string()).map(|n| n as f64),
        _ => None,
    }
}

fn parse_integer(s: &str) -> Option<i128> {
    let s = s.replace('_', "");
    let (neg, digits) = match s.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, s.strip_prefix('+').unwrap_or(&s)),
    };
    let (radix, digits) = match digits.get(..2) {
        Some("0x") => (16, &digits[2..]),
        Some("0o") => (8, &digits[2..]),
        Some("0b") => (2, &digits[2..]),
        _ => (10, digits),
    };
    let n = i128::from_str_radix(digits, radix).ok()?;
    Some(if neg { -n } else { n })
}

fn did_you_mean<'n>(word: &str, names: &[&'n str]) -> Option<&'n str> {
    names
        .iter()
        .map(|n| (strsim::damerau_levenshtein(word, n), *n))
        .filter(|(d, n)| *d <= 2.max(n.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| n)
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
    t.check_keys(&[
        "method",
        "radius",
        "samples",
        "membership",
        "tau",
        "normalization",
        "axis",
        "interleave",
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
        interleave: t.bool("interleave")?.unwrap_or(d.interleave),
        rays: t.u32_in("rays", 1, MAX_RAYS)?.unwrap_or(d.rays),
        chords: t.u32_in("chords", 8, MAX_CHORDS)?.unwrap_or(d.chords),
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
            .map_or(d.sample_set, |i| {
                crate::scene::options::SampleSetKind::ALL[i]
            }),
        relief_occlusion: t.bool("relief_occlusion")?.unwrap_or(d.relief_occlusion),
        pipes: t
            .choice("pipes", &crate::scene::options::PipeDefinition::NAMES)?
            .map_or(d.pipes, |i| crate::scene::options::PipeDefinition::ALL[i]),
        pipe_model: t
            .choice("pipe_model", &crate::scene::options::PipeModel::NAMES)?
            .map_or(d.pipe_model, |i| crate::scene::options::PipeModel::ALL[i]),
        pipe_steps: t.u32_in("pipe_steps", 0, crate::scene::options::MAX_PIPE_MARCH)?,
        target_error: match t.number("target_error")? {
            None => None,
            Some((e, _)) if e > 0.0 && e < 1.0 => Some(e),
            Some((e, span)) => {
                return Err(t.err(
                    span,
                    format!("`target_error` = {e} must lie strictly between 0 and 1"),
                ));
            }
        },
        debug_pipes: false,
    };
    if let Err(message) = settings.check_pipe_steps() {
        let span = t.key_span("pipe_steps").unwrap_or(0..0);
        return Err(t.err(span, message));
    }
    Ok(settings)
}

fn lighting(t: &Table) -> Result<Lighting> {
    t.check_keys(&[
        "sky",
        "sun",
        "environment",
        "environment_intensity",
        "bent_normal",
    ])?;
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
                .map_err(|e| t.err(span.clone(), format!("cannot read `{path}`: {e}")))?;
            let env = crate::environment::Environment::decode(&bytes)
                .map_err(|e| t.err(span, format!("`{path}`: {e}")))?;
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
        None => None,
        Some(s) => {
            s.check_keys(&["direction", "color"])?;
            Some(Sun {
                direction: s.req("direction", s.direction("direction")?)?,
                color: s.color("color", 1e4)?.unwrap_or([1.0; 3]),
            })
        }
    };
    Ok(Lighting {
        sky: t.color("sky", 1e4)?.unwrap_or([1.0; 3]),
        sun,
        environment,
        bent_normal,
    })
}

const COMMON_KEYS: [&str; 11] = [
    "type",
    "albedo",
    "translate",
    "rotate",
    "scale",
    "round",
    "shell",
    "repeat",
    "displace",
    "spin",
    "oscillate",
];

const TYPES: [&str; 12] = [
    "plane",
    "sphere",
    "box",
    "round_box",
    "torus",
    "capsule",
    "cylinder",
    "cone",
    "union",
    "intersection",
    "difference",
    "heightfield",
];

fn object(t: &Table, depth: usize) -> Result<Object> {
    let Some((kind, kind_span)) = t.string("type")? else {
        return Err(t.missing("type"));
    };
    let Some(kind_index) = TYPES.iter().position(|n| *n == kind) else {
        let mut msg = format!("unknown object type \"{kind}\"");
        match did_you_mean(kind, &TYPES) {
            Some(best) => msg.push_str(&format!("; did you mean \"{best}\"?")),
            None => msg.push_str(&format!("; expected one of: {}", TYPES.join(", "))),
        }
        return Err(t.err(kind_span, msg));
    };
    let kind = TYPES[kind_index];
    let specific: &[&str] = match kind {
        "plane" => &["normal", "offset"],
        "sphere" => &["center", "radius"],
        "box" => &["center", "half_extents"],
        "round_box" => &["center", "half_extents", "radius"],
        "torus" => &["center", "major_radius", "minor_radius"],
        "capsule" => &["a", "b", "radius"],
        "cylinder" => &["center", "radius", "height"],
        "cone" => &["center", "height", "radius_bottom", "radius_top"],
        "heightfield" => &["size", "height", "depth", "image", "noise"],
        _ => &["children", "k"],
    };
    let allowed: Vec<&str> = COMMON_KEYS.iter().chain(specific).copied().collect();
    let t = Table {
        ctx: t.ctx,
        map: t.map,
        span: t.span.clone(),
        what: format!("{} ({kind})", t.what),
    };
    t.check_keys(&allowed)?;

    let center = || -> Result<DVec3> { Ok(t.point("center")?.unwrap_or(DVec3::ZERO)) };
    let shape = match kind {
        "plane" => Shape::Plane {
            normal: t.req("normal", t.direction("normal")?)?,
            offset: t.finite("offset")?.unwrap_or(0.0),
        },
        "sphere" => Shape::Sphere {
            center: center()?,
            radius: t.req("radius", t.positive("radius")?)?,
        },
        "box" => Shape::Box {
            center: center()?,
            half_extents: t.req("half_extents", t.positive_vec3("half_extents")?)?,
        },
        "round_box" => {
            let half_extents = t.req("half_extents", t.positive_vec3("half_extents")?)?;
            let radius = t.req("radius", t.positive("radius")?)?;
            if radius.get() > half_extents.get().min_element() {
                let span = t.key_span("radius").unwrap_or(t.span.clone());
                return Err(t.err(
                    span,
                    format!(
                        "`radius` = {radius} must not exceed the smallest half extent {}",
                        half_extents.get().min_element()
                    ),
                ));
            }
            Shape::RoundBox {
                center: center()?,
                half_extents,
                radius,
            }
        }
        "torus" => {
            let major = t.req("major_radius", t.positive("major_radius")?)?;
            let minor = t.req("minor_radius", t.positive("minor_radius")?)?;
            if minor > major {
                let span = t.key_span("minor_radius").unwrap_or(t.span.clone());
                return Err(t.err(
                    span,
                    format!("`minor_radius` = {minor} must not exceed `major_radius` = {major}"),
                ));
            }
            Shape::Torus {
                center: center()?,
                major_radius: major,
                minor_radius: minor,
            }
        }
        "capsule" => {
            let a = t.req("a", t.point("a")?)?;
            let (b, b_span) = t.req("b", t.vec3("b")?)?;
            if (a - b).length() <= 1e-6 * a.length().max(b.length()).max(1.0) {
                return Err(t.err(b_span, "capsule end `b` must differ from `a` (by more than 1e-6 of their size, so that f32 tells them apart)"));
            }
            Shape::Capsule {
                a,
                b,
                radius: t.req("radius", t.positive("radius")?)?,
            }
        }
        "cylinder" => Shape::Cylinder {
            center: center()?,
            radius: t.req("radius", t.positive("radius")?)?,
            height: t.req("height", t.positive("height")?)?,
        },
        "cone" => {
            let height = t.req("height", t.positive("height")?)?;
            let radius = |key: &str| -> Result<f64> {
                match t.number(key)? {
                    Some((r, span)) if r < 0.0 => {
                        Err(t.err(span, format!("`{key}` must not be negative, found {r}")))
                    }
                    Some((r, _)) => Ok(r),
                    None => Ok(0.0),
                }
            };
            let radius_bottom = radius("radius_bottom")?;
            let radius_top = radius("radius_top")?;
            if radius_bottom == 0.0 && radius_top == 0.0 {
                return Err(t.err(
                    t.span.clone(),
                    "a cone needs `radius_bottom` or `radius_top` greater than 0",
                ));
            }
            Shape::Cone {
                center: center()?,
                height,
                radius_bottom,
                radius_top,
            }
        }
        "heightfield" => Shape::Heightfield(heightfield(&t)?),
        _ => {
            let op = match kind {
                "union" => CsgOp::Union,
                "intersection" => CsgOp::Intersection,
                _ => CsgOp::Difference,
            };
            let Some((children, children_span)) = t.tables("children")? else {
                return Err(t.missing("children"));
            };
            if depth >= MAX_NESTING {
                return Err(t.err(
                    children_span,
                    format!("objects are nested too deeply: at most {MAX_NESTING} levels"),
                ));
            }
            let least = if op == CsgOp::Difference { 2 } else { 1 };
            if children.len() < least {
                return Err(t.err(
                    children_span,
                    format!(
                        "{kind} needs at least {least} children, found {}",
                        children.len()
                    ),
                ));
            }
            let children = children
                .iter()
                .map(|c| object(c, depth + 1))
                .collect::<Result<Vec<_>>>()?;
            Shape::Csg {
                op,
                children,
                k: t.positive("k")?,
            }
        }
    };

    let repeat = match t.table("repeat")? {
        None => None,
        Some(r) => {
            r.check_keys(&["period", "count"])?;
            let (count, count_span) = r.req("count", r.array_of_numbers("count", 3)?)?;
            let mut counts = [1u32; 3];
            for (slot, c) in counts.iter_mut().zip(&count) {
                if c.fract() != 0.0 || *c < 1.0 || *c > MAX_REPEAT as f64 {
                    return Err(r.err(
                        count_span,
                        format!("every `count` must be a whole number in 1..={MAX_REPEAT}"),
                    ));
                }
                *slot = *c as u32;
            }
            Some(Repeat {
                period: r.req("period", r.positive_vec3("period")?)?,
                count: counts,
            })
        }
    };
    let translate = t.point("translate")?.unwrap_or(DVec3::ZERO);
    let rotate = t.point("rotate")?.unwrap_or(DVec3::ZERO);
    let scale = t.positive("scale")?.unwrap_or(Length::ONE);
    let spin = match t.table("spin")? {
        None => None,
        Some(s) => {
            s.check_keys(&["axis", "speed"])?;
            let speed = s.req("speed", s.finite("speed")?)?;
            Some((s.req("axis", s.direction("axis")?)?, speed))
        }
    };
    let oscillate = match t.table("oscillate")? {
        None => None,
        Some(o) => {
            o.check_keys(&["offset", "period"])?;
            Some((
                o.req("offset", o.point("offset")?)?,
                o.req("period", o.positive("period")?)?,
            ))
        }
    };
    let animation = (spin.is_some() || oscillate.is_some()).then_some(super::Animation {
        translate,
        rotate_degrees: rotate,
        scale,
        spin,
        oscillate,
    });
    Ok(Object {
        shape,
        animation,
        transform: Transform::new(translate, rotate, scale),
        repeat,
        round: t.positive("round")?,
        shell: t.positive("shell")?,
        displace: match t.table("displace")? {
            None => None,
            Some(d) => {
                d.check_keys(&["image", "noise", "amplitude", "tile"])?;
                let amplitude = d.req("amplitude", d.positive("amplitude")?)?;
                let tile = d.positive("tile")?.unwrap_or(Length::ONE);
                Some(super::Displace::new(height_map(&d)?, amplitude, tile))
            }
        },
        albedo: t.color("albedo", 1.0)?,
    })
}

/// A height map from `image = "file.png"` or `noise = { ... }` in `t`: exactly one of them.
fn height_map(t: &Table) -> Result<crate::heightmap::HeightMap> {
    use crate::heightmap::{Fbm, HeightMap};
    match (t.string("image")?, t.table("noise")?) {
        (Some((path, span)), None) => {
            let bytes = (t.ctx.assets)(path)
                .map_err(|e| t.err(span.clone(), format!("cannot read `{path}`: {e}")))?;
            HeightMap::from_png(&bytes).map_err(|e| t.err(span, format!("`{path}`: {e}")))
        }
        (None, Some(n)) => {
            n.check_keys(&[
                "octaves",
                "frequency",
                "lacunarity",
                "gain",
                "seed",
                "resolution",
            ])?;
            let d = Fbm::default();
            let gain = n.positive("gain")?.map_or(d.gain, |g| g.get());
            if gain > 1.0 {
                let span = n.key_span("gain").unwrap_or(n.span.clone());
                return Err(n.err(span, format!("`gain` = {gain} must not exceed 1")));
            }
            Ok(HeightMap::fbm(&Fbm {
                octaves: n.u32_in("octaves", 1, 12)?.unwrap_or(d.octaves),
                frequency: n.positive("frequency")?.map_or(d.frequency, |f| f.get()),
                lacunarity: n.positive("lacunarity")?.map_or(d.lacunarity, |l| l.get()),
                gain,
                seed: n.integer("seed", 0, u64::MAX)?.map_or(d.seed, |(s, _)| s),
                resolution: n
                    .u32_in("resolution", 2, crate::heightmap::MAX_SIDE)?
                    .unwrap_or(d.resolution),
            }))
        }
        (Some((_, span)), Some(_)) => Err(t.err(
            span,
            format!("{} has both `image` and `noise`: give one", t.what),
        )),
        (None, None) => Err(t.err(
            t.span.clone(),
            format!(
                "{} needs `image = \"file.png\"` or `noise = {{ ... }}`",
                t.what
            ),
        )),
    }
}

fn heightfield(t: &Table) -> Result<super::Heightfield> {
    let (size, span) = t.req("size", t.array_of_numbers("size", 2)?)?;
    let side = |x: f64| {
        Length::new(x).map_err(|m| t.err(span.clone(), format!("every `size` component {m}")))
    };
    let size = [side(size[0])?, side(size[1])?];
    let height = t.req("height", t.positive("height")?)?;
    let depth = match t.positive("depth")? {
        Some(d) => d,
        None => Length::new(0.1 * height.get()).map_err(|m| t.err(t.span.clone(), m))?,
    };
    Ok(super::Heightfield::new(size, height, depth, height_map(t)?))
}

#[cfg(test)]
mod tests {
    use super::*;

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
