//! Polygon meshes of the obstacle shapes, for drawing: boxes, cylinders of
//! any axis, spheres.

use std::collections::BTreeMap;

use escapefield_onboard::geometry::Geometry;
use glam::DVec3;

/// Segments around a cylinder or a sphere.
const AROUND: usize = 36;
/// Latitude bands of a sphere.
const BANDS: usize = 14;

/// A closed convex mesh: vertices (m, world), faces as vertex loops, and the
/// edges drawn as lines (box edges, cylinder rims).
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Vertices, m.
    pub vertices: Vec<DVec3>,
    /// Faces, each a loop of vertex indices.
    pub faces: Vec<Vec<usize>>,
    /// Outward unit normal of each face.
    pub normals: Vec<DVec3>,
    /// Edges drawn as outlines wherever a face next to them is visible.
    pub sharp_edges: Vec<(usize, usize)>,
    /// For each edge (lower index first), the faces that share it.
    pub edge_faces: BTreeMap<(usize, usize), Vec<usize>>,
}

impl Mesh {
    /// A mesh from vertices, faces and sharp edges; normals point away from `inside_m`.
    fn build(
        vertices: Vec<DVec3>,
        faces: Vec<Vec<usize>>,
        sharp_edges: Vec<(usize, usize)>,
        inside_m: DVec3,
    ) -> Mesh {
        let normals = faces
            .iter()
            .map(|f| {
                let c = centroid(&vertices, f);
                // Newell's method for the plane normal
                let mut n = DVec3::ZERO;
                for k in 0..f.len() {
                    let a = vertices[f[k]];
                    let b = vertices[f[(k + 1) % f.len()]];
                    n += DVec3::new(
                        (a.y - b.y) * (a.z + b.z),
                        (a.z - b.z) * (a.x + b.x),
                        (a.x - b.x) * (a.y + b.y),
                    );
                }
                let n = n.normalize_or(c - inside_m);
                if n.dot(c - inside_m) < 0.0 {
                    -n
                } else {
                    n
                }
            })
            .collect();
        let mut edge_faces: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
        for (fi, f) in faces.iter().enumerate() {
            for k in 0..f.len() {
                let (a, b) = (f[k], f[(k + 1) % f.len()]);
                if a != b {
                    edge_faces.entry((a.min(b), a.max(b))).or_default().push(fi);
                }
            }
        }
        Mesh {
            vertices,
            faces,
            normals,
            sharp_edges: sharp_edges
                .into_iter()
                .map(|(a, b)| (a.min(b), a.max(b)))
                .collect(),
            edge_faces,
        }
    }

    /// The centroid of face `f`, m.
    pub fn face_center(&self, f: usize) -> DVec3 {
        centroid(&self.vertices, &self.faces[f])
    }

    /// The mesh of an obstacle shape.
    pub fn of(g: &Geometry) -> Mesh {
        match *g {
            Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad,
            } => box_mesh(center_m, half_extents_m, yaw_rad),
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            } => cylinder_mesh(center_m, axis, radius_m, half_length_m),
            Geometry::Sphere { center_m, radius_m } => sphere_mesh(center_m, radius_m),
        }
    }
}

fn centroid(vertices: &[DVec3], f: &[usize]) -> DVec3 {
    if f.is_empty() {
        return DVec3::ZERO;
    }
    f.iter().map(|&k| vertices[k]).sum::<DVec3>() / f.len() as f64
}

fn box_mesh(c: DVec3, h: DVec3, yaw_rad: f64) -> Mesh {
    let (s, co) = yaw_rad.sin_cos();
    let ex = DVec3::new(co, s, 0.0) * h.x;
    let ey = DVec3::new(-s, co, 0.0) * h.y;
    let ez = DVec3::Z * h.z;
    // vertex k: bit 0 -> +x, bit 1 -> +y, bit 2 -> +z
    let vertices: Vec<DVec3> = (0..8)
        .map(|k| {
            let sx = if k & 1 != 0 { 1.0 } else { -1.0 };
            let sy = if k & 2 != 0 { 1.0 } else { -1.0 };
            let sz = if k & 4 != 0 { 1.0 } else { -1.0 };
            c + ex * sx + ey * sy + ez * sz
        })
        .collect();
    let faces = vec![
        vec![0, 2, 6, 4], // -x
        vec![1, 5, 7, 3], // +x
        vec![0, 4, 5, 1], // -y
        vec![2, 3, 7, 6], // +y
        vec![0, 1, 3, 2], // -z
        vec![4, 6, 7, 5], // +z
    ];
    let mut edges = Vec::new();
    for a in 0..8usize {
        for bit in [1usize, 2, 4] {
            if a & bit == 0 {
                edges.push((a, a | bit));
            }
        }
    }
    Mesh::build(vertices, faces, edges, c)
}

fn cylinder_mesh(c: DVec3, axis: DVec3, r: f64, half: f64) -> Mesh {
    let a = axis.normalize_or(DVec3::Z);
    let (u, w) = a.any_orthonormal_pair();
    let n = AROUND;
    let mut vertices = Vec::with_capacity(2 * n);
    for end in [-1.0, 1.0] {
        for k in 0..n {
            let th = std::f64::consts::TAU * k as f64 / n as f64;
            vertices.push(c + a * (end * half) + (u * th.cos() + w * th.sin()) * r);
        }
    }
    let mut faces: Vec<Vec<usize>> = (0..n)
        .map(|k| {
            let k1 = (k + 1) % n;
            vec![k, k1, n + k1, n + k]
        })
        .collect();
    faces.push((0..n).collect());
    faces.push((n..2 * n).collect());
    let mut edges = Vec::with_capacity(2 * n);
    for k in 0..n {
        edges.push((k, (k + 1) % n));
        edges.push((n + k, n + (k + 1) % n));
    }
    Mesh::build(vertices, faces, edges, c)
}

fn sphere_mesh(c: DVec3, r: f64) -> Mesh {
    let n = AROUND;
    let m = BANDS;
    let mut vertices = vec![c - DVec3::Z * r];
    for b in 1..m {
        let lat = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * b as f64 / m as f64;
        for k in 0..n {
            let lon = std::f64::consts::TAU * k as f64 / n as f64;
            vertices
                .push(c + DVec3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()) * r);
        }
    }
    let top = vertices.len();
    vertices.push(c + DVec3::Z * r);
    let ring = |b: usize, k: usize| 1 + (b - 1) * n + (k % n);
    let mut faces = Vec::new();
    for k in 0..n {
        faces.push(vec![0, ring(1, k + 1), ring(1, k)]);
    }
    for b in 1..m - 1 {
        for k in 0..n {
            faces.push(vec![
                ring(b, k),
                ring(b, k + 1),
                ring(b + 1, k + 1),
                ring(b + 1, k),
            ]);
        }
    }
    for k in 0..n {
        faces.push(vec![ring(m - 1, k), ring(m - 1, k + 1), top]);
    }
    Mesh::build(vertices, faces, Vec::new(), c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_mesh_has_eight_corners_six_faces_twelve_edges() {
        let m = Mesh::of(&Geometry::Box {
            center_m: DVec3::new(1.0, 2.0, 3.0),
            half_extents_m: DVec3::new(1.0, 2.0, 3.0),
            yaw_rad: 0.3,
        });
        assert_eq!(
            (m.vertices.len(), m.faces.len(), m.sharp_edges.len()),
            (8, 6, 12)
        );
        // every edge is shared by exactly two faces: the mesh is closed
        assert!(m.edge_faces.values().all(|f| f.len() == 2));
        for (f, n) in m.normals.iter().enumerate() {
            assert!(n.dot(m.face_center(f) - DVec3::new(1.0, 2.0, 3.0)) > 0.0);
        }
    }

    #[test]
    fn cylinder_and_sphere_meshes_are_closed_and_on_their_surface() {
        let c = DVec3::new(0.0, 0.0, 5.0);
        let cyl = Mesh::of(&Geometry::Cylinder {
            center_m: c,
            axis: DVec3::new(1.0, 1.0, 0.0).normalize(),
            radius_m: 2.0,
            half_length_m: 4.0,
        });
        assert!(cyl.edge_faces.values().all(|f| f.len() == 2));
        let sph = Mesh::of(&Geometry::Sphere {
            center_m: c,
            radius_m: 3.0,
        });
        assert!(sph.edge_faces.values().all(|f| f.len() == 2));
        assert!(sph
            .vertices
            .iter()
            .all(|v| ((*v - c).length() - 3.0).abs() < 1e-9));
    }
}
