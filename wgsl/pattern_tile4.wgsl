// decorrelation = "tile4", the paper's interleaved sampling (Section 3.3): 16 rotations of the
// sample set over a repeating 4x4 tile. CPU twin: `cpu::decorrelate::pixel_jitter`.
fn pixel_jitter(pixel: vec2<u32>) -> Jitter {
    return Jitter(params.rotations[(pixel.x % 4u) + 4u * (pixel.y % 4u)].xy, vec2<f32>(0.0));
}
