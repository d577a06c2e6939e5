//! sdf-vao: raymarched signed distance fields shaded with volumetric ambient occlusion (VAO),
//! after Szirmay-Kalos et al., "Volumetric Ambient Occlusion".
//!
//! The data flow, module by module:
//!
//! ```text
//! TOML text ──scene::parse──▶ validated Scene ─┬─codegen──▶ WGSL ──naga──▶ gpu (wgpu) ─┐
//!                                               │  (+ codegen::Values)                  ├▶ Frame
//!                                               ├─cpu::render (the f32 mirror, f64 refs)┘
//!                                               └─probe──▶ every method at one point
//! Frame ──output──▶ PNG / EXR;  ──regress / sweep──▶ comparisons, reports
//! GpuFrame ──present (gpu::Presenter)──▶ the viewer's window, with the HUD
//! ```
//!
//! - [`scene`]: the scene language and the validated model; errors carry file:line:col.
//! - [`sdf`]: distance functions, generic over f32 (the GPU's precision) and f64 (references).
//! - [`ao`], [`samples`]: method options and the one source of truth for sample sets.
//! - [`cpu`]: the CPU renderer, the f32 mirror of the GPU stages and the f64 ground truths.
//! - [`codegen`], [`gpu`]: the scene's WGSL, validated by naga, and the wgpu renderer.
//! - [`frame`], [`output`]: rendered pixels and their encoding.
//! - [`present`], [`viewer`]: the live viewer's composite (compare mode, heat map, HUD).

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
pub mod present;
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
