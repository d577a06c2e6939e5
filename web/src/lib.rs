//! The browser's entry points: parse a scene's text, render it on the page's WebGPU device with
//! the same codegen and renderer as the native GPU backend, and hand back its 8-bit pixels for a
//! canvas. The page (`web/static/main.js`) owns the editor, the controls and the canvas.

use std::cell::RefCell;

use sdf_vao::gpu::{GpuContext, GpuRenderer};
use sdf_vao::output::Channel;
use sdf_vao::scene::{Length, SampleCount, Scene};
use sdf_vao::spec::AoMethod;
use wasm_bindgen::prelude::*;

thread_local! {
    /// The renderer, opened once by [`start`]; taken out while a frame renders.
    static RENDERER: RefCell<Option<GpuRenderer>> = const { RefCell::new(None) };
}

/// Opens the browser's WebGPU adapter; returns its name.
#[wasm_bindgen]
pub async fn start() -> Result<String, JsValue> {
    let context = GpuContext::new(wgpu::Backends::BROWSER_WEBGPU)
        .await
        .map_err(|e| JsValue::from_str(&format!("WebGPU: {e}")))?;
    let name = match context.info.name.as_str() {
        "" => "WebGPU".to_string(),
        adapter => format!("WebGPU: {adapter}"),
    };
    RENDERER.with(|r| *r.borrow_mut() = Some(GpuRenderer::new(context)));
    Ok(name)
}

/// How the page renders a scene: its own settings, and the view's orbit about `look_at`.
#[wasm_bindgen]
#[derive(Clone, Copy, Default)]
pub struct View {
    pub width: u32,
    pub height: u32,
    /// 0: the scene's; else this n.
    pub samples: u32,
    /// 0: the scene's; else this R.
    pub radius: f64,
    /// Index into `methods()`, or −1 for the scene's.
    pub method: i32,
    pub ao_only: bool,
    /// Degrees about the world's up axis and about the camera's right axis.
    pub yaw: f64,
    pub pitch: f64,
    /// The camera's distance to `look_at`, as a factor.
    pub zoom: f64,
    /// The look-at point's shift, in units of that distance, along the camera's right and up.
    pub pan_x: f64,
    pub pan_y: f64,
}

#[wasm_bindgen]
impl View {
    #[wasm_bindgen(constructor)]
    pub fn new() -> View {
        View {
            method: -1,
            zoom: 1.0,
            ..View::default()
        }
    }
}

/// The GPU's AO methods, by name, in the order `View::method` counts them.
#[wasm_bindgen]
pub fn methods() -> Vec<String> {
    AoMethod::ALL.iter().map(|m| m.name().to_string()).collect()
}

/// Parses `text` (named `name` in messages) and applies the view: the scene to render, or the
/// located message (`file:line:col: message` and the line).
fn scene_for(name: &str, text: &str, view: &View) -> Result<Scene, String> {
    let mut scene = sdf_vao::parse(name, text).map_err(|e| e.to_string())?;
    if view.width > 0 && view.height > 0 {
        scene.image = sdf_vao::scene::ImageSize::new(view.width, view.height)?;
    }
    if view.samples > 0 {
        scene.ao.samples = SampleCount::new(view.samples)?;
    }
    if view.radius > 0.0 {
        scene.ao.radius = Length::new(view.radius)?;
    }
    if let Some(&m) = usize::try_from(view.method)
        .ok()
        .and_then(|i| AoMethod::ALL.get(i))
    {
        scene.ao.method = m;
    }
    orbit(&mut scene, view);
    Ok(scene)
}

/// Moves the camera by the view's orbit (yaw about the camera's up axis, pitch up to 89° from
/// the horizon either way), zoom and pan about the scene's `look_at`.
fn orbit(scene: &mut Scene, view: &View) {
    let camera = &mut scene.camera;
    let (right, up, _) = camera.frame();
    let axis = camera.up.get();
    let side = right.cross(axis);
    let offset = camera.position - camera.look_at;
    let distance = offset.length();
    let azimuth = offset.dot(side).atan2(offset.dot(right)) + view.yaw.to_radians();
    let limit = 89f64.to_radians();
    let elevation = ((offset.dot(axis) / distance).clamp(-1.0, 1.0).asin()
        + view.pitch.to_radians())
    .clamp(-limit, limit);
    let direction =
        (right * azimuth.cos() + side * azimuth.sin()) * elevation.cos() + axis * elevation.sin();
    let target = camera.look_at + (right * view.pan_x + up * view.pan_y) * distance;
    camera.look_at = target;
    camera.position = target + direction * distance * view.zoom.clamp(0.05, 20.0);
}

/// Renders the scene `text` (named `name` in messages) with `view`, and returns its pixels as
/// RGBA, 8 bits, sRGB: what the native `render` writes to an 8-bit PNG. A scene error is
/// thrown as its located message; the page keeps its last picture.
#[wasm_bindgen]
pub async fn render(name: String, text: String, view: View) -> Result<Vec<u8>, JsValue> {
    let scene = scene_for(&name, &text, &view).map_err(|e| JsValue::from_str(&e))?;
    let mut renderer = RENDERER
        .with(|r| r.borrow_mut().take())
        .ok_or_else(|| JsValue::from_str("the renderer is not started, or busy"))?;
    let frame = renderer.render(&name, &scene).await;
    RENDERER.with(|r| *r.borrow_mut() = Some(renderer));
    let frame = frame.map_err(|e| JsValue::from_str(&e.to_string()))?;
    let channel = if view.ao_only {
        Channel::AoOnly
    } else {
        Channel::Color
    };
    let rgb = sdf_vao::output::rgb8(&frame, channel);
    let mut rgba = Vec::with_capacity(rgb.len() / 3 * 4);
    for px in rgb.chunks_exact(3) {
        rgba.extend_from_slice(&[px[0], px[1], px[2], 255]);
    }
    Ok(rgba)
}
