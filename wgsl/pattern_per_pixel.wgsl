// decorrelation = "per_pixel": each pixel's rotation and shifts from Roberts' R3 sequence at the
// pixel's index along a Hilbert curve over PATTERN_TILE-sided tiles, moved on by
// PATTERN_FRAME_STRIDE points a frame (params.frame_index is the frame index), in fixed point so
// that both backends compute the same bits. CPU twin: `cpu::decorrelate::per_pixel_jitter`. The
// constants come from contract::samples (contract::codes).

@group(0) @binding(9) var<storage, read> pattern_rotations: array<vec2<f32>>;

// The index of the pixel along the Hilbert curve through its tile.
fn hilbert_index(pixel: vec2<u32>) -> u32 {
    let n = PATTERN_TILE;
    var x = pixel.x % n;
    var y = pixel.y % n;
    var d = 0u;
    for (var s = n / 2u; s > 0u; s /= 2u) {
        let rx = select(0u, 1u, (x & s) > 0u);
        let ry = select(0u, 1u, (y & s) > 0u);
        d += s * s * ((3u * rx) ^ ry);
        // Turn the quadrant, so that the curve through it starts where the last one ended.
        if ry == 0u {
            if rx == 1u {
                x = n - 1u - x;
                y = n - 1u - y;
            }
            let t = x;
            x = y;
            y = t;
        }
    }
    return d;
}

fn pixel_jitter(pixel: vec2<u32>) -> Jitter {
    let k = hilbert_index(pixel) + params.frame_index * PATTERN_FRAME_STRIDE;
    let v = vec3<u32>(0x80000000u) + k * R3_FIXED;
    // The top 24 bits of each fraction, as the f32 they are exactly.
    let shift = vec2<f32>(f32(v.y >> 8u), f32(v.z >> 8u)) * (1.0 / 16777216.0);
    return Jitter(pattern_rotations[v.x >> PATTERN_ROTATION_SHIFT], shift);
}
