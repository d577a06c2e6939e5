//! sdf-vao: raymarched signed distance fields shaded with volumetric ambient occlusion (VAO),
//! after Szirmay-Kalos et al., "Volumetric Ambient Occlusion".
//!
//! The data flow, module by module:
//!
//! ```text
//! TOML text ──scene::parse──▶ validated Scene ──cpu::render──▶ Frame ──output──▶ PNG / EXR
//!                                  │                 (sdf: f(p), ao + samples: estimators' inputs)
//!                                  └──probe──▶ every method at one point
//! ```
//!
//! - [`scene`]: the scene language and the validated model; errors carry file:line:col.
//! - [`sdf`]: distance functions, generic over f32 (the GPU's precision) and f64 (references).
//! - [`ao`], [`samples`]: method options and the one source of truth for sample sets.
//! - [`cpu`]: the CPU renderer, the f32 mirror of the GPU stages and the f64 ground truths.
//! - [`frame`], [`output`]: rendered pixels and their encoding.

pub mod ao;
pub mod codegen;
pub mod cpu;
pub mod dual;
pub mod environment;
pub mod files;
pub mod frame;
pub mod gpu;
pub mod heightmap;
pub mod output;
pub mod probe;
pub mod regress;
pub mod report;
pub mod samples;
pub mod scene;
pub mod sdf;
pub mod sweep;
pub mod viewer;

pub use frame::{Frame, NonFinite};
pub use scene::{Scene, SceneError, parse};
