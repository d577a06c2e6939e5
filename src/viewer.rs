//! The live viewer (`sdf-vao view`): a winit window presenting the GPU renderer's frames, with
//! the scene file watched and reloaded on save. A scene that fails to load keeps the last good
//! one on screen and prints its error (file:line:col). `--frames N --screenshot OUT` renders N
//! frames, writes the last and exits, so the viewer runs headless under Xvfb in the tests.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

use crate::gpu::{GpuContext, GpuRenderer};
use crate::output::{BitDepth, Channel, FileFormat};
use crate::scene::Scene;

/// One timed action of a `--script` file, the way a test drives the viewer without a person.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Copy a file over another (rewrite the scene as an editor would).
    Copy(PathBuf, PathBuf),
    /// Write the current frame.
    Screenshot(PathBuf),
    Quit,
}

/// Parses a script: one `SECONDS ACTION ARGS` a line (`copy FROM TO`, `screenshot PATH`,
/// `quit`), `#` comments and blank lines ignored; paths relative to the script's folder.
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
            ["quit"] => Action::Quit,
            _ => return Err(bad("expected `copy FROM TO`, `screenshot PATH` or `quit`")),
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
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("the window's event loop failed: {e}"))?;
    drop(watcher);
    app.result
}

fn load(path: &Path, size: Option<crate::scene::ImageSize>) -> Result<Scene, String> {
    let mut scene = crate::files::load_scene(path).map_err(|e| e.to_string())?;
    if let Some(s) = size {
        scene.image = s;
    }
    Ok(scene)
}

struct State {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: GpuRenderer,
    last: Option<crate::Frame>,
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
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| {
                matches!(
                    f,
                    wgpu::TextureFormat::Bgra8UnormSrgb
                        | wgpu::TextureFormat::Rgba8UnormSrgb
                        | wgpu::TextureFormat::Bgra8Unorm
                        | wgpu::TextureFormat::Rgba8Unorm
                )
            })
            .ok_or("the window offers no 8-bit RGBA format")?;
        if !caps.usages.contains(wgpu::TextureUsages::COPY_DST) {
            return Err("the window's surface cannot be copied into".into());
        }
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::COPY_DST,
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
        Ok(State {
            window,
            surface,
            config,
            renderer: GpuRenderer::new(context),
            last: None,
        })
    }

    /// Reloads the scene if its file changed; a bad file keeps the last good scene.
    fn reload(&mut self) {
        let mut changed = false;
        while let Ok(paths) = self.changes.try_recv() {
            changed |= paths
                .iter()
                .any(|p| p.file_name() == self.options.scene.file_name());
        }
        if !changed {
            return;
        }
        match load(&self.options.scene, self.options.size) {
            Ok(mut scene) => {
                // The window keeps its size.
                scene.image = self.scene.image;
                let same = scene == self.scene;
                self.scene = scene;
                if !same {
                    self.reloaded_at = std::fs::metadata(&self.options.scene)
                        .and_then(|m| m.modified())
                        .ok();
                }
            }
            Err(e) => eprintln!("{e}\n(keeping the last good scene)"),
        }
    }

    /// Runs the script's actions that are due; false once it says quit.
    fn run_script(&mut self) -> Result<bool, String> {
        let elapsed = self.start.elapsed().as_secs_f64();
        while let Some((at, action)) = self.options.script.get(self.next_action).cloned() {
            if at > elapsed {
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
                Action::Quit => return Ok(false),
            }
        }
        Ok(true)
    }

    fn draw(&mut self) -> Result<(), String> {
        let name = self.options.scene.display().to_string();
        let Some(state) = self.state.as_mut() else {
            return Ok(());
        };
        let frame = pollster::block_on(state.renderer.render(&name, &self.scene))
            .map_err(|e| e.to_string())?;
        let texture = match state.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            _ => {
                state
                    .surface
                    .configure(&state.renderer.context.device, &state.config);
                state.last = Some(frame);
                return Ok(());
            }
        };
        let bgra = matches!(
            state.config.format,
            wgpu::TextureFormat::Bgra8UnormSrgb | wgpu::TextureFormat::Bgra8Unorm
        );
        let rgb = crate::output::rgb8(&frame, Channel::Color);
        let pixels: Vec<u8> = rgb
            .chunks_exact(3)
            .flat_map(|c| {
                if bgra {
                    [c[2], c[1], c[0], 255]
                } else {
                    [c[0], c[1], c[2], 255]
                }
            })
            .collect();
        let (w, h) = (
            frame.width.min(state.config.width),
            frame.height.min(state.config.height),
        );
        state.renderer.context.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &pixels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * frame.width),
                rows_per_image: Some(frame.height),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        state.window.pre_present_notify();
        state.renderer.context.queue.present(texture);
        state.last = Some(frame);
        Ok(())
    }

    fn write_screenshot(&self) -> Result<(), String> {
        match &self.options.screenshot {
            Some(path) => self.write_frame(path),
            None => Ok(()),
        }
    }

    fn write_frame(&self, path: &Path) -> Result<(), String> {
        let frame = self
            .state
            .as_ref()
            .and_then(|s| s.last.as_ref())
            .ok_or("no frame was rendered")?;
        let format = FileFormat::from_path(path)?;
        let bytes = crate::output::encode(frame, Channel::Color, format, BitDepth::Eight)?;
        crate::output::write_atomic(path, &bytes)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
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
            WindowEvent::RedrawRequested => {
                self.reload();
                if let Err(e) = self.draw() {
                    return self.fail(event_loop, e);
                }
                // The reload latency: from the file's write to the first frame of the new scene.
                if let Some(written) = self.reloaded_at.take() {
                    let ms = written.elapsed().map_or(0.0, |d| d.as_secs_f64() * 1e3);
                    eprintln!(
                        "reloaded {} ({ms:.0} ms from the file write to the new frame)",
                        self.options.scene.display()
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
