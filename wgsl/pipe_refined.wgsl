// Certified subdivision whose effort follows the geometry (subdivide.wgsl): a node is halved
// until it is certified or no longer than 2 PIPE_LEAF_HALF (the scene's leaf limit,
// `AoParams::pipe_leaf_half`), within PIPE_BUDGET evaluations a pipe, shared out between the
// halves of each node (constants codegen emits).
// CPU twin: `pipe_models::pipe_free`, PipeModel::Refined.

const PIPE_NODES: u32 = PIPE_BUDGET;

// By how many evaluations in all the node at each depth on the way to the one under way must be
// done: its share of the budget, 6 bits a depth (PIPE_BUDGET <= 32) packed in one word, which
// stays in a register where an array indexed by depth went to memory and made the AO pass 1.6
// times slower on lavapipe. PIPE_DEPTH, the depth limit, is `MAX_PIPE_DEPTH`, where leaves of
// R/16 on a chord of at most R lie: 5 depths, 30 bits. CPU twin: `Subdivision::ends`.
var<private> pipe_ends: u32;

fn pipe_end(d: u32) -> u32 {
    return (pipe_ends >> (6u * d)) & 63u;
}

fn set_pipe_end(d: u32, end: u32) {
    pipe_ends = (pipe_ends & ~(63u << (6u * d))) | (end << (6u * d));
}

fn walk_start() {
    pipe_ends = PIPE_BUDGET;
}

// A halved node at depth d - 1, `used` evaluations taken: half of what it leaves, rounded up,
// is its first half's share.
fn walk_descend(d: u32, used: u32) {
    set_pipe_end(d, used + (pipe_end(d - 1u) - used + 1u) / 2u);
}

// A second half at depth d ends where its parent does, with what the first half left unspent.
fn walk_sibling(d: u32) {
    set_pipe_end(d, pipe_end(d - 1u));
}

// Below the root (halved wherever it is not certified), a node is a leaf at the depth limit,
// where its share of the budget cannot pay for itself and both halves, or at depth
// PIPE_MIN_DEPTH or below once it is short. CPU twin: `Subdivision::at_leaf`.
fn node_is_leaf(d: u32, half: f32, used: u32) -> bool {
    if d == PIPE_DEPTH {
        return true;
    }
    if d == 0u {
        return false;
    }
    if pipe_end(d) - used < 3u {
        return true;
    }
    return d >= PIPE_MIN_DEPTH && half <= PIPE_LEAF_HALF;
}
