//! The `[[object]]` tables: shapes, operators, transforms, repetition, displacement and
//! height fields.

use super::*;
use crate::scene::Place;

pub(super) const COMMON_KEYS: [&str; 11] = [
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

pub(super) const TYPES: [&str; 12] = [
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

pub(super) fn object(t: &Table, depth: usize) -> Result<Object> {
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

    let shape = shape(&t, kind, depth)?;
    let repeat = repeat(&t)?;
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
    let animation = (spin.is_some() || oscillate.is_some()).then_some(crate::scene::Animation {
        translate,
        rotate_degrees: rotate,
        scale,
        spin,
        oscillate,
    });
    let mut object = Object {
        shape,
        animation,
        transform: Transform::new(translate, rotate, scale),
        repeat,
        round: t.positive("round")?,
        shell: t.positive("shell")?,
        displace: None,
        albedo: t.color("albedo", 1.0)?,
        place: Place::at(t.err(kind_span, "")),
    };
    object.displace = displace(&t, &object)?;
    Ok(object)
}

/// The shape of an object of type `kind` (its keys checked), children parsed `depth` deep.
fn shape(t: &Table, kind: &str, depth: usize) -> Result<Shape> {
    let center = || -> Result<DVec3> { Ok(t.point("center")?.unwrap_or(DVec3::ZERO)) };
    Ok(match kind {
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
                    Some((r, span)) if r < 0.0 => Err(t.err(
                        span,
                        format!("`{key}` must not be negative, found {}", number(r)),
                    )),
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
        "heightfield" => Shape::Heightfield(heightfield(t)?),
        _ => csg(t, kind, depth)?,
    })
}

/// A union, intersection or difference of `children`, with its smoothing radius `k`.
fn csg(t: &Table, kind: &str, depth: usize) -> Result<Shape> {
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
    Ok(Shape::Csg {
        op,
        children,
        k: t.positive("k")?,
    })
}

/// `repeat = { period, count }`: finite domain repetition.
fn repeat(t: &Table) -> Result<Option<Repeat>> {
    Ok(match t.table("repeat")? {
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
    })
}

/// `displace = { image | noise, amplitude, tile, projection }` of `object`: a height map along
/// the surface normal. The projection is triplanar by default on an object with a box (other
/// than a height field), planar otherwise.
fn displace(t: &Table, object: &Object) -> Result<Option<crate::scene::Displace>> {
    use crate::scene::Projection;
    Ok(match t.table("displace")? {
        None => None,
        Some(d) => {
            d.check_keys(&["image", "noise", "amplitude", "tile", "projection"])?;
            let amplitude = d.req("amplitude", d.positive("amplitude")?)?;
            let tile = d.positive("tile")?.unwrap_or(Length::ONE);
            let frame = object.local_box();
            let triplanar = |b: crate::scene::LocalBox| Projection::Triplanar {
                center: b.center(),
                half: b.half(),
            };
            let projection = match (d.choice("projection", &["planar", "triplanar"])?, frame) {
                (Some(0), _) => Projection::Planar,
                (Some(_), Some(b)) => triplanar(b),
                (Some(_), None) => {
                    let span = d.string("projection")?.map(|(_, span)| span);
                    return Err(d.err(
                        span.unwrap_or_else(|| d.span.clone()),
                        "`triplanar` needs a bounded object to centre its blend on; this one \
                         is unbounded (a plane, or a union holding one): use `planar`"
                            .to_string(),
                    ));
                }
                (None, Some(b)) if !matches!(object.shape, Shape::Heightfield(_)) => triplanar(b),
                (None, _) => Projection::Planar,
            };
            Some(crate::scene::Displace::new(
                height_map(&d)?,
                amplitude,
                tile,
                projection,
            ))
        }
    })
}

/// A height map from `image = "file.png"` or `noise = { ... }` in `t`: exactly one of them.
pub(super) fn height_map(t: &Table) -> Result<crate::heightmap::HeightMap> {
    use crate::heightmap::{Fbm, HeightMap};
    match (t.string("image")?, t.table("noise")?) {
        (Some((path, span)), None) => {
            let bytes = (t.ctx.assets)(path)
                .map_err(|e| t.err(span.clone(), format!("cannot read `{}`: {e}", shown(path))))?;
            HeightMap::from_png(&bytes).map_err(|e| t.err(span, format!("`{}`: {e}", shown(path))))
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
            let progress = |n| t.ctx.progress.advance(n);
            let fbm = Fbm {
                octaves: n.u32_in("octaves", 1, 12)?.unwrap_or(d.octaves),
                frequency: n.positive("frequency")?.map_or(d.frequency, |f| f.get()),
                lacunarity: n.positive("lacunarity")?.map_or(d.lacunarity, |l| l.get()),
                gain,
                seed: n.integer("seed", 0, u64::MAX)?.map_or(d.seed, |(s, _)| s),
                resolution: n
                    .u32_in("resolution", 2, crate::heightmap::MAX_SIDE)?
                    .unwrap_or(d.resolution),
            };
            Ok(if t.ctx.progress.bakes() {
                HeightMap::fbm_with_progress(&fbm, &progress)
            } else {
                HeightMap::flat()
            })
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

pub(super) fn heightfield(t: &Table) -> Result<crate::scene::Heightfield> {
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
    Ok(crate::scene::Heightfield::new(
        size,
        height,
        depth,
        height_map(t)?,
    ))
}
