// decorrelation = "none": every pixel takes the same samples. CPU twin:
// `cpu::decorrelate::pixel_jitter`.
fn pixel_jitter(pixel: vec2<u32>) -> Jitter {
    return Jitter(vec2<f32>(1.0, 0.0), vec2<f32>(0.0));
}
