//! Triangle soup with one material per part, built from a few solids (boxes, prisms, bent
//! bars). Coordinates are the scene's: metres, +Z up, the tool lying on a table.
//!
//! Trigonometry goes through [`crate::math`], so the generated files are the same bytes on
//! every machine (a test compares them with the shipped ones).

use glam::{Quat, Vec3};

/// A named material: sRGB colour in [0, 1] as a viewer sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub name: &'static str,
    pub srgb: [f32; 3],
}

/// Triangles grouped by material, in the order the materials were first used.
#[derive(Clone, Debug, Default)]
pub struct MeshBuilder {
    pub materials: Vec<Material>,
    /// Per material: positions and normals, three vertices per triangle.
    pub parts: Vec<Vec<([f32; 3], [f32; 3])>>,
}

impl MeshBuilder {
    fn slot(&mut self, m: Material) -> usize {
        if let Some(i) = self.materials.iter().position(|x| x.name == m.name) {
            return i;
        }
        self.materials.push(m);
        self.parts.push(Vec::new());
        self.materials.len() - 1
    }

    /// A flat-shaded convex polygon (vertices counter-clockwise seen from outside).
    pub fn polygon(&mut self, m: Material, points: &[Vec3]) {
        if points.len() < 3 {
            return;
        }
        let n = (points[1] - points[0])
            .cross(points[2] - points[0])
            .normalize_or(Vec3::Z);
        let slot = self.slot(m);
        for i in 1..points.len() - 1 {
            for p in [points[0], points[i], points[i + 1]] {
                self.parts[slot].push((p.to_array(), n.to_array()));
            }
        }
    }

    /// A box with these half extents, turned by `rotation` about its centre.
    pub fn cuboid(&mut self, m: Material, centre: Vec3, half: Vec3, rotation: Quat) {
        let c = |x: f32, y: f32, z: f32| centre + rotation * (half * Vec3::new(x, y, z));
        let faces = [
            [
                c(1., -1., -1.),
                c(1., 1., -1.),
                c(1., 1., 1.),
                c(1., -1., 1.),
            ],
            [
                c(-1., 1., -1.),
                c(-1., -1., -1.),
                c(-1., -1., 1.),
                c(-1., 1., 1.),
            ],
            [
                c(1., 1., -1.),
                c(-1., 1., -1.),
                c(-1., 1., 1.),
                c(1., 1., 1.),
            ],
            [
                c(-1., -1., -1.),
                c(1., -1., -1.),
                c(1., -1., 1.),
                c(-1., -1., 1.),
            ],
            [
                c(-1., -1., 1.),
                c(1., -1., 1.),
                c(1., 1., 1.),
                c(-1., 1., 1.),
            ],
            [
                c(-1., 1., -1.),
                c(1., 1., -1.),
                c(1., -1., -1.),
                c(-1., -1., -1.),
            ],
        ];
        for f in faces {
            self.polygon(m, &f);
        }
    }

    /// A prism of `sides` sides (a cylinder when many, a hex bar with 6) from `a` to `b`,
    /// `radius` to its corners. `smooth` gives the side faces radial normals (a round look).
    /// The section is turned so that a side face, not a corner, points down when the axis is
    /// horizontal: the part rests flat.
    pub fn prism(&mut self, m: Material, a: Vec3, b: Vec3, radius: f32, sides: u32, smooth: bool) {
        let axis = (b - a).normalize_or(Vec3::X);
        // A frame whose first section axis points down (-Z) for a horizontal bar.
        let down = (Vec3::NEG_Z - axis * axis.dot(Vec3::NEG_Z)).normalize_or(Vec3::Y);
        let side = axis.cross(down);
        let half_step = std::f32::consts::PI / sides as f32;
        let ring = |i: u32| {
            let a = std::f32::consts::TAU * i as f32 / sides as f32 + half_step;
            let (s, c) = crate::math::sin_cos_f32(a);
            down * c + side * s
        };
        let slot = self.slot(m);
        for i in 0..sides {
            let (u, v) = (ring(i), ring(i + 1));
            let quad = [
                a + u * radius,
                a + v * radius,
                b + v * radius,
                b + u * radius,
            ];
            if smooth {
                let normals = [u, v, v, u];
                for k in [0, 1, 2, 0, 2, 3] {
                    self.parts[slot].push((quad[k].to_array(), normals[k].to_array()));
                }
            } else {
                self.polygon(m, &quad);
            }
        }
        let cap = |end: Vec3| {
            (0..sides)
                .map(|i| end + ring(i) * radius)
                .collect::<Vec<_>>()
        };
        self.polygon(m, &cap(b));
        let mut start = cap(a);
        start.reverse();
        self.polygon(m, &start);
    }

    /// A flat plate: the polygon `outline` (counter-clockwise in the XY plane, seen from
    /// above) extruded from `z0` to `z1`.
    pub fn plate(&mut self, m: Material, outline: &[[f32; 2]], z0: f32, z1: f32) {
        let at = |p: [f32; 2], z: f32| Vec3::new(p[0], p[1], z);
        let top: Vec<Vec3> = outline.iter().map(|&p| at(p, z1)).collect();
        let bottom: Vec<Vec3> = outline.iter().rev().map(|&p| at(p, z0)).collect();
        self.polygon(m, &top);
        self.polygon(m, &bottom);
        for i in 0..outline.len() {
            let (p, q) = (outline[i], outline[(i + 1) % outline.len()]);
            self.polygon(m, &[at(p, z0), at(q, z0), at(q, z1), at(p, z1)]);
        }
    }

    /// A flat ring (annulus) around `centre` from `inner` to `outer` radius, `z0` to `z1`
    /// high, in `n` segments: top, bottom, outer and inner walls, no faces inside.
    #[allow(clippy::too_many_arguments)]
    pub fn ring(
        &mut self,
        m: Material,
        centre: [f32; 2],
        inner: f32,
        outer: f32,
        z0: f32,
        z1: f32,
        n: u32,
    ) {
        let o = circle(centre, outer, n, 0.0, std::f32::consts::TAU);
        let i = circle(centre, inner, n, 0.0, std::f32::consts::TAU);
        let at = |p: [f32; 2], z: f32| Vec3::new(p[0], p[1], z);
        for k in 0..n as usize {
            self.polygon(
                m,
                &[
                    at(i[k], z1),
                    at(o[k], z1),
                    at(o[k + 1], z1),
                    at(i[k + 1], z1),
                ],
            );
            self.polygon(
                m,
                &[
                    at(i[k + 1], z0),
                    at(o[k + 1], z0),
                    at(o[k], z0),
                    at(i[k], z0),
                ],
            );
            self.polygon(
                m,
                &[
                    at(o[k], z0),
                    at(o[k + 1], z0),
                    at(o[k + 1], z1),
                    at(o[k], z1),
                ],
            );
            self.polygon(
                m,
                &[
                    at(i[k + 1], z0),
                    at(i[k], z0),
                    at(i[k], z1),
                    at(i[k + 1], z1),
                ],
            );
        }
    }

    /// Surface area drawn in each material (m²), in material order.
    pub fn areas(&self) -> Vec<f32> {
        self.parts
            .iter()
            .map(|tris| {
                tris.chunks(3)
                    .map(|t| {
                        let p = |i: usize| Vec3::from(t[i].0);
                        (p(1) - p(0)).cross(p(2) - p(0)).length() * 0.5
                    })
                    .sum()
            })
            .collect()
    }
}

/// A round outline (counter-clockwise) of `n` points, for plates.
pub fn circle(centre: [f32; 2], radius: f32, n: u32, from: f32, to: f32) -> Vec<[f32; 2]> {
    (0..=n)
        .map(|i| {
            let a = from + (to - from) * i as f32 / n as f32;
            let (s, c) = crate::math::sin_cos_f32(a);
            [centre[0] + radius * c, centre[1] + radius * s]
        })
        .collect()
}
