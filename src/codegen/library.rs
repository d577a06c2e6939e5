//! The hand-written WGSL files a pass is assembled from, and which of the library's
//! primitives and operators a scene uses.

use super::*;
use crate::scene::Projection;

/// One library file: its name, its text, and the library files it calls.
pub(super) struct LibraryFile {
    pub(super) name: &'static str,
    pub(super) source: &'static str,
    pub(super) needs: &'static [&'static str],
}

/// The SDF library, in the order it is assembled.
pub(super) const LIBRARY: &[LibraryFile] = &[
    LibraryFile {
        name: "sdf_plane",
        source: include_str!("../../wgsl/sdf_plane.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_sphere",
        source: include_str!("../../wgsl/sdf_sphere.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_box",
        source: include_str!("../../wgsl/sdf_box.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_round_box",
        source: include_str!("../../wgsl/sdf_round_box.wgsl"),
        needs: &["sdf_box"],
    },
    LibraryFile {
        name: "sdf_torus",
        source: include_str!("../../wgsl/sdf_torus.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_capsule",
        source: include_str!("../../wgsl/sdf_capsule.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_cylinder",
        source: include_str!("../../wgsl/sdf_cylinder.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_capped_cone",
        source: include_str!("../../wgsl/sdf_capped_cone.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_smooth",
        source: include_str!("../../wgsl/sdf_smooth.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_repeat",
        source: include_str!("../../wgsl/sdf_repeat.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "heights",
        source: include_str!("../../wgsl/heights.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_heightfield",
        source: include_str!("../../wgsl/sdf_heightfield.wgsl"),
        needs: &["heights", "sdf_box"],
    },
    LibraryFile {
        name: "sdf_mirror",
        source: include_str!("../../wgsl/sdf_mirror.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_displace",
        source: include_str!("../../wgsl/sdf_displace.wgsl"),
        needs: &["heights", "sdf_mirror"],
    },
    LibraryFile {
        name: "sdf_displace_triplanar",
        source: include_str!("../../wgsl/sdf_displace_triplanar.wgsl"),
        needs: &["heights", "sdf_mirror"],
    },
    // The dual-number twins, for the analytic derivative only.
    LibraryFile {
        name: "heights_dual",
        source: include_str!("../../wgsl/heights_dual.wgsl"),
        needs: &["heights", "dual"],
    },
    LibraryFile {
        name: "sdf_heightfield_dual",
        source: include_str!("../../wgsl/sdf_heightfield_dual.wgsl"),
        needs: &["heights_dual", "sdf_box_dual", "dual"],
    },
    LibraryFile {
        name: "sdf_mirror_dual",
        source: include_str!("../../wgsl/sdf_mirror_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_displace_dual",
        source: include_str!("../../wgsl/sdf_displace_dual.wgsl"),
        needs: &["heights_dual", "sdf_mirror_dual", "dual"],
    },
    LibraryFile {
        name: "sdf_displace_triplanar_dual",
        source: include_str!("../../wgsl/sdf_displace_triplanar_dual.wgsl"),
        needs: &["heights_dual", "sdf_mirror_dual", "dual"],
    },
    LibraryFile {
        name: "dual",
        source: include_str!("../../wgsl/dual.wgsl"),
        needs: &[],
    },
    LibraryFile {
        name: "sdf_plane_dual",
        source: include_str!("../../wgsl/sdf_plane_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_sphere_dual",
        source: include_str!("../../wgsl/sdf_sphere_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_box_dual",
        source: include_str!("../../wgsl/sdf_box_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_round_box_dual",
        source: include_str!("../../wgsl/sdf_round_box_dual.wgsl"),
        needs: &["sdf_box_dual", "dual"],
    },
    LibraryFile {
        name: "sdf_torus_dual",
        source: include_str!("../../wgsl/sdf_torus_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_capsule_dual",
        source: include_str!("../../wgsl/sdf_capsule_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_cylinder_dual",
        source: include_str!("../../wgsl/sdf_cylinder_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_capped_cone_dual",
        source: include_str!("../../wgsl/sdf_capped_cone_dual.wgsl"),
        needs: &["dual"],
    },
    LibraryFile {
        name: "sdf_smooth_dual",
        source: include_str!("../../wgsl/sdf_smooth_dual.wgsl"),
        needs: &["dual"],
    },
];

pub(super) const FULLSCREEN: &str = include_str!("../../wgsl/fullscreen.wgsl");
pub(super) const COMMON: &str = include_str!("../../wgsl/common.wgsl");
pub(super) const PRESENT: &str = include_str!("../../wgsl/present.wgsl");
pub(super) const RAYMARCH: &str = include_str!("../../wgsl/raymarch.wgsl");
pub(super) const AO_PASS: &str = include_str!("../../wgsl/ao_pass.wgsl");
pub(super) const AO_VOLUMETRIC: &str = include_str!("../../wgsl/ao_volumetric.wgsl");
pub(super) const AO_CONTAINMENT: &str = include_str!("../../wgsl/ao_containment.wgsl");
pub(super) const AO_RAYTRACED: &str = include_str!("../../wgsl/ao_raytraced.wgsl");
pub(super) const AO_EXACT: &str = include_str!("../../wgsl/ao_exact.wgsl");
pub(super) const AO_NORMAL_MARCH: &str = include_str!("../../wgsl/ao_normal_march.wgsl");
pub(super) const AO_CRYTEK: &str = include_str!("../../wgsl/ao_crytek.wgsl");
pub(super) const AO_ZBUFFER: &str = include_str!("../../wgsl/ao_zbuffer.wgsl");
pub(super) const SLOPE_CENTRAL: &str = include_str!("../../wgsl/slope_central.wgsl");
pub(super) const SLOPE_FORWARD: &str = include_str!("../../wgsl/slope_forward.wgsl");
pub(super) const SLOPE_DUAL: &str = include_str!("../../wgsl/slope_dual.wgsl");
pub(super) const CHORD: &str = include_str!("../../wgsl/chord.wgsl");
pub(super) const CHORD_VOLUME: &str = include_str!("../../wgsl/chord_volume.wgsl");
pub(super) const CHORD_FIRST_HIT: &str = include_str!("../../wgsl/chord_first_hit.wgsl");
pub(super) const PIPE_TAYLOR: &str = include_str!("../../wgsl/pipe_taylor.wgsl");
pub(super) const PIPE_NEWTON: &str = include_str!("../../wgsl/pipe_newton.wgsl");
pub(super) const PIPE_SEGMENTS: &str = include_str!("../../wgsl/pipe_segments.wgsl");
pub(super) const PIPE_CERTIFIED: &str = include_str!("../../wgsl/pipe_certified.wgsl");
pub(super) const PIPE_REFINED: &str = include_str!("../../wgsl/pipe_refined.wgsl");
pub(super) const SUBDIVIDE: &str = include_str!("../../wgsl/subdivide.wgsl");
pub(super) const PIPE_WHOLE: &str = include_str!("../../wgsl/pipe_whole.wgsl");
pub(super) const PIPES_FIXED: &str = include_str!("../../wgsl/pipes_fixed.wgsl");
pub(super) const PIPES_TARGET: &str = include_str!("../../wgsl/pipes_target.wgsl");
pub(super) const PIPE_MARCH: &str = include_str!("../../wgsl/pipe_march.wgsl");
pub(super) const AO_RELIEF: &str = include_str!("../../wgsl/ao_relief.wgsl");
pub(super) const AO_HEIGHTFIELD: &str = include_str!("../../wgsl/ao_heightfield.wgsl");
pub(super) const PIPES: &str = include_str!("../../wgsl/pipes.wgsl");
pub(super) const DEPTH_BUFFER: &str = include_str!("../../wgsl/depth_buffer.wgsl");
pub(super) const INTERLEAVE: &str = include_str!("../../wgsl/interleave.wgsl");
pub(super) const DENOISE: &str = include_str!("../../wgsl/denoise.wgsl");
pub(super) const AO_TEXEL: &str = include_str!("../../wgsl/ao_texel.wgsl");
pub(super) const ACCUMULATE: &str = include_str!("../../wgsl/accumulate.wgsl");
pub(super) const AO_STORE: &str = include_str!("../../wgsl/ao_store.wgsl");
pub(super) const PATTERN_NONE: &str = include_str!("../../wgsl/pattern_none.wgsl");
pub(super) const PATTERN_TILE4: &str = include_str!("../../wgsl/pattern_tile4.wgsl");
pub(super) const PATTERN_PER_PIXEL: &str = include_str!("../../wgsl/pattern_per_pixel.wgsl");
pub(super) const SAMPLES_TURNED: &str = include_str!("../../wgsl/samples_turned.wgsl");
pub(super) const SAMPLES_SHIFTED: &str = include_str!("../../wgsl/samples_shifted.wgsl");
pub(super) const SHADE: &str = include_str!("../../wgsl/shade.wgsl");
pub(super) const SOFT_SHADOW: &str = include_str!("../../wgsl/soft_shadow.wgsl");
pub(super) const HARD_SHADOW: &str = include_str!("../../wgsl/hard_shadow.wgsl");
pub(super) const SKY: &str = include_str!("../../wgsl/sky.wgsl");
pub(super) const ENVIRONMENT: &str = include_str!("../../wgsl/environment.wgsl");
pub(super) const PROJECTION_DISTANCE: &str = include_str!("../../wgsl/projection_distance.wgsl");
pub(super) const PROJECTION_BOUND: &str = include_str!("../../wgsl/projection_bound.wgsl");
pub(super) const GBUFFER: &str = include_str!("../../wgsl/gbuffer.wgsl");
pub(super) const FUSED: &str = include_str!("../../wgsl/fused.wgsl");

/// Which library files the objects need, with their dependencies, and with their dual-number
/// twins when `dual`.
pub(super) fn library_used(objects: &[Object], dual: bool) -> Vec<&'static str> {
    fn visit(o: &Object, used: &mut Vec<&'static str>) {
        let mut add = |name: &'static str| {
            if !used.contains(&name) {
                used.push(name);
            }
        };
        if o.repeat.is_some() {
            add("sdf_repeat");
        }
        match o.displace.as_ref().map(|d| d.projection) {
            Some(Projection::Planar) => add("sdf_displace"),
            Some(Projection::Triplanar { .. }) => add("sdf_displace_triplanar"),
            None => {}
        }
        match &o.shape {
            Shape::Plane { .. } => add("sdf_plane"),
            Shape::Sphere { .. } => add("sdf_sphere"),
            Shape::Box { .. } => add("sdf_box"),
            Shape::RoundBox { .. } => add("sdf_round_box"),
            Shape::Torus { .. } => add("sdf_torus"),
            Shape::Capsule { .. } => add("sdf_capsule"),
            Shape::Cylinder { .. } => add("sdf_cylinder"),
            Shape::Cone { .. } => add("sdf_capped_cone"),
            Shape::Heightfield(_) => add("sdf_heightfield"),
            Shape::Csg { children, k, .. } => {
                if k.is_some() {
                    add("sdf_smooth");
                }
                for c in children {
                    visit(c, used);
                }
            }
        }
    }
    let mut used = Vec::new();
    for o in objects {
        visit(o, &mut used);
    }
    if dual {
        let twins: Vec<&'static str> = used
            .iter()
            .filter_map(|name| {
                LIBRARY
                    .iter()
                    .find(|f| f.name.strip_suffix("_dual") == Some(name))
                    .map(|f| f.name)
            })
            .collect();
        used.extend(twins);
        used.push("dual");
    }
    let mut i = 0;
    while i < used.len() {
        if let Some(file) = LIBRARY.iter().find(|f| f.name == used[i]) {
            for dep in file.needs {
                if !used.contains(dep) {
                    used.push(dep);
                }
            }
        }
        i += 1;
    }
    used
}
