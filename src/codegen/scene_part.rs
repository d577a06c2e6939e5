//! The scene-specific WGSL: `map`, `material`, the AO estimator's factors and `ao_estimate`,
//! and the `scene_values` uniform they read.

use super::*;

/// An f32 literal that naga parses back to the same f32 the CPU mirror uses.
pub(super) fn lit(x: impl Into<f64>) -> String {
    let v = x.into() as f32;
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

pub(super) fn vec3(v: impl Into<glam::DVec3>) -> String {
    let v: glam::DVec3 = v.into();
    format!("vec3<f32>({}, {}, {})", lit(v.x), lit(v.y), lit(v.z))
}

/// The scene's positions, in the order the generated code reads them from the `scene_values`
/// uniform (binding 12): each vector in the xyz of a slot of its own, scalars four to a slot.
/// They are the numbers that the camera-relative shift and the animation change (translations,
/// rotations, centres, end points and plane offsets), so that a moving camera or a playing
/// scene reuses its pipelines and uploads new values, and the albedos. The shapes' sizes stay literals, which
/// the shader compiler folds: on lavapipe, reading every number from the uniform made a frame
/// 1.4 times slower.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values {
    /// With `Positions::Baked`, nothing is stored: the numbers are written as literals.
    baked: bool,
    pub slots: Vec<[f32; 4]>,
    /// The slot that scalars are filling, and its next lane.
    open: Option<(usize, usize)>,
}

impl Values {
    /// Stores `x` as the f32 the CPU mirror rounds it to; returns the WGSL that reads it.
    pub(super) fn scalar(&mut self, x: impl Into<f64>) -> String {
        if self.baked {
            return lit(x);
        }
        let (slot, lane) = match self.open {
            Some((slot, lane)) if lane < 4 => (slot, lane),
            _ => {
                self.slots.push([0.0; 4]);
                (self.slots.len() - 1, 0)
            }
        };
        self.slots[slot][lane] = x.into() as f32;
        self.open = Some((slot, lane + 1));
        format!("scene_values[{slot}].{}", ["x", "y", "z", "w"][lane])
    }

    pub(super) fn vec3(&mut self, v: impl Into<glam::DVec3>) -> String {
        let v: glam::DVec3 = v.into();
        if self.baked {
            return vec3(v);
        }
        self.slots.push([v.x as f32, v.y as f32, v.z as f32, 0.0]);
        format!("scene_values[{}].xyz", self.slots.len() - 1)
    }

    /// An albedo: read once per pixel, so a value costs nothing and a colour edit rebuilds no
    /// pipeline.
    pub(super) fn rgb(&mut self, a: [f32; 3]) -> String {
        self.vec3(glam::DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64))
    }

    /// The declaration of the uniform these values fill (a binding cannot be empty).
    pub(super) fn declaration(&self) -> String {
        format!(
            "// The scene's numbers (codegen::Values), uploaded each frame, and copied once per\n// invocation into private memory, where the compiler can keep a small scene's in registers.\n@group(0) @binding(12) var<uniform> scene_uniform: array<vec4<f32>, {n}>;\nvar<private> scene_values: array<vec4<f32>, {n}>;\n\nfn load_scene_values() {{\n    scene_values = scene_uniform;\n}}\n\n",
            n = self.slots.len().max(1)
        )
    }
}

/// The arguments after the point of `sd_heightfield` for `hf`, whose samples start at
/// `offset` in the `heights` buffer.
pub(super) fn heightfield_args(hf: &crate::scene::Heightfield, offset: u32) -> String {
    format!(
        "vec2<f32>({}, {}), {}, {}, {}, {offset}u, vec2<u32>({}u, {}u)",
        lit(hf.size[0].get()),
        lit(hf.size[1].get()),
        lit(hf.height.get()),
        lit(hf.depth.get()),
        lit(1.0 / (1.0 + hf.lipschitz * hf.lipschitz).sqrt()),
        hf.map.width,
        hf.map.height
    )
}

/// The displacement function of `dp` (`relief_height` or `relief_height_triplanar`, before
/// the dialect's suffix) and its arguments after the point; its samples start at `offset`.
pub(super) fn displace_call(dp: &crate::scene::Displace, offset: u32) -> (&'static str, String) {
    let planar = format!(
        "{}, {}, {offset}u, vec2<u32>({}u, {}u)",
        lit(dp.amplitude.get()),
        lit(dp.tile.get()),
        dp.map.width,
        dp.map.height
    );
    match dp.projection {
        crate::scene::Projection::Planar => ("relief_height", planar),
        crate::scene::Projection::Triplanar { center, half } => (
            "relief_height_triplanar",
            format!(
                "{planar}, {}, {}, {}",
                vec3(center),
                vec3(half.recip()),
                lit(crate::scene::TRIPLANAR_DELTA)
            ),
        ),
    }
}

/// The `heights` storage buffer: every height map's samples (height fields, then each
/// object's displacement), in the order the generated code addresses them (children before
/// their parent, in order), or one 0 when there are none (a binding cannot be empty).
pub fn height_buffer(scene: &Scene) -> Vec<f32> {
    let mut out: Vec<f32> = scene
        .height_maps()
        .iter()
        .flat_map(|m| m.samples.iter().copied())
        .collect();
    if out.is_empty() {
        out.push(0.0);
    }
    out
}

/// `map`, `material` and one function per object, in the order of the CPU evaluator, and the
/// values they read.
pub(super) fn scene_part(
    scene: &Scene,
    params: &AoParams,
    dual: bool,
    volumetric: bool,
    positions: Positions,
) -> (String, Values) {
    let program = crate::sdf::Program::new(&scene.objects);
    let mut generator = Generator {
        out: String::new(),
        dual,
        values: Values {
            baked: positions == Positions::Baked,
            ..Values::default()
        },
    };
    generator.program(&program);
    let top = &program.top;
    let mut out = String::from("// Generated from the scene by src/codegen/.\n\n");
    out.push_str(&generator.out);
    out.push_str("fn map(p: vec3<f32>) -> f32 {\n");
    let _ = writeln!(out, "    var d = obj_{}(p);", top[0]);
    for id in &top[1..] {
        let _ = writeln!(out, "    d = min(d, obj_{id}(p));");
    }
    out.push_str("    return d;\n}\n\n");
    out.push_str("fn material(p: vec3<f32>) -> vec3<f32> {\n");
    let _ = writeln!(out, "    var best = mat_{}(p);", top[0]);
    for id in &top[1..] {
        let _ = writeln!(
            out,
            "    let m_{id} = mat_{id}(p);\n    if m_{id}.w < best.w {{\n        best = m_{id};\n    }}"
        );
    }
    out.push_str("    return best.xyz;\n}\n");
    if volumetric {
        out.push_str(&volumetric_factors(
            scene,
            params,
            &program,
            &mut generator,
            dual,
        ));
    }
    let values = generator.values;
    (format!("{}{out}", values.declaration()), values)
}

/// For the volumetric estimator: `map_implicit` (and `map_implicit_dual`), the distance to the
/// top-level objects it steps by Taylor, and `height_fields_free`, the part of a pipe's chord
/// that its height-field factors leave (the CPU twin splits them in `cpu::Occluders`).
pub(super) fn volumetric_factors(
    scene: &Scene,
    params: &AoParams,
    program: &crate::sdf::Program,
    generator: &mut Generator,
    dual: bool,
) -> String {
    let top = &program.top;
    let relief = relief_is_a_factor(scene, params);
    // Top-level index i is relief id i + 1 (0: none), as `cpu::ao_relief::relief_at` finds it.
    let (factors, implicit): (Vec<_>, Vec<_>) = scene
        .objects
        .iter()
        .zip(top)
        .enumerate()
        .map(|(i, (o, id))| (i, o, id))
        .partition(|(_, o, _)| o.is_height_field_factor());
    let factors: Vec<(&Object, &usize)> = factors.into_iter().map(|(_, o, id)| (o, id)).collect();
    // One term of map_implicit: the object, or its base where it is the shaded relief.
    let term = |i: usize, o: &Object, id: usize, suffix: &str, arg: &str, min: &str| -> String {
        if relief && o.is_relief_factor() {
            format!(
                "    if relief_own == {}u {{\n        d = {min}(d, obj_{id}_base{suffix}({arg}));\n    }} else {{\n        d = {min}(d, obj_{id}{suffix}({arg}));\n    }}\n",
                i + 1
            )
        } else {
            format!("    d = {min}(d, obj_{id}{suffix}({arg}));\n")
        }
    };
    let mut out = String::from(
        "\n// The objects the volumetric estimator steps by Taylor (cpu::Occluders); the shaded\n// relief object (relief_own, ao_relief.wgsl) by its base.\nfn map_implicit(p: vec3<f32>) -> f32 {\n",
    );
    if implicit.is_empty() {
        out.push_str("    return 3.0e38;\n}\n");
    } else {
        out.push_str("    var d = 3.0e38;\n");
        for (i, o, id) in &implicit {
            out.push_str(&term(*i, o, **id, "", "p", "min"));
        }
        out.push_str("    return d;\n}\n");
    }
    if dual {
        out.push_str("\n// map_implicit and its derivative along `axis`, on dual numbers (dual.wgsl).\nfn map_implicit_dual(p: vec3<f32>, axis: vec3<f32>) -> vec2<f32> {\n    let q = Dual3(p, axis);\n");
        if implicit.is_empty() {
            out.push_str("    return vec2<f32>(3.0e38, 0.0);\n}\n");
        } else {
            out.push_str("    var d = vec2<f32>(3.0e38, 0.0);\n");
            for (i, o, id) in &implicit {
                out.push_str(&term(*i, o, **id, "_dual", "q", "d_min"));
            }
            out.push_str("    return d;\n}\n");
        }
    }
    if relief {
        out.push_str(&relief_dispatch(scene, top));
    }
    let mut body = String::new();
    for (o, id) in &factors {
        let Shape::Heightfield(hf) = &o.shape else {
            continue;
        };
        let offset = match program.functions[**id].body {
            crate::sdf::ir::Body::Primitive { heights_at, .. } => heights_at,
            crate::sdf::ir::Body::Csg { .. } => 0,
        };
        let t = &o.transform;
        let mut f = format!(
            "\nfn height_field_free_{id}(q: vec3<f32>, axis: vec3<f32>, h: f32, delta: f32) -> vec2<f32> {{\n    var p = q - {};\n    var a = axis;\n",
            generator.values.vec3(t.translate)
        );
        let [r0, r1, r2] = t.inverse_rotation_rows;
        let _ = writeln!(
            f,
            "    p = vec3<f32>(dot({0}, p), dot({1}, p), dot({2}, p));\n    a = vec3<f32>(dot({0}, a), dot({1}, a), dot({2}, a));",
            generator.values.vec3(r0),
            generator.values.vec3(r1),
            generator.values.vec3(r2)
        );
        let args = heightfield_args(hf, offset);
        if t.scale == Length::ONE {
            let _ = writeln!(
                f,
                "    return heightfield_free(p, a, h, delta, {args});\n}}"
            );
        } else {
            let inv = lit(1.0 / t.scale.get());
            let _ = writeln!(
                f,
                "    return heightfield_free(p * {inv}, a, h * {inv}, delta * {inv}, {args}) * {};\n}}",
                lit(t.scale.get())
            );
        }
        out.push_str(&f);
        let _ = writeln!(
            body,
            "    let f_{id} = height_field_free_{id}(q, axis, h, delta);\n    free = vec2<f32>(max(free.x, f_{id}.x), min(free.y, f_{id}.y));"
        );
    }
    if !factors.is_empty() {
        let _ = write!(
            out,
            "\n// The part of a pipe's chord [-h, h] that the height-field factors leave (ao_heightfield.wgsl).\nfn height_fields_free(q: vec3<f32>, axis: vec3<f32>, h: f32, delta: f32) -> vec2<f32> {{\n    var free = vec2<f32>(-h, h);\n{body}    return free;\n}}\n"
        );
    }
    out.push_str(&chord_factors(!factors.is_empty(), relief));
    out
}

/// `chord_factors_at(x)`, the per-point set-up of the other factors (the shaded point's
/// relief), and `chord_clip`, the free interval they leave of a chord: whole when the scene has
/// neither height fields nor reliefs.
pub(super) fn chord_factors(height_fields: bool, relief: bool) -> String {
    let mut out = String::from(
        "\n// The other factors of the product of characteristic functions (cpu::Occluders).\n",
    );
    if relief {
        out.push_str("var<private> shaded_relief: Relief;\n\nfn chord_factors_at(x: vec3<f32>) {\n    shaded_relief = relief_at(x, difference_step(x));\n    relief_own = shaded_relief.id;\n}\n");
    } else {
        out.push_str("fn chord_factors_at(x: vec3<f32>) {}\n");
    }
    out.push_str("\nfn chord_clip(q: vec3<f32>, axis: vec3<f32>, h: f32) -> vec2<f32> {\n");
    match (height_fields, relief) {
        (false, false) => out.push_str("    return vec2<f32>(-h, h);\n}\n"),
        _ => {
            out.push_str("    let delta = difference_step(q);\n    var clip = vec2<f32>(-h, h);\n");
            if height_fields {
                out.push_str("    clip = height_fields_free(q, axis, h, delta);\n");
            }
            if relief {
                out.push_str("    let own = relief_free(shaded_relief, q, axis, h, delta);\n    clip = vec2<f32>(max(clip.x, own.x), min(clip.y, own.y));\n");
            }
            out.push_str("    return clip;\n}\n");
        }
    }
    out
}

/// The relief dispatch of ao_relief.wgsl: which displaced object is nearest, and its base
/// distance and relief height by id.
pub(super) fn relief_dispatch(scene: &Scene, top: &[usize]) -> String {
    let mut object = String::from(
        "\n// The relief id at x: the nearest top-level object's, 0 unless it is displaced.\nfn relief_object(x: vec3<f32>) -> u32 {\n",
    );
    let mut base = String::from(
        "\nfn relief_base_distance(id: u32, p: vec3<f32>) -> f32 {\n    switch id {\n",
    );
    let mut height =
        String::from("\nfn relief_height_at(id: u32, p: vec3<f32>) -> f32 {\n    switch id {\n");
    for (i, (o, id)) in scene.objects.iter().zip(top).enumerate() {
        let rid = if o.is_relief_factor() { i + 1 } else { 0 };
        if i == 0 {
            let _ = writeln!(object, "    var best = obj_{id}(x);\n    var id = {rid}u;");
        } else {
            let _ = writeln!(
                object,
                "    let d_{i} = obj_{id}(x);\n    if d_{i} < best {{\n        best = d_{i};\n        id = {rid}u;\n    }}"
            );
        }
        if o.is_relief_factor() {
            let _ = writeln!(
                base,
                "        case {rid}u: {{\n            return obj_{id}_base(p);\n        }}"
            );
            let _ = writeln!(
                height,
                "        case {rid}u: {{\n            return relief_height_{id}(p);\n        }}"
            );
        }
    }
    object.push_str("    return id;\n}\n");
    for f in [&mut base, &mut height] {
        f.push_str("        default: {\n            return 0.0;\n        }\n    }\n}\n");
    }
    object + &base + &height
}

/// `ao_estimate`, which calls the scene's AO method, and the constants of its knobs.
pub(super) fn ao_estimate(params: &AoParams) -> String {
    let ao = params;
    let mut constants = String::new();
    let debug_call: String;
    let call: &str = match ao.method {
        AoMethod::Volumetric => {
            let (name, steps) = match ao.pipe_model {
                PipeModel::Taylor => ("NEWTON_STEPS", ao.newton_steps),
                PipeModel::Segments => ("PIPE_SEGMENTS", ao.pipe_steps),
                PipeModel::Certified => ("PIPE_DEPTH", ao.pipe_steps),
                PipeModel::Refined => ("PIPE_BUDGET", ao.pipe_steps),
                PipeModel::March => ("PIPE_MARCH", ao.pipe_steps),
            };
            if ao.pipe_model != PipeModel::Taylor || ao.newton_steps > 0 {
                let _ = writeln!(constants, "const {name}: u32 = {steps}u;");
            }
            if let Some(e) = ao.target_error {
                let _ = writeln!(
                    constants,
                    "const TARGET_ERROR: f32 = {};\nconst TARGET_BATCH: u32 = {}u;\nconst UNIFORM_PIPES: f32 = {};",
                    lit(e),
                    crate::contract::TARGET_BATCH,
                    lit(crate::contract::UNIFORM_PIPES)
                );
            } else {
                let _ = writeln!(
                    constants,
                    "const OPEN_SPHERE_UNSEEN: f32 = {};",
                    lit(crate::contract::OPEN_SPHERE_UNSEEN)
                );
            }
            if ao.pipe_model == PipeModel::Refined {
                let _ = writeln!(
                    constants,
                    "const PIPE_LEAF_HALF: f32 = {};\nconst PIPE_MIN_DEPTH: u32 = {}u;\nconst PIPE_DEPTH: u32 = {}u;",
                    lit(ao.pipe_leaf_half),
                    crate::contract::PIPE_MIN_DEPTH,
                    crate::contract::MAX_PIPE_DEPTH
                );
            }
            let axis = match ao.axis {
                Axis::View => "view",
                Axis::Normal => "normal",
                Axis::Up => "vec3<f32>(0.0, 1.0, 0.0)",
            };
            debug_call = if ao.debug_pipes {
                format!(
                    "_ = ao_volumetric(x, normal, {axis}, jitter);\n    return vec4<f32>(f32(pipes_taken) / f32(params.samples), normal);"
                )
            } else {
                format!("return ao_volumetric(x, normal, {axis}, jitter);")
            };
            &debug_call
        }
        AoMethod::Containment => "return vec4<f32>(ao_containment(x, normal, jitter), normal);",
        AoMethod::Raytraced => "return vec4<f32>(ao_raytraced(x, normal, jitter), normal);",
        AoMethod::NormalMarch => "return vec4<f32>(ao_normal_march(x, normal), normal);",
        AoMethod::Crytek => "return vec4<f32>(ao_crytek(x, view, jitter), normal);",
        AoMethod::ZBuffer => "return vec4<f32>(ao_zbuffer(x, normal, view, jitter), normal);",
        AoMethod::Exact => "return vec4<f32>(ao_exact(x, normal), normal);",
        AoMethod::None => "return vec4<f32>(1.0, normal);",
    };
    format!(
        "// Generated by src/codegen/: the knobs of the scene's AO method, the method, and the bent\n// normal (the normal where the method gives none).\n{constants}fn ao_estimate(x: vec3<f32>, normal: vec3<f32>, view: vec3<f32>, jitter: Jitter) -> vec4<f32> {{\n    {call}\n}}\n"
    )
}
