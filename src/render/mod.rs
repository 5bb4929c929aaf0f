//! Offscreen rendering of scenes as the physics sees them, with `wgpu` (no window, no display
//! server): every collider of the world a scene builds (robot links, the microwave and its
//! door at its current angle, the cup, ...) drawn at its pose in its entity's colour, under
//! a directional light with Lambert shading plus ambient, with a depth buffer; optional marker
//! spheres for the demonstrator's hands.
//!
//! [`mesh`] tessellates collider shapes, [`draw`] holds what a frame shows ([`DrawScene`]),
//! [`camera`] the pinhole model and the named views, [`state`] the states a frame can show
//! (a sim run's MCAP at a time, a demonstration's hands at a time), [`video`] a
//! demonstration's camera images, and [`gpu`] the renderer.
//!
//! ```no_run
//! use lfo::render::{Renderer, RendererOptions, SceneFrame, View};
//! use lfo::scene::Scene;
//! let scene = Scene::load("scenes/microwave".as_ref()).unwrap();
//! let mut renderer = Renderer::new(RendererOptions::default()).unwrap();
//! let mut frame = SceneFrame::new(&scene).unwrap();
//! frame.set_articulation(&scene, "door", 1.2).unwrap();
//! let png = frame.render_png(&mut renderer, &scene, View::Front, 640, 480).unwrap();
//! std::fs::write("frame.png", png).unwrap();
//! ```

pub mod camera;
pub mod draw;
pub mod gpu;
pub mod mesh;
pub mod state;
pub mod video;

pub use camera::{CameraModel, View};
pub use draw::{DrawScene, Rgb};
pub use gpu::{AdapterDescription, Backend, Renderer, RendererOptions};
pub use state::RunPoses;

use crate::scene::Scene;
use crate::sim::world::World;
use image::RgbaImage;
use rapier3d::glamx::DVec3;
use std::path::PathBuf;

/// A frame that cannot be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No graphics adapter on the backends tried.
    #[error("no usable graphics adapter (tried {tried}); {hint}")]
    NoAdapter {
        /// The APIs tried.
        tried: &'static str,
        /// What to install.
        hint: &'static str,
    },
    /// The adapter refused a device.
    #[error("graphics adapter {adapter}: cannot open a device: {message}")]
    Device {
        /// The adapter.
        adapter: String,
        /// Why.
        message: String,
    },
    /// The device reported an error while drawing.
    #[error("graphics adapter {adapter}: {message}")]
    Gpu {
        /// The adapter.
        adapter: String,
        /// What went wrong.
        message: String,
    },
    /// An image size of zero or beyond what the adapter can draw.
    #[error("image size {width}x{height}: each side must be between 1 and {max} px on {adapter}")]
    Size {
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
        /// The largest side allowed.
        max: u32,
        /// The adapter.
        adapter: String,
    },
    /// A multisampling count other than 1 or 4.
    #[error("{0} samples per pixel: use 1 or 4")]
    Samples(u32),
    /// A size that is not WIDTHxHEIGHT.
    #[error("size '{0}': expected WIDTHxHEIGHT, e.g. 640x480")]
    SizeSyntax(String),
    /// A view name that does not exist.
    #[error("unknown view '{name}'; the views are {known}")]
    UnknownView {
        /// The name given.
        name: String,
        /// The names there are.
        known: String,
    },
    /// A backend name that does not exist.
    #[error("unknown graphics backend '{0}'; the backends are {names}", names = Backend::NAMES)]
    UnknownBackend(String),
    /// The scene has no `[camera]` where one is needed.
    #[error("{path}: the scene has no [camera], needed {why}")]
    NoSceneCamera {
        /// The scene file.
        path: PathBuf,
        /// What for.
        why: &'static str,
    },
    /// A time outside a run or demonstration.
    #[error("{path}: time {t} s is outside {what} ({start:.3} s to {end:.3} s)")]
    TimeOutside {
        /// "the run" or "the demonstration".
        what: &'static str,
        /// Its file.
        path: PathBuf,
        /// The time asked for (s).
        t: f64,
        /// Its first time (s).
        start: f64,
        /// Its last time (s).
        end: f64,
    },
    /// A sim run's MCAP that cannot be used.
    #[error("{path}: {message}")]
    Run {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A demonstration that cannot be used.
    #[error("{path}: {message}")]
    Demo {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An articulation or joint the scene does not have.
    #[error("'{object}' has no moving joint '{joint}'")]
    UnknownJoint {
        /// The object (or articulation).
        object: String,
        /// The joint.
        joint: String,
    },
    /// An articulation name the scene does not have.
    #[error("the scene has no articulation '{name}' (it has: {known})")]
    UnknownArticulation {
        /// The name given.
        name: String,
        /// The scene's articulations.
        known: String,
    },
    /// A joint position that is not a finite number.
    #[error("joint '{joint}': position {position} is not finite")]
    BadJointPosition {
        /// The joint.
        joint: String,
        /// The value.
        position: f64,
    },
    /// A pose or marker with a non-finite number.
    #[error("the frame has a non-finite pose")]
    NonFinite,
    /// The scene's physics world cannot be built.
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    /// PNG encoding failed.
    #[error("cannot encode PNG: {0}")]
    Png(String),
}

/// Parses an image size written WIDTHxHEIGHT (e.g. "640x480"); the sides are checked against
/// the adapter when rendering.
pub fn parse_size(text: &str) -> Result<(u32, u32), RenderError> {
    let bad = || RenderError::SizeSyntax(text.to_string());
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

/// The image size a view is drawn at when none is given: the scene camera's for `camera`,
/// 640x480 otherwise.
pub fn default_size(view: View, scene: &Scene) -> (u32, u32) {
    match (view, &scene.camera) {
        (View::Camera, Some(c)) => (c.config.width, c.config.height),
        _ => (640, 480),
    }
}

/// The view used when none is given: the scene's camera where it has one, else `front`.
pub fn default_view(scene: &Scene) -> View {
    if scene.camera.is_some() {
        View::Camera
    } else {
        View::Front
    }
}

/// The camera of a view for an image of this size: the scene's camera (intrinsics scaled to
/// the size), or a framed view of `outline` (points that outline what to show; a box around
/// the origin when empty).
pub fn view_camera(
    view: View,
    scene: Option<&Scene>,
    outline: &[DVec3],
    width: u32,
    height: u32,
) -> Result<CameraModel, RenderError> {
    if view == View::Camera {
        let scene = scene.ok_or(RenderError::NoSceneCamera {
            path: PathBuf::new(),
            why: "for the camera view",
        })?;
        let cam = scene
            .camera
            .as_ref()
            .ok_or_else(|| RenderError::NoSceneCamera {
                path: scene.path.clone(),
                why: "for the camera view",
            })?;
        return Ok(CameraModel::from_scene(&cam.config, cam.camera_to_world).resized(width, height));
    }
    let unit_box = [DVec3::splat(-0.5), DVec3::splat(0.5)];
    let points = if outline.is_empty() {
        &unit_box[..]
    } else {
        outline
    };
    camera::framed_view(view, points, width, height).ok_or(RenderError::NonFinite)
}

/// Encodes an image as PNG bytes.
pub fn encode_png(image: &RgbaImage) -> Result<Vec<u8>, RenderError> {
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| RenderError::Png(e.to_string()))?;
    Ok(out.into_inner())
}

/// A scene's physics world posed (not simulated) and what it draws: the scene's initial
/// state, with articulations settable, and body poses that a run can override.
pub struct SceneFrame {
    /// The world the simulation builds from the scene.
    pub world: World,
    /// What the frame draws.
    pub frame: DrawScene,
    /// Outline of the initial state, so that framed views stay put as things move.
    pub initial_outline: Vec<DVec3>,
}

impl SceneFrame {
    /// The scene's initial state: the robot at its home configuration, objects at their
    /// placements, articulations at zero.
    pub fn new(scene: &Scene) -> Result<SceneFrame, RenderError> {
        let world = World::new(scene)?;
        let frame = DrawScene::from_world(&world);
        let initial_outline = frame.outline_points();
        Ok(SceneFrame {
            world,
            frame,
            initial_outline,
        })
    }

    /// Sets an articulation of the scene (by its name, e.g. "door") to a position (rad or m).
    pub fn set_articulation(
        &mut self,
        scene: &Scene,
        name: &str,
        position: f64,
    ) -> Result<(), RenderError> {
        let a = scene
            .articulation(name)
            .ok_or_else(|| RenderError::UnknownArticulation {
                name: name.to_string(),
                known: scene
                    .config
                    .articulations
                    .iter()
                    .map(|a| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        draw::pose_object_joint(&mut self.world, &a.object, &a.joint, position)?;
        self.frame.update_from_world(&self.world);
        Ok(())
    }

    /// The camera of a view at this size (framed views fit the initial state).
    pub fn camera(
        &self,
        scene: &Scene,
        view: View,
        width: u32,
        height: u32,
    ) -> Result<CameraModel, RenderError> {
        view_camera(view, Some(scene), &self.initial_outline, width, height)
    }

    /// Renders the frame from a view.
    pub fn render(
        &self,
        renderer: &mut Renderer,
        scene: &Scene,
        view: View,
        width: u32,
        height: u32,
    ) -> Result<RgbaImage, RenderError> {
        renderer.check_size(width, height)?;
        let camera = self.camera(scene, view, width, height)?;
        renderer.render(&self.frame, &camera)
    }

    /// Renders the frame from a view as PNG bytes (e.g. a report's keyframe).
    pub fn render_png(
        &self,
        renderer: &mut Renderer,
        scene: &Scene,
        view: View,
        width: u32,
        height: u32,
    ) -> Result<Vec<u8>, RenderError> {
        encode_png(&self.render(renderer, scene, view, width, height)?)
    }
}
