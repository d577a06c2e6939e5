//! The codes by which the uniform block names its run-time modes. The GPU renderer writes
//! them into `Params.modes` and codegen emits them as WGSL `const`s, both from here, so that
//! the shaders compare with a name (`params.normalization == NORMALIZATION_WIS`), never a number.

use super::{Membership, Normalization};

/// `Params.normalization`: the normalization, its index in [`Normalization::ALL`].
pub fn normalization_code(n: Normalization) -> u32 {
    index(&Normalization::ALL.map(Normalization::name), n.name())
}

/// `Params.membership_kind`: the membership function, its index in [`Membership::NAMES`].
pub fn membership_code(m: Membership) -> u32 {
    index(&Membership::NAMES, m.name())
}

fn index(names: &[&str], name: &str) -> u32 {
    names.iter().position(|n| *n == name).unwrap_or(0) as u32
}

/// `const NORMALIZATION_WIS: u32 = 0u;` and the rest, one line each, for every code above.
pub fn wgsl_consts() -> String {
    let line = |prefix: &str, name: &str, code: u32| {
        format!(
            "const {prefix}_{}: u32 = {code}u;\n",
            name.to_ascii_uppercase()
        )
    };
    let mut out = String::from("// The uniform block's mode codes (contract::codes).\n");
    for n in Normalization::ALL {
        out += &line("NORMALIZATION", n.name(), normalization_code(n));
    }
    for (code, name) in Membership::NAMES.iter().enumerate() {
        out += &line("MEMBERSHIP", name, code as u32);
    }
    out += &format!(
        "// The shadow ray's clearing steps (contract::policy).\nconst SHADOW_CLEAR_STEPS: u32 = {}u;\n",
        super::policy::SHADOW_CLEAR_STEPS
    );
    out += &format!(
        "// The surface projection on a bound (contract::policy).\nconst BOUND_SLOPE: f32 = {:?};\nconst BOUND_PROJECTION_STEPS: u32 = {}u;\n",
        super::policy::BOUND_SLOPE,
        super::policy::BOUND_PROJECTION_STEPS
    );
    out += &format!(
        "// The planes a reach holds (contract::reach).\nconst MAX_REACH_PLANES: u32 = {}u;\n",
        super::reach::MAX_REACH_PLANES
    );
    {
        use super::samples::{PATTERN_FRAME_STRIDE, PATTERN_ROTATIONS, PATTERN_TILE, R3_FIXED};
        out += &format!(
            "// The per-pixel pattern (contract::samples).\nconst PATTERN_TILE: u32 = {PATTERN_TILE}u;\nconst PATTERN_FRAME_STRIDE: u32 = {PATTERN_FRAME_STRIDE}u;\nconst R3_FIXED = vec3<u32>({}u, {}u, {}u);\nconst PATTERN_ROTATION_SHIFT: u32 = {}u;\n",
            R3_FIXED[0],
            R3_FIXED[1],
            R3_FIXED[2],
            32 - PATTERN_ROTATIONS.trailing_zeros()
        );
    }
    let corners: Vec<String> = crate::sdf::TETRAHEDRON
        .iter()
        .map(|[x, y, z]| format!("vec3<f32>({x:?}, {y:?}, {z:?})"))
        .collect();
    out += &format!(
        "// The corners of the normal's taps (sdf::TETRAHEDRON).\nconst TETRAHEDRON = array<vec3<f32>, 4>({});\n",
        corners.join(", ")
    );
    out
}
