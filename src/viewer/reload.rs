//! Opening the window, reloading the scene when its file changes (the new scene's
//! shaders are built on another thread while the last good one is drawn), and the timed
//! actions of a `--script`.

use super::*;

impl App {
    pub(super) fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<State, String> {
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
            hud_uploaded: None,
        })
    }

    /// Reloads the scene if its file changed; a bad file keeps the last good scene.
    /// The new scene's pipelines are built on another thread while the last scene keeps
    /// being drawn; the swap happens at the first frame after they are ready.
    pub(super) fn reload(&mut self) {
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
        if let Some(why) =
            crate::contract::capability::gpu_refusal(shown.ao.method, shown.ao.chords)
        {
            self.preparing = None;
            let why = format!("the viewer renders on the GPU: {why}");
            // At the file's line, where the file's settings are the refused ones (not a key's).
            let from_file =
                shown.ao.method == scene.ao.method && shown.ao.chords == scene.ao.chords;
            let located = ["ao.chords", "ao.method"]
                .iter()
                .filter(|_| from_file)
                .find_map(|key| scene.origin.locate(key, why.clone()));
            return self.reload_failed(match located {
                Some(e) => e.to_string(),
                None => format!("{}: {why}", self.options.scene.display()),
            });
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

    pub(super) fn reload_failed(&mut self, e: String) {
        eprintln!("{e}\n(keeping the last good scene)");
        self.view.reload_error = Some(e);
    }

    /// The scenes a frame of `shown` draws: it, the right half's method in compare mode, and
    /// the reference the HUD's compare mode needs.
    pub(super) fn drawn_scenes(&self, shown: &Scene) -> Vec<Scene> {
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
    pub(super) fn reference_pending(&self) -> bool {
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
    pub(super) fn run_script(&mut self) -> Result<bool, String> {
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
}
