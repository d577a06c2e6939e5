// The free part of one chord t in [-h, h], as a definition counts it (chord_volume.wgsl or
// chord_first_hit.wgsl define chord_piece). CPU twin: `src/cpu/chord.rs`. A pipe model walks
// the chord from its end on the tangent-plane side and hands over each piece it resolves, in
// walk order; the chord's other factors (height fields, reliefs) leave `clip` of it open.

struct Chord {
    clip: vec2<f32>,
    // The free length and its first moment, the integral of t dt (for the bent normal).
    free: f32,
    moment: f32,
    // First hit: where the free run under way ends so far, whether it has begun to count, and
    // whether it is over.
    run_end: f32,
    started: bool,
    done: bool,
    // Gaps narrower than this are rounding between pieces, not solid: 2^-20 of the chord.
    gap: f32,
}

fn chord_new(clip: vec2<f32>, h: f32) -> Chord {
    return Chord(clip, 0.0, 0.0, -h, false, false, h * (1.0 / 1048576.0));
}

// Adds the free part [lo, hi] as far as the clip leaves it; whether anything was left.
fn chord_add(c: ptr<function, Chord>, lo: f32, hi: f32) -> bool {
    let l = max(lo, (*c).clip.x);
    let u = min(hi, (*c).clip.y);
    if u > l {
        let length = u - l;
        (*c).free += length;
        (*c).moment += 0.5 * (l + u) * length;
        return true;
    }
    return false;
}
