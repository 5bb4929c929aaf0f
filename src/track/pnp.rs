//! A camera's pose from points marked in its image whose places in the world are known
//! (perspective-n-point): a first pose from the plane's homography (points on one plane, four
//! or more) or the direct linear transform (six or more anywhere), then refined by
//! Gauss-Newton on the reprojection error in pixels.

use crate::demo::Intrinsics;
use rapier3d::na::{DMatrix, Matrix3, Rotation3, Vector3};

/// A world point (m) and where it shows in the image (px).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Correspondence {
    /// The point in the world frame.
    pub world: [f64; 3],
    /// Its pixel.
    pub pixel: [f64; 2],
}

/// The camera's pose that PnP found.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraPose {
    /// World to camera rotation (camera axes as OpenCV's: x right, y down, z forward).
    pub rotation: [[f64; 3]; 3],
    /// World to camera translation (m).
    pub translation: [f64; 3],
    /// Root mean square reprojection error (px).
    pub rms_px: f64,
    /// Each point's reprojection error (px).
    pub errors_px: Vec<f64>,
}

impl CameraPose {
    /// The camera's position in the world (m).
    pub fn position(&self) -> [f64; 3] {
        let (r, t) = (mat(&self.rotation), Vector3::from(self.translation));
        let c = -(r.transpose() * t);
        [c.x, c.y, c.z]
    }

    /// The camera-to-world rotation as a unit quaternion (x, y, z, w).
    pub fn quaternion_xyzw(&self) -> [f64; 4] {
        let r = Rotation3::from_matrix_unchecked(mat(&self.rotation).transpose());
        let q = rapier3d::na::UnitQuaternion::from_rotation_matrix(&r);
        [q.i, q.j, q.k, q.w]
    }
}

fn mat(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| r[i][j])
}

fn reprojection(
    k: &Intrinsics,
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    c: &Correspondence,
) -> Option<[f64; 2]> {
    let p = r * Vector3::from(c.world) + t;
    if p.z <= 1e-9 {
        return None;
    }
    let u = k.fx * p.x / p.z + k.cx;
    let v = k.fy * p.y / p.z + k.cy;
    Some([u - c.pixel[0], v - c.pixel[1]])
}

/// Solves the camera's pose; the error says why it cannot (too few points, points in a line,
/// no pose in front of the camera).
pub fn solve(k: &Intrinsics, points: &[Correspondence]) -> Result<CameraPose, String> {
    if points.len() < 4 {
        return Err(format!(
            "{} points; a camera's pose needs at least 4",
            points.len()
        ));
    }
    let (r, t) = match plane_basis(points)? {
        Some(basis) => from_homography(k, points, &basis)?,
        None if points.len() >= 6 => from_dlt(k, points)?,
        None => {
            return Err(format!(
                "{} points off one plane; give at least 6, or 4 on one plane",
                points.len()
            ))
        }
    };
    let (r, t) = refine(k, points, r, t);
    finish(k, points, r, t)
}

/// The pose refined by Gauss-Newton on the reprojection error from `start`, as [`solve`]
/// refines its first estimate; an error where a point falls behind the camera.
pub fn refine_from(
    k: &Intrinsics,
    points: &[Correspondence],
    start: &CameraPose,
) -> Result<CameraPose, String> {
    let (r, t) = refine(
        k,
        points,
        mat(&start.rotation),
        Vector3::from(start.translation),
    );
    finish(k, points, r, t)
}

fn finish(
    k: &Intrinsics,
    points: &[Correspondence],
    r: Matrix3<f64>,
    t: Vector3<f64>,
) -> Result<CameraPose, String> {
    let errors: Vec<f64> = points
        .iter()
        .map(|c| reprojection(k, &r, &t, c).map_or(f64::INFINITY, |e| e[0].hypot(e[1])))
        .collect();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    if !rms.is_finite() {
        return Err("no camera pose sees every point in front of it".into());
    }
    Ok(CameraPose {
        rotation: [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[(i, j)])),
        translation: [t.x, t.y, t.z],
        rms_px: rms,
        errors_px: errors,
    })
}

/// The origin and two axes of the plane the world points lie on (their thinnest extent under
/// 2 % of the next), `None` when they spread in three dimensions; an error for points on a
/// line or at one place, from which no pose follows.
fn plane_basis(points: &[Correspondence]) -> Result<Option<PlaneBasis>, String> {
    let n = points.len() as f64;
    let mean = points
        .iter()
        .map(|c| Vector3::from(c.world))
        .sum::<Vector3<f64>>()
        / n;
    let m = DMatrix::from_fn(points.len(), 3, |i, j| points[i].world[j] - mean[j]);
    let svd = m.svd(false, true);
    let v_t = svd.v_t.ok_or("the points' spread cannot be computed")?;
    let s = &svd.singular_values;
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
    let (big, mid, small) = (s[order[0]], s[order[1]], s[order[2]]);
    if !(big > 1e-6 && mid > 0.02 * big) {
        return Err(
            "the points lie on one line (or at one place): mark points that span a plane".into(),
        );
    }
    if small > 0.02 * mid {
        return Ok(None);
    }
    let axis = |i: usize| Vector3::new(v_t[(i, 0)], v_t[(i, 1)], v_t[(i, 2)]);
    Ok(Some((mean, axis(order[0]), axis(order[1]))))
}

/// A plane's origin and two unit axes.
type PlaneBasis = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// The pose from the homography between the plane's coordinates and the normalised image.
fn from_homography(
    k: &Intrinsics,
    points: &[Correspondence],
    (origin, e1, e2): &PlaneBasis,
) -> Result<(Matrix3<f64>, Vector3<f64>), String> {
    let mut a = DMatrix::zeros(2 * points.len(), 9);
    for (i, c) in points.iter().enumerate() {
        let w = Vector3::from(c.world) - origin;
        let (x, y) = (w.dot(e1), w.dot(e2));
        let (u, v) = ((c.pixel[0] - k.cx) / k.fx, (c.pixel[1] - k.cy) / k.fy);
        let rows = [
            [x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, -u],
            [0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, -v],
        ];
        for (r, row) in rows.iter().enumerate() {
            for (j, val) in row.iter().enumerate() {
                a[(2 * i + r, j)] = *val;
            }
        }
    }
    let h = null_vector(a).ok_or("the marked points give no homography")?;
    let col = |j: usize| Vector3::new(h[j], h[3 + j], h[6 + j]);
    let (h1, h2, h3) = (col(0), col(1), col(2));
    let norm = h1.norm() + h2.norm();
    if !(norm > 1e-12 && norm.is_finite()) {
        return Err("the marked points give no homography".into());
    }
    let mut scale = 2.0 / norm;
    // The plane's origin lies in front of the camera.
    if h3.z * scale < 0.0 {
        scale = -scale;
    }
    let (r1, r2) = (h1 * scale, h2 * scale);
    let r_plane = orthonormal(Matrix3::from_columns(&[r1, r2, r1.cross(&r2)]));
    // World = origin + x e1 + y e2 (+ z n): camera = R_plane * (x, y, z) + t_plane.
    let basis = Matrix3::from_columns(&[*e1, *e2, e1.cross(e2)]);
    let r = r_plane * basis.transpose();
    let t = h3 * scale - r * origin;
    Ok((r, t))
}

/// The pose from the direct linear transform of six or more points.
fn from_dlt(
    k: &Intrinsics,
    points: &[Correspondence],
) -> Result<(Matrix3<f64>, Vector3<f64>), String> {
    let mut a = DMatrix::zeros(2 * points.len(), 12);
    for (i, c) in points.iter().enumerate() {
        let [x, y, z] = c.world;
        let (u, v) = ((c.pixel[0] - k.cx) / k.fx, (c.pixel[1] - k.cy) / k.fy);
        let rows = [
            [x, y, z, 1.0, 0.0, 0.0, 0.0, 0.0, -u * x, -u * y, -u * z, -u],
            [0.0, 0.0, 0.0, 0.0, x, y, z, 1.0, -v * x, -v * y, -v * z, -v],
        ];
        for (r, row) in rows.iter().enumerate() {
            for (j, val) in row.iter().enumerate() {
                a[(2 * i + r, j)] = *val;
            }
        }
    }
    let p = null_vector(a).ok_or("the marked points give no projection")?;
    let m = Matrix3::new(p[0], p[1], p[2], p[4], p[5], p[6], p[8], p[9], p[10]);
    let t = Vector3::new(p[3], p[7], p[11]);
    let mut scale = 1.0 / m.row(2).norm();
    let mean = points
        .iter()
        .map(|c| Vector3::from(c.world))
        .sum::<Vector3<f64>>()
        / points.len() as f64;
    if (m * mean + t).z * scale < 0.0 {
        scale = -scale;
    }
    let r = orthonormal(m * scale);
    Ok((r, t * scale))
}

/// The unit vector the matrix maps nearest to zero (its last right singular vector).
fn null_vector(a: DMatrix<f64>) -> Option<Vec<f64>> {
    let cols = a.ncols();
    // The normal equations' smallest eigenvector: AᵀA is small (9x9 or 12x12).
    let ata = a.transpose() * &a;
    let eig = ata.symmetric_eigen();
    let (i, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let v: Vec<f64> = (0..cols).map(|j| eig.eigenvectors[(j, i)]).collect();
    v.iter().all(|x| x.is_finite()).then_some(v)
}

/// The rotation nearest to `m`.
fn orthonormal(m: Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.unwrap_or_default(), svd.v_t.unwrap_or_default());
    let mut r = u * v_t;
    if r.determinant() < 0.0 {
        let mut u = u;
        u.column_mut(2).neg_mut();
        r = u * v_t;
    }
    r
}

/// Gauss-Newton on the rotation (as a small rotation vector applied on the left) and the
/// translation, with a numeric Jacobian.
fn refine(
    k: &Intrinsics,
    points: &[Correspondence],
    mut r: Matrix3<f64>,
    mut t: Vector3<f64>,
) -> (Matrix3<f64>, Vector3<f64>) {
    let residuals = |r: &Matrix3<f64>, t: &Vector3<f64>| -> Option<Vec<f64>> {
        let mut out = Vec::with_capacity(2 * points.len());
        for c in points {
            out.extend(reprojection(k, r, t, c)?);
        }
        Some(out)
    };
    let apply = |r: &Matrix3<f64>, t: &Vector3<f64>, d: &[f64]| {
        let dr = Rotation3::new(Vector3::new(d[0], d[1], d[2])).into_inner();
        (dr * r, t + Vector3::new(d[3], d[4], d[5]))
    };
    for _ in 0..30 {
        let Some(r0) = residuals(&r, &t) else { break };
        let m = r0.len();
        let mut jac = DMatrix::zeros(m, 6);
        for j in 0..6 {
            let mut d = [0.0; 6];
            d[j] = 1e-7;
            let (rj, tj) = apply(&r, &t, &d);
            let Some(rj) = residuals(&rj, &tj) else {
                return (r, t);
            };
            for i in 0..m {
                jac[(i, j)] = (rj[i] - r0[i]) / 1e-7;
            }
        }
        let rv = DMatrix::from_column_slice(m, 1, &r0);
        let lhs = jac.transpose() * &jac + DMatrix::identity(6, 6) * 1e-9;
        let Some(step) = lhs.lu().solve(&(jac.transpose() * rv)) else {
            break;
        };
        let d: Vec<f64> = step.iter().map(|v| -v).collect();
        let (rn, tn) = apply(&r, &t, &d);
        let cost = |res: &[f64]| res.iter().map(|x| x * x).sum::<f64>();
        match residuals(&rn, &tn) {
            Some(res) if cost(&res) <= cost(&r0) => {
                (r, t) = (rn, tn);
                if d.iter().map(|x| x * x).sum::<f64>() < 1e-18 {
                    break;
                }
            }
            _ => break,
        }
    }
    (r, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> (Intrinsics, Matrix3<f64>, Vector3<f64>) {
        let k = Intrinsics::from_fov(640, 480, 60.0);
        // A camera 1.5 m from the origin, looking at it from the front and above.
        let r = Rotation3::from_euler_angles(-2.0, 0.1, 0.3).into_inner();
        let t = Vector3::new(0.05, -0.1, 1.5);
        (k, r, t)
    }

    fn seen(
        k: &Intrinsics,
        r: &Matrix3<f64>,
        t: &Vector3<f64>,
        world: &[[f64; 3]],
    ) -> Vec<Correspondence> {
        world
            .iter()
            .map(|&w| {
                let p = r * Vector3::from(w) + t;
                Correspondence {
                    world: w,
                    pixel: [k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy],
                }
            })
            .collect()
    }

    #[test]
    fn four_corners_of_a_plane_give_the_camera_back() {
        let (k, r, t) = camera();
        // A microwave's front face: 0.5 x 0.3 m, upright.
        let face = [
            [0.0, -0.25, 0.0],
            [0.0, 0.25, 0.0],
            [0.0, 0.25, 0.3],
            [0.0, -0.25, 0.3],
        ];
        let pose = solve(&k, &seen(&k, &r, &t, &face)).unwrap();
        assert!(pose.rms_px < 1e-6, "{}", pose.rms_px);
        let want = -(r.transpose() * t);
        let got = pose.position();
        assert!(
            (Vector3::from(got) - want).norm() < 1e-6,
            "{got:?} {want:?}"
        );
    }

    #[test]
    fn points_off_one_plane_give_it_back_and_noise_costs_little() {
        let (k, r, t) = camera();
        let box_corners: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                [
                    0.4 * (i & 1) as f64,
                    0.5 * ((i >> 1) & 1) as f64,
                    0.3 * (i >> 2) as f64,
                ]
            })
            .collect();
        let mut pts = seen(&k, &r, &t, &box_corners);
        let pose = solve(&k, &pts).unwrap();
        assert!(pose.rms_px < 1e-6);
        // One pixel of error on each mark moves the camera by centimetres, not decimetres.
        for (i, p) in pts.iter_mut().enumerate() {
            p.pixel[0] += if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        let pose = solve(&k, &pts).unwrap();
        let moved = (Vector3::from(pose.position()) + r.transpose() * t).norm();
        assert!(
            moved < 0.05 && pose.rms_px < 2.0,
            "{moved} m, {} px",
            pose.rms_px
        );
    }

    #[test]
    fn too_few_or_collinear_points_are_refused() {
        let (k, r, t) = camera();
        let three = seen(&k, &r, &t, &[[0.0; 3], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]]);
        assert!(solve(&k, &three).unwrap_err().contains("at least 4"));
        let line: Vec<[f64; 3]> = (0..8).map(|i| [0.1 * i as f64, 0.0, 0.0]).collect();
        let err = solve(&k, &seen(&k, &r, &t, &line)).unwrap_err();
        assert!(err.contains("one line"), "{err}");
    }
}

/// A points file (`lfo calibrate --points`): points marked in one image of the camera, each
/// at a known place: in the world, or on a scene object (in the object's own frame).
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkedPoints {
    /// The video the image is from (for the reader).
    #[serde(default)]
    pub video: Option<String>,
    /// The frame the points were marked on (for the reader).
    #[serde(default)]
    pub frame: Option<usize>,
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// The camera's intrinsics FX, FY, CX, CY (px).
    #[serde(default)]
    pub intrinsics: Option<[f64; 4]>,
    /// Or its horizontal field of view (degrees; default 60, as `lfo track`'s).
    #[serde(default)]
    pub fov_deg: Option<f64>,
    /// The points.
    pub point: Vec<MarkedPoint>,
}

/// One marked point.
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkedPoint {
    /// What it is ("microwave front, top left").
    pub name: String,
    /// Where it shows in the image (px).
    pub pixel: [f64; 2],
    /// Where it is in the world (m).
    #[serde(default)]
    pub world: Option<[f64; 3]>,
    /// Or the scene object it is on...
    #[serde(default)]
    pub object: Option<String>,
    /// ...and where on it, in the object's frame (m).
    #[serde(default)]
    pub at: Option<[f64; 3]>,
}

impl MarkedPoints {
    /// The camera's intrinsics these points were marked with.
    pub fn camera(&self) -> Result<Intrinsics, String> {
        let k = match (self.intrinsics, self.fov_deg) {
            (Some(_), Some(_)) => return Err("give intrinsics or fov_deg, not both".into()),
            (Some([fx, fy, cx, cy]), None) => Intrinsics {
                width: self.width,
                height: self.height,
                fx,
                fy,
                cx,
                cy,
            },
            (None, fov) => {
                let fov = fov.unwrap_or(60.0);
                if !(fov > 1.0 && fov < 179.0) {
                    return Err(format!(
                        "fov_deg {fov}: a field of view lies between 1 and 179 degrees"
                    ));
                }
                Intrinsics::from_fov(self.width, self.height, fov)
            }
        };
        k.problem().map_or(Ok(k), Err)
    }
}
