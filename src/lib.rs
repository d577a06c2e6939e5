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
//! 1. Numerics: [`numeric`] (the `Real`/`Vector` traits, the generator), [`dual`], [`lanes`]
//!    (packets of points, the CPU's SIMD), [`magma`].
//! 2. Assets: [`heightmap`], [`environment`].
//! 3. The scene model: [`scene`], with its option enums (published by [`contract`]); errors
//!    carry file:line:col.
//! 4. The distance functions: [`sdf`], generic over f32 (the GPU's precision) and f64
//!    (references).
//! 5. The contract both backends consume: [`contract`] (AO parameters, step policy, sample sets).
//! 6. The backends, which never name each other: [`cpu`] (the f32 mirror of every GPU stage and
//!    the f64 ground truths) | [`codegen`] and [`gpu`] (the scene's WGSL, validated by naga, and
//!    the wgpu renderer). Beside them: [`Frame`], [`output`], [`animation`] (GIF, APNG),
//!    [`files`], [`picture`] (FLIP and structure), [`present`] (the viewer's composite).
//! 7. Behind cargo features, on by default: `tools` ([`probe`], [`sweep`], [`regress`],
//!    [`report`], [`shard`]) and `viewer` ([`viewer`]). Without them the library builds for
//!    `wasm32-unknown-unknown`.
//! 8. The command line, `src/main.rs`.
//!
//! # The façade
//!
//! Each public item has one path (`tests/contract.rs::no_public_item_has_two_paths`): a module
//! keeps its parts private and names its API flat, and the crate root re-exports only what
//! lives in a private module. What a user of the library reaches for:
//!
//! - parse: [`scene::parse`], [`scene::parse_with_assets`] (height maps, environments), or
//!   [`files::load_scene`] from a path; [`scene::AoOverrides`] over the `[ao]` settings;
//! - render on the CPU: [`cpu::render`] gives a [`Frame`];
//! - render on the GPU: [`gpu::GpuContext`], then [`gpu::GpuRenderer::render`] (the same
//!   [`Frame`]), or `render_on_gpu` to keep it there for the [`present`] composite;
//! - what the GPU can render: [`contract::capability`];
//! - write it: [`output`] (PNG, EXR, written whole or not at all);
//! - probe one point with every method: `probe::probe` (`tools`);
//! - regress a suite: `regress::Suite` and `regress::run` (`tools`).

pub mod dual;
pub mod lanes;
pub mod magma;
pub mod numeric;

pub mod environment;
pub mod heightmap;

pub mod scene;

pub mod sdf;

pub mod contract;

pub mod animation;
pub mod codegen;
pub mod cpu;
pub mod files;
pub(crate) mod frame;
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
