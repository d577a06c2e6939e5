//! The view's state: the time, the shown scene with the keys' overrides, the keys, and the
//! camera's drag and zoom.

use super::*;
use crate::contract::{Axis, Decorrelation, Denoise, FreeLength, PipeModel};
use crate::scene::{Length, SampleCount};

impl App {
    /// The scene as shown: the file's, with the camera and knobs the user changed.
    /// The animation time: the seconds since the viewer started, less the paused spells.
    pub(super) fn time(&self) -> f64 {
        self.view
            .paused_at
            .unwrap_or_else(|| self.start.elapsed().as_secs_f64() - self.view.time_offset)
    }

    pub(super) fn shown_scene(&self) -> Scene {
        self.shown(&self.scene)
    }

    /// `base` at the current time, with the camera and knobs the user changed.
    pub(super) fn shown(&self, base: &Scene) -> Scene {
        let mut s = if base.is_animated() {
            base.at_time(self.time())
        } else {
            base.clone()
        };
        let v = &self.view;
        if let Some(c) = &v.camera {
            s.camera = c.clone();
        }
        // Overrides a reloaded file no longer takes (an accumulation the new method cannot
        // take) give way to the file's settings.
        let mut ao = s.ao.clone();
        if v.ao.apply(&mut ao).is_ok() {
            s.ao = ao;
        }
        s
    }

    /// The scene the left half renders while nothing moves, and its accumulated frame k: each
    /// frame takes the next frame index and blends into the frames before it (the viewer's k-th
    /// picture is an offline `--accumulate k + 1`); any change of the shown scene starts again
    /// at k = 0. `None` where the scene cannot accumulate (a deterministic method, a pattern the
    /// frame index does not advance), or `hold` is set (compare mode's other method, which
    /// draws from another preparation each frame).
    pub(super) fn accumulation(&mut self, shown: &Scene, hold: bool) -> Option<(Scene, u32)> {
        let mut scene = shown.clone();
        scene.ao.accumulate = crate::contract::MAX_ACCUMULATE;
        if hold || scene.ao.check_accumulate().is_err() {
            self.view.accumulated = None;
            return None;
        }
        let k = match &self.view.accumulated {
            Some((s, k)) if s == shown => (k + 1).min(crate::contract::MAX_ACCUMULATE - 1),
            _ => 0,
        };
        self.view.accumulated = Some((shown.clone(), k));
        scene.ao.frame_index = k;
        Some((scene, k))
    }

    /// A key of the key map; returns false for quit.
    pub(super) fn key(&mut self, key: &str) -> Result<bool, String> {
        let shown = self.shown_scene();
        // The number keys, from 1: the methods.
        let numbered = key
            .parse::<usize>()
            .ok()
            .and_then(|i| i.checked_sub(1))
            .and_then(|i| key_methods().nth(i));
        let mut o = self.view.ao.clone();
        let ao = &shown.ao;
        let mut knob = true;
        match key {
            _ if numbered.is_some() => o.method = numbered,
            "+" | "=" => match ao.target_error {
                Some(e) => o.target_error = Some(Some((e * 2.0).min(0.5))),
                None => o.samples = SampleCount::new((ao.samples.get() * 2).min(1024)).ok(),
            },
            "-" => match ao.target_error {
                Some(e) => o.target_error = Some(Some((e / 2.0).max(1e-4))),
                None => o.samples = SampleCount::new((ao.samples.get() / 2).max(1)).ok(),
            },
            "t" => {
                o.target_error = Some(match ao.target_error {
                    Some(_) => None,
                    None => Some(DEFAULT_TARGET_ERROR),
                })
            }
            "[" => o.radius = Length::new(ao.radius.get() / 1.25).ok(),
            "]" => o.radius = Length::new(ao.radius.get() * 1.25).ok(),
            "i" => o.decorrelation = Some(next_of(&Decorrelation::ALL, ao.decorrelation())),
            "d" => o.denoise = Some(next_of(&Denoise::ALL, ao.denoise())),
            "a" => o.axis = Some(next_of(&Axis::ALL, ao.axis)),
            "p" => o.free_length = Some(next_of(&FreeLength::ALL, ao.free_length)),
            "m" => o.pipe_model = Some(next_of(&PipeModel::ALL, ao.pipe_model)),
            _ => knob = false,
        }
        if knob {
            // The file's settings must take the keys' overrides as the parser's checks say.
            let mut checked = self.scene.ao.clone();
            o.apply(&mut checked)
                .map_err(|(_, m)| format!("key {key}: {m}"))?;
            self.view.ao = o;
            return Ok(true);
        }
        let v = &mut self.view;
        match key {
            "o" => v.ao_only = !v.ao_only,
            "tab" => v.split = !v.split,
            "b" => {
                // Reference, then each method in the order of the number keys.
                let next = match v.right {
                    RightHalf::Reference => 0,
                    RightHalf::Method(m) => key_methods().position(|k| k == m).map_or(0, |i| i + 1),
                };
                v.right = key_methods()
                    .nth(next)
                    .map_or(RightHalf::Reference, RightHalf::Method);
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
    pub(super) fn screenshot_name(&self, s: &Scene) -> PathBuf {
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
    pub(super) fn drag(&mut self, dx: f64, dy: f64) {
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

    pub(super) fn zoom(&mut self, steps: f64) {
        let mut c = self.shown_scene().camera;
        let offset = (c.position - c.look_at) * 0.9f64.powf(steps);
        if offset.length() > 1e-6 {
            c.position = c.look_at + offset;
        }
        self.view.camera = Some(c);
    }
}
