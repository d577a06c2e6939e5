//! The emitter of each object's distance (`obj_N`), albedo (`mat_N`) and dual-number
//! distance (`obj_N_dual`).

use super::*;

pub(super) struct Generator {
    pub(super) out: String,
    pub(super) next: usize,
    /// Also emit `obj_N_dual`, each object's distance on dual numbers.
    pub(super) dual: bool,
    /// Where the next height field's samples start in the `heights` buffer.
    pub(super) height_offset: u32,
    /// Each height field's object id and where its samples start.
    pub(super) height_offsets: Vec<(usize, u32)>,
    pub(super) values: Values,
}

impl Generator {
    /// Emits `obj_N` (distance) and `mat_N` (albedo, distance) for `o` and its children, and
    /// returns N. `inherited` is the albedo of the enclosing object.
    pub(super) fn object(&mut self, o: &Object, inherited: [f32; 3]) -> usize {
        let id = self.next;
        self.next += 1;
        let albedo = o.albedo.unwrap_or(inherited);
        let children: Vec<usize> = match &o.shape {
            Shape::Csg { children, .. } => {
                children.iter().map(|c| self.object(c, albedo)).collect()
            }
            _ => Vec::new(),
        };
        // Height fields take their samples' place in the `heights` buffer in visiting order,
        // the order of `height_buffer`.
        let heights_at = self.height_offset;
        if let Shape::Heightfield(hf) = &o.shape {
            self.height_offsets.push((id, heights_at));
            self.height_offset += hf.map.width * hf.map.height;
        }
        let displace_at = self.height_offset;
        if let Some(dp) = &o.displace {
            self.height_offset += dp.map.width * dp.map.height;
        }
        let t = &o.transform;
        let mut local = String::from("    var q = p;\n");
        if t.translate != glam::DVec3::ZERO {
            let _ = writeln!(local, "    q = q - {};", self.values.vec3(t.translate));
        }
        let [r0, r1, r2] = t.inverse_rotation_rows;
        if [r0, r1, r2] != [glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z] {
            let _ = writeln!(
                local,
                "    q = vec3<f32>(dot({}, q), dot({}, q), dot({}, q));",
                self.values.vec3(r0),
                self.values.vec3(r1),
                self.values.vec3(r2)
            );
        }
        if t.scale != Length::ONE {
            let _ = writeln!(local, "    q = q * {};", lit(1.0 / t.scale.get()));
        }
        if let Some(r) = &o.repeat {
            let count = glam::DVec3::new(r.count[0] as f64, r.count[1] as f64, r.count[2] as f64);
            let _ = writeln!(
                local,
                "    q = op_repeat(q, {}, {});",
                vec3(r.period),
                vec3(count)
            );
        }
        let shape = match &o.shape {
            Shape::Plane { normal, offset } => {
                format!(
                    "sd_plane(q, {}, {})",
                    vec3(*normal),
                    self.values.scalar(*offset)
                )
            }
            Shape::Sphere { center, radius } => {
                format!(
                    "sd_sphere(q - {}, {})",
                    self.values.vec3(*center),
                    lit(*radius)
                )
            }
            Shape::Box {
                center,
                half_extents,
            } => {
                format!(
                    "sd_box(q - {}, {})",
                    self.values.vec3(*center),
                    vec3(*half_extents)
                )
            }
            Shape::RoundBox {
                center,
                half_extents,
                radius,
            } => format!(
                "sd_round_box(q - {}, {}, {})",
                self.values.vec3(*center),
                vec3(*half_extents),
                lit(*radius)
            ),
            Shape::Torus {
                center,
                major_radius,
                minor_radius,
            } => format!(
                "sd_torus(q - {}, {}, {})",
                self.values.vec3(*center),
                lit(*major_radius),
                lit(*minor_radius)
            ),
            Shape::Capsule { a, b, radius } => {
                format!(
                    "sd_capsule(q, {}, {}, {})",
                    self.values.vec3(*a),
                    self.values.vec3(*b),
                    lit(*radius)
                )
            }
            Shape::Cylinder {
                center,
                radius,
                height,
            } => format!(
                "sd_cylinder(q - {}, {}, {})",
                self.values.vec3(*center),
                lit(*radius),
                lit(0.5 * height.get())
            ),
            Shape::Cone {
                center,
                height,
                radius_bottom,
                radius_top,
            } => format!(
                "sd_capped_cone(q - {}, {}, {}, {})",
                self.values.vec3(*center),
                lit(0.5 * height.get()),
                lit(*radius_bottom),
                lit(*radius_top)
            ),
            Shape::Heightfield(hf) => {
                format!("sd_heightfield(q, {})", heightfield_args(hf, heights_at))
            }
            Shape::Csg { op, k, .. } => {
                let mut expr = format!("obj_{}(q)", children[0]);
                for c in &children[1..] {
                    let f = match (op, k) {
                        (CsgOp::Union, None) => "min".to_string(),
                        (CsgOp::Intersection, None) => "max".to_string(),
                        (CsgOp::Difference, None) => {
                            expr = format!("max({expr}, -obj_{c}(q))");
                            continue;
                        }
                        (CsgOp::Union, Some(_)) => "op_smooth_union".to_string(),
                        (CsgOp::Intersection, Some(_)) => "op_smooth_intersection".to_string(),
                        (CsgOp::Difference, Some(_)) => "op_smooth_difference".to_string(),
                    };
                    expr = match k {
                        Some(k) => format!("{f}({expr}, obj_{c}(q), {})", lit(*k)),
                        None => format!("{f}({expr}, obj_{c}(q))"),
                    };
                }
                expr
            }
        };
        let mut finish = String::new();
        if let Some(r) = o.round {
            let _ = writeln!(finish, "    d = d - {};", lit(r));
        }
        if let Some(s) = o.shell {
            let _ = writeln!(finish, "    d = abs(d) - {};", lit(s));
        }
        let scale = if t.scale != Length::ONE {
            format!(" * {}", lit(t.scale))
        } else {
            String::new()
        };
        if let Some(dp) = &o.displace {
            // The base surface (for the relief factor) and the displaced one.
            let _ = write!(
                self.out,
                "fn obj_{id}_base(p: vec3<f32>) -> f32 {{\n{local}    var d = {shape};\n{finish}    return d{scale};\n}}\n\n"
            );
            let _ = write!(
                self.out,
                "fn relief_height_{id}(p: vec3<f32>) -> f32 {{\n{local}    return relief_height(q, {}){scale};\n}}\n\n",
                displace_args(dp, displace_at)
            );
            let _ = writeln!(
                finish,
                "    d = (d - relief_height(q, {})) * {};",
                displace_args(dp, displace_at),
                lit(dp.inv_bound())
            );
        }
        let _ = write!(
            self.out,
            "fn obj_{id}(p: vec3<f32>) -> f32 {{\n{local}    var d = {shape};\n{finish}    return d{scale};\n}}\n\n"
        );
        if self.dual {
            self.object_dual(id, o, &children, heights_at, displace_at);
        }
        // The surface of a union belongs to its nearest child; of an intersection or a
        // difference, to its first child (as `sdf::scene_material`).
        let body = match &o.shape {
            Shape::Csg {
                op: CsgOp::Union, ..
            } => {
                let mut s = format!("{local}    var best = mat_{}(q);\n", children[0]);
                for c in &children[1..] {
                    let _ = writeln!(
                        s,
                        "    let m_{c} = mat_{c}(q);\n    if m_{c}.w < best.w {{\n        best = m_{c};\n    }}"
                    );
                }
                let _ = writeln!(s, "    return vec4<f32>(best.xyz, obj_{id}(p));");
                s
            }
            Shape::Csg { children: kids, .. } => {
                let first = kids.first().and_then(|c| c.albedo).unwrap_or(albedo);
                format!(
                    "    return vec4<f32>({}, obj_{id}(p));\n",
                    self.values.rgb(first)
                )
            }
            _ => format!(
                "    return vec4<f32>({}, obj_{id}(p));\n",
                self.values.rgb(albedo)
            ),
        };
        let _ = write!(
            self.out,
            "fn mat_{id}(p: vec3<f32>) -> vec4<f32> {{\n{body}}}\n\n"
        );
        id
    }
}

impl Generator {
    /// Emits `obj_N_dual`: object N's distance on dual numbers, the same steps as `obj_N`
    /// with the dual.wgsl operations (`children` are the ids of its CSG children).
    pub(super) fn object_dual(
        &mut self,
        id: usize,
        o: &Object,
        children: &[usize],
        heights_at: u32,
        displace_at: u32,
    ) {
        let t = &o.transform;
        let mut local = String::from("    var q = p;\n");
        if t.translate != glam::DVec3::ZERO {
            let _ = writeln!(
                local,
                "    q = d3_sub(q, {});",
                self.values.vec3(t.translate)
            );
        }
        let [r0, r1, r2] = t.inverse_rotation_rows;
        if [r0, r1, r2] != [glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z] {
            let _ = writeln!(
                local,
                "    q = d3_rotate(q, {}, {}, {});",
                self.values.vec3(r0),
                self.values.vec3(r1),
                self.values.vec3(r2)
            );
        }
        if t.scale != Length::ONE {
            let _ = writeln!(local, "    q = d3_scale(q, {});", lit(1.0 / t.scale.get()));
        }
        if let Some(r) = &o.repeat {
            let count = glam::DVec3::new(r.count[0] as f64, r.count[1] as f64, r.count[2] as f64);
            // Repetition shifts the point piecewise: the derivative passes through.
            let _ = writeln!(
                local,
                "    q = Dual3(op_repeat(q.v, {}, {}), q.d);",
                vec3(r.period),
                vec3(count)
            );
        }
        let mut at = |c: &glam::DVec3| format!("d3_sub(q, {})", self.values.vec3(*c));
        let shape = match &o.shape {
            Shape::Plane { normal, offset } => {
                format!(
                    "sd_plane_dual(q, {}, {})",
                    vec3(*normal),
                    self.values.scalar(*offset)
                )
            }
            Shape::Sphere { center, radius } => {
                format!("sd_sphere_dual({}, {})", at(center), lit(*radius))
            }
            Shape::Box {
                center,
                half_extents,
            } => format!("sd_box_dual({}, {})", at(center), vec3(*half_extents)),
            Shape::RoundBox {
                center,
                half_extents,
                radius,
            } => format!(
                "sd_round_box_dual({}, {}, {})",
                at(center),
                vec3(*half_extents),
                lit(*radius)
            ),
            Shape::Torus {
                center,
                major_radius,
                minor_radius,
            } => format!(
                "sd_torus_dual({}, {}, {})",
                at(center),
                lit(*major_radius),
                lit(*minor_radius)
            ),
            Shape::Capsule { a, b, radius } => format!(
                "sd_capsule_dual(q, {}, {}, {})",
                self.values.vec3(*a),
                self.values.vec3(*b),
                lit(*radius)
            ),
            Shape::Cylinder {
                center,
                radius,
                height,
            } => format!(
                "sd_cylinder_dual({}, {}, {})",
                at(center),
                lit(*radius),
                lit(0.5 * height.get())
            ),
            Shape::Cone {
                center,
                height,
                radius_bottom,
                radius_top,
            } => format!(
                "sd_capped_cone_dual({}, {}, {}, {})",
                at(center),
                lit(0.5 * height.get()),
                lit(*radius_bottom),
                lit(*radius_top)
            ),
            Shape::Heightfield(hf) => {
                format!(
                    "sd_heightfield_dual(q, {})",
                    heightfield_args(hf, heights_at)
                )
            }
            Shape::Csg { op, k, .. } => {
                let mut expr = format!("obj_{}_dual(q)", children[0]);
                for c in &children[1..] {
                    expr = match (op, k) {
                        (CsgOp::Union, None) => format!("d_min({expr}, obj_{c}_dual(q))"),
                        (CsgOp::Intersection, None) => format!("d_max({expr}, obj_{c}_dual(q))"),
                        (CsgOp::Difference, None) => format!("d_max({expr}, -obj_{c}_dual(q))"),
                        (op, Some(k)) => {
                            let f = match op {
                                CsgOp::Union => "op_smooth_union_dual",
                                CsgOp::Intersection => "op_smooth_intersection_dual",
                                CsgOp::Difference => "op_smooth_difference_dual",
                            };
                            format!("{f}({expr}, obj_{c}_dual(q), {})", lit(*k))
                        }
                    };
                }
                expr
            }
        };
        let mut finish = String::new();
        if let Some(r) = o.round {
            let _ = writeln!(finish, "    d = d - d_const({});", lit(r));
        }
        if let Some(s) = o.shell {
            let _ = writeln!(finish, "    d = d_abs(d) - d_const({});", lit(s));
        }
        let scale = if t.scale != Length::ONE {
            format!(" * {}", lit(t.scale))
        } else {
            String::new()
        };
        if let Some(dp) = &o.displace {
            let _ = write!(
                self.out,
                "fn obj_{id}_base_dual(p: Dual3) -> vec2<f32> {{\n{local}    var d = {shape};\n{finish}    return d{scale};\n}}\n\n"
            );
            let _ = writeln!(
                finish,
                "    d = (d - relief_height_dual(q, {})) * {};",
                displace_args(dp, displace_at),
                lit(dp.inv_bound())
            );
        }
        let _ = write!(
            self.out,
            "fn obj_{id}_dual(p: Dual3) -> vec2<f32> {{\n{local}    var d = {shape};\n{finish}    return d{scale};\n}}\n\n"
        );
    }
}
