// Certified subdivision of the whole chord (subdivide.wgsl) down to depth PIPE_DEPTH.
// CPU twin: `pipe_models::pipe_free`, PipeModel::Certified.

// 2^(PIPE_DEPTH + 1) - 1 nodes at most.
const PIPE_NODES: u32 = (2u << PIPE_DEPTH) - 1u;

// No budget to share out.
fn walk_start() {}
fn walk_descend(d: u32, used: u32) {}
fn walk_sibling(d: u32) {}

// A node is a leaf at the depth limit. CPU twin: `Subdivision::at_leaf`.
fn node_is_leaf(d: u32, half: f32, used: u32) -> bool {
    return d == PIPE_DEPTH;
}
