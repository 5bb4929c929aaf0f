//! URDF models: parsing and checking a URDF file, resolving its meshes (`package://`, relative
//! and absolute paths), building collision shapes from its primitives and meshes, and the
//! kinematic chain from the root to a named link.

use crate::geom::Iso3;
use crate::geom::{rpy_to_quat, Pose};
use rapier3d::geometry::{MeshConverter, SharedShape};
use rapier3d::glamx::{DMat3, DVec3};
use rapier3d_urdf::urdf_rs;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

/// A URDF file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    /// The URDF file does not exist or cannot be read.
    #[error("{path}: cannot read URDF file: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a valid URDF document.
    #[error("{path}: malformed URDF: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A joint type that the simulator does not support.
    #[error("{path}: joint '{joint}' has type '{kind}'; supported types are revolute, continuous, prismatic and fixed")]
    JointType {
        /// The file.
        path: PathBuf,
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A mesh file that cannot be found or loaded.
    #[error("{path}: mesh '{mesh}' of link '{link}': {message}")]
    Mesh {
        /// The URDF file.
        path: PathBuf,
        /// The link.
        link: String,
        /// The mesh file name as written.
        mesh: String,
        /// What is wrong.
        message: String,
    },
}

/// One collision shape of a link, in the link's frame.
#[derive(Clone)]
pub struct LinkShape {
    /// The entity name: the collision element's name, or the link's name when it has none.
    pub name: String,
    /// Pose of the shape in the link frame.
    pub local: Iso3,
    /// The shape (meshes become convex hulls).
    pub shape: SharedShape,
}

/// A parsed and checked URDF model with its collision shapes.
#[derive(Clone)]
pub struct UrdfModel {
    /// The URDF file.
    pub path: PathBuf,
    /// The parsed description.
    pub robot: urdf_rs::Robot,
    /// Collision shapes of each link, in the order of `robot.links`.
    pub shapes: Vec<Vec<LinkShape>>,
}

impl std::fmt::Debug for UrdfModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UrdfModel")
            .field("path", &self.path)
            .field("links", &self.robot.links.len())
            .field("joints", &self.robot.joints.len())
            .finish()
    }
}

/// The type keyword of a joint as written in URDF.
pub fn joint_type_name(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

/// The value of attribute `key` in an XML start tag's text, quoted with ' or ".
fn xml_attr(tag: &str, key: &str) -> Option<String> {
    let pat = format!("{key}=");
    let i = tag.find(&pat)? + pat.len();
    let quote = tag[i..].chars().next().filter(|&q| q == '"' || q == '\'')?;
    let rest = &tag[i + quote.len_utf8()..];
    let end = rest.find(quote)?;
    Some(rest[..end].to_string())
}

/// Finds joint type keywords that are not URDF's, to name them in the error (urdf-rs only says
/// that a variant is unknown).
fn unknown_joint_type(text: &str) -> Option<(String, String)> {
    const KNOWN: [&str; 7] = [
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "floating",
        "planar",
        "spherical",
    ];
    let mut rest = text;
    while let Some(i) = rest.find("<joint") {
        let tag_start = &rest[i..];
        let end = tag_start.find('>').unwrap_or(tag_start.len());
        let tag = &tag_start[..end];
        if tag.starts_with("<joint ") || tag.starts_with("<joint\n") || tag.starts_with("<joint\t")
        {
            if let Some(kind) = xml_attr(tag, "type") {
                if !KNOWN.contains(&kind.as_str()) {
                    let name = xml_attr(tag, "name").unwrap_or_default();
                    return Some((name, kind));
                }
            }
        }
        rest = &tag_start[end..];
    }
    None
}

/// Resolves a mesh file name written in a URDF: `package://NAME/rest` is looked up in the
/// URDF's folder and its ancestors (a folder called NAME, or a folder NAME inside one), then in
/// `ROS_PACKAGE_PATH`; `file://` and plain paths are taken relative to the URDF's folder.
pub fn resolve_mesh(urdf_dir: &Path, filename: &str) -> Result<PathBuf, String> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (pkg, sub) = rest
            .split_once('/')
            .ok_or_else(|| "a package:// URI needs a package name and a path".to_string())?;
        let mut roots: Vec<PathBuf> = urdf_dir.ancestors().map(Path::to_path_buf).collect();
        if let Ok(paths) = std::env::var("ROS_PACKAGE_PATH") {
            roots.extend(std::env::split_paths(&paths));
        }
        let mut tried = Vec::new();
        for root in &roots {
            let candidates = [
                (root.file_name().and_then(|n| n.to_str()) == Some(pkg)).then(|| root.join(sub)),
                Some(root.join(pkg).join(sub)),
            ];
            for c in candidates.into_iter().flatten() {
                if c.is_file() {
                    return Ok(c);
                }
                tried.push(c);
            }
        }
        return Err(format!(
            "not found (looked for package '{pkg}' in {} and its parent folders and ROS_PACKAGE_PATH)",
            urdf_dir.display()
        ));
    }
    let plain = filename.strip_prefix("file://").unwrap_or(filename);
    let p = urdf_dir.join(plain);
    if p.is_file() {
        Ok(p)
    } else {
        Err(format!("not found at {}", p.display()))
    }
}

fn urdf_pose(p: &urdf_rs::Pose) -> Iso3 {
    Iso3::from_parts(
        DVec3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        rpy_to_quat([p.rpy[0], p.rpy[1], p.rpy[2]]),
    )
}

/// Reads, parses and checks a URDF file, and builds its collision shapes.
pub fn load_urdf(path: &Path) -> Result<UrdfModel, UrdfError> {
    let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let malformed = |message: String| UrdfError::Malformed {
        path: path.to_path_buf(),
        message,
    };
    if let Some((joint, kind)) = unknown_joint_type(&text) {
        return Err(UrdfError::JointType {
            path: path.to_path_buf(),
            joint,
            kind,
        });
    }
    let robot = urdf_rs::read_from_string(&text).map_err(|e| malformed(e.to_string()))?;
    check_structure(&robot).map_err(malformed)?;
    check_inertials(&robot, &links_with_inertial(&text)).map_err(malformed)?;
    for j in &robot.joints {
        match j.joint_type {
            urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
            | urdf_rs::JointType::Fixed => {}
            ref t => {
                return Err(UrdfError::JointType {
                    path: path.to_path_buf(),
                    joint: j.name.clone(),
                    kind: joint_type_name(t).to_string(),
                })
            }
        }
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut shapes = Vec::with_capacity(robot.links.len());
    for link in &robot.links {
        let mut list = Vec::new();
        for col in &link.collision {
            let name = col
                .name
                .clone()
                .filter(|n| !n.is_empty())
                .unwrap_or_else(|| link.name.clone());
            let origin = urdf_pose(&col.origin);
            let bad_size = |what: &str| malformed(format!("link '{}': {what}", link.name));
            match &col.geometry {
                urdf_rs::Geometry::Box { size } => {
                    if size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                        return Err(bad_size("box sizes must be positive"));
                    }
                    list.push(LinkShape {
                        name,
                        local: origin,
                        shape: SharedShape::cuboid(
                            (size[0] / 2.0) as f32,
                            (size[1] / 2.0) as f32,
                            (size[2] / 2.0) as f32,
                        ),
                    });
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    if !(*radius > 0.0 && *length > 0.0) {
                        return Err(bad_size("cylinder radius and length must be positive"));
                    }
                    // rapier's cylinders are along y; URDF's along z.
                    let turn = Iso3::from_rotation(rapier3d::glamx::DQuat::from_rotation_x(
                        std::f64::consts::FRAC_PI_2,
                    ));
                    list.push(LinkShape {
                        name,
                        local: origin * turn,
                        shape: SharedShape::cylinder((*length / 2.0) as f32, *radius as f32),
                    });
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    if !(*radius > 0.0 && *length >= 0.0) {
                        return Err(bad_size("capsule radius must be positive"));
                    }
                    list.push(LinkShape {
                        name,
                        local: origin,
                        shape: SharedShape::capsule_z((*length / 2.0) as f32, *radius as f32),
                    });
                }
                urdf_rs::Geometry::Sphere { radius } => {
                    if *radius <= 0.0 {
                        return Err(bad_size("sphere radius must be positive"));
                    }
                    list.push(LinkShape {
                        name,
                        local: origin,
                        shape: SharedShape::ball(*radius as f32),
                    });
                }
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    let mesh_err = |message: String| UrdfError::Mesh {
                        path: path.to_path_buf(),
                        link: link.name.clone(),
                        mesh: filename.clone(),
                        message,
                    };
                    let file = resolve_mesh(dir, filename).map_err(mesh_err)?;
                    let s = scale.map(|s| [s[0], s[1], s[2]]).unwrap_or([1.0; 3]);
                    let scale = rapier3d::math::Vector::new(s[0] as f32, s[1] as f32, s[2] as f32);
                    let loaded = rapier3d_meshloader::load_from_path(
                        &file,
                        &MeshConverter::ConvexHull,
                        scale,
                    )
                    .map_err(|e| mesh_err(format!("cannot load {}: {e}", file.display())))?;
                    let mut n = 0;
                    for part in loaded {
                        let part = part.map_err(|e| {
                            mesh_err(format!("cannot convert {}: {e}", file.display()))
                        })?;
                        let p = crate::geom::to_f64(&part.pose);
                        list.push(LinkShape {
                            name: name.clone(),
                            local: origin * p,
                            shape: part.shape,
                        });
                        n += 1;
                    }
                    if n == 0 {
                        return Err(mesh_err(format!("{} holds no mesh", file.display())));
                    }
                }
            }
        }
        shapes.push(list);
    }
    Ok(UrdfModel {
        path: path.to_path_buf(),
        robot,
        shapes,
    })
}

/// Checks that links are unique, joints name existing links, every link has at most one parent
/// and there is exactly one root.
fn check_structure(robot: &urdf_rs::Robot) -> Result<(), String> {
    if robot.links.is_empty() {
        return Err("no <link>".into());
    }
    let mut names = HashSet::new();
    for l in &robot.links {
        if !names.insert(l.name.as_str()) {
            return Err(format!("link '{}' is defined twice", l.name));
        }
    }
    let mut parent_of: HashMap<&str, &str> = HashMap::new();
    let mut joint_names = HashSet::new();
    for j in &robot.joints {
        if !joint_names.insert(j.name.as_str()) {
            return Err(format!("joint '{}' is defined twice", j.name));
        }
        for l in [&j.parent.link, &j.child.link] {
            if !names.contains(l.as_str()) {
                return Err(format!(
                    "joint '{}' names link '{l}', which does not exist",
                    j.name
                ));
            }
        }
        if parent_of
            .insert(j.child.link.as_str(), j.parent.link.as_str())
            .is_some()
        {
            return Err(format!("link '{}' has two parent joints", j.child.link));
        }
        let axis = DVec3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        let moving = matches!(
            j.joint_type,
            urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic
        );
        if moving && !(axis.is_finite() && axis.length() > 1e-9) {
            return Err(format!("joint '{}' has a zero or invalid axis", j.name));
        }
        if let Some(m) = &j.mimic {
            if !robot.joints.iter().any(|o| o.name == m.joint) {
                return Err(format!(
                    "joint '{}' mimics joint '{}', which does not exist",
                    j.name, m.joint
                ));
            }
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_of.contains_key(n))
        .collect();
    if roots.is_empty() {
        return Err(
            "no root link: every link has a parent joint, so the links form a cycle".into(),
        );
    }
    if roots.len() != 1 {
        return Err(format!(
            "expected one root link, found {} ({})",
            roots.len(),
            roots.join(", ")
        ));
    }
    // A loop would leave some link unreachable from the root.
    for l in &robot.links {
        let mut cur = l.name.as_str();
        let mut steps = 0;
        while let Some(p) = parent_of.get(cur) {
            cur = p;
            steps += 1;
            if steps > robot.links.len() {
                return Err(format!("link '{}' is part of a kinematic loop", l.name));
            }
        }
    }
    Ok(())
}

/// The names of the links whose element holds an `<inertial>` (the parser gives the others a
/// zero mass, which then comes from their shapes).
fn links_with_inertial(text: &str) -> HashSet<String> {
    let mut out = HashSet::new();
    let mut rest = text;
    while let Some(at) = rest.find("<link") {
        rest = &rest[at + 5..];
        let Some(tag_end) = rest.find('>') else { break };
        let tag = &rest[..tag_end];
        if !tag.starts_with(char::is_whitespace) {
            continue;
        }
        let name = xml_attr(tag, "name").unwrap_or_default();
        if tag.ends_with('/') {
            continue;
        }
        let body_end = rest.find("</link>").unwrap_or(rest.len());
        if rest[..body_end].contains("<inertial") {
            out.insert(name);
        }
    }
    out
}

/// Masses and inertias that physics can use: finite and not negative, and a positive mass for
/// every link a moving joint carries that states one (a massless moving body has no dynamics).
fn check_inertials(robot: &urdf_rs::Robot, stated: &HashSet<String>) -> Result<(), String> {
    let moved: HashSet<&str> = robot
        .joints
        .iter()
        .filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .map(|j| j.child.link.as_str())
        .collect();
    for l in &robot.links {
        let i = &l.inertial;
        let m = i.mass.value;
        if !(m.is_finite() && m >= 0.0) {
            return Err(format!(
                "link '{}' has mass {m}; a mass must be 0 or more",
                l.name
            ));
        }
        if m == 0.0 && moved.contains(l.name.as_str()) && stated.contains(&l.name) {
            return Err(format!(
                "link '{}' has mass 0 but a moving joint carries it; give it a positive mass",
                l.name
            ));
        }
        let t = &i.inertia;
        let diagonal = [t.ixx, t.iyy, t.izz];
        let all = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
        if !all.iter().all(|v| v.is_finite()) || diagonal.iter().any(|&v| v < 0.0) {
            return Err(format!(
                "link '{}' has an inertia with a negative or non-finite entry",
                l.name
            ));
        }
    }
    Ok(())
}

impl UrdfModel {
    /// The root link's name.
    pub fn root(&self) -> &str {
        let children: HashSet<&str> = self
            .robot
            .joints
            .iter()
            .map(|j| j.child.link.as_str())
            .collect();
        self.robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .find(|n| !children.contains(n))
            .unwrap_or("")
    }

    /// The index of a link by name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.robot.links.iter().position(|l| l.name == name)
    }

    /// The index of a joint by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.robot.joints.iter().position(|j| j.name == name)
    }

    /// The joints from the root to `link`, in order.
    pub fn path_to(&self, link: &str) -> Option<Vec<usize>> {
        self.link_index(link)?;
        let mut path = Vec::new();
        let mut cur = link.to_string();
        while let Some(ji) = self.robot.joints.iter().position(|j| j.child.link == cur) {
            path.push(ji);
            cur = self.robot.joints[ji].parent.link.clone();
        }
        path.reverse();
        Some(path)
    }

    /// Pose of `link` in the root frame with every joint at zero.
    pub fn link_pose_at_zero(&self, link: &str) -> Option<Iso3> {
        let path = self.path_to(link)?;
        Some(path.iter().fold(Iso3::IDENTITY, |acc, &ji| {
            acc * urdf_pose(&self.robot.joints[ji].origin)
        }))
    }

    /// The joint's origin in its parent link frame and its unit axis in the joint frame.
    pub fn joint_frame(&self, joint: usize) -> (Iso3, DVec3) {
        let j = &self.robot.joints[joint];
        let axis = DVec3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]).normalize_or_zero();
        (urdf_pose(&j.origin), axis)
    }
}

/// A collision shape of a model whose fixed joints were merged, with the link it came from.
#[derive(Clone)]
pub struct MergedShape {
    /// The link the shape belongs to in the URDF file.
    pub link: String,
    /// The shape, posed in the frame of the link it was merged into.
    pub shape: LinkShape,
}

/// A model with every fixed joint folded away: a link fixed to its parent becomes part of it
/// (mass, centre of mass, inertia and shapes), and joints below it hang from the parent. The
/// physics is that of the same rigid assembly with fewer bodies to integrate.
pub struct MergedModel {
    /// The description without fixed joints (links in the file's order, merged ones left out).
    pub robot: urdf_rs::Robot,
    /// Collision shapes of each link of `robot`, in its order.
    pub shapes: Vec<Vec<MergedShape>>,
}

/// The inertia tensor of an inertial in the link frame, with its mass and centre of mass.
fn inertia_in_link(i: &urdf_rs::Inertial) -> (f64, DVec3, DMat3) {
    let frame = urdf_pose(&i.origin);
    let t = &i.inertia;
    let local = DMat3::from_cols(
        DVec3::new(t.ixx, t.ixy, t.ixz),
        DVec3::new(t.ixy, t.iyy, t.iyz),
        DVec3::new(t.ixz, t.iyz, t.izz),
    );
    let r = DMat3::from_quat(frame.rotation);
    (i.mass.value, frame.translation, r * local * r.transpose())
}

/// Mass, centre of mass and inertia about it of parts given in one frame (parallel axes).
fn combine_inertia(parts: &[(f64, DVec3, DMat3)]) -> (f64, DVec3, DMat3) {
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    if mass <= 0.0 {
        return (0.0, DVec3::ZERO, DMat3::ZERO);
    }
    let com = parts.iter().map(|p| p.1 * p.0).sum::<DVec3>() / mass;
    let mut inertia = DMat3::ZERO;
    for (m, c, i) in parts {
        let d = *c - com;
        let shift = DMat3::from_diagonal(DVec3::splat(d.length_squared()))
            - DMat3::from_cols(d * d.x, d * d.y, d * d.z);
        inertia += *i + shift * *m;
    }
    (mass, com, inertia)
}

fn to_urdf_pose(p: &Iso3) -> urdf_rs::Pose {
    let pose = Pose::from_dpose(p);
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3(pose.position),
        rpy: urdf_rs::Vec3(pose.rpy),
    }
}

impl UrdfModel {
    /// The model as it is, in the form of a merged one (every link its own).
    pub fn unmerged(&self) -> MergedModel {
        MergedModel {
            robot: self.robot.clone(),
            shapes: self
                .robot
                .links
                .iter()
                .zip(&self.shapes)
                .map(|(l, shapes)| {
                    shapes
                        .iter()
                        .map(|s| MergedShape {
                            link: l.name.clone(),
                            shape: s.clone(),
                        })
                        .collect()
                })
                .collect(),
        }
    }

    /// The model with its fixed joints merged away (see [`MergedModel`]).
    pub fn merged(&self) -> MergedModel {
        let links = &self.robot.links;
        let joints = &self.robot.joints;
        let parent_joint = |link: &str| joints.iter().position(|j| j.child.link == link);
        // Each link's host (itself, or the nearest ancestor not fixed to its parent) and its
        // pose in the host's frame.
        let host_of = |link: &str| -> (String, Iso3) {
            let mut cur = link.to_string();
            let mut pose = Iso3::IDENTITY;
            while let Some(ji) = parent_joint(&cur) {
                let j = &joints[ji];
                if !matches!(j.joint_type, urdf_rs::JointType::Fixed) {
                    break;
                }
                pose = urdf_pose(&j.origin) * pose;
                cur = j.parent.link.clone();
            }
            (cur, pose)
        };
        let hosts: Vec<(String, Iso3)> = links.iter().map(|l| host_of(&l.name)).collect();
        let mut robot = self.robot.clone();
        robot.links.clear();
        let mut shapes = Vec::new();
        for (li, link) in links.iter().enumerate() {
            if hosts[li].0 != link.name {
                continue;
            }
            let members: Vec<usize> = (0..links.len())
                .filter(|&k| hosts[k].0 == link.name)
                .collect();
            let parts: Vec<(f64, DVec3, DMat3)> = members
                .iter()
                .map(|&k| {
                    let (m, c, i) = inertia_in_link(&links[k].inertial);
                    let r = DMat3::from_quat(hosts[k].1.rotation);
                    (m, hosts[k].1 * c, r * i * r.transpose())
                })
                .collect();
            let mut merged = link.clone();
            if members.len() > 1 {
                let (mass, com, i) = combine_inertia(&parts);
                merged.inertial = urdf_rs::Inertial {
                    origin: to_urdf_pose(&Iso3::from_translation(com)),
                    mass: urdf_rs::Mass { value: mass },
                    inertia: urdf_rs::Inertia {
                        ixx: i.x_axis.x,
                        ixy: i.y_axis.x,
                        ixz: i.z_axis.x,
                        iyy: i.y_axis.y,
                        iyz: i.z_axis.y,
                        izz: i.z_axis.z,
                    },
                };
            }
            robot.links.push(merged);
            shapes.push(
                members
                    .iter()
                    .flat_map(|&k| {
                        let (name, at) = (&links[k].name, hosts[k].1);
                        self.shapes[k].iter().map(move |s| MergedShape {
                            link: name.clone(),
                            shape: LinkShape {
                                name: s.name.clone(),
                                local: at * s.local,
                                shape: s.shape.clone(),
                            },
                        })
                    })
                    .collect(),
            );
        }
        robot.joints = joints
            .iter()
            .filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
            .map(|j| {
                let mut j = j.clone();
                let (host, pose) = host_of(&j.parent.link);
                j.origin = to_urdf_pose(&(pose * urdf_pose(&j.origin)));
                j.parent.link = host;
                j
            })
            .collect();
        MergedModel { robot, shapes }
    }
}
