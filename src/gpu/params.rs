//! The uniform block of `wgsl/common.wgsl`, filled from the same `AoParams` and `StepPolicy`
//! that the CPU mirror reads, and the sample buffers.

use bytemuck::{Pod, Zeroable};

use crate::contract::StepPolicy;
use crate::contract::reach::MAX_REACH_PLANES;
use crate::contract::samples::fibonacci_disk;
use crate::contract::{AoParams, Membership, codes};
use crate::scene::Scene;

/// Declares a uniform block's Rust twin with [`FIELDS`](GpuParams::FIELDS), each field's
/// name and byte offset, which a test holds to naga's layout of the WGSL struct.
macro_rules! uniform_block {
    ($(#[$meta:meta])* pub struct $name:ident { $(pub $field:ident: $ty:ty,)* }) => {
        $(#[$meta])*
        pub struct $name { $(pub $field: $ty,)* }

        impl $name {
            /// Each field's name and byte offset, in order.
            pub const FIELDS: &'static [(&'static str, usize)] =
                &[$((stringify!($field), std::mem::offset_of!($name, $field)),)*];
        }
    };
}
pub(super) use uniform_block;

uniform_block! {
    /// `struct Params` of `wgsl/common.wgsl`, field for field (tests/shaders.rs holds the
    /// names and offsets to naga's layout).
    #[repr(C)]
    #[derive(Clone, Copy, Debug, Pod, Zeroable)]
    pub struct GpuParams {
        pub camera_position: [f32; 4],
        pub camera_right: [f32; 4],
        pub camera_up: [f32; 4],
        pub camera_forward: [f32; 4],
        pub size: [f32; 4],
        pub march: [f32; 4],
        pub radius: f32,
        pub derivative_step: f32,
        pub parallel_eps: f32,
        pub filter_depth_limit: f32,
        pub max_steps: u32,
        pub samples: u32,
        pub rays: u32,
        pub counts_pad: u32,
        pub normalization: u32,
        pub frame_index: u32,
        pub membership_kind: u32,
        pub modes_pad: u32,
        pub tau: f32,
        pub membership_cutoff: f32,
        pub membership_pad: [f32; 2],
        pub derivative_step_per_distance: f32,
        pub newton_min_slope: f32,
        pub chords: f32,
        pub frame_weight: f32,
        pub denoise_plane: f32,
        pub denoise_plane_cutoff: f32,
        pub denoise_distance: f32,
        pub denoise_normal_cutoff: f32,
        pub shadow_steps: u32,
        pub reach_plane_count: u32,
        pub knobs_pad: [u32; 2],
        pub sky: [f32; 4],
        pub sun_direction: [f32; 4],
        pub sun_color: [f32; 4],
        pub rotations: [[f32; 4]; 16],
        pub environment: [f32; 4],
        pub environment_sh: [[f32; 4]; 9],
        pub reach: [f32; 4],
        pub reach_planes: [[f32; 4]; MAX_REACH_PLANES],
        pub reach_tops: [f32; MAX_REACH_PLANES],
        pub reach_margin: [f32; 4],
    }
}

fn v4(v: glam::DVec3, w: f32) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w]
}

impl GpuParams {
    /// The block for a frame of `scene`; `accumulated` is the number of frames in the history
    /// this one is blended into (0: none, or no accumulation).
    pub fn new(scene: &Scene, ao: &AoParams, policy: &StepPolicy, accumulated: u32) -> Self {
        let cam = &scene.camera;
        let (right, up, forward) = cam.frame();
        let (w, h) = (scene.image.width(), scene.image.height());
        let tan_half = (0.5 * cam.fov_y).to_radians().tan() as f32;
        let tau = match ao.membership {
            Membership::Exponential { tau } => tau as f32,
            _ => 0.0,
        };
        let mut rotations = [[0.0; 4]; 16];
        for (slot, r) in rotations.iter_mut().zip(ao.rotations.iter()) {
            *slot = [r[0], r[1], 0.0, 0.0];
        }
        let (sun_direction, sun_color) = match &scene.lighting.sun {
            Some(sun) => (
                v4(sun.direction.get(), 1.0),
                [sun.color[0], sun.color[1], sun.color[2], 0.0],
            ),
            None => ([0.0; 4], [0.0; 4]),
        };
        let sky = scene.lighting.sky;
        Self {
            camera_position: v4(cam.position, tan_half),
            camera_right: v4(right, w as f32 / h as f32),
            camera_up: v4(up, 0.0),
            camera_forward: v4(forward, 0.0),
            size: [w as f32, h as f32, policy.newton_floor, 0.0],
            march: [
                policy.t_max,
                policy.min_eps,
                policy.pixel_cone,
                policy.normal_step,
            ],
            radius: ao.radius,
            derivative_step: ao.derivative_step,
            parallel_eps: ao.parallel_eps,
            filter_depth_limit: ao.filter_depth_limit,
            max_steps: policy.max_steps,
            samples: ao.samples.len() as u32,
            rays: ao.rays,
            counts_pad: 0,
            normalization: codes::normalization_code(ao.normalization),
            frame_index: ao.frame_index,
            membership_kind: codes::membership_code(ao.membership),
            modes_pad: 0,
            tau,
            membership_cutoff: ao.membership.max_distance(ao.radius as f64) as f32,
            membership_pad: [0.0; 2],
            derivative_step_per_distance: ao.derivative_step_per_distance,
            newton_min_slope: crate::contract::NEWTON_MIN_SLOPE,
            chords: ao.chords as f32,
            frame_weight: crate::contract::accumulate_weight(accumulated),
            denoise_plane: ao.edge_aware.plane,
            denoise_plane_cutoff: ao.edge_aware.plane_cutoff,
            denoise_distance: ao.edge_aware.distance,
            denoise_normal_cutoff: ao.edge_aware.normal_cutoff,
            // Newton steps and the derivative are baked into the shader by codegen.
            shadow_steps: policy.shadow_steps,
            reach_plane_count: policy.reach.map_or(0, |r| r.plane_count),
            knobs_pad: [0; 2],
            sky: [sky[0], sky[1], sky[2], 0.0],
            sun_direction,
            sun_color,
            rotations,
            environment: match &scene.lighting.environment {
                Some(env) => [
                    env.width as f32,
                    env.height as f32,
                    1.0,
                    if scene.lighting.bent_normal { 1.0 } else { 0.0 },
                ],
                None => [0.0; 4],
            },
            environment_sh: match &scene.lighting.environment {
                Some(env) => env.sh.map(|c| [c[0], c[1], c[2], 0.0]),
                None => [[0.0; 4]; 9],
            },
            reach: match &policy.reach {
                Some(r) => [r.center.x, r.center.y, r.center.z, r.radius],
                None => [0.0, 0.0, 0.0, -1.0],
            },
            reach_planes: policy
                .reach
                .map_or([[0.0; 4]; MAX_REACH_PLANES], |r| r.planes),
            reach_tops: policy.reach.map_or([0.0; MAX_REACH_PLANES], |r| r.tops),
            reach_margin: policy
                .reach
                .map_or([0.0; 4], |r| [r.margin[0], r.margin[1], 0.0, 0.0]),
        }
    }
}

uniform_block! {
    /// `struct Sample` of `wgsl/ao_pass.wgsl`, field for field (tests/shaders.rs holds the
    /// names and offsets to naga's layout).
    #[repr(C)]
    #[derive(Clone, Copy, Debug, Pod, Zeroable)]
    pub struct GpuSample {
        pub disk: [f32; 2],
        pub radius: f32,
        pub xi: f32,
        pub direction: [f32; 2],
        pub area: f32,
        pub ball_height: f32,
        pub ball: [f32; 3],
        pub pad0: f32,
        pub ball_direction: [f32; 2],
        pub pad1: [f32; 2],
    }
}

/// The `samples` buffer: each sample of the set with the per-pixel pattern's view of it.
pub fn sample_buffer(ao: &AoParams) -> Vec<GpuSample> {
    let s = &ao.samples;
    (0..s.len())
        .map(|i| GpuSample {
            disk: s.disk[i],
            radius: ao.containment_radii[i],
            xi: s.radius_xi[i],
            direction: s.strata.direction[i],
            area: s.strata.area[i],
            ball_height: s.strata.ball_height[i],
            ball: s.ball[i],
            pad0: 0.0,
            ball_direction: s.strata.ball_direction[i],
            pad1: [0.0; 2],
        })
        .collect()
}

/// The `pattern_rotations` buffer of the per-pixel pattern.
pub fn pattern_buffer(ao: &AoParams) -> Vec<[f32; 2]> {
    ao.pattern_rotations.clone()
}

/// The `environment` buffer: the kept environment map's linear radiance, (r, g, b, 0) per
/// pixel, or one black pixel when there is none (a binding cannot be empty).
pub fn environment_buffer(scene: &Scene) -> Vec<[f32; 4]> {
    match &scene.lighting.environment {
        Some(env) => env.pixels.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect(),
        None => vec![[0.0; 4]],
    }
}

/// The `ray_dirs` buffer of the ray-traced estimator: the same Fibonacci disk points as
/// `cpu::ao_raytraced`, computed in f64 here rather than in f32 on the GPU, (x, y) and their
/// direction (x, y) / r, which the per-pixel pattern moves along its ring.
pub fn ray_buffer(ao: &AoParams) -> Vec<[f32; 4]> {
    (0..ao.rays as usize)
        .map(|i| {
            let [x, y] = fibonacci_disk(i, ao.rays as usize);
            let r = x.hypot(y);
            [x as f32, y as f32, (x / r) as f32, (y / r) as f32]
        })
        .collect()
}
