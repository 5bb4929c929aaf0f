//! Keyframes of a simulation run: the scene drawn with the bodies where the run had them at
//! the end of each task step (the offscreen renderer of [`crate::render`]). Without a
//! graphics adapter the report says so in their place.

use super::artifacts::SimRecord;
use crate::render::{Backend, RenderError, Renderer, RendererOptions, RunPoses, SceneFrame, View};
use crate::scene::Scene;

/// One rendered keyframe.
#[derive(Clone, Debug)]
pub struct Keyframe {
    /// The step's index in the task.
    pub step: usize,
    /// The step's action.
    pub action: String,
    /// The step's object.
    pub object: Option<String>,
    /// Simulated time of the frame (s).
    pub time: f64,
    /// Whether the step succeeded.
    pub ok: bool,
    /// The PNG.
    pub png: Vec<u8>,
}

/// The keyframes, or why there are none.
#[derive(Clone, Debug)]
pub enum Keyframes {
    /// Rendered frames.
    Rendered {
        /// The adapter they were drawn on.
        adapter: String,
        /// The view.
        view: View,
        /// One per step.
        frames: Vec<Keyframe>,
    },
    /// No frames, and why (no graphics adapter, no scene, ...).
    Unavailable(String),
}

/// How keyframes are drawn.
#[derive(Clone, Copy, Debug)]
pub struct KeyframeOptions {
    /// Graphics API.
    pub backend: Backend,
    /// The view.
    pub view: View,
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
}

impl Default for KeyframeOptions {
    fn default() -> Self {
        KeyframeOptions {
            backend: Backend::Auto,
            view: View::Front,
            width: 400,
            height: 300,
        }
    }
}

/// Renders one keyframe per step that ran, at the step's end.
pub fn render_keyframes(
    scene: &Scene,
    sim: &SimRecord,
    poses: &RunPoses,
    renderer: &mut Renderer,
    options: &KeyframeOptions,
) -> Result<Vec<Keyframe>, RenderError> {
    let mut frame = SceneFrame::new(scene)?;
    let (start, end) = poses.range();
    let mut out = Vec::with_capacity(sim.outcomes.len());
    for o in &sim.outcomes {
        let t = o.end.clamp(start, end);
        poses.apply(&mut frame.frame, t)?;
        let png = frame.render_png(renderer, scene, options.view, options.width, options.height)?;
        out.push(Keyframe {
            step: o.index,
            action: o.action.name().to_string(),
            object: o.object.clone(),
            time: t,
            ok: o.ok,
            png,
        });
    }
    Ok(out)
}

/// The keyframes of a run: rendered where there is a scene and a graphics adapter, else a
/// note saying what is missing.
pub fn keyframes(
    scene: Result<&Scene, &str>,
    sim: &SimRecord,
    poses: &RunPoses,
    options: &KeyframeOptions,
) -> Keyframes {
    let scene = match scene {
        Ok(s) => s,
        Err(why) => return Keyframes::Unavailable(why.to_string()),
    };
    if sim.outcomes.is_empty() {
        return Keyframes::Unavailable("the simulation ran no step".into());
    }
    crate::render::gpu::quiet_vulkan_device_select();
    let mut renderer = match Renderer::new(RendererOptions {
        backend: options.backend,
        samples: None,
    }) {
        Ok(r) => r,
        Err(e) => return Keyframes::Unavailable(format!("keyframes not rendered: {e}")),
    };
    match render_keyframes(scene, sim, poses, &mut renderer, options) {
        Ok(frames) => Keyframes::Rendered {
            adapter: renderer.adapter().to_string(),
            view: options.view,
            frames,
        },
        Err(e) => Keyframes::Unavailable(format!("keyframes not rendered: {e}")),
    }
}
