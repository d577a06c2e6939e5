// The viewer's composite (CPU twin: `present::present`): one frame, or two side by side, each
// half shaded, as AO or as the heat map of its AO's error against the reference, and the HUD
// over them. Written into the window's surface, or into an RGBA8 texture for screenshots.
// Assembled after fullscreen.wgsl (codegen::present_shader).

struct PresentParams {
    // width, height, the first column of the right half (width when not split), 1 when the
    // target encodes sRGB itself
    size: vec4<u32>,
    // what the left and right halves show (present::Show::id), whether a reference is bound
    modes: vec4<u32>,
    // x: the error drawn as the brightest colour of the heat map
    heat: vec4<f32>,
}

@group(0) @binding(0) var<uniform> present: PresentParams;
@group(0) @binding(1) var left_color: texture_2d<u32>;
@group(0) @binding(2) var left_ao: texture_2d<u32>;
@group(0) @binding(3) var right_color: texture_2d<u32>;
@group(0) @binding(4) var right_ao: texture_2d<u32>;
@group(0) @binding(5) var reference_ao: texture_2d<u32>;
@group(0) @binding(6) var hud: texture_2d<f32>;
// FLIP's magma ramp (present::magma), 256 sRGB colours.
@group(0) @binding(7) var<storage, read> magma: array<vec4<f32>, 256>;

// CPU twin: `output::srgb_encode`.
fn srgb_encode(linear: f32) -> f32 {
    let c = clamp(linear, 0.0, 1.0);
    if c <= 0.0031308 {
        return 12.92 * c;
    }
    return 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

fn srgb_decode(encoded: f32) -> f32 {
    let c = clamp(encoded, 0.0, 1.0);
    if c <= 0.04045 {
        return c / 12.92;
    }
    return pow((c + 0.055) / 1.055, 2.4);
}

fn heat(e: f32) -> vec3<f32> {
    let t = clamp(e / present.heat.x, 0.0, 1.0);
    return magma[min(u32(t * 255.0 + 0.5), 255u)].xyz;
}

// What `show` draws at `pixel` of a frame.
fn panel(color: texture_2d<u32>, ao: texture_2d<u32>, show: u32, pixel: vec2<u32>) -> vec3<f32> {
    if show == SHOW_COLOR {
        let c = bitcast<vec3<f32>>(textureLoad(color, pixel, 0).xyz);
        return vec3<f32>(srgb_encode(c.x), srgb_encode(c.y), srgb_encode(c.z));
    }
    let a = bitcast<f32>(textureLoad(ao, pixel, 0).x);
    if show == SHOW_AO {
        return vec3<f32>(clamp(a, 0.0, 1.0));
    }
    if present.modes.z == 0u {
        return vec3<f32>(0.0);
    }
    return heat(abs(a - bitcast<f32>(textureLoad(reference_ao, pixel, 0).x)));
}

@fragment
fn fs_present(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<u32>(frag.xy);
    var rgb: vec3<f32>;
    if pixel.x >= present.size.z {
        rgb = panel(right_color, right_ao, present.modes.y, pixel);
    } else {
        rgb = panel(left_color, left_ao, present.modes.x, pixel);
    }
    if pixel.x == present.size.z {
        rgb = vec3<f32>(1.0);
    }
    // The HUD is premultiplied.
    let h = textureLoad(hud, pixel, 0);
    rgb = clamp(h.xyz + (1.0 - h.w) * rgb, vec3<f32>(0.0), vec3<f32>(1.0));
    if present.size.w == 1u {
        // The target encodes sRGB on store: hand it the linear value of the same code.
        rgb = vec3<f32>(srgb_decode(rgb.x), srgb_decode(rgb.y), srgb_decode(rgb.z));
    }
    return vec4<f32>(rgb, 1.0);
}
