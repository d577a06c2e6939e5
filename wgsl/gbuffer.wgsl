// The G-buffer and the AO the passes after the raymarch read (f32 bits, raymarch.wgsl), declared
// once for the AO and shade passes and the fused frame, which include each other's files; a pass
// binds only what its entry point reads (gpu::reflect).

@group(0) @binding(2) var gbuf_position: texture_2d<u32>;
@group(0) @binding(3) var gbuf_normal: texture_2d<u32>;
@group(0) @binding(7) var ao_final: texture_2d<u32>;
