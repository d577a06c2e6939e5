// The first hit counts a chord's first free run from its tangent-plane end, up to the first
// solid point after it. CPU twin: `Chord::piece`, FreeLength::FirstHit.
// The piece of the chord ending at `hi`, next in walk order, is free on [free_lo, free_hi]
// (empty when free_hi <= free_lo) and solid on the rest.
fn chord_piece(c: ptr<function, Chord>, hi: f32, free_lo: f32, free_hi: f32) {
    if (*c).done {
        return;
    }
    let nonempty = free_hi > free_lo;
    if nonempty {
        if (*c).started && free_lo > (*c).run_end + (*c).gap {
            (*c).done = true;
            return;
        }
        if chord_add(c, free_lo, free_hi) {
            (*c).started = true;
        }
        (*c).run_end = free_hi;
    }
    // The run ends at a solid point, or where the other factors' clip does.
    if (*c).started && (!nonempty || free_hi < hi || free_hi >= (*c).clip.y) {
        (*c).done = true;
    }
}
