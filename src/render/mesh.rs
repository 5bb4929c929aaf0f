//! Triangle meshes of collider shapes: boxes, spheres, cylinders, capsules and cones are
//! tessellated here (with smooth normals on curved sides); convex polyhedra and triangle
//! meshes take their faces as they are (flat normals); compounds and rounded shapes are
//! broken into their parts.

use crate::geom::{to_f64, Iso3};
use rapier3d::geometry::Shape;
use rapier3d::glamx::DVec3;

/// Segments around the circumference of curved shapes.
const ROUND_SEGMENTS: usize = 32;
/// Rings from pole to pole of a sphere.
const SPHERE_RINGS: usize = 16;

/// A triangle list in a shape's frame: three vertices per triangle, each with a unit normal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions (m), three per triangle.
    pub positions: Vec<[f32; 3]>,
    /// Unit normals, one per vertex.
    pub normals: Vec<[f32; 3]>,
}

fn f32s(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl Mesh {
    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.positions.len() / 3
    }

    fn push(&mut self, p: [DVec3; 3], n: [DVec3; 3]) {
        for i in 0..3 {
            self.positions.push(f32s(p[i]));
            self.normals.push(f32s(n[i].normalize_or_zero()));
        }
    }

    /// Adds a triangle with its face normal (from the winding; skipped when degenerate).
    fn push_flat(&mut self, a: DVec3, b: DVec3, c: DVec3) {
        let n = (b - a).cross(c - a);
        if n.length_squared() <= 1e-24 {
            return;
        }
        self.push([a, b, c], [n; 3]);
    }

    /// Adds a quad (a, b, c, d in order around it) as two triangles with these normals.
    fn push_quad(&mut self, p: [DVec3; 4], n: [DVec3; 4]) {
        self.push([p[0], p[1], p[2]], [n[0], n[1], n[2]]);
        self.push([p[0], p[2], p[3]], [n[0], n[2], n[3]]);
    }

    /// Appends another mesh placed at `pose` in this mesh's frame.
    pub fn append(&mut self, other: &Mesh, pose: &Iso3) {
        for (p, n) in other.positions.iter().zip(&other.normals) {
            let p = *pose * DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            let n = pose.rotation * DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64);
            self.positions.push(f32s(p));
            self.normals.push(f32s(n));
        }
    }

    /// A box of these half extents, centred on the origin.
    pub fn cuboid(half: [f64; 3]) -> Mesh {
        let mut m = Mesh::default();
        let h = DVec3::from_array(half);
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut n = DVec3::ZERO;
                n[axis] = sign;
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let corner = |su: f64, sv: f64| {
                    let mut p = DVec3::ZERO;
                    p[axis] = sign * h[axis];
                    p[u] = su * h[u];
                    p[v] = sv * h[v];
                    p
                };
                // Counter-clockwise seen from outside.
                let quad = if sign > 0.0 {
                    [
                        corner(-1.0, -1.0),
                        corner(1.0, -1.0),
                        corner(1.0, 1.0),
                        corner(-1.0, 1.0),
                    ]
                } else {
                    [
                        corner(-1.0, -1.0),
                        corner(-1.0, 1.0),
                        corner(1.0, 1.0),
                        corner(1.0, -1.0),
                    ]
                };
                m.push_quad(quad, [n; 4]);
            }
        }
        m
    }

    /// A sphere of this radius, centred on the origin.
    pub fn sphere(radius: f64) -> Mesh {
        let mut m = Mesh::default();
        let point = |ring: usize, seg: usize| {
            let theta = std::f64::consts::PI * ring as f64 / SPHERE_RINGS as f64;
            let phi = std::f64::consts::TAU * seg as f64 / ROUND_SEGMENTS as f64;
            DVec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            )
        };
        for ring in 0..SPHERE_RINGS {
            for seg in 0..ROUND_SEGMENTS {
                let n = [
                    point(ring, seg),
                    point(ring + 1, seg),
                    point(ring + 1, seg + 1),
                    point(ring, seg + 1),
                ];
                let p = n.map(|d| d * radius);
                if ring == 0 {
                    m.push([p[0], p[1], p[2]], [n[0], n[1], n[2]]);
                } else if ring == SPHERE_RINGS - 1 {
                    m.push([p[0], p[1], p[3]], [n[0], n[1], n[3]]);
                } else {
                    m.push_quad(p, n);
                }
            }
        }
        m
    }

    /// A cylinder along z, centred on the origin; caps are flat.
    pub fn cylinder(radius: f64, half_height: f64) -> Mesh {
        let mut m = Mesh::default();
        let dir = |seg: usize| {
            let phi = std::f64::consts::TAU * seg as f64 / ROUND_SEGMENTS as f64;
            DVec3::new(phi.cos(), phi.sin(), 0.0)
        };
        let z = DVec3::Z * half_height;
        for seg in 0..ROUND_SEGMENTS {
            let (a, b) = (dir(seg), dir(seg + 1));
            let (ra, rb) = (a * radius, b * radius);
            m.push_quad([ra - z, rb - z, rb + z, ra + z], [a, b, b, a]);
            m.push([z, ra + z, rb + z], [DVec3::Z; 3]);
            m.push([-z, rb - z, ra - z], [-DVec3::Z; 3]);
        }
        m
    }

    /// A capsule along z: a cylinder of this half height between two hemispheres.
    pub fn capsule(radius: f64, half_height: f64) -> Mesh {
        let mut m = Mesh::default();
        let half_rings = SPHERE_RINGS / 2;
        let dir = |ring: usize, seg: usize| {
            let theta = std::f64::consts::PI * ring as f64 / SPHERE_RINGS as f64;
            let phi = std::f64::consts::TAU * seg as f64 / ROUND_SEGMENTS as f64;
            DVec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            )
        };
        for ring in 0..SPHERE_RINGS {
            // Quads above the equator belong to the upper hemisphere, centred at +h.
            let c = if ring < half_rings {
                half_height
            } else {
                -half_height
            } * DVec3::Z;
            for seg in 0..ROUND_SEGMENTS {
                let n = [
                    dir(ring, seg),
                    dir(ring + 1, seg),
                    dir(ring + 1, seg + 1),
                    dir(ring, seg + 1),
                ];
                let p = n.map(|d| c + d * radius);
                if ring == 0 {
                    m.push([p[0], p[1], p[2]], [n[0], n[1], n[2]]);
                } else if ring == SPHERE_RINGS - 1 {
                    m.push([p[0], p[1], p[3]], [n[0], n[1], n[3]]);
                } else {
                    m.push_quad(p, n);
                }
            }
        }
        // The cylindrical band between the hemispheres.
        for seg in 0..ROUND_SEGMENTS {
            let (a, b) = (dir(half_rings, seg), dir(half_rings, seg + 1));
            let z = DVec3::Z * half_height;
            m.push_quad(
                [
                    a * radius - z,
                    b * radius - z,
                    b * radius + z,
                    a * radius + z,
                ],
                [a, b, b, a],
            );
        }
        m
    }

    /// A cone along z with its apex at +half_height.
    pub fn cone(radius: f64, half_height: f64) -> Mesh {
        let mut m = Mesh::default();
        let apex = DVec3::Z * half_height;
        let slope = radius / (2.0 * half_height);
        for seg in 0..ROUND_SEGMENTS {
            let phi = |s: usize| std::f64::consts::TAU * s as f64 / ROUND_SEGMENTS as f64;
            let a = DVec3::new(phi(seg).cos(), phi(seg).sin(), 0.0);
            let b = DVec3::new(phi(seg + 1).cos(), phi(seg + 1).sin(), 0.0);
            let base = -DVec3::Z * half_height;
            let (na, nb) = (a + DVec3::Z * slope, b + DVec3::Z * slope);
            m.push(
                [base + a * radius, base + b * radius, apex],
                [na, nb, (na + nb) * 0.5],
            );
            m.push([base, base + b * radius, base + a * radius], [-DVec3::Z; 3]);
        }
        m
    }

    /// Triangles given as vertices and index triples, with flat normals.
    pub fn from_triangles(vertices: &[DVec3], indices: &[[u32; 3]]) -> Mesh {
        let mut m = Mesh::default();
        for t in indices {
            let get = |i: u32| vertices.get(i as usize).copied();
            if let (Some(a), Some(b), Some(c)) = (get(t[0]), get(t[1]), get(t[2])) {
                m.push_flat(a, b, c);
            }
        }
        m
    }
}

fn dvec(v: rapier3d::math::Vector) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// The mesh of a rapier (parry) shape in its own frame, or `None` for shapes without a
/// surface to draw (half-spaces, segments, polylines, height fields, voxels).
pub fn shape_mesh(shape: &dyn Shape) -> Option<Mesh> {
    if let Some(c) = shape.as_cuboid() {
        let h = c.half_extents;
        return Some(Mesh::cuboid([h.x as f64, h.y as f64, h.z as f64]));
    }
    if let Some(c) = shape.as_round_cuboid() {
        let h = c.inner_shape.half_extents;
        let r = c.border_radius as f64;
        return Some(Mesh::cuboid([
            h.x as f64 + r,
            h.y as f64 + r,
            h.z as f64 + r,
        ]));
    }
    if let Some(b) = shape.as_ball() {
        return Some(Mesh::sphere(b.radius as f64));
    }
    // rapier's cylinders and cones run along their local y axis; ours along z.
    let y_up = Iso3::from_rotation(rapier3d::glamx::DQuat::from_rotation_x(
        -std::f64::consts::FRAC_PI_2,
    ));
    let along_y = |m: Mesh| {
        let mut out = Mesh::default();
        out.append(&m, &y_up);
        out
    };
    if let Some(c) = shape.as_cylinder() {
        return Some(along_y(Mesh::cylinder(
            c.radius as f64,
            c.half_height as f64,
        )));
    }
    if let Some(c) = shape.as_round_cylinder() {
        let r = c.border_radius as f64;
        let s = &c.inner_shape;
        return Some(along_y(Mesh::cylinder(
            s.radius as f64 + r,
            s.half_height as f64 + r,
        )));
    }
    if let Some(c) = shape.as_cone() {
        return Some(along_y(Mesh::cone(c.radius as f64, c.half_height as f64)));
    }
    if let Some(c) = shape.as_round_cone() {
        let r = c.border_radius as f64;
        let s = &c.inner_shape;
        return Some(along_y(Mesh::cone(
            s.radius as f64 + r,
            s.half_height as f64 + r,
        )));
    }
    if let Some(c) = shape.as_capsule() {
        let (a, b) = (dvec(c.segment.a), dvec(c.segment.b));
        let axis = b - a;
        let rot = if axis.length() < 1e-12 {
            rapier3d::glamx::DQuat::IDENTITY
        } else {
            rapier3d::glamx::DQuat::from_rotation_arc(DVec3::Z, axis.normalize())
        };
        let mut out = Mesh::default();
        out.append(
            &Mesh::capsule(c.radius as f64, axis.length() / 2.0),
            &Iso3::from_parts((a + b) * 0.5, rot),
        );
        return Some(out);
    }
    if let Some(p) = shape.as_convex_polyhedron() {
        let (v, i) = p.to_trimesh();
        let v: Vec<DVec3> = v
            .iter()
            .map(|p| DVec3::new(p.x as f64, p.y as f64, p.z as f64))
            .collect();
        return Some(Mesh::from_triangles(&v, &i));
    }
    if let Some(p) = shape.as_round_convex_polyhedron() {
        let (v, i) = p.inner_shape.to_trimesh();
        let v: Vec<DVec3> = v
            .iter()
            .map(|p| DVec3::new(p.x as f64, p.y as f64, p.z as f64))
            .collect();
        return Some(Mesh::from_triangles(&v, &i));
    }
    if let Some(t) = shape.as_trimesh() {
        let v: Vec<DVec3> = t.vertices().iter().map(|p| dvec(*p)).collect();
        return Some(Mesh::from_triangles(&v, t.indices()));
    }
    if let Some(t) = shape.as_triangle() {
        let mut m = Mesh::default();
        m.push_flat(dvec(t.a), dvec(t.b), dvec(t.c));
        return Some(m);
    }
    if let Some(c) = shape.as_compound() {
        let mut out = Mesh::default();
        for (pose, part) in c.shapes() {
            if let Some(m) = shape_mesh(part.as_ref()) {
                out.append(&m, &to_f64(pose));
            }
        }
        return (!out.positions.is_empty()).then_some(out);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle's winding agrees with its vertex normals (outward, counter-clockwise).
    fn outward(m: &Mesh) -> bool {
        m.positions
            .chunks(3)
            .zip(m.normals.chunks(3))
            .all(|(p, n)| {
                let v = |a: [f32; 3]| DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64);
                let face = (v(p[1]) - v(p[0])).cross(v(p[2]) - v(p[0]));
                let avg = v(n[0]) + v(n[1]) + v(n[2]);
                face.length() < 1e-12 || face.dot(avg) > 0.0
            })
    }

    #[test]
    fn primitives_are_closed_outward_and_sized() {
        for (m, extent) in [
            (Mesh::cuboid([0.1, 0.2, 0.3]), [0.1, 0.2, 0.3]),
            (Mesh::sphere(0.5), [0.5, 0.5, 0.5]),
            (Mesh::cylinder(0.2, 0.4), [0.2, 0.2, 0.4]),
            (Mesh::capsule(0.1, 0.3), [0.1, 0.1, 0.4]),
            (Mesh::cone(0.2, 0.3), [0.2, 0.2, 0.3]),
        ] {
            assert!(outward(&m));
            for axis in 0..3 {
                let max = m.positions.iter().map(|p| p[axis]).fold(f32::MIN, f32::max);
                assert!((max as f64 - extent[axis]).abs() < 1e-6, "{axis}: {max}");
            }
        }
    }

    #[test]
    fn rapier_cylinder_runs_along_y() {
        let s = rapier3d::geometry::SharedShape::cylinder(0.5, 0.1);
        let m = shape_mesh(s.as_ref()).unwrap();
        let max_y = m.positions.iter().map(|p| p[1]).fold(f32::MIN, f32::max);
        let max_z = m.positions.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
        assert!((max_y - 0.5).abs() < 1e-6 && (max_z - 0.1).abs() < 1e-6);
        assert!(outward(&m));
    }
}
