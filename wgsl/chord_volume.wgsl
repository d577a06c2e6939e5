// Eq. 6 counts every free piece of a chord. CPU twin: `Chord::piece`, FreeLength::Volume.
// The piece of the chord ending at `hi`, next in walk order, is free on [free_lo, free_hi]
// (empty when free_hi <= free_lo) and solid on the rest.
fn chord_piece(c: ptr<function, Chord>, hi: f32, free_lo: f32, free_hi: f32) {
    if free_hi > free_lo {
        _ = chord_add(c, free_lo, free_hi);
    }
}
