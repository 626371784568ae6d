//! Programmatic models for tests and benchmarks: calibrated rectangular plates.
//!
//! A plate of `nx` x `ny` squares is triangulated either into two right triangles per square
//! (diagonal from lower left to upper right) or criss-cross (four triangles around a centre
//! node). Calibration per docs/physics.md, section 1: a triangle of volume `V = area * thickness`
//! gives each of its three bonds `k = lambda E V / (3 l0^2)` and each of its nodes the mass
//! `rho V / 3`. A node pair shared by two triangles is one merged bond with the summed
//! stiffness (both contributions have the same law and l0); its `cell` is the lower tag.
//!
//! What the calibration implies for these structured lattices (plane stress, lambda = 3; see
//! the wave-speed test for the derivation): the right-triangle lattice has `E_x = E_y = E`
//! under uniaxial stress with `nu = 0` and a normal-shear coupling; the criss-cross lattice has
//! cubic symmetry with `E_x = E_y = 3 E / 4`, `nu = 1/2`, and modulus `E` exactly under
//! uniaxial strain. Only unstructured meshes approach the isotropic `nu = 1/3`.

use dvib::{Bond, BondKind, Cell, Model};
use math::{Point, Vector};

/// How each square of the plate is split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlateMesh {
    /// Two right triangles per square.
    RightTriangle,
    /// Four triangles around a centre node per square.
    CrissCross,
}

/// A rectangular plate; build it with [`Plate::build`].
#[derive(Clone, Debug, PartialEq)]
pub struct Plate {
    /// Squares along x.
    pub nx: usize,
    /// Squares along y.
    pub ny: usize,
    /// Size along x (m).
    pub width: f64,
    /// Size along y (m).
    pub height: f64,
    /// Lower-left corner (m).
    pub origin: Point,
    /// Thickness t (m), default 1.
    pub thickness: f64,
    /// Young's modulus of intra-block bonds (Pa), default 10 GPa.
    pub young: f64,
    /// Young's modulus of inter-block bonds (Pa), default 10 GPa.
    pub young_inter: f64,
    /// Density (kg/m^3), default 2500.
    pub density: f64,
    /// Calibration factor lambda, default 3 (plane stress).
    pub lambda: f64,
    /// Triangulation, default right triangles.
    pub mesh: PlateMesh,
    /// Block boundaries along x (m, increasing): a node with `x >= split[k]` is in block
    /// `k + 1` or higher; bonds between blocks are inter-block. Empty: no blocks (block -1).
    pub block_splits_x: Vec<f64>,
}

impl Plate {
    /// A plate of `nx` x `ny` squares of `width` x `height` metres with the defaults above.
    pub fn new(nx: usize, ny: usize, width: f64, height: f64) -> Self {
        Self {
            nx,
            ny,
            width,
            height,
            origin: Point::origin(),
            thickness: 1.0,
            young: 10e9,
            young_inter: 10e9,
            density: 2500.0,
            lambda: 3.0,
            mesh: PlateMesh::RightTriangle,
            block_splits_x: Vec::new(),
        }
    }

    /// The same plate with another triangulation.
    pub fn with_mesh(mut self, mesh: PlateMesh) -> Self {
        self.mesh = mesh;
        self
    }

    /// Square size (m) along x and y.
    pub fn spacing(&self) -> Vector {
        Vector::new(self.width / self.nx as f64, self.height / self.ny as f64)
    }

    /// Builds the calibrated model (material 0, body 0; cell tags from 1).
    pub fn build(&self) -> Model {
        let (nx, ny) = (self.nx, self.ny);
        let s = self.spacing();
        let (hx, hy) = (s.x, s.y);
        let corners = (nx + 1) * (ny + 1);
        let c = |i: usize, j: usize| j * (nx + 1) + i;
        let mut nodes = Vec::with_capacity(corners + if self.mesh == PlateMesh::CrissCross { nx * ny } else { 0 });
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push(Point::new(self.origin.x + i as f64 * hx, self.origin.y + j as f64 * hy));
            }
        }
        let per_square = match self.mesh {
            PlateMesh::RightTriangle => 2,
            PlateMesh::CrissCross => 4,
        };
        if self.mesh == PlateMesh::CrissCross {
            for j in 0..ny {
                for i in 0..nx {
                    nodes
                        .push(Point::new(self.origin.x + (i as f64 + 0.5) * hx, self.origin.y + (j as f64 + 0.5) * hy));
                }
            }
        }
        let m = |i: usize, j: usize| corners + j * nx + i;
        let volume = hx * hy / per_square as f64 * self.thickness;
        let block_of = |p: Point| -> i64 {
            if self.block_splits_x.is_empty() {
                -1
            } else {
                self.block_splits_x.iter().filter(|&&s| p.x >= s).count() as i64
            }
        };
        let block: Vec<i64> = nodes.iter().map(|&p| block_of(p)).collect();

        let mut cells = Vec::with_capacity(nx * ny * per_square);
        let mut mass = vec![0.0; nodes.len()];
        let mut add_cell = |tri: [usize; 3], cells: &mut Vec<Cell>| {
            for &n in &tri {
                mass[n] += self.density * volume / 3.0;
            }
            cells.push(Cell {
                tag: cells.len() + 1,
                nodes: dvib::NodeList::from_slice(&tri),
                body: 0,
                material: 0,
                volume,
            });
        };
        for j in 0..ny {
            for i in 0..nx {
                match self.mesh {
                    PlateMesh::RightTriangle => {
                        add_cell([c(i, j), c(i + 1, j), c(i + 1, j + 1)], &mut cells);
                        add_cell([c(i, j), c(i + 1, j + 1), c(i, j + 1)], &mut cells);
                    }
                    PlateMesh::CrissCross => {
                        let mm = m(i, j);
                        add_cell([c(i, j), c(i + 1, j), mm], &mut cells);
                        add_cell([c(i + 1, j), c(i + 1, j + 1), mm], &mut cells);
                        add_cell([c(i + 1, j + 1), c(i, j + 1), mm], &mut cells);
                        add_cell([c(i, j + 1), c(i, j), mm], &mut cells);
                    }
                }
            }
        }

        let mut bonds = Vec::new();
        let mut edge = |a: usize, b: usize, tris: &[usize]| {
            let (a, b) = (a.min(b), a.max(b));
            let (p, q) = (nodes[a], nodes[b]);
            let l0 = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
            let kind = if block[a] == block[b] { BondKind::Intra } else { BondKind::Inter };
            let e = if kind == BondKind::Intra { self.young } else { self.young_inter };
            let k1 = self.lambda * e * volume / (3.0 * l0 * l0);
            let count = tris.len() as f64;
            let cell = tris.iter().min().map(|t| t + 1).unwrap_or(1);
            bonds.push(Bond { nodes: [a, b], kind, l0, stiffness: count * k1, cell, material: 0 });
        };
        let sq = |i: usize, j: usize| j * nx + i;
        let mut tris = Vec::with_capacity(2);
        // Horizontal square edges.
        for j in 0..=ny {
            for i in 0..nx {
                tris.clear();
                match self.mesh {
                    PlateMesh::RightTriangle => {
                        if j > 0 {
                            tris.push(2 * sq(i, j - 1) + 1);
                        }
                        if j < ny {
                            tris.push(2 * sq(i, j));
                        }
                    }
                    PlateMesh::CrissCross => {
                        if j > 0 {
                            tris.push(4 * sq(i, j - 1) + 2);
                        }
                        if j < ny {
                            tris.push(4 * sq(i, j));
                        }
                    }
                }
                edge(c(i, j), c(i + 1, j), &tris);
            }
        }
        // Vertical square edges.
        for j in 0..ny {
            for i in 0..=nx {
                tris.clear();
                match self.mesh {
                    PlateMesh::RightTriangle => {
                        if i > 0 {
                            tris.push(2 * sq(i - 1, j));
                        }
                        if i < nx {
                            tris.push(2 * sq(i, j) + 1);
                        }
                    }
                    PlateMesh::CrissCross => {
                        if i > 0 {
                            tris.push(4 * sq(i - 1, j) + 1);
                        }
                        if i < nx {
                            tris.push(4 * sq(i, j) + 3);
                        }
                    }
                }
                edge(c(i, j), c(i, j + 1), &tris);
            }
        }
        // Inside the squares.
        for j in 0..ny {
            for i in 0..nx {
                let s = sq(i, j);
                match self.mesh {
                    PlateMesh::RightTriangle => edge(c(i, j), c(i + 1, j + 1), &[2 * s, 2 * s + 1]),
                    PlateMesh::CrissCross => {
                        let mm = m(i, j);
                        edge(mm, c(i, j), &[4 * s, 4 * s + 3]);
                        edge(mm, c(i + 1, j), &[4 * s, 4 * s + 1]);
                        edge(mm, c(i + 1, j + 1), &[4 * s + 1, 4 * s + 2]);
                        edge(mm, c(i, j + 1), &[4 * s + 2, 4 * s + 3]);
                    }
                }
            }
        }

        Model { node_tags: (1..=nodes.len()).collect(), body: vec![0; nodes.len()], block, mass, nodes, cells, bonds }
    }
}

/// Model indices of the nodes whose reference position satisfies `pred`.
pub fn nodes_where(model: &Model, pred: impl Fn(Point) -> bool) -> Vec<usize> {
    model.nodes.iter().enumerate().filter(|(_, p)| pred(**p)).map(|(i, _)| i).collect()
}
