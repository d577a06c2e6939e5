//! The browser's entry points: parse a scene's text (with the files it names, which the page
//! fetches by URL relative to the scene), render it on the page's WebGPU device with the same
//! codegen and renderer as the native GPU backend, and compose it as the native viewer does
//! (`gpu::Presenter`: compare split, AO only, heat map against the reference) into 8-bit pixels
//! for a canvas. The page (`web/static/main.js`) owns the editor, the controls and the canvas.

use std::cell::RefCell;
use std::collections::HashMap;

use sdf_vao::contract::AoMethod;
use sdf_vao::contract::{gpu_reference_scene as reference_scene, reference_label};
use sdf_vao::gpu::{GpuContext, GpuFrame, GpuRenderer, Panels, Presenter};
use sdf_vao::present::{Composite, HEAT_SCALE, Show};
use sdf_vao::scene::{AoOverrides, Length, SampleCount, Scene};
use wasm_bindgen::prelude::*;

/// What the page renders with: one device, its pipelines, and compare mode's last reference.
struct Viewer {
    renderer: GpuRenderer,
    presenter: Presenter,
    /// The page's canvas as a WebGPU surface, and its configuration (its size follows the
    /// frame's); `None` where the page reads frames back instead.
    surface: Option<(wgpu::Surface<'static>, wgpu::SurfaceConfiguration)>,
    /// The reference of the last frame that wanted one, and the scene it was rendered for.
    reference: Option<(Scene, GpuFrame)>,
    /// Accumulation: the shown scene the history holds frames of, and the last frame k blended
    /// into it (the picture is then that of k + 1 frames, as the native viewer's).
    accumulated: Option<(Scene, u32)>,
}

/// The scene the page shows: its name in messages, its text, and the scene parsed from it.
struct Parsed {
    name: String,
    text: String,
    scene: Scene,
}

thread_local! {
    /// The viewer, opened once by [`start`]; taken out while a frame renders.
    static VIEWER: RefCell<Option<Viewer>> = const { RefCell::new(None) };
    static PARSED: RefCell<Option<Parsed>> = const { RefCell::new(None) };
    /// The files scenes name, by the path as written, as the page fetched them (or why not).
    static ASSETS: RefCell<HashMap<String, Result<Vec<u8>, String>>> =
        RefCell::new(HashMap::new());
}

fn js_error(e: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&e.to_string())
}

/// Opens the browser's WebGPU adapter; returns its name. With a `canvas`, frames are
/// presented on it as a WebGPU canvas context; without, [`render`] returns their pixels.
#[wasm_bindgen]
pub async fn start(canvas: Option<web_sys::HtmlCanvasElement>) -> Result<String, JsValue> {
    let webgpu = |e: &dyn std::fmt::Display| js_error(format!("WebGPU: {e}"));
    let (context, surface) = match canvas {
        None => (
            GpuContext::new(wgpu::Backends::BROWSER_WEBGPU)
                .await
                .map_err(|e| webgpu(&e))?,
            None,
        ),
        Some(canvas) => {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = wgpu::Backends::BROWSER_WEBGPU;
            let instance = wgpu::Instance::new(desc);
            let surface = instance
                .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
                .map_err(|e| webgpu(&e))?;
            let adapter = instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    compatible_surface: Some(&surface),
                    ..Default::default()
                })
                .await
                .map_err(|e| webgpu(&e))?;
            let format = surface
                .get_capabilities(&adapter)
                .formats
                .first()
                .copied()
                .ok_or_else(|| webgpu(&"the canvas takes no format"))?;
            let context = GpuContext::from_adapter(adapter)
                .await
                .map_err(|e| webgpu(&e))?;
            let config = wgpu::SurfaceConfiguration {
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                format,
                width: 0,
                height: 0,
                present_mode: wgpu::PresentMode::Fifo,
                desired_maximum_frame_latency: 2,
                alpha_mode: wgpu::CompositeAlphaMode::Opaque,
                view_formats: vec![],
                color_space: wgpu::SurfaceColorSpace::Auto,
            };
            (context, Some((surface, config)))
        }
    };
    let mut name = match context.info.name.as_str() {
        "" => "WebGPU".to_string(),
        adapter => format!("WebGPU: {adapter}"),
    };
    if !context.timestamps {
        name.push_str(" (no timestamp queries)");
    }
    let presenter = Presenter::new(&context).map_err(js_error)?;
    VIEWER.with(|v| {
        *v.borrow_mut() = Some(Viewer {
            renderer: GpuRenderer::new(context),
            presenter,
            surface,
            reference: None,
            accumulated: None,
        })
    });
    Ok(name)
}

/// Parses the scene `text` (named `name` in messages) for the next [`render`]s. Returns the
/// path of a file the scene names that the page has not fetched yet ([`add_asset`] it, or
/// [`asset_failed`], and parse again), or nothing once the scene is parsed. A scene error is
/// thrown as its located message (`file:line:col: message` and the line).
#[wasm_bindgen]
pub fn parse(name: String, text: String) -> Result<Option<String>, JsValue> {
    let current = PARSED.with(|p| {
        p.borrow()
            .as_ref()
            .is_some_and(|p| p.name == name && p.text == text)
    });
    if current {
        return Ok(None);
    }
    let missing = RefCell::new(None);
    let lookup = |path: &str| {
        ASSETS.with(|a| match a.borrow().get(path) {
            Some(file) => file.clone(),
            None => {
                *missing.borrow_mut() = Some(path.to_string());
                Err("not fetched yet".to_string())
            }
        })
    };
    let result = sdf_vao::scene::parse_with_assets(&name, &text, &lookup);
    if let Some(path) = missing.into_inner() {
        return Ok(Some(path));
    }
    let scene = result.map_err(js_error)?;
    PARSED.with(|p| *p.borrow_mut() = Some(Parsed { name, text, scene }));
    Ok(None)
}

/// The parsed scene's own n and R (`[ao] samples` and `radius`), which the page's fields show
/// until the user sets them; empty before a scene is parsed.
#[wasm_bindgen]
pub fn scene_values() -> Vec<f64> {
    PARSED.with(|p| {
        p.borrow().as_ref().map_or_else(Vec::new, |p| {
            vec![f64::from(p.scene.ao.samples.get()), p.scene.ao.radius.get()]
        })
    })
}

/// The file at `path` (as the scene writes it), fetched by the page.
#[wasm_bindgen]
pub fn add_asset(path: String, bytes: Vec<u8>) {
    ASSETS.with(|a| a.borrow_mut().insert(path, Ok(bytes)));
}

/// Why the page could not fetch `path`: the parse reports it at the scene's line.
#[wasm_bindgen]
pub fn asset_failed(path: String, message: String) {
    ASSETS.with(|a| a.borrow_mut().insert(path, Err(message)));
}

/// Forgets the fetched files: a scene from another URL names its own.
#[wasm_bindgen]
pub fn forget_assets() {
    ASSETS.with(|a| a.borrow_mut().clear());
    PARSED.with(|p| *p.borrow_mut() = None);
}

/// How the page renders the parsed scene: its own settings, the view's orbit about `look_at`,
/// and the native viewer's compare mode.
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
    /// Compare mode: the canvas split down the middle, its right half showing the method
    /// `right_method` (an index into `methods()`) or, for −1, the reference.
    pub split: bool,
    pub right_method: i32,
    /// Each half whose reference is the one drawn shows |AO − reference| on magma, 0 to 0.1.
    pub heat: bool,
    /// The most frames a still view accumulates (1: none); 0 for the default, 64.
    pub accumulate: u32,
    /// Read this frame back (its [`Picture::pixels`]) instead of presenting it on the canvas:
    /// what a page without a canvas surface does always, and Save PNG once.
    pub read_back: bool,
}

#[wasm_bindgen]
impl View {
    #[wasm_bindgen(constructor)]
    pub fn new() -> View {
        View {
            method: -1,
            right_method: -1,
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

fn method(index: i32) -> Option<AoMethod> {
    usize::try_from(index)
        .ok()
        .and_then(|i| AoMethod::ALL.get(i).copied())
}

/// A composed frame: RGBA pixels, and what the HUD reports of it.
#[wasm_bindgen]
pub struct Picture {
    pixels: Vec<u8>,
    passes: Vec<String>,
    pass_ms: Vec<f64>,
    right_label: String,
    reference_rendered: bool,
    frames: u32,
    accumulating: bool,
}

#[wasm_bindgen]
impl Picture {
    /// RGBA, 8 bits, sRGB: what the native viewer's screenshot holds.
    #[wasm_bindgen(getter)]
    pub fn pixels(&self) -> Vec<u8> {
        self.pixels.clone()
    }

    /// The left half's passes, and each one's GPU milliseconds from timestamp queries; empty
    /// when the adapter has none.
    #[wasm_bindgen(getter)]
    pub fn passes(&self) -> Vec<String> {
        self.passes.clone()
    }

    #[wasm_bindgen(getter)]
    pub fn pass_ms(&self) -> Vec<f64> {
        self.pass_ms.clone()
    }

    /// What the right half shows in compare mode.
    #[wasm_bindgen(getter)]
    pub fn right_label(&self) -> String {
        self.right_label.clone()
    }

    /// Whether this frame rendered the reference (its wall time holds it), rather than keeping
    /// the last one.
    #[wasm_bindgen(getter)]
    pub fn reference_rendered(&self) -> bool {
        self.reference_rendered
    }

    /// The frames the left half's picture averages: 1, or, while the view holds still and its
    /// scene can accumulate, one more each frame up to the view's `accumulate`.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Whether the next frame of the same view blends into this one (below the cap).
    #[wasm_bindgen(getter)]
    pub fn accumulating(&self) -> bool {
        self.accumulating
    }
}

/// The frames a still view accumulates unless the page asks otherwise.
const DEFAULT_ACCUMULATE: u32 = 64;

/// The parsed scene with the view's settings and orbit.
fn shown_scene(scene: &Scene, view: &View) -> Result<Scene, String> {
    let mut scene = scene.clone();
    if view.width > 0 && view.height > 0 {
        scene.image = sdf_vao::scene::ImageSize::new(view.width, view.height)?;
    }
    // The page's fields, 0 where they keep the scene's value, through the one override type.
    let overrides = AoOverrides {
        samples: (view.samples > 0)
            .then(|| SampleCount::new(view.samples))
            .transpose()?,
        radius: (view.radius > 0.0)
            .then(|| Length::new(view.radius))
            .transpose()?,
        method: method(view.method),
        ..AoOverrides::default()
    };
    overrides.apply(&mut scene.ao).map_err(|(_, m)| m)?;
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

/// Renders the parsed scene with `view` and composes it as the native viewer does. Throws a
/// settings error or the GPU's message; the page keeps its last picture.
#[wasm_bindgen]
pub async fn render(view: View) -> Result<Picture, JsValue> {
    let (name, scene) = PARSED
        .with(|p| {
            p.borrow()
                .as_ref()
                .map(|p| (p.name.clone(), shown_scene(&p.scene, &view)))
        })
        .ok_or_else(|| js_error("no scene is parsed"))?;
    let scene = scene.map_err(js_error)?;
    let mut viewer = VIEWER
        .with(|v| v.borrow_mut().take())
        .ok_or_else(|| js_error("the renderer is not started, or busy"))?;
    let picture = compose(&mut viewer, &name, &scene, &view).await;
    VIEWER.with(|v| *v.borrow_mut() = Some(viewer));
    picture.map_err(js_error)
}

/// The frame of `shown`, compare mode's right half and reference, and their composite.
async fn compose(
    viewer: &mut Viewer,
    name: &str,
    shown: &Scene,
    view: &View,
) -> Result<Picture, String> {
    let gpu = |e: sdf_vao::gpu::GpuError| e.to_string();
    // A still view accumulates, as the native viewer does (`viewer::App::accumulation`): frame
    // k takes frame index k and blends into the k before it; the other method of compare mode
    // draws from another preparation each frame, whose history would not survive.
    let cap = match view.accumulate {
        0 => DEFAULT_ACCUMULATE,
        k => k.min(sdf_vao::contract::MAX_ACCUMULATE),
    };
    let mut accumulating = shown.clone();
    accumulating.ao.accumulate = sdf_vao::contract::MAX_ACCUMULATE;
    let other_half = view.split && method(view.right_method).is_some();
    let accumulates = cap > 1 && !other_half && accumulating.ao.check_accumulate().is_ok();
    let k = match &viewer.accumulated {
        Some((s, k)) if accumulates && s == shown => (k + 1).min(cap - 1),
        _ => 0,
    };
    let left = if accumulates {
        accumulating.ao.frame_index = k;
        let built = viewer.renderer.preparations();
        let frame = viewer
            .renderer
            .render_accumulating_on_gpu(name, &accumulating, true, k)
            .await
            .map_err(gpu)?;
        if k > 0 && viewer.renderer.preparations() != built {
            // A new preparation has no history: start again.
            accumulating.ao.frame_index = 0;
            viewer.accumulated = Some((shown.clone(), 0));
            viewer
                .renderer
                .render_accumulating_on_gpu(name, &accumulating, true, 0)
                .await
                .map_err(gpu)?
        } else {
            viewer.accumulated = Some((shown.clone(), k));
            frame
        }
    } else {
        viewer.accumulated = None;
        viewer
            .renderer
            .render_on_gpu(name, shown, true)
            .await
            .map_err(gpu)?
    };
    let frames = match &viewer.accumulated {
        Some((_, k)) => k + 1,
        None => 1,
    };
    let reference_for = reference_scene(shown);
    let wants_reference = view.heat || (view.split && method(view.right_method).is_none());
    let kept = matches!(&viewer.reference, Some((s, _)) if *s == reference_for);
    if wants_reference && !kept {
        // Rendered in one band, on a preparation of its own that no later frame draws over.
        let mut banded = viewer.renderer.begin_banded(name, &reference_for);
        viewer
            .renderer
            .advance(&mut banded, reference_for.image.height())
            .await
            .map_err(gpu)?;
        viewer.reference = banded.into_frame().map(|f| (reference_for.clone(), f));
    }
    let reference_rendered = wants_reference && !kept;
    let reference = viewer
        .reference
        .as_ref()
        .filter(|_| wants_reference)
        .map(|(_, f)| f.clone());
    let plain = if view.ao_only { Show::Ao } else { Show::Color };
    // A half shows its heat map when the reference drawn is its own (containment's is
    // `raytraced`, the other methods' `exact`).
    let own = |half: &Scene| {
        if view.heat && reference.is_some() && reference_scene(half) == reference_for {
            Show::Heat
        } else {
            plain
        }
    };
    let (right, right_show, right_label) = match (view.split, method(view.right_method)) {
        (false, _) => (None, plain, String::new()),
        (true, None) => (reference.clone(), plain, reference_label(&reference_for)),
        (true, Some(m)) => {
            let mut other = shown.clone();
            other.ao.method = m;
            let frame = viewer
                .renderer
                .render_on_gpu(name, &other, false)
                .await
                .map_err(gpu)?;
            let show = own(&other);
            (
                Some(frame),
                show,
                format!("{} n={}", m.name(), other.ao.samples.get()),
            )
        }
    };
    let layout = Composite {
        split: view.split.then_some(left.width / 2),
        left: own(shown),
        right: right_show,
        heat_scale: HEAT_SCALE,
    };
    let panels = Panels {
        left: &left,
        right: right.as_ref(),
        reference: reference.as_ref(),
    };
    let context = &viewer.renderer.context;
    let mut pixels = Vec::new();
    match viewer.surface.as_mut().filter(|_| !view.read_back) {
        Some((surface, config)) => {
            if (config.width, config.height) != (left.width, left.height) {
                config.width = left.width;
                config.height = left.height;
                surface.configure(&context.device, config);
            }
            let frame = match surface.get_current_texture() {
                wgpu::CurrentSurfaceTexture::Success(t)
                | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
                _ => {
                    // Lost or outdated: configured again, drawn by the next frame.
                    surface.configure(&context.device, config);
                    return Err("the canvas lost its texture; the next frame draws".into());
                }
            };
            let target = frame.texture.create_view(&Default::default());
            viewer
                .presenter
                .draw(context, &panels, &layout, &target, config.format, false)
                .await
                .map_err(gpu)?;
            context.queue.present(frame);
        }
        None => {
            let rgb = viewer
                .presenter
                .read_back(context, &panels, &layout)
                .await
                .map_err(gpu)?;
            pixels.reserve(rgb.len() / 3 * 4);
            for px in rgb.chunks_exact(3) {
                pixels.extend_from_slice(&[px[0], px[1], px[2], 255]);
            }
        }
    }
    let (passes, pass_ms) = left
        .times
        .map(|t| t.passes())
        .unwrap_or_default()
        .into_iter()
        .map(|(name, ms)| (name.to_string(), ms))
        .unzip();
    Ok(Picture {
        pixels,
        passes,
        pass_ms,
        right_label,
        reference_rendered,
        frames,
        accumulating: accumulates && frames < cap,
    })
}
