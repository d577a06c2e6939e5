// Accumulation (accumulate > 1, and the viewer while nothing moves): the AO pass blends its
// estimate into the running mean of the frames before it, `mean + (estimate - mean) w` with
// w = 1 / (k + 1) for frame k (params.frame_weight; 1 for the first frame, which only stores),
// of the AO and the bent normal. The history is the last frame's AO texel (ao_texel.wgsl),
// copied after each AO pass. CPU twin: `cpu::accumulate`.

@group(0) @binding(13) var ao_history: texture_2d<u32>;

fn ao_output(pixel: vec2<u32>, estimate: vec4<f32>) -> vec4<f32> {
    let w = params.frame_weight;
    if w >= 1.0 {
        return estimate;
    }
    let last = ao_texel_unpack(textureLoad(ao_history, pixel, 0));
    let mean = vec4<f32>(last.ao, last.bent);
    return mean + (estimate - mean) * w;
}
