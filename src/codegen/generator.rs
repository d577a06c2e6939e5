//! The printer of the distance IR ([`Program`]): each function's distance (`obj_N`), albedo
//! (`mat_N`) and, where the analytic derivative is used, its distance on dual numbers
//! (`obj_N_dual`). One walk prints both dialects; only the operations differ
//! ([`Dialect`]), so the shape dispatch is written once here.

use super::*;
use crate::sdf::ir::{Albedo, Body, Function, Modifier, Program, Step};

pub(super) struct Generator {
    pub(super) out: String,
    /// Also emit `obj_N_dual`, each object's distance on dual numbers.
    pub(super) dual: bool,
    pub(super) values: Values,
}

/// The WGSL a function is printed in: f32, or the dual numbers of `wgsl/dual.wgsl`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dialect {
    F32,
    Dual,
}

impl Dialect {
    /// Of each function and primitive: `sd_box` and `sd_box_dual`.
    fn suffix(self) -> &'static str {
        match self {
            Dialect::F32 => "",
            Dialect::Dual => "_dual",
        }
    }

    fn signature(self) -> &'static str {
        match self {
            Dialect::F32 => "(p: vec3<f32>) -> f32",
            Dialect::Dual => "(p: Dual3) -> vec2<f32>",
        }
    }

    /// q − v, v a constant vector.
    fn sub(self, q: &str, v: &str) -> String {
        match self {
            Dialect::F32 => format!("{q} - {v}"),
            Dialect::Dual => format!("d3_sub({q}, {v})"),
        }
    }

    fn step(self, step: &Step, values: &mut Values) -> String {
        match (self, *step) {
            (d, Step::Translate(t)) => format!("q = {};", d.sub("q", &values.vec3(t))),
            (d, Step::Rotate([r0, r1, r2])) => {
                let (r0, r1, r2) = (values.vec3(r0), values.vec3(r1), values.vec3(r2));
                match d {
                    Dialect::F32 => {
                        format!("q = vec3<f32>(dot({r0}, q), dot({r1}, q), dot({r2}, q));")
                    }
                    Dialect::Dual => format!("q = d3_rotate(q, {r0}, {r1}, {r2});"),
                }
            }
            (Dialect::F32, Step::Scale(s)) => format!("q = q * {};", lit(s)),
            (Dialect::Dual, Step::Scale(s)) => format!("q = d3_scale(q, {});", lit(s)),
            (Dialect::F32, Step::Repeat { period, count }) => {
                format!("q = op_repeat(q, {}, {});", vec3(period), vec3(count))
            }
            // Repetition shifts the point piecewise: the derivative passes through.
            (Dialect::Dual, Step::Repeat { period, count }) => format!(
                "q = Dual3(op_repeat(q.v, {}, {}), q.d);",
                vec3(period),
                vec3(count)
            ),
        }
    }

    fn min(self) -> &'static str {
        match self {
            Dialect::F32 => "min",
            Dialect::Dual => "d_min",
        }
    }

    fn max(self) -> &'static str {
        match self {
            Dialect::F32 => "max",
            Dialect::Dual => "d_max",
        }
    }

    fn modifier(self, m: &Modifier) -> String {
        match (self, *m) {
            (Dialect::F32, Modifier::Round(r)) => format!("d = d - {};", lit(r)),
            (Dialect::F32, Modifier::Shell(t)) => format!("d = abs(d) - {};", lit(t)),
            (Dialect::Dual, Modifier::Round(r)) => format!("d = d - d_const({});", lit(r)),
            (Dialect::Dual, Modifier::Shell(t)) => format!("d = d_abs(d) - d_const({});", lit(t)),
        }
    }
}

/// One function's WGSL pieces in one dialect, printed once and shared by the functions built
/// from them (`obj_N`, `obj_N_base`, `relief_height_N`, `mat_N`).
struct Pieces {
    local: String,
    body: String,
    modifiers: String,
    scale: String,
}

impl Generator {
    /// Emits every function of `program`, children before their parents.
    pub(super) fn program(&mut self, program: &Program) {
        for (id, f) in program.functions.iter().enumerate() {
            let plain = self.pieces(f, Dialect::F32);
            self.distance(id, f, &plain, Dialect::F32);
            if self.dual {
                let dual = self.pieces(f, Dialect::Dual);
                self.distance(id, f, &dual, Dialect::Dual);
            }
            self.material(id, f, &plain);
        }
    }

    fn pieces(&mut self, f: &Function, d: Dialect) -> Pieces {
        let mut local = String::from("    var q = p;\n");
        for step in &f.steps {
            let _ = writeln!(local, "    {}", d.step(step, &mut self.values));
        }
        let body = match &f.body {
            Body::Primitive { shape, heights_at } => self.primitive(shape, *heights_at, d),
            Body::Csg { op, k, children } => csg(*op, *k, children, d),
        };
        let mut modifiers = String::new();
        for m in &f.modifiers {
            let _ = writeln!(modifiers, "    {}", d.modifier(m));
        }
        let scale = f.scale.map_or(String::new(), |s| format!(" * {}", lit(s)));
        Pieces {
            local,
            body,
            modifiers,
            scale,
        }
    }

    /// `obj_N` in dialect `d`, and before it, for a displaced object, its base surface
    /// `obj_N_base` (for the relief factor) and, in f32, its height `relief_height_N`.
    fn distance(&mut self, id: usize, f: &Function, w: &Pieces, d: Dialect) {
        let (suffix, signature) = (d.suffix(), d.signature());
        let Pieces {
            local,
            body,
            modifiers,
            scale,
        } = w;
        let mut finish = modifiers.clone();
        if let Some((dp, at)) = f.displace {
            let _ = write!(
                self.out,
                "fn obj_{id}_base{suffix}{signature} {{\n{local}    var d = {body};\n{modifiers}    return d{scale};\n}}\n\n"
            );
            let (relief, args) = displace_call(dp, at);
            if d == Dialect::F32 {
                let _ = write!(
                    self.out,
                    "fn relief_height_{id}(p: vec3<f32>) -> f32 {{\n{local}    return {relief}(q, {args}){scale};\n}}\n\n"
                );
            }
            let _ = writeln!(
                finish,
                "    d = (d - {relief}{suffix}(q, {args})) * {};",
                lit(dp.inv_bound())
            );
        }
        let _ = write!(
            self.out,
            "fn obj_{id}{suffix}{signature} {{\n{local}    var d = {body};\n{finish}    return d{scale};\n}}\n\n"
        );
    }

    /// `mat_N`: the albedo at p and the distance (as `sdf::Program::material`).
    fn material(&mut self, id: usize, f: &Function, w: &Pieces) {
        let body = match (f.albedo, f.body.children().split_first()) {
            (Albedo::NearestChild, Some((first, rest))) => {
                let mut s = format!("{}    var best = mat_{first}(q);\n", w.local);
                for c in rest {
                    let _ = writeln!(
                        s,
                        "    let m_{c} = mat_{c}(q);\n    if m_{c}.w < best.w {{\n        best = m_{c};\n    }}"
                    );
                }
                let _ = writeln!(s, "    return vec4<f32>(best.xyz, obj_{id}(p));");
                s
            }
            (albedo, _) => {
                let rgb = match albedo {
                    Albedo::Own(rgb) => rgb,
                    Albedo::NearestChild => DEFAULT_ALBEDO,
                };
                format!(
                    "    return vec4<f32>({}, obj_{id}(p));\n",
                    self.values.rgb(rgb)
                )
            }
        };
        let _ = write!(
            self.out,
            "fn mat_{id}(p: vec3<f32>) -> vec4<f32> {{\n{body}}}\n\n"
        );
    }

    /// q − c, c a position.
    fn at(&mut self, c: &glam::DVec3, d: Dialect) -> String {
        d.sub("q", &self.values.vec3(*c))
    }

    /// The GPU's shape dispatch: a primitive's call at the local point `q`, in dialect `d`.
    fn primitive(&mut self, shape: &Shape, heights_at: u32, d: Dialect) -> String {
        let (name, point, args) = match shape {
            Shape::Plane { normal, offset } => (
                "sd_plane",
                "q".to_string(),
                vec![vec3(*normal), self.values.scalar(*offset)],
            ),
            Shape::Sphere { center, radius } => {
                ("sd_sphere", self.at(center, d), vec![lit(*radius)])
            }
            Shape::Box {
                center,
                half_extents,
            } => ("sd_box", self.at(center, d), vec![vec3(*half_extents)]),
            Shape::RoundBox {
                center,
                half_extents,
                radius,
            } => (
                "sd_round_box",
                self.at(center, d),
                vec![vec3(*half_extents), lit(*radius)],
            ),
            Shape::Torus {
                center,
                major_radius,
                minor_radius,
            } => (
                "sd_torus",
                self.at(center, d),
                vec![lit(*major_radius), lit(*minor_radius)],
            ),
            Shape::Capsule { a, b, radius } => (
                "sd_capsule",
                "q".to_string(),
                vec![self.values.vec3(*a), self.values.vec3(*b), lit(*radius)],
            ),
            Shape::Cylinder {
                center,
                radius,
                height,
            } => (
                "sd_cylinder",
                self.at(center, d),
                vec![lit(*radius), lit(0.5 * height.get())],
            ),
            Shape::Cone {
                center,
                height,
                radius_bottom,
                radius_top,
            } => (
                "sd_capped_cone",
                self.at(center, d),
                vec![
                    lit(0.5 * height.get()),
                    lit(*radius_bottom),
                    lit(*radius_top),
                ],
            ),
            Shape::Heightfield(hf) => (
                "sd_heightfield",
                "q".to_string(),
                vec![heightfield_args(hf, heights_at)],
            ),
            // Lowering turns every CSG node into a Body::Csg.
            Shape::Csg { .. } => return "3.0e38".to_string(),
        };
        format!("{name}{}({point}, {})", d.suffix(), args.join(", "))
    }
}

/// A CSG node's expression over its children's functions, left to right (as
/// `sdf::Program::distance`).
fn csg(op: CsgOp, k: Option<f64>, children: &[usize], d: Dialect) -> String {
    let call = |c: usize| format!("obj_{c}{}(q)", d.suffix());
    let mut expr = call(children[0]);
    for &c in &children[1..] {
        let (min, max, child) = (d.min(), d.max(), call(c));
        expr = match (op, k) {
            (CsgOp::Union, None) => format!("{min}({expr}, {child})"),
            (CsgOp::Intersection, None) => format!("{max}({expr}, {child})"),
            (CsgOp::Difference, None) => format!("{max}({expr}, -{child})"),
            (op, Some(k)) => {
                let f = match op {
                    CsgOp::Union => "op_smooth_union",
                    CsgOp::Intersection => "op_smooth_intersection",
                    CsgOp::Difference => "op_smooth_difference",
                };
                format!("{f}{}({expr}, {child}, {})", d.suffix(), lit(k))
            }
        };
    }
    expr
}
