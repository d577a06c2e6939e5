// The mirrored repeat a displacement map tiles by. CPU twin: `sdf::mirror_repeat`.

// u in [0, 1], then back down to 0 at 2, and so on: the map tiles without seams.
fn mirror_repeat(u: f32) -> f32 {
    let s = u - 2.0 * floor(u * 0.5);
    return select(s, 2.0 - s, s > 1.0);
}
