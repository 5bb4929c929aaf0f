//! Cameras: a pinhole model with OpenCV intrinsics (fx, fy, cx, cy in pixels, camera frame
//! x right, y down, z forward), its projection onto the GPU's clip space, and the named views
//! (`camera`: the scene's camera; `front`, `top`: framed on the scene's bounds).

use super::RenderError;
use crate::geom::Iso3;
use crate::scene::CameraConfig;
use rapier3d::glamx::{DMat3, DMat4, DQuat, DVec3, DVec4};

/// Nearest depth drawn (m).
pub const NEAR: f64 = 0.02;
/// Farthest depth drawn (m).
pub const FAR: f64 = 50.0;

/// A pinhole camera: OpenCV intrinsics for an image of `width` x `height` pixels and the
/// camera's pose (camera frame to world). Pixel (0, 0) is the centre of the top-left pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraModel {
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// Focal length along x (px).
    pub fx: f64,
    /// Focal length along y (px).
    pub fy: f64,
    /// Principal point x (px).
    pub cx: f64,
    /// Principal point y (px).
    pub cy: f64,
    /// Camera-to-world transform of the OpenCV camera frame.
    pub camera_to_world: Iso3,
}

/// The rotation of an OpenCV camera frame at `eye` looking at `target`, with the image's up
/// direction as close to world +z as the view allows (world +x when looking straight down).
pub fn look_at_rotation(eye: DVec3, target: DVec3) -> Option<DQuat> {
    let z = (target - eye).normalize_or_zero();
    if z == DVec3::ZERO || !z.is_finite() {
        return None;
    }
    let mut x = z.cross(DVec3::Z);
    if x.length() < 1e-6 {
        // Looking straight down (or up): the image's up is world +x.
        x = z.cross(DVec3::X);
    }
    let x = x.normalize();
    let y = z.cross(x);
    Some(DQuat::from_mat3(&DMat3::from_cols(x, y, z)).normalize())
}

impl CameraModel {
    /// The camera of a scene file, with the pose the scene loader computed.
    pub fn from_scene(config: &CameraConfig, camera_to_world: Iso3) -> CameraModel {
        CameraModel {
            width: config.width,
            height: config.height,
            fx: config.fx,
            fy: config.fy,
            cx: config.cx,
            cy: config.cy,
            camera_to_world,
        }
    }

    /// A camera at `eye` looking at `target` with a vertical field of view (rad), centred.
    pub fn look_at(
        eye: DVec3,
        target: DVec3,
        vertical_fov: f64,
        width: u32,
        height: u32,
    ) -> Option<CameraModel> {
        let rot = look_at_rotation(eye, target)?;
        let f = height as f64 / 2.0 / (vertical_fov / 2.0).tan();
        Some(CameraModel {
            width,
            height,
            fx: f,
            fy: f,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
            camera_to_world: Iso3::from_parts(eye, rot),
        })
    }

    /// The same camera for an image of another size: the intrinsics scale with the image
    /// (each axis on its own, as when the camera's image is resized).
    pub fn resized(&self, width: u32, height: u32) -> CameraModel {
        let sx = width as f64 / self.width as f64;
        let sy = height as f64 / self.height as f64;
        CameraModel {
            width,
            height,
            fx: self.fx * sx,
            fy: self.fy * sy,
            cx: (self.cx + 0.5) * sx - 0.5,
            cy: (self.cy + 0.5) * sy - 0.5,
            camera_to_world: self.camera_to_world,
        }
    }

    /// The camera centre in the world.
    pub fn eye(&self) -> DVec3 {
        self.camera_to_world.translation
    }

    /// A world point in the camera frame.
    pub fn to_camera(&self, p_world: DVec3) -> DVec3 {
        self.camera_to_world.inverse_transform_point(p_world)
    }

    /// The pixel (x right, y down; pixel centres at integers) of a world point, or `None`
    /// when it is behind the camera.
    pub fn project(&self, p_world: DVec3) -> Option<[f64; 2]> {
        let c = self.to_camera(p_world);
        if c.z <= 1e-9 {
            return None;
        }
        Some([self.fx * c.x / c.z + self.cx, self.fy * c.y / c.z + self.cy])
    }

    /// The matrix from world coordinates to wgpu's clip space (x right, y up, depth 0..1 from
    /// [`NEAR`] to [`FAR`]) that puts every world point on the pixel [`project`](Self::project)
    /// gives it.
    pub fn view_projection(&self) -> DMat4 {
        let (w, h) = (self.width as f64, self.height as f64);
        // Pixel centre u sits at framebuffer coordinate u + 0.5.
        let a = FAR / (FAR - NEAR);
        let proj = DMat4::from_cols(
            DVec4::new(2.0 * self.fx / w, 0.0, 0.0, 0.0),
            DVec4::new(0.0, -2.0 * self.fy / h, 0.0, 0.0),
            DVec4::new(
                2.0 * (self.cx + 0.5) / w - 1.0,
                1.0 - 2.0 * (self.cy + 0.5) / h,
                a,
                1.0,
            ),
            DVec4::new(0.0, 0.0, -a * NEAR, 0.0),
        );
        let world_to_camera = self.camera_to_world.inverse();
        let view =
            DMat4::from_rotation_translation(world_to_camera.rotation, world_to_camera.translation);
        proj * view
    }
}

/// A named view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The scene's camera (the demonstrator's camera).
    Camera,
    /// From the robot's side of the table, raised and turned a little, framing the scene.
    Front,
    /// Straight down onto the scene, world +x up in the image.
    Top,
}

impl View {
    /// Every view, in the order they are listed in messages.
    pub const ALL: [View; 3] = [View::Camera, View::Front, View::Top];

    /// The view's name.
    pub fn name(self) -> &'static str {
        match self {
            View::Camera => "camera",
            View::Front => "front",
            View::Top => "top",
        }
    }

    /// The list of names, for messages.
    pub fn names() -> String {
        View::ALL.map(View::name).join(", ")
    }
}

impl std::str::FromStr for View {
    type Err = RenderError;
    fn from_str(s: &str) -> Result<View, RenderError> {
        View::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| RenderError::UnknownView {
                name: s.to_string(),
                known: View::names(),
            })
    }
}

impl std::fmt::Display for View {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Vertical field of view of the framed views (rad).
const FRAMED_FOV: f64 = 0.8;

/// A camera for a framed view that shows all of `points` (e.g. the corners of every part's
/// box) in an image of this size, as large as a margin of 4% allows, centred (the principal
/// point moves off the image centre where the content is lopsided).
pub fn framed_view(view: View, points: &[DVec3], width: u32, height: u32) -> Option<CameraModel> {
    if points.is_empty() || points.iter().any(|p| !p.is_finite()) || width == 0 || height == 0 {
        return None;
    }
    let lo = points
        .iter()
        .fold(DVec3::splat(f64::INFINITY), |a, p| a.min(*p));
    let hi = points
        .iter()
        .fold(DVec3::splat(f64::NEG_INFINITY), |a, p| a.max(*p));
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(0.05);
    let dir = match view {
        // From -x (the robot's side) and +y, raised 34 degrees.
        View::Front => {
            let (yaw, pitch) = (0.45f64, 0.6f64);
            DVec3::new(
                -yaw.cos() * pitch.cos(),
                yaw.sin() * pitch.cos(),
                pitch.sin(),
            )
        }
        View::Top => DVec3::Z,
        View::Camera => return None,
    };
    let (w, h) = (width as f64, height as f64);
    let margin = 0.04 * w.min(h);
    // Extents of the points in normalised image coordinates (x/z, y/z) from distance d.
    let extents = |d: f64| -> Option<CameraModel> {
        let cam = CameraModel::look_at(centre + dir * d, centre, FRAMED_FOV, width, height)?;
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in points {
            let c = cam.to_camera(*p);
            if c.z <= NEAR {
                return None;
            }
            let (x, y) = (c.x / c.z, c.y / c.z);
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let f = cam.fx;
        if (x1 - x0) * f > w - 2.0 * margin || (y1 - y0) * f > h - 2.0 * margin {
            return None;
        }
        // Centre the content with the principal point.
        let cx = (w - 1.0) / 2.0 - f * (x0 + x1) / 2.0;
        let cy = (h - 1.0) / 2.0 - f * (y0 + y1) / 2.0;
        Some(CameraModel { cx, cy, ..cam })
    };
    // The bounding sphere fits inside the narrower field of view from `far`; come closer while
    // the points still fit.
    let aspect = w / h;
    let half_fov = (FRAMED_FOV / 2.0).min(((FRAMED_FOV / 2.0).tan() * aspect).atan());
    let (mut near, mut far) = (0.0, radius / half_fov.sin() * 1.2);
    extents(far)?;
    for _ in 0..40 {
        let mid = 0.5 * (near + far);
        if extents(mid).is_some() {
            far = mid;
        } else {
            near = mid;
        }
    }
    extents(far)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_camera() -> CameraModel {
        let rot = look_at_rotation(DVec3::new(1.6, -0.2, 1.0), DVec3::new(0.5, 0.05, 0.1)).unwrap();
        CameraModel {
            width: 640,
            height: 576,
            fx: 504.0,
            fy: 500.0,
            cx: 320.0,
            cy: 288.0,
            camera_to_world: Iso3::from_parts(DVec3::new(1.6, -0.2, 1.0), rot),
        }
    }

    #[test]
    fn clip_space_lands_on_the_projected_pixel() {
        let cam = test_camera();
        let m = cam.view_projection();
        for p in [
            DVec3::new(0.5, 0.05, 0.1),
            DVec3::new(0.3, 0.4, 0.05),
            DVec3::new(0.9, -0.3, 0.3),
        ] {
            let c = m * p.extend(1.0);
            let ndc = c.truncate() / c.w;
            let fb = [
                (ndc.x + 1.0) / 2.0 * 640.0 - 0.5,
                (1.0 - ndc.y) / 2.0 * 576.0 - 0.5,
            ];
            let px = cam.project(p).unwrap();
            assert!((fb[0] - px[0]).abs() < 1e-9 && (fb[1] - px[1]).abs() < 1e-9);
            assert!(ndc.z > 0.0 && ndc.z < 1.0);
        }
    }

    #[test]
    fn look_at_puts_the_target_at_the_centre_with_z_up() {
        let cam = test_camera();
        let px = cam.project(DVec3::new(0.5, 0.05, 0.1)).unwrap();
        assert!((px[0] - 320.0).abs() < 1e-9 && (px[1] - 288.0).abs() < 1e-9);
        // A point above the target is higher in the image (smaller y).
        let up = cam.project(DVec3::new(0.5, 0.05, 0.3)).unwrap();
        assert!(up[1] < px[1]);
        let top = look_at_rotation(DVec3::new(0.0, 0.0, 2.0), DVec3::ZERO).unwrap();
        // Looking down, image up (-y of the camera) is world +x.
        let img_up = top * DVec3::new(0.0, -1.0, 0.0);
        assert!((img_up - DVec3::X).length() < 1e-9);
    }

    #[test]
    fn resizing_keeps_the_view() {
        let cam = test_camera();
        let half = cam.resized(320, 288);
        let p = DVec3::new(0.3, 0.4, 0.05);
        let (a, b) = (cam.project(p).unwrap(), half.project(p).unwrap());
        assert!(((a[0] + 0.5) / 2.0 - (b[0] + 0.5)).abs() < 1e-9);
        assert!(((a[1] + 0.5) / 2.0 - (b[1] + 0.5)).abs() < 1e-9);
    }

    #[test]
    fn framed_views_fill_the_image_with_the_points() {
        let points = [
            DVec3::new(-0.5, -0.7, -0.5),
            DVec3::new(1.2, 0.7, 0.0),
            DVec3::new(0.9, -0.2, 0.8),
            DVec3::new(0.2, 0.5, 0.3),
        ];
        for v in [View::Front, View::Top] {
            let cam = framed_view(v, &points, 640, 480).unwrap();
            let px: Vec<[f64; 2]> = points.iter().map(|p| cam.project(*p).unwrap()).collect();
            for p in &px {
                assert!(
                    p[0] >= 18.0 && p[0] <= 622.0 && p[1] >= 18.0 && p[1] <= 462.0,
                    "{v}: {p:?}"
                );
            }
            // Tight on one axis at least, centred on both.
            let (x0, x1) = px
                .iter()
                .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p[0]), a.1.max(p[0])));
            let (y0, y1) = px
                .iter()
                .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p[1]), a.1.max(p[1])));
            assert!(
                x1 - x0 > 590.0 || y1 - y0 > 430.0,
                "{v}: {x0} {x1} {y0} {y1}"
            );
            assert!(((x0 + x1) / 2.0 - 319.5).abs() < 1.0 && ((y0 + y1) / 2.0 - 239.5).abs() < 1.0);
        }
        assert!("side".parse::<View>().is_err());
    }
}
