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
//! The layers, each using only those above it in this list (docs/architecture.md;
//! `tests/contract.rs` and `python3 ../shared/tools/layers.py src` check the graph):
//!
//! 1. Numerics: [`numeric`] (the `Real`/`Vector` traits, the generator), [`dual`], [`magma`].
//! 2. Assets: [`heightmap`], [`environment`].
//! 3. The scene model: [`scene`], with its option enums in [`scene::options`]; errors carry
//!    file:line:col.
//! 4. The distance functions: [`sdf`], generic over f32 (the GPU's precision) and f64
//!    (references).
//! 5. The contract both backends consume: [`contract`] (AO parameters, step policy, sample sets).
//! 6. The backends, which never name each other: [`cpu`] (the f32 mirror of every GPU stage and
//!    the f64 ground truths) | [`codegen`] and [`gpu`] (the scene's WGSL, validated by naga, and
//!    the wgpu renderer). Beside them: [`frame`], [`output`], [`files`], [`picture`] (FLIP and
//!    structure), [`present`] (the viewer's composite).
//! 7. Behind cargo features, on by default: `tools` ([`probe`], [`sweep`], [`regress`],
//!    [`report`], [`shard`]) and `viewer` ([`viewer`]). Without them the library builds for
//!    `wasm32-unknown-unknown`.
//! 8. The command line, `src/main.rs`.

pub mod dual;
pub mod magma;
pub mod numeric;

pub mod environment;
pub mod heightmap;

pub mod scene;

pub mod sdf;

pub mod contract;

pub mod codegen;
pub mod cpu;
pub mod files;
pub mod frame;
pub mod gpu;
pub mod output;
pub mod picture;
pub mod present;
pub mod text;

#[cfg(feature = "tools")]
pub mod probe;
#[cfg(feature = "tools")]
pub mod regress;
#[cfg(feature = "tools")]
pub mod report;
#[cfg(feature = "tools")]
pub mod shard;
#[cfg(feature = "tools")]
pub mod sweep;
#[cfg(feature = "viewer")]
pub mod viewer;

pub use frame::{Frame, NonFinite};
pub use scene::{Scene, SceneError, parse};
