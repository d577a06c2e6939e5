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

mod draw;
mod reload;
mod view;

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

use crate::contract::AoMethod;
use crate::gpu::{BandedFrame, GpuContext, GpuFrame, GpuRenderer, Panels, Presenter};
use crate::output::{BitDepth, Channel, FileFormat};
use crate::present::{Composite, HudText, Show};
use crate::scene::Scene;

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

/// The key map, shown by `h`: the option names come from the scene model's enums.
pub fn key_map() -> Vec<String> {
    let methods: Vec<&str> = key_methods().map(AoMethod::name).collect();
    let names = |n: &[&str], sep: &str| n.join(sep);
    vec![
        format!("1-{}  method: {}", methods.len(), methods.join(" ")),
        "+ -  samples n x2 / /2 (in the target-error mode: E x2 / /2)".into(),
        format!("t    target-error mode on/off (E = {DEFAULT_TARGET_ERROR}, n the cap)"),
        "[ ]  radius R /1.25 / x1.25".into(),
        "tab  compare: split the window (right: the reference or another method)".into(),
        "b    the right half: reference, then each method".into(),
        "e    heat map of |AO - reference| (magma, 0 to 0.1)".into(),
        format!(
            "i    sample pattern: {}",
            names(&crate::contract::Decorrelation::NAMES, " ")
        ),
        format!(
            "d    denoiser: {}  (a still view accumulates)",
            names(&crate::contract::Denoise::NAMES, " ")
        ),
        format!(
            "a    pipe axis: {}",
            names(&crate::contract::Axis::NAMES, ", ")
        ),
        format!(
            "p    pipe definition: {} (Eq. 6) / {}",
            crate::contract::FreeLength::NAMES[0],
            crate::contract::FreeLength::NAMES[1]
        ),
        format!(
            "m    pipe model: {}",
            names(&crate::contract::PipeModel::NAMES, " ")
        ),
        "o    AO only / shaded      space  pause the animation".into(),
        "left drag  orbit   right drag  pan   wheel  zoom".into(),
        "r    reset the camera".into(),
        "c    print the camera as a [camera] table".into(),
        "s    screenshot beside the scene file".into(),
        "h    this key map".into(),
        "esc  quit".into(),
    ]
}

/// The methods the number keys select, from 1: the GPU's, in the order of `AoMethod::ALL`.
fn key_methods() -> impl Iterator<Item = AoMethod> {
    AoMethod::ALL
        .into_iter()
        .filter(|&m| crate::contract::capability::gpu_supports(m))
}

/// The option after `current` in `all`, cycling.
fn next_of<T: Copy + PartialEq>(all: &[T], current: T) -> T {
    let i = all.iter().position(|&x| x == current).unwrap_or(0);
    all[(i + 1) % all.len()]
}

/// The target error `t` switches on.
const DEFAULT_TARGET_ERROR: f64 = 0.01;

pub(crate) use crate::present::HEAT_SCALE;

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

pub(crate) use crate::contract::gpu_reference_scene as reference_scene;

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
            median(passes.iter().map(|(t, _, _)| f(t)).collect())
        };
        eprintln!(
            "median GPU ms per pass (timestamps): raymarch {:.1}, ao {:.1}, filter {:.1}, shade {:.1}, fused {:.1}, composite {:.1}",
            of(|t| t.raymarch),
            of(|t| t.ao),
            of(|t| t.denoise),
            of(|t| t.shade),
            of(|t| t.fused),
            median(passes.iter().map(|(_, c, _)| *c).collect())
        );
        let overhead = median(
            passes
                .iter()
                .map(|(t, composite, frame)| frame - t.total() - composite)
                .collect(),
        );
        eprintln!(
            "median ms a frame beyond its passes' and its composite's GPU time: {overhead:.1} (HUD, uniforms, submission, presentation)"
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
    /// The HUD text whose raster the presenter holds.
    hud_uploaded: Option<HudText>,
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

/// How often the HUD's figures refresh (frame time, GPU ms, animation time), in seconds; a
/// frame in between draws the HUD already uploaded (its raster and upload took 5–6 ms of a
/// 1280×720 frame on lavapipe, docs/performance.md).
const HUD_REFRESH_S: f64 = 0.25;

/// The HUD's changing figures, as last taken.
#[derive(Clone, Copy, Default)]
struct HudFigures {
    /// The last frame's time; `None` before the first.
    frame_ms: Option<f64>,
    pass_ms: Option<crate::gpu::PassTimes>,
    composite_ms: Option<f64>,
    time: f64,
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
    /// Each timed frame's passes, its composite's GPU ms and its whole time, for the same
    /// summary.
    pass_history: Vec<(crate::gpu::PassTimes, f64, f64)>,
    /// Animation time: seconds played, and whether it is paused.
    paused_at: Option<f64>,
    time_offset: f64,
    /// Compare mode: the window split, what its right half shows, and the heat map.
    split: bool,
    right: RightHalf,
    heat: bool,
    /// The last reload's error, shown until a good file is saved.
    reload_error: Option<String>,
    /// The GPU's milliseconds per pass of the last frame (timestamp queries), if it has them,
    /// and of its composite.
    pass_ms: Option<crate::gpu::PassTimes>,
    composite_ms: Option<f64>,
    /// The figures the HUD shows, and when they were taken: they refresh every
    /// [`HUD_REFRESH_S`], so that the HUD is rasterised and uploaded only then.
    hud_figures: HudFigures,
    hud_taken: Option<std::time::Instant>,
    /// The reference's state, for the HUD: rendered fraction, or why there is none.
    reference_status: Option<String>,
    /// The settings overridden by keys, applied over each reloaded scene.
    ao: crate::scene::AoOverrides,
    /// Accumulation: the shown scene the history holds frames of, and the last frame blended
    /// into it (k, from 0: the picture is then that of k + 1 frames).
    accumulated: Option<(Scene, u32)>,
    /// FLIP and structure of the shown AO against compare mode's reference, refreshed with
    /// the HUD's figures.
    scores: Option<(Option<f64>, f64)>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, message: String) {
        self.result = Err(message);
        event_loop.exit();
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
