//! What the GPU renders, in one place: the CLI, the viewer, the probe, the regression suite and
//! the browser page ask here before they hand it a scene.

use super::AoMethod;
use crate::scene::Scene;

/// The most chords a side of the GPU's exact reference (`wgsl/ao_exact.wgsl`): 16² chords of at
/// most 64 steps stay within llvmpipe's budget of 65535 iterations a loop (docs/numerics.md).
pub const GPU_EXACT_MAX_CHORDS: u32 = 16;

/// The AO methods the GPU renders with their default settings. `exact` is the CPU's f64 ground
/// truth; the GPU has an f32 twin of it for the viewer's reference, with at most
/// [`GPU_EXACT_MAX_CHORDS`] chords a side ([`gpu_supports_settings`]).
pub fn gpu_supports(method: AoMethod) -> bool {
    method != AoMethod::Exact
}

/// Whether the GPU renders these settings: every method but `exact` (the default's 64² chords
/// are the CPU's), and `exact` with at most [`GPU_EXACT_MAX_CHORDS`] chords a side.
pub fn gpu_supports_settings(method: AoMethod, chords: u32) -> bool {
    gpu_supports(method) || chords <= GPU_EXACT_MAX_CHORDS
}

/// Why the GPU does not render `method` with `chords` chords a side, if it does not: the one
/// wording of the refusal.
pub fn gpu_refusal(method: AoMethod, chords: u32) -> Option<String> {
    (!gpu_supports_settings(method, chords)).then(|| {
        format!(
            "the {} method with {chords} chords a side is a CPU-only f64 reference (the GPU's f32 twin takes at most {GPU_EXACT_MAX_CHORDS})",
            method.name()
        )
    })
}

/// Why the GPU cannot hold `scene`'s height maps, if it cannot: every map's f32 samples share
/// one storage binding (`heights`, [`Scene::height_maps`]' order), which the adapter holds to
/// `limit` bytes (`max_storage_buffer_binding_size`; WebGPU's default is 128 MiB). The message
/// gives the total and the limit, and is located at the object of the largest map, where the
/// file wrote its `type`.
pub fn heights_refusal(scene: &Scene, limit: u64) -> Option<String> {
    let owners = scene.height_map_owners();
    let bytes = |m: &crate::heightmap::HeightMap| 4 * m.samples.len() as u64;
    let total: u64 = owners.iter().map(|(m, _)| bytes(m)).sum();
    if total <= limit {
        return None;
    }
    let (largest, owner) = owners.iter().max_by_key(|(m, _)| bytes(m))?;
    let size = |b: u64| match b {
        b if b >= 1 << 20 => format!("{:.1} MiB", b as f64 / f64::from(1 << 20)),
        b => format!("{b} bytes"),
    };
    let message = format!(
        "the scene's {} height maps take {}, more than the {} this GPU binds in one buffer; the largest, {}x{} samples ({}), is this object's: lower its noise `resolution` or use a smaller image",
        owners.len(),
        size(total),
        size(limit),
        largest.width,
        largest.height,
        size(bytes(largest)),
    );
    Some(match owner.place.locate(message.clone()) {
        Some(located) => located.to_string(),
        None => message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two noise height fields of 33² and 65² samples: 4 bytes a sample, 4·(33² + 65²) =
    /// 21 256 bytes in all. At that limit they fit; one byte less, the refusal names the line
    /// of the larger one's `type`, with its caret, as a parse error does.
    #[test]
    fn height_maps_past_the_binding_are_refused_at_the_largest() {
        let text = r#"[camera]
position = [0.0, 2.0, 5.0]
look_at = [0.0, 0.0, 0.0]

[[object]]
type = "heightfield"
size = [4.0, 4.0]
height = 1.0
noise = { resolution = 33 }

[[object]]
type = "heightfield"
size = [4.0, 4.0]
height = 1.0
noise = { resolution = 65 }
"#;
        let scene = crate::scene::parse("maps.toml", text).expect("a valid scene");
        let total = 4 * (33 * 33 + 65 * 65);
        assert_eq!(heights_refusal(&scene, total), None);
        let why = heights_refusal(&scene, total - 1).expect("one byte short");
        let second = text
            .lines()
            .enumerate()
            .filter(|(_, l)| l.starts_with("type"))
            .nth(1)
            .map(|(i, _)| i + 1)
            .expect("two objects");
        assert!(
            why.starts_with(&format!("maps.toml:{second}:8: the scene's 2 height maps")),
            "{why}"
        );
        assert!(why.contains("65x65") && why.contains("\n"), "{why}");
        assert!(why.contains("^"), "the caret: {why}");
    }
}
