//! The live viewer (`sdf-vao view`): a winit window into which the GPU renderer's frames are
//! composited (`gpu::Presenter`, with the HUD), with the scene file watched and reloaded on
//! save. A scene that fails to load keeps the last good one on screen and shows its error
//! (file:line:col) in the window and on the terminal. Compare mode splits the window between
//! the current method and another one or the reference, and the heat map shows the AO's error
//! against that reference, which is rendered on the GPU a band of rows a frame and cached.
//! `--frames N --screenshot OUT` renders N frames, writes the last and exits, so the viewer
//! runs headless under Xvfb in the tests.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

use crate::gpu::{BandedFrame, GpuContext, GpuFrame, GpuRenderer, Panels, Presenter};
use crate::output::{BitDepth, Channel, FileFormat};
use crate::present::{Composite, HudText, Show};
use crate::scene::Scene;
use crate::spec::AoMethod;

/// One timed action of a `--script` file, the way a test drives the viewer without a person.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Copy a file over another (rewrite the scene as an editor would).
    Copy(PathBuf, PathBuf),
    /// Write the current frame.
    Screenshot(PathBuf),
    /// Press a key (its character, as in the key map).
    Key(String),
    /// Hold the later actions until the reference that compare mode needs is rendered.
    Settle,
    Quit,
}

/// The key map, shown by `h`.
pub const KEYS: [&str; 18] = [
    "1-7  method: volumetric containment raytraced normal_march crytek zbuffer none",
    "+ -  samples n x2 / /2 (in the target-error mode: E x2 / /2)",
    "t    target-error mode on/off (E = 0.01, n the cap)",
    "[ ]  radius R /1.25 / x1.25",
    "tab  compare: split the window (right: the reference or another method)",
    "b    the right half: reference, then each method",
    "e    heat map of |AO - reference| (magma, 0 to 0.1)",
    "i    interleaving and filter on/off",
    "a    pipe axis: view, normal, up",
    "p    pipe definition: volume (Eq. 6) / first_hit",
    "m    pipe model: taylor segments certified adaptive march",
    "o    AO only / shaded      space  pause the animation",
    "left drag  orbit   right drag  pan   wheel  zoom",
    "r    reset the camera",
    "c    print the camera as a [camera] table",
    "s    screenshot beside the scene file",
    "h    this key map",
    "esc  quit",
];

/// The methods keys 1 to 7 select.
const KEY_METHODS: [AoMethod; 7] = [
    AoMethod::Volumetric,
    AoMethod::Containment,
    AoMethod::Raytraced,
    AoMethod::NormalMarch,
    AoMethod::Crytek,
    AoMethod::ZBuffer,
    AoMethod::None,
];

/// The target error `t` switches on.
const DEFAULT_TARGET_ERROR: f64 = 0.01;

/// The error drawn as the brightest colour of the heat map.
pub const HEAT_SCALE: f32 = 0.1;

/// A band of the reference takes about this fraction of a frame's time (at least
/// `MIN_BAND_MS`): frames keep coming at two thirds of their rate while it renders (on
/// lavapipe the exact reference of a 1280×720 frame takes about 9 s).
const REFERENCE_BAND_SHARE: f64 = 0.5;
const MIN_BAND_MS: f64 = 10.0;

/// References kept: switching back to a recent view, R or time shows its heat map at once.
const REFERENCES_KEPT: usize = 4;

/// What the right half shows in compare mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RightHalf {
    /// The reference the current method is scored against (as `sweep` scores it).
    #[default]
    Reference,
    Method(AoMethod),
}

/// The reference the shown scene's AO is compared with: the sweep's (`exact` for estimates of
/// the free volume, `raytraced` with the same membership for the containment test), on the GPU,
/// so `exact` is its f32 twin at `codegen::GPU_EXACT_MAX_CHORDS` chords a side.
pub fn reference_scene(shown: &Scene) -> Scene {
    let mut r = shown.clone();
    r.ao = crate::sweep::reference_settings(&shown.ao);
    if r.ao.method == AoMethod::Exact {
        r.ao.chords = crate::codegen::GPU_EXACT_MAX_CHORDS;
    }
    r
}

/// The camera as a `[camera]` table that can be pasted into a scene file.
pub fn camera_toml(c: &crate::scene::Camera) -> String {
    let v = |p: glam::DVec3| format!("[{:.4}, {:.4}, {:.4}]", p.x, p.y, p.z);
    format!(
        "[camera]\nposition = {}\nlook_at = {}\nup = {}\nfov_y = {:.2}\n",
        v(c.position),
        v(c.look_at),
        v(c.up.get()),
        c.fov_y
    )
}

/// Parses a script: one `SECONDS ACTION ARGS` a line (`copy FROM TO`, `screenshot PATH`,
/// `key K`, `settle`, `quit`), `#` comments and blank lines ignored; paths relative to the
/// script's folder.
pub fn parse_script(text: &str, folder: &Path) -> Result<Vec<(f64, Action)>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let bad = |m: &str| format!("script line {}: {m}: `{line}`", i + 1);
        let words: Vec<&str> = line.split_whitespace().collect();
        let at: f64 = words[0]
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite() && *t >= 0.0)
            .ok_or_else(|| bad("the line must start with a time in seconds"))?;
        let action = match &words[1..] {
            ["copy", from, to] => Action::Copy(folder.join(from), folder.join(to)),
            ["screenshot", path] => Action::Screenshot(folder.join(path)),
            ["key", k] => Action::Key(k.to_string()),
            ["settle"] => Action::Settle,
            ["quit"] => Action::Quit,
            _ => {
                return Err(bad(
                    "expected `copy FROM TO`, `screenshot PATH`, `key K`, `settle` or `quit`",
                ));
            }
        };
        out.push((at, action));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

pub struct ViewOptions {
    pub scene: PathBuf,
    /// Timed actions (`--script`).
    pub script: Vec<(f64, Action)>,
    /// Render this many frames, then stop (with `screenshot`, after writing it).
    pub frames: Option<u32>,
    pub screenshot: Option<PathBuf>,
    /// Override the scene's image size (the window's size).
    pub size: Option<crate::scene::ImageSize>,
    /// Screenshots include the HUD.
    pub hud: bool,
}

/// Opens the window and runs until it closes, or until `frames` frames have been shown.
pub fn run(options: ViewOptions) -> Result<(), String> {
    let scene = load(&options.scene, options.size)?;
    let event_loop = EventLoop::new().map_err(|e| format!("cannot open a window: {e}"))?;
    let (tx, rx) = channel();
    // Watch the scene's folder (editors save by renaming), and pick the file's events.
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        if let Ok(e) = event {
            let _ = tx.send(e.paths);
        }
    })
    .map_err(|e| format!("cannot watch the scene file: {e}"))?;
    let folder = options
        .scene
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    notify::Watcher::watch(&mut watcher, &folder, notify::RecursiveMode::NonRecursive)
        .map_err(|e| format!("cannot watch {}: {e}", folder.display()))?;
    let display = event_loop.owned_display_handle();
    let mut app = App {
        options,
        scene,
        display: Some(display),
        state: None,
        shown: 0,
        changes: rx,
        result: Ok(()),
        start: std::time::Instant::now(),
        next_action: 0,
        reloaded_at: None,
        preparing: None,
        reload_started_at_frame: 0,
        view: ViewState::default(),
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("the window's event loop failed: {e}"))?;
    drop(watcher);
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let times = &app.view.frame_times;
    if !times.is_empty() {
        eprintln!(
            "{} frames, median {:.1} ms a frame (render and composite, as the HUD shows)",
            times.len(),
            median(times.clone())
        );
    }
    let passes = &app.view.pass_history;
    if !passes.is_empty() {
        let of = |f: fn(&crate::gpu::PassTimes) -> f64| {
            median(passes.iter().map(|(t, _)| f(t)).collect())
        };
        eprintln!(
            "median GPU ms per pass (timestamps): raymarch {:.1}, ao {:.1}, filter {:.1}, shade {:.1}, fused {:.1}",
            of(|t| t.raymarch),
            of(|t| t.ao),
            of(|t| t.interleave),
            of(|t| t.shade),
            of(|t| t.fused)
        );
        let overhead = median(passes.iter().map(|(t, frame)| frame - t.total()).collect());
        eprintln!(
            "median ms a frame beyond its passes' GPU time: {overhead:.1} (composite, HUD, uniforms, submission)"
        );
    }
    app.result
}

fn load(path: &Path, size: Option<crate::scene::ImageSize>) -> Result<Scene, String> {
    let mut scene = crate::files::load_scene(path).map_err(|e| e.to_string())?;
    if let Some(s) = size {
        scene.image = s;
    }
    Ok(scene)
}

/// A reloaded scene, once its pipelines are built (or failed to build).
struct Prepared {
    scene: Scene,
    result: Result<(), String>,
    written: Option<std::time::SystemTime>,
}

struct State {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: GpuRenderer,
    presenter: Presenter,
    /// What the last frame drew, for screenshots.
    last: Option<Drawn>,
    /// Finished references, newest last.
    references: Vec<(Scene, GpuFrame)>,
    /// The reference being rendered, a band a frame, and the band's height.
    pending: Option<BandedFrame>,
    band_rows: u32,
    /// How long the last band took (0 once the reference is done).
    band_ms: f64,
}

/// One composite: its frames, layout and HUD, and the scene shown.
struct Drawn {
    scene: Scene,
    left: GpuFrame,
    right: Option<GpuFrame>,
    reference: Option<GpuFrame>,
    layout: Composite,
    hud: HudText,
}

impl State {
    fn reference(&self, scene: &Scene) -> Option<&GpuFrame> {
        self.references
            .iter()
            .rev()
            .find(|(s, _)| s == scene)
            .map(|(_, f)| f)
    }

    /// Renders the next band of the reference for `scene` unless it is cached; returns the
    /// fraction rendered.
    fn advance_reference(
        &mut self,
        name: &str,
        scene: &Scene,
        frame_ms: f64,
    ) -> Result<f64, String> {
        if self.reference(scene).is_some() {
            self.band_ms = 0.0;
            return Ok(1.0);
        }
        let mut pending = match self.pending.take() {
            Some(p) if &p.scene == scene => p,
            _ => self.renderer.begin_banded(name, scene),
        };
        let start = std::time::Instant::now();
        let done = pollster::block_on(self.renderer.advance(&mut pending, self.band_rows))
            .map_err(|e| e.to_string())?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        // The share of the frame's own time, without the last band.
        let budget = (REFERENCE_BAND_SHARE * (frame_ms - self.band_ms)).max(MIN_BAND_MS);
        self.band_ms = ms;
        // At most twice as many rows as the last band: rows of sky cost nothing, rows of
        // surface a lot.
        let scaled =
            (self.band_rows as f64 * budget / ms.max(1.0)).min(2.0 * self.band_rows as f64);
        self.band_rows = (scaled.round() as u32).clamp(1, scene.image.height());
        if !done {
            let progress = pending.progress();
            self.pending = Some(pending);
            return Ok(progress);
        }
        if let Some(frame) = pending.into_frame() {
            self.references.push((scene.clone(), frame));
            if self.references.len() > REFERENCES_KEPT {
                self.references.remove(0);
            }
        }
        Ok(1.0)
    }
}

struct App {
    options: ViewOptions,
    scene: Scene,
    display: Option<winit::event_loop::OwnedDisplayHandle>,
    state: Option<State>,
    shown: u32,
    changes: Receiver<Vec<PathBuf>>,
    result: Result<(), String>,
    start: std::time::Instant,
    next_action: usize,
    /// When the scene file that was just reloaded was written.
    reloaded_at: Option<std::time::SystemTime>,
    /// A reloaded scene whose pipelines are being built, and the frame count when it began.
    preparing: Option<(Scene, Receiver<Prepared>)>,
    reload_started_at_frame: u32,
    view: ViewState,
}

/// What the user changed since the scene loaded: the camera and the knobs survive reloads.
#[derive(Default)]
struct ViewState {
    camera: Option<crate::scene::Camera>,
    ao_only: bool,
    show_keys: bool,
    /// Mouse buttons held: left orbits, right or middle pans.
    orbiting: bool,
    panning: bool,
    cursor: Option<(f64, f64)>,
    frame_ms: f64,
    /// Every frame's time, for the summary printed at exit.
    frame_times: Vec<f64>,
    /// Every timed frame's GPU ms per pass, for the same summary.
    /// Each timed frame's passes and its whole time.
    pass_history: Vec<(crate::gpu::PassTimes, f64)>,
    /// Animation time: seconds played, and whether it is paused.
    paused_at: Option<f64>,
    time_offset: f64,
    /// Compare mode: the window split, what its right half shows, and the heat map.
    split: bool,
    right: RightHalf,
    heat: bool,
    /// The last reload's error, shown until a good file is saved.
    reload_error: Option<String>,
    /// The GPU's milliseconds per pass of the last frame (timestamp queries), if it has them.
    pass_ms: Option<crate::gpu::PassTimes>,
    /// The reference's state, for the HUD: rendered fraction, or why there is none.
    reference_status: Option<String>,
    /// The settings overridden by keys, applied over each reloaded scene.
    method: Option<AoMethod>,
    samples: Option<u32>,
    radius: Option<f64>,
    interleave: Option<bool>,
    axis: Option<crate::spec::Axis>,
    pipes: Option<crate::spec::PipeDefinition>,
    pipe_model: Option<crate::spec::PipeModel>,
    /// The target-error mode's E set by keys: `Some(None)` switches a scene's mode off.
    target_error: Option<Option<f64>>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, message: String) {
        self.result = Err(message);
        event_loop.exit();
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<State, String> {
        let (w, h) = (self.scene.image.width(), self.scene.image.height());
        let attributes = Window::default_attributes()
            .with_title(format!("sdf-vao: {}", self.options.scene.display()))
            .with_inner_size(winit::dpi::PhysicalSize::new(w, h))
            .with_resizable(false);
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = crate::gpu::backends_from_env();
        desc.display = self
            .display
            .take()
            .map(|d| Box::new(d) as Box<dyn wgpu::wgt::WgpuHasDisplayHandle>);
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| format!("cannot draw into the window: {e}"))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|e| format!("no GPU adapter can draw into the window: {e}"))?;
        let context = pollster::block_on(GpuContext::from_adapter(adapter.clone()))
            .map_err(|e| e.to_string())?;
        let caps = surface.get_capabilities(&adapter);
        // An 8-bit format; present.wgsl encodes sRGB itself, or hands an sRGB format the
        // linear value of the same code.
        let format = [
            wgpu::TextureFormat::Bgra8Unorm,
            wgpu::TextureFormat::Rgba8Unorm,
            wgpu::TextureFormat::Bgra8UnormSrgb,
            wgpu::TextureFormat::Rgba8UnormSrgb,
        ]
        .into_iter()
        .find(|f| caps.formats.contains(f))
        .ok_or("the window offers no 8-bit RGBA format")?;
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: w,
            height: h,
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&context.device, &config);
        let presenter = Presenter::new(&context).map_err(|e| e.to_string())?;
        // One shader for every camera and time: dragging and playing upload values.
        let mut renderer = GpuRenderer::new(context);
        renderer.positions = crate::codegen::Positions::Uniform;
        Ok(State {
            window,
            surface,
            config,
            renderer,
            presenter,
            last: None,
            references: Vec::new(),
            pending: None,
            band_rows: 8,
            band_ms: 0.0,
        })
    }

    /// Reloads the scene if its file changed; a bad file keeps the last good scene.
    /// The new scene's pipelines are built on another thread while the last scene keeps
    /// being drawn; the swap happens at the first frame after they are ready.
    fn reload(&mut self) {
        let finished = match self.preparing.as_ref().map(|(_, r)| r.try_recv()) {
            Some(Ok(ready)) => Some(ready.result.map(|()| (ready.scene, ready.written))),
            Some(Err(std::sync::mpsc::TryRecvError::Disconnected)) => {
                Some(Err("building the new scene's shaders failed".to_string()))
            }
            _ => None,
        };
        if let Some(result) = finished {
            self.preparing = None;
            match result {
                Ok((scene, written)) => {
                    self.scene = scene;
                    self.reloaded_at = written;
                    self.view.reload_error = None;
                }
                Err(e) => self.reload_failed(e),
            }
        }
        let mut changed = false;
        while let Ok(paths) = self.changes.try_recv() {
            changed |= paths
                .iter()
                .any(|p| p.file_name() == self.options.scene.file_name());
        }
        if !changed {
            return;
        }
        let mut scene = match load(&self.options.scene, self.options.size) {
            Ok(scene) => scene,
            Err(e) => {
                // The file now on disk is broken: a build of an earlier save is stale.
                self.preparing = None;
                return self.reload_failed(e);
            }
        };
        // The window keeps its size.
        scene.image = self.scene.image;
        let shown = self.shown(&scene);
        if !crate::codegen::gpu_supports_settings(shown.ao.method, shown.ao.chords) {
            self.preparing = None;
            return self.reload_failed(format!(
                "{}: the viewer renders on the GPU, whose {} takes at most {} chords a side",
                self.options.scene.display(),
                shown.ao.method.name(),
                crate::codegen::GPU_EXACT_MAX_CHORDS
            ));
        }
        self.view.reload_error = None;
        if scene == self.scene {
            // Saved back to what is shown: a build in flight is for a file that is gone.
            self.preparing = None;
            return;
        }
        if self.preparing.as_ref().is_some_and(|(s, _)| *s == scene) {
            return;
        }
        let written = std::fs::metadata(&self.options.scene)
            .and_then(|m| m.modified())
            .ok();
        let Some(state) = &self.state else {
            self.scene = scene;
            return;
        };
        self.reload_started_at_frame = self.shown;
        let preparer = state.renderer.preparer();
        let drawn = self.drawn_scenes(&shown);
        if !preparer.needs_building(&drawn) {
            // Only values changed (or shaders seen before): swap at once.
            self.preparing = None;
            self.scene = scene;
            self.reloaded_at = written;
            return;
        }
        let name = self.options.scene.display().to_string();
        let (tx, rx) = channel();
        // A later save replaces the receiver: the earlier build's result is dropped.
        self.preparing = Some((scene.clone(), rx));
        std::thread::spawn(move || {
            let result =
                pollster::block_on(preparer.prepare(&name, &drawn)).map_err(|e| e.to_string());
            let _ = tx.send(Prepared {
                scene,
                result,
                written,
            });
        });
    }

    fn reload_failed(&mut self, e: String) {
        eprintln!("{e}\n(keeping the last good scene)");
        self.view.reload_error = Some(e);
    }

    /// The scenes a frame of `shown` draws: it, the right half's method in compare mode, and
    /// the reference the HUD's compare mode needs.
    fn drawn_scenes(&self, shown: &Scene) -> Vec<Scene> {
        let v = &self.view;
        let mut scenes = vec![shown.clone()];
        if let (true, RightHalf::Method(m)) = (v.split, v.right) {
            let mut other = shown.clone();
            other.ao.method = m;
            scenes.push(other);
        }
        if v.heat || (v.split && v.right == RightHalf::Reference) {
            scenes.push(reference_scene(shown));
        }
        scenes
    }

    /// Whether compare mode waits for a reference that is being rendered (one that cannot
    /// come, while the animation plays, is not waited for).
    fn reference_pending(&self) -> bool {
        let v = &self.view;
        let shown = self.shown_scene();
        let wants = v.heat || (v.split && v.right == RightHalf::Reference);
        let playing = shown.is_animated() && v.paused_at.is_none();
        wants
            && !playing
            && self
                .state
                .as_ref()
                .is_some_and(|s| s.reference(&reference_scene(&shown)).is_none())
    }

    /// Runs the script's actions that are due; false once it says quit.
    fn run_script(&mut self) -> Result<bool, String> {
        let elapsed = self.start.elapsed().as_secs_f64();
        while let Some((at, action)) = self.options.script.get(self.next_action).cloned() {
            if at > elapsed {
                break;
            }
            if action == Action::Settle && self.reference_pending() {
                break;
            }
            self.next_action += 1;
            match action {
                Action::Copy(from, to) => {
                    let bytes = std::fs::read(&from)
                        .map_err(|e| format!("script: cannot read {}: {e}", from.display()))?;
                    std::fs::write(&to, bytes)
                        .map_err(|e| format!("script: cannot write {}: {e}", to.display()))?;
                }
                Action::Screenshot(path) => self.write_frame(&path)?,
                Action::Key(k) => {
                    if !self.key(&k)? {
                        return Ok(false);
                    }
                    // The key shows in the next frame: later actions (a screenshot) wait for it.
                    break;
                }
                Action::Settle => {}
                Action::Quit => return Ok(false),
            }
        }
        Ok(true)
    }

    /// The scene as shown: the file's, with the camera and knobs the user changed.
    /// The animation time: the seconds since the viewer started, less the paused spells.
    fn time(&self) -> f64 {
        self.view
            .paused_at
            .unwrap_or_else(|| self.start.elapsed().as_secs_f64() - self.view.time_offset)
    }

    fn shown_scene(&self) -> Scene {
        self.shown(&self.scene)
    }

    /// `base` at the current time, with the camera and knobs the user changed.
    fn shown(&self, base: &Scene) -> Scene {
        let mut s = if base.is_animated() {
            base.at_time(self.time())
        } else {
            base.clone()
        };
        let v = &self.view;
        if let Some(c) = &v.camera {
            s.camera = c.clone();
        }
        if let Some(m) = v.method {
            s.ao.method = m;
        }
        if let Some(n) = v
            .samples
            .and_then(|n| crate::scene::SampleCount::new(n).ok())
        {
            s.ao.samples = n;
        }
        if let Some(r) = v.radius.and_then(|r| crate::scene::Length::new(r).ok()) {
            s.ao.radius = r;
        }
        if let Some(i) = v.interleave {
            s.ao.interleave = i;
        }
        if let Some(a) = v.axis {
            s.ao.axis = a;
        }
        if let Some(p) = v.pipes {
            s.ao.pipes = p;
        }
        if let Some(e) = v.target_error {
            s.ao.target_error = e;
        }
        if let Some(m) = v.pipe_model {
            s.ao.set_pipe_model(m);
        }
        s
    }

    /// A key of the key map; returns false for quit.
    fn key(&mut self, key: &str) -> Result<bool, String> {
        let shown = self.shown_scene();
        let v = &mut self.view;
        match key {
            "1" | "2" | "3" | "4" | "5" | "6" | "7" => {
                let i = key.parse::<usize>().unwrap_or(1) - 1;
                v.method = KEY_METHODS.get(i).copied();
            }
            "+" | "=" => match shown.ao.target_error {
                Some(e) => v.target_error = Some(Some((e * 2.0).min(0.5))),
                None => v.samples = Some((shown.ao.samples.get() * 2).min(1024)),
            },
            "-" => match shown.ao.target_error {
                Some(e) => v.target_error = Some(Some((e / 2.0).max(1e-4))),
                None => v.samples = Some((shown.ao.samples.get() / 2).max(1)),
            },
            "t" => {
                v.target_error = Some(match shown.ao.target_error {
                    Some(_) => None,
                    None => Some(DEFAULT_TARGET_ERROR),
                })
            }
            "[" => v.radius = Some(shown.ao.radius.get() / 1.25),
            "]" => v.radius = Some(shown.ao.radius.get() * 1.25),
            "i" => v.interleave = Some(!shown.ao.interleave),
            "a" => {
                v.axis = Some(match shown.ao.axis {
                    crate::spec::Axis::View => crate::spec::Axis::Normal,
                    crate::spec::Axis::Normal => crate::spec::Axis::Up,
                    crate::spec::Axis::Up => crate::spec::Axis::View,
                })
            }
            "p" => {
                v.pipes = Some(match shown.ao.pipes {
                    crate::spec::PipeDefinition::Volume => crate::spec::PipeDefinition::FirstHit,
                    crate::spec::PipeDefinition::FirstHit => crate::spec::PipeDefinition::Volume,
                })
            }
            "m" => {
                let all = crate::spec::PipeModel::ALL;
                let i = all
                    .iter()
                    .position(|&m| m == shown.ao.pipe_model)
                    .unwrap_or(0);
                v.pipe_model = Some(all[(i + 1) % all.len()]);
            }
            "o" => v.ao_only = !v.ao_only,
            "tab" => v.split = !v.split,
            "b" => {
                // Reference, then each method in the order of keys 1-7.
                let next = match v.right {
                    RightHalf::Reference => 0,
                    RightHalf::Method(m) => KEY_METHODS
                        .iter()
                        .position(|&k| k == m)
                        .map_or(0, |i| i + 1),
                };
                v.right = KEY_METHODS
                    .get(next)
                    .map_or(RightHalf::Reference, |&m| RightHalf::Method(m));
            }
            "e" => v.heat = !v.heat,
            " " | "space" => {
                let now = self.start.elapsed().as_secs_f64();
                match v.paused_at.take() {
                    Some(t) => v.time_offset = now - t,
                    None => v.paused_at = Some(now - v.time_offset),
                }
            }
            "h" => v.show_keys = !v.show_keys,
            "r" => v.camera = None,
            "c" => print!("{}", camera_toml(&shown.camera)),
            "s" => {
                let path = self.screenshot_name(&shown);
                self.write_frame(&path)?;
                eprintln!("wrote {}", path.display());
            }
            "escape" => return Ok(false),
            _ => {}
        }
        Ok(true)
    }

    /// `<scene>-<method>-n<N>-r<R>[-ao].png` beside the scene file.
    fn screenshot_name(&self, s: &Scene) -> PathBuf {
        let stem = self
            .options
            .scene
            .file_stem()
            .map_or("view".into(), |s| s.to_string_lossy().to_string());
        let name = format!(
            "{stem}-{}-n{}-r{}{}.png",
            s.ao.method.name(),
            s.ao.samples.get(),
            s.ao.radius.get(),
            if self.view.ao_only { "-ao" } else { "" }
        );
        self.options.scene.with_file_name(name)
    }

    /// Orbit (yaw about the camera's up, pitch about its right) or pan by a cursor move.
    fn drag(&mut self, dx: f64, dy: f64) {
        let mut c = self.shown_scene().camera;
        let (right, up, _) = c.frame();
        if self.view.orbiting {
            let (yaw, pitch) = (-dx * 0.01, -dy * 0.01);
            let offset = c.position - c.look_at;
            let r = glam::DQuat::from_axis_angle(c.up.get(), yaw)
                * glam::DQuat::from_axis_angle(right, pitch);
            let moved = r * offset;
            // Stop short of the poles, where the view would flip over the up vector.
            if moved.normalize().dot(c.up.get()).abs() < 0.995 {
                c.position = c.look_at + moved;
            }
        } else if self.view.panning {
            let scale = c.scale() * 0.002;
            let shift = (-right * dx + up * dy) * scale;
            c.position += shift;
            c.look_at += shift;
        }
        self.view.camera = Some(c);
    }

    fn zoom(&mut self, steps: f64) {
        let mut c = self.shown_scene().camera;
        let offset = (c.position - c.look_at) * 0.9f64.powf(steps);
        if offset.length() > 1e-6 {
            c.position = c.look_at + offset;
        }
        self.view.camera = Some(c);
    }

    /// The HUD: method, n, R, the GPU's ms per pass, frame time and FPS, compare mode, the key
    /// map (`h`) and the last reload error.
    fn hud_text(&self, s: &Scene, right_label: Option<(u32, String)>) -> HudText {
        let v = &self.view;
        let mut lines = vec![
            format!(
                "{}  n={}{}  R={}  axis={}  interleave={}  pipes={}  model={}",
                s.ao.method.name(),
                s.ao.samples.get(),
                s.ao.target_error
                    .map_or(String::new(), |e| format!(" (cap; target error {e})")),
                s.ao.radius.get(),
                s.ao.axis.name(),
                if s.ao.interleave { "on" } else { "off" },
                s.ao.pipes,
                s.ao.pipe_model
            ),
            match &v.pass_ms {
                Some(t) => format!(
                    "GPU ms: {}  (timestamps)",
                    t.passes()
                        .iter()
                        .map(|(name, ms)| format!("{name} {ms:.1}"))
                        .collect::<Vec<_>>()
                        .join("  ")
                ),
                None => "GPU ms per pass: this adapter has no timestamp queries".to_string(),
            },
            format!(
                "{}  t={:.2} s{}  (h: keys)",
                if v.frame_times.is_empty() {
                    "first frame".to_string()
                } else {
                    format!(
                        "{:.1} ms/frame  {:.1} FPS",
                        v.frame_ms,
                        1e3 / v.frame_ms.max(1e-3)
                    )
                },
                self.time(),
                if v.paused_at.is_some() { " paused" } else { "" }
            ),
        ];
        if v.split || v.heat {
            let mut line = String::from("compare:");
            if v.split {
                line.push_str(" split (tab, b: right half)");
            }
            if v.heat {
                let _ = std::fmt::Write::write_fmt(
                    &mut line,
                    format_args!(" heat |AO - reference| 0..{HEAT_SCALE} (e)"),
                );
            }
            lines.push(line);
            if let Some(status) = &v.reference_status {
                lines.push(status.clone());
            }
        }
        if v.show_keys {
            lines.extend(KEYS.iter().map(|k| k.to_string()));
        }
        let error = match &v.reload_error {
            Some(e) => {
                let mut e: Vec<String> = e.lines().map(str::to_string).collect();
                e.push("(showing the last good scene)".into());
                e
            }
            None => Vec::new(),
        };
        HudText {
            lines,
            right_label,
            error,
        }
    }

    fn draw(&mut self) -> Result<(), String> {
        let name = self.options.scene.display().to_string();
        let shown = self.shown_scene();
        let start = std::time::Instant::now();
        let Some(state) = self.state.as_mut() else {
            return Ok(());
        };
        let gpu = |e: crate::gpu::GpuError| e.to_string();
        let left =
            pollster::block_on(state.renderer.render_on_gpu(&name, &shown, true)).map_err(gpu)?;
        let v = &self.view;
        // The reference: rendered a band a frame while the view holds still, then cached.
        let reference_scene = reference_scene(&shown);
        let playing = shown.is_animated() && v.paused_at.is_none();
        let wants_reference = v.heat || (v.split && v.right == RightHalf::Reference);
        let mut status = None;
        if wants_reference {
            if state.reference(&reference_scene).is_none() && playing {
                status = Some("reference: pause the animation (space) to render it".to_string());
            } else {
                let done = state.advance_reference(&name, &reference_scene, v.frame_ms)?;
                if done < 1.0 {
                    status = Some(format!(
                        "reference: {} rendering on the GPU, {:.0}%",
                        reference_scene.ao.method.name(),
                        100.0 * done
                    ));
                }
            }
        } else {
            state.band_ms = 0.0;
        }
        let reference = state.reference(&reference_scene).cloned();
        let (w, h) = (left.width, left.height);
        // A half shows its heat map against the reference when that is its own reference
        // (containment's is `raytraced`, the other methods' `exact`).
        let own = |half: &Scene| {
            if v.heat
                && reference.is_some()
                && crate::viewer::reference_scene(half) == reference_scene
            {
                Show::Heat
            } else if v.ao_only {
                Show::Ao
            } else {
                Show::Color
            }
        };
        let (right, right_show, label) = if v.split {
            match v.right {
                RightHalf::Reference => (
                    reference.clone(),
                    if v.ao_only { Show::Ao } else { Show::Color },
                    match &reference {
                        Some(_) => format!(
                            "reference: {}{}",
                            reference_scene.ao.method.name(),
                            if reference_scene.ao.method == AoMethod::Exact {
                                format!(" ({0}x{0} chords, f32)", reference_scene.ao.chords)
                            } else {
                                format!(" ({} rays)", reference_scene.ao.rays)
                            }
                        ),
                        None => "reference: not ready (the left frame meanwhile)".to_string(),
                    },
                ),
                RightHalf::Method(m) => {
                    let mut other = shown.clone();
                    other.ao.method = m;
                    let frame =
                        pollster::block_on(state.renderer.render_on_gpu(&name, &other, false))
                            .map_err(gpu)?;
                    (
                        Some(frame),
                        own(&other),
                        format!("{}  n={}", m.name(), other.ao.samples.get()),
                    )
                }
            }
        } else {
            (None, Show::Color, String::new())
        };
        let layout = Composite {
            split: v.split.then_some(w / 2),
            left: own(&shown),
            right: right_show,
            heat_scale: HEAT_SCALE,
        };
        self.view.reference_status = status;
        self.view.pass_ms = left.times;
        let hud = self.hud_text(&shown, self.view.split.then_some((w / 2, label)));
        let Some(state) = self.state.as_mut() else {
            return Ok(());
        };
        let drawn = Drawn {
            scene: shown,
            left,
            right,
            reference,
            layout,
            hud,
        };
        let texture = match state.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            _ => {
                state
                    .surface
                    .configure(&state.renderer.context.device, &state.config);
                None
            }
        };
        if let Some(texture) = texture {
            let pixels = crate::present::draw_hud(w, h, &drawn.hud).ok_or("the HUD has no size")?;
            let context = &state.renderer.context;
            state.presenter.set_hud(context, &pixels, w, h);
            let target = texture.texture.create_view(&Default::default());
            pollster::block_on(state.presenter.draw(
                context,
                &panels(&drawn),
                &drawn.layout,
                &target,
                state.config.format,
            ))
            .map_err(gpu)?;
            state.window.pre_present_notify();
            context.queue.present(texture);
        }
        state.last = Some(drawn);
        self.view.frame_ms = start.elapsed().as_secs_f64() * 1e3;
        self.view.frame_times.push(self.view.frame_ms);
        if let Some(t) = self.view.pass_ms {
            self.view.pass_history.push((t, self.view.frame_ms));
        }
        Ok(())
    }

    fn write_screenshot(&mut self) -> Result<(), String> {
        match self.options.screenshot.clone() {
            Some(path) => self.write_frame(&path),
            None => Ok(()),
        }
    }

    /// Writes what the window shows: the composite (with the HUD under `--hud`) as PNG, or the
    /// left frame's linear colour as EXR.
    fn write_frame(&mut self, path: &Path) -> Result<(), String> {
        let name = self.options.scene.display().to_string();
        let hud = self.options.hud;
        let ao_only = self.view.ao_only;
        let state = self.state.as_mut().ok_or("no window")?;
        let drawn = state.last.as_ref().ok_or("no frame was rendered")?;
        let format = FileFormat::from_path(path)?;
        let bytes = match format {
            FileFormat::Png => {
                let (w, h) = (drawn.left.width, drawn.left.height);
                let text = if hud {
                    drawn.hud.clone()
                } else {
                    HudText::default()
                };
                let pixels = crate::present::draw_hud(w, h, &text).ok_or("the HUD has no size")?;
                let context = &state.renderer.context;
                state.presenter.set_hud(context, &pixels, w, h);
                let rgb = pollster::block_on(state.presenter.read_back(
                    context,
                    &panels(drawn),
                    &drawn.layout,
                ))
                .map_err(|e| e.to_string())?;
                let img = image::RgbImage::from_raw(w, h, rgb).ok_or("frame size mismatch")?;
                let mut out = std::io::Cursor::new(Vec::new());
                img.write_to(&mut out, image::ImageFormat::Png)
                    .map_err(|e| format!("cannot encode the screenshot: {e}"))?;
                out.into_inner()
            }
            FileFormat::Exr => {
                let scene = drawn.scene.clone();
                let frame = pollster::block_on(state.renderer.render(&name, &scene))
                    .map_err(|e| e.to_string())?;
                let channel = if ao_only {
                    Channel::AoOnly
                } else {
                    Channel::Color
                };
                crate::output::encode(&frame, channel, format, BitDepth::Eight)?
            }
        };
        crate::output::write_atomic(path, &bytes)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}

fn panels(drawn: &Drawn) -> Panels<'_> {
    Panels {
        left: &drawn.left,
        right: drawn.right.as_ref(),
        reference: drawn.reference.as_ref(),
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(state) => {
                state.window.request_redraw();
                self.state = Some(state);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::KeyboardInput { event, .. } if event.state.is_pressed() => {
                let key = match &event.logical_key {
                    winit::keyboard::Key::Named(winit::keyboard::NamedKey::Escape) => {
                        "escape".to_string()
                    }
                    winit::keyboard::Key::Named(winit::keyboard::NamedKey::Space) => {
                        "space".to_string()
                    }
                    winit::keyboard::Key::Named(winit::keyboard::NamedKey::Tab) => {
                        "tab".to_string()
                    }
                    winit::keyboard::Key::Character(c) => c.to_lowercase(),
                    _ => String::new(),
                };
                match self.key(&key) {
                    Ok(true) => {}
                    Ok(false) => event_loop.exit(),
                    Err(e) => eprintln!("{e}"),
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let down = state.is_pressed();
                match button {
                    winit::event::MouseButton::Left => self.view.orbiting = down,
                    winit::event::MouseButton::Right | winit::event::MouseButton::Middle => {
                        self.view.panning = down
                    }
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let now = (position.x, position.y);
                if let Some((x, y)) = self.view.cursor
                    && (self.view.orbiting || self.view.panning)
                {
                    self.drag(now.0 - x, now.1 - y);
                }
                self.view.cursor = Some(now);
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    winit::event::MouseScrollDelta::LineDelta(_, y) => y as f64,
                    winit::event::MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                self.zoom(steps);
            }
            WindowEvent::RedrawRequested => {
                self.reload();
                if let Err(e) = self.draw() {
                    return self.fail(event_loop, e);
                }
                // The reload latency: from the file's write to the first frame of the new scene.
                if let Some(written) = self.reloaded_at.take() {
                    let ms = written.elapsed().map_or(0.0, |d| d.as_secs_f64() * 1e3);
                    eprintln!(
                        "reloaded {} ({ms:.0} ms from the file write to the new frame; {} frames of the last scene drawn meanwhile)",
                        self.options.scene.display(),
                        self.shown.saturating_sub(self.reload_started_at_frame)
                    );
                }
                match self.run_script() {
                    Ok(true) => {}
                    Ok(false) => return event_loop.exit(),
                    Err(e) => return self.fail(event_loop, e),
                }
                self.shown += 1;
                if self.options.frames.is_some_and(|n| self.shown >= n) {
                    if let Err(e) = self.write_screenshot() {
                        return self.fail(event_loop, e);
                    }
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(s) = &self.state {
            s.window.request_redraw();
        }
    }
}
