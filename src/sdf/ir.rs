//! The scene's distance expression as a small IR, lowered once from the validated objects.
//!
//! A [`Program`] is one [`Function`] per object, children before their parents, so that an
//! id is the `N` of the generated WGSL's `obj_N`. Each function moves the point into the
//! object's frame ([`Step`]), evaluates its body (a primitive, or a CSG of earlier functions),
//! applies the modifiers, the displacement and the scale back. Three consumers read it, each
//! with the one shape dispatch of its backend: the CPU evaluator ([`Program::distance`],
//! `sdf/eval.rs`) and codegen's f32 and dual-number printers (`codegen/generator.rs`).
//! Identity transforms are dropped here, once, for all three.

use glam::DVec3;

use crate::scene::{CsgOp, DEFAULT_ALBEDO, Displace, Length, Object, Shape};

/// The lowered scene: its functions and the ids of the top-level objects, in scene order.
#[derive(Clone, Debug)]
pub struct Program<'a> {
    pub functions: Vec<Function<'a>>,
    pub top: Vec<usize>,
}

/// One object's distance, `obj_N`.
#[derive(Clone, Debug)]
pub struct Function<'a> {
    /// The object lowered, for the predicates the estimators split the scene by.
    pub object: &'a Object,
    /// From the parent's point to the object's local point, in order.
    pub steps: Vec<Step>,
    pub body: Body<'a>,
    /// On the local distance, in order.
    pub modifiers: Vec<Modifier>,
    /// The displacement, last of the modifiers, with where its samples start in the heights
    /// buffer (codegen's `height_buffer`).
    pub displace: Option<(&'a Displace, u32)>,
    /// The uniform scale that multiplies the local distance back to world units; `None` for 1.
    pub scale: Option<f64>,
    pub albedo: Albedo,
}

/// A step of the point into an object's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// q − t: a position, which the camera shift and the animation change.
    Translate(DVec3),
    /// The rows of the inverse rotation: also a position.
    Rotate([DVec3; 3]),
    /// q · s, s the inverse of the object's scale.
    Scale(f64),
    /// `op_repeat(q, period, count)`.
    Repeat { period: DVec3, count: DVec3 },
}

/// What an object evaluates at its local point.
#[derive(Clone, Debug)]
pub enum Body<'a> {
    /// A primitive shape (never `Shape::Csg`); a height field's samples start at `heights_at`.
    Primitive { shape: &'a Shape, heights_at: u32 },
    /// The combination of earlier functions, evaluated at this object's local point.
    Csg {
        op: CsgOp,
        k: Option<f64>,
        children: Vec<usize>,
    },
}

impl Body<'_> {
    /// The functions a CSG node combines; none for a primitive.
    pub fn children(&self) -> &[usize] {
        match self {
            Body::Csg { children, .. } => children,
            Body::Primitive { .. } => &[],
        }
    }
}

/// A modifier of the local distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Modifier {
    /// d − r: inflates and rounds.
    Round(f64),
    /// |d| − t: a wall 2t thick.
    Shell(f64),
}

/// Whose albedo a surface point of the object takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Albedo {
    /// This colour: a primitive's own (or inherited) albedo, and an intersection's or a
    /// difference's first child's, which the others only cut.
    Own([f32; 3]),
    /// The nearest child's: the surface of a union.
    NearestChild,
}

impl<'a> Program<'a> {
    /// Lowers `objects` (a validated scene's: CSG nodes have children). Height maps take
    /// their places in the heights buffer in visiting order, as `Scene::height_maps` lists
    /// them.
    pub fn new(objects: &'a [Object]) -> Self {
        let mut program = Program {
            functions: Vec::new(),
            top: Vec::new(),
        };
        let mut heights = 0;
        for o in objects {
            let id = program.lower(o, DEFAULT_ALBEDO, &mut heights);
            program.top.push(id);
        }
        program
    }

    fn lower(&mut self, o: &'a Object, inherited: [f32; 3], heights: &mut u32) -> usize {
        let own = o.albedo.unwrap_or(inherited);
        let (body, albedo) = match &o.shape {
            Shape::Csg { op, k, children } => {
                let ids = children
                    .iter()
                    .map(|c| self.lower(c, own, heights))
                    .collect();
                let albedo = match op {
                    CsgOp::Union => Albedo::NearestChild,
                    CsgOp::Intersection | CsgOp::Difference => {
                        Albedo::Own(children.first().and_then(|c| c.albedo).unwrap_or(own))
                    }
                };
                let body = Body::Csg {
                    op: *op,
                    k: k.map(|k| k.get()),
                    children: ids,
                };
                (body, albedo)
            }
            shape => {
                let heights_at = *heights;
                if let Shape::Heightfield(hf) = shape {
                    *heights += hf.map.width * hf.map.height;
                }
                (Body::Primitive { shape, heights_at }, Albedo::Own(own))
            }
        };
        let displace = o.displace.as_ref().map(|dp| {
            let at = *heights;
            *heights += dp.map.width * dp.map.height;
            (dp, at)
        });
        let mut modifiers = Vec::new();
        modifiers.extend(o.round.map(|r| Modifier::Round(r.get())));
        modifiers.extend(o.shell.map(|t| Modifier::Shell(t.get())));
        let scale = (o.transform.scale != Length::ONE).then(|| o.transform.scale.get());
        self.functions.push(Function {
            object: o,
            steps: steps(o),
            body,
            modifiers,
            displace,
            scale,
            albedo,
        });
        self.functions.len() - 1
    }

    /// The top-level objects' functions, in scene order.
    pub fn top_functions(&self) -> impl Iterator<Item = (usize, &Function<'a>)> {
        self.top.iter().map(|&id| (id, &self.functions[id]))
    }
}

/// The steps that move a point into `o`'s frame, identities left out.
fn steps(o: &Object) -> Vec<Step> {
    let t = &o.transform;
    let mut steps = Vec::new();
    if t.translate != DVec3::ZERO {
        steps.push(Step::Translate(t.translate));
    }
    if t.inverse_rotation_rows != [DVec3::X, DVec3::Y, DVec3::Z] {
        steps.push(Step::Rotate(t.inverse_rotation_rows));
    }
    if t.scale != Length::ONE {
        steps.push(Step::Scale(1.0 / t.scale.get()));
    }
    if let Some(r) = &o.repeat {
        let count = DVec3::new(r.count[0] as f64, r.count[1] as f64, r.count[2] as f64);
        steps.push(Step::Repeat {
            period: r.period.into(),
            count,
        });
    }
    steps
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"
[camera]
position = [0.0, 1.0, 4.0]
look_at = [0.0, 0.0, 0.0]

[[object]]
type = "heightfield"
size = [4.0, 4.0]
height = 1.0
noise = { octaves = 2, frequency = 2.0, seed = 1, resolution = 9 }

[[object]]
type = "difference"
albedo = [0.1, 0.2, 0.3]
translate = [0.0, 1.0, 0.0]
children = [
  { type = "union", children = [
      { type = "box", half_extents = [0.4, 0.4, 0.4], albedo = [0.9, 0.9, 0.9] },
      { type = "sphere", radius = 0.5, scale = 2.0 },
  ] },
  { type = "cylinder", radius = 0.2, height = 1.0, rotate = [90.0, 0.0, 0.0] },
]

[[object]]
type = "sphere"
radius = 0.5
round = 0.1
shell = 0.05
displace = { noise = { octaves = 2, frequency = 2.0, seed = 2, resolution = 17 }, amplitude = 0.05, tile = 1.0 }
"#;

    fn scene() -> crate::scene::Scene {
        crate::scene::parse("ir.toml", SCENE).expect("the test scene parses")
    }

    /// Ids are post-order (a function's children come before it), so that the printers can
    /// emit functions in id order; the top ids are the roots, in scene order.
    #[test]
    fn children_come_before_their_parents() {
        let scene = scene();
        let program = Program::new(&scene.objects);
        assert_eq!(
            program.functions.len(),
            7,
            "1 + (1 + 2 + 1 + 1) + 1 objects"
        );
        assert_eq!(program.top, vec![0, 5, 6]);
        for (id, f) in program.functions.iter().enumerate() {
            assert!(f.body.children().iter().all(|&c| c < id), "function {id}");
        }
        let Body::Csg { children, .. } = &program.functions[5].body else {
            panic!("the difference is a CSG node");
        };
        assert_eq!(children, &[3, 4]);
    }

    /// The height maps' offsets follow `Scene::height_maps`, the order codegen's heights
    /// buffer is filled in: each map starts where the previous ones' samples end.
    #[test]
    fn height_maps_start_where_the_previous_ones_end() {
        let scene = scene();
        let program = Program::new(&scene.objects);
        let sizes: Vec<u32> = scene
            .height_maps()
            .iter()
            .map(|m| m.width * m.height)
            .collect();
        assert_eq!(sizes, vec![81, 289]);
        let Body::Primitive { heights_at, .. } = program.functions[0].body else {
            panic!("the height field is a primitive");
        };
        assert_eq!(heights_at, 0);
        let (_, displace_at) = program.functions[6].displace.expect("displaced");
        assert_eq!(displace_at, sizes[0]);
    }

    /// Identity transforms leave no step; the others appear in the order translate, rotate,
    /// scale; modifiers in the order round, shell; the scale multiplies back.
    #[test]
    fn steps_and_modifiers_are_the_objects_own() {
        let scene = scene();
        let program = Program::new(&scene.objects);
        let f = &program.functions;
        assert!(f[0].steps.is_empty() && f[0].scale.is_none());
        assert_eq!(f[5].steps, vec![Step::Translate(DVec3::Y)]);
        assert_eq!(f[2].steps, vec![Step::Scale(0.5)]);
        assert_eq!(f[2].scale, Some(2.0));
        assert!(matches!(f[4].steps.as_slice(), [Step::Rotate(_)]));
        assert_eq!(
            f[6].modifiers,
            vec![Modifier::Round(0.1), Modifier::Shell(0.05)]
        );
    }

    /// A union's surface takes its nearest child's albedo; an intersection's or a
    /// difference's, its first child's own or else its own; a child without one inherits.
    #[test]
    fn albedos_follow_the_csg_rules() {
        let scene = scene();
        let program = Program::new(&scene.objects);
        let f = &program.functions;
        assert_eq!(f[1].albedo, Albedo::Own([0.9, 0.9, 0.9]));
        assert_eq!(f[2].albedo, Albedo::Own([0.1, 0.2, 0.3]), "inherited");
        assert_eq!(f[3].albedo, Albedo::NearestChild);
        assert_eq!(
            f[5].albedo,
            Albedo::Own([0.1, 0.2, 0.3]),
            "its first child has none"
        );
        assert_eq!(f[6].albedo, Albedo::Own(DEFAULT_ALBEDO));
    }
}
