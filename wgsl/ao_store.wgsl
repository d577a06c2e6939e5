// Without accumulation the AO pass stores its estimate as it is.
fn ao_output(pixel: vec2<u32>, estimate: vec4<f32>) -> vec4<f32> {
    return estimate;
}
