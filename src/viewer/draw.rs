//! A frame: the left half, compare mode's right half or reference (rendered a band a frame),
//! the HUD, the composite into the window, and screenshots.

use super::*;

impl App {
    /// The HUD: method, n, R, the GPU's ms per pass, frame time and FPS, compare mode, the key
    /// map (`h`) and the last reload error.
    pub(super) fn hud_text(&self, s: &Scene, right_label: Option<(u32, String)>) -> HudText {
        let v = &self.view;
        let f = &v.hud_figures;
        let mut lines = vec![
            format!(
                "{}  n={}{}  R={}  axis={}",
                s.ao.method.name(),
                s.ao.samples.get(),
                s.ao.target_error
                    .map_or(String::new(), |e| format!(" (cap; target error {e})")),
                s.ao.radius.get(),
                s.ao.axis.name(),
            ),
            format!(
                "pattern={}  denoise={}  pipes={}  model={}{}",
                s.ao.decorrelation(),
                s.ao.denoise(),
                s.ao.free_length,
                s.ao.pipe_model,
                match &v.accumulated {
                    Some((_, k)) => format!("  frames={}", k + 1),
                    None => String::new(),
                }
            ),
            match &f.pass_ms {
                Some(t) => format!(
                    "GPU ms: {}{}  (timestamps)",
                    t.passes()
                        .iter()
                        .map(|(name, ms)| format!("{name} {ms:.1}"))
                        .collect::<Vec<_>>()
                        .join("  "),
                    f.composite_ms
                        .map_or(String::new(), |ms| format!("  composite {ms:.1}"))
                ),
                None => "GPU ms per pass: this adapter has no timestamp queries".to_string(),
            },
            format!(
                "{}  t={:.2} s{}  (h: keys)",
                match f.frame_ms {
                    None => "first frame".to_string(),
                    Some(ms) => format!("{ms:.1} ms/frame  {:.1} FPS", 1e3 / ms.max(1e-3)),
                },
                f.time,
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
            if let Some((flip, structure)) = v.scores {
                if let Some(flip) = flip {
                    let _ = std::fmt::Write::write_fmt(&mut line, format_args!("  FLIP {flip:.3}"));
                }
                let _ = std::fmt::Write::write_fmt(
                    &mut line,
                    format_args!("  structure {structure:.3}"),
                );
            }
            lines.push(line);
            if let Some(status) = &v.reference_status {
                lines.push(status.clone());
            }
        }
        if v.show_keys {
            lines.extend(key_map());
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

    pub(super) fn draw(&mut self) -> Result<(), String> {
        let name = self.options.scene.display().to_string();
        let shown = self.shown_scene();
        let start = std::time::Instant::now();
        if self.state.is_none() {
            return Ok(());
        }
        let gpu = |e: crate::gpu::GpuError| e.to_string();
        // The other method of compare mode takes another preparation each frame: the left
        // half's history would not survive it.
        let hold = self.view.split && matches!(self.view.right, RightHalf::Method(_));
        let accumulation = self.accumulation(&shown, hold);
        let Some(state) = self.state.as_mut() else {
            return Ok(());
        };
        let left = match &accumulation {
            Some((scene, k)) => {
                let built = state.renderer.preparations();
                let mut frame = pollster::block_on(
                    state
                        .renderer
                        .render_accumulating_on_gpu(&name, scene, true, *k),
                )
                .map_err(gpu)?;
                if *k > 0 && state.renderer.preparations() != built {
                    // A new preparation has no history to blend into: start again.
                    let mut first = scene.clone();
                    first.ao.frame_index = 0;
                    frame = pollster::block_on(
                        state
                            .renderer
                            .render_accumulating_on_gpu(&name, &first, true, 0),
                    )
                    .map_err(gpu)?;
                    self.view.accumulated = Some((shown.clone(), 0));
                }
                frame
            }
            None => pollster::block_on(state.renderer.render_on_gpu(&name, &shown, true))
                .map_err(gpu)?,
        };
        let v = &self.view;
        // The reference: rendered a band a frame while the view holds still, then cached.
        let reference_scene = reference_scene(&shown);
        let status = advance_reference(state, v, &name, &shown, &reference_scene)?;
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
                    reference_label(&reference_scene, reference.is_some()),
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
        let due = self
            .view
            .hud_taken
            .is_none_or(|t| t.elapsed().as_secs_f64() >= HUD_REFRESH_S);
        if due {
            self.view.scores = match (&reference, self.state.as_ref()) {
                (Some(r), Some(state)) => Some(scores(&state.renderer, &left, r)?),
                _ => None,
            };
            self.view.hud_figures = HudFigures {
                frame_ms: (!self.view.frame_times.is_empty()).then_some(self.view.frame_ms),
                pass_ms: self.view.pass_ms,
                composite_ms: self.view.composite_ms,
                time: self.time(),
            };
            self.view.hud_taken = Some(std::time::Instant::now());
        }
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
        let mut composite_ms = None;
        if let Some(texture) = texture {
            let context = &state.renderer.context;
            if state.hud_uploaded.as_ref() != Some(&drawn.hud) {
                let hud =
                    crate::present::draw_hud(w, h, &drawn.hud).ok_or("the HUD has no size")?;
                state.presenter.set_hud(context, &hud);
                state.hud_uploaded = Some(drawn.hud.clone());
            }
            let target = texture.texture.create_view(&Default::default());
            composite_ms = pollster::block_on(state.presenter.draw(
                context,
                &panels(&drawn),
                &drawn.layout,
                &target,
                state.config.format,
                true,
            ))
            .map_err(gpu)?;
            state.window.pre_present_notify();
            context.queue.present(texture);
        }
        state.last = Some(drawn);
        self.view.frame_ms = start.elapsed().as_secs_f64() * 1e3;
        self.view.frame_times.push(self.view.frame_ms);
        self.view.composite_ms = composite_ms;
        if let (Some(t), Some(c)) = (self.view.pass_ms, composite_ms) {
            self.view.pass_history.push((t, c, self.view.frame_ms));
        }
        Ok(())
    }

    pub(super) fn write_screenshot(&mut self) -> Result<(), String> {
        match self.options.screenshot.clone() {
            Some(path) => self.write_frame(&path),
            None => Ok(()),
        }
    }

    /// Writes what the window shows: the composite (with the HUD under `--hud`) as PNG, or the
    /// left frame's linear colour as EXR.
    pub(super) fn write_frame(&mut self, path: &Path) -> Result<(), String> {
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
                let hud = crate::present::draw_hud(w, h, &text).ok_or("the HUD has no size")?;
                let context = &state.renderer.context;
                state.presenter.set_hud(context, &hud);
                state.hud_uploaded = Some(text);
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

/// FLIP (with the `flip` feature) and structure (`picture`) of the shown frame's AO against
/// the reference's, over every pixel (a miss is 1 in both).
fn scores(
    renderer: &crate::gpu::GpuRenderer,
    shown: &GpuFrame,
    reference: &GpuFrame,
) -> Result<(Option<f64>, f64), String> {
    let read = |f: &GpuFrame| pollster::block_on(renderer.read_ao(f)).map_err(|e| e.to_string());
    let (a, r) = (read(shown)?, read(reference)?);
    let (w, h) = (shown.width, shown.height);
    if a.len() != r.len() {
        return Err("the reference's size is not the frame's".into());
    }
    let errors: Vec<Option<f32>> = a.iter().zip(&r).map(|(a, r)| Some(a - r)).collect();
    #[cfg(feature = "flip")]
    let flip = Some(crate::picture::flip(&a, &r, w, h));
    #[cfg(not(feature = "flip"))]
    let flip = None;
    Ok((flip, crate::picture::structure(&errors, w, h)))
}

fn panels(drawn: &Drawn) -> Panels<'_> {
    Panels {
        left: &drawn.left,
        right: drawn.right.as_ref(),
        reference: drawn.reference.as_ref(),
    }
}

/// Renders the next band of compare mode's reference where the view wants it and holds still;
/// the HUD's status line while it is not ready.
fn advance_reference(
    state: &mut State,
    v: &ViewState,
    name: &str,
    shown: &Scene,
    reference_scene: &Scene,
) -> Result<Option<String>, String> {
    let wants_reference = v.heat || (v.split && v.right == RightHalf::Reference);
    if !wants_reference {
        state.band_ms = 0.0;
        return Ok(None);
    }
    let playing = shown.is_animated() && v.paused_at.is_none();
    if state.reference(reference_scene).is_none() && playing {
        return Ok(Some(
            "reference: pause the animation (space) to render it".to_string(),
        ));
    }
    let done = state.advance_reference(name, reference_scene, v.frame_ms)?;
    Ok((done < 1.0).then(|| {
        format!(
            "reference: {} rendering on the GPU, {:.0}%",
            reference_scene.ao.method.name(),
            100.0 * done
        )
    }))
}

/// The right half's label when it shows the reference.
fn reference_label(reference_scene: &Scene, ready: bool) -> String {
    if !ready {
        return "reference: not ready (the left frame meanwhile)".to_string();
    }
    crate::contract::reference_label(reference_scene)
}
