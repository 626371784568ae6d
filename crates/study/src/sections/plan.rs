//! The study's plan: which sizes, steps, caps, seeds and durations each sweep runs, for
//! `make study` (full) and for the study's own test (quick).

/// What the study sweeps. `full` is `make study`; `quick` is the same code on small, short
/// runs (the test of the study).
pub struct Plan {
    pub patch_sizes: Vec<f64>,
    pub bar_sizes: Vec<f64>,
    pub kirsch_arcs: Vec<usize>,
    pub dt_fractions: Vec<f64>,
    pub caps: Vec<Option<f64>>,
    pub impact_sizes: Vec<f64>,
    /// The impact scenes of section 2 (pipelines/impact/NAME.json), each at every size of
    /// `impact_sizes`: the paper's two, and the same two in the strength and fracture-energy
    /// form of the bond laws.
    pub impact_scenes: Vec<&'static str>,
    pub seeds: Vec<u64>,
    pub tunnel_sizes: Vec<f64>,
    /// Shortened durations for the quick plan (None: the scene's own).
    pub impact_duration: Option<f64>,
    pub tunnel_duration: Option<f64>,
    /// Voronoi seeds of the tunnel runs (the first is the scene's own).
    pub tunnel_seeds: Vec<u64>,
    /// The impact target's graded mesh: (near, far) sizes; the tunnel's.
    pub impact_field: (f64, f64),
    pub tunnel_field: (f64, f64),
    /// Steps of the bare-kernel benchmark in section 8.
    pub kernel_steps: usize,
}

const R2: f64 = std::f64::consts::SQRT_2;

impl Plan {
    pub fn full() -> Plan {
        Plan {
            patch_sizes: vec![0.01, 0.01 / R2, 0.005, 0.005 / R2, 0.0025],
            bar_sizes: vec![0.004, 0.004 / R2, 0.002, 0.002 / R2, 0.001],
            kirsch_arcs: vec![20, 28, 40, 56],
            dt_fractions: vec![0.1, 0.25, 0.5, 0.7, 0.9],
            caps: vec![Some(1.0), Some(3.0), Some(6.0), None],
            impact_sizes: vec![0.004, 0.004 / R2, 0.002, 0.002 / R2, 0.001],
            impact_scenes: vec!["impact", "impact-fast", "impact-soft", "impact-fast-soft"],
            seeds: vec![2020, 1, 2, 3, 4],
            tunnel_sizes: vec![0.4, 0.4 / R2, 0.2, 0.2 / R2, 0.1],
            impact_duration: None,
            tunnel_duration: None,
            tunnel_seeds: vec![2020, 1, 2],
            impact_field: (0.001, 0.004 / R2),
            tunnel_field: (0.1, 0.4 / R2),
            kernel_steps: 1000,
        }
    }

    pub fn quick() -> Plan {
        Plan {
            patch_sizes: vec![0.02, 0.02 / R2],
            bar_sizes: vec![0.005, 0.005 / R2],
            kirsch_arcs: vec![10, 14],
            dt_fractions: vec![0.5, 0.9],
            caps: vec![Some(1.0), None],
            impact_sizes: vec![0.004, 0.004 / R2],
            // The softening form refuses meshes coarser than its cohesive length (4 mm here).
            impact_scenes: vec!["impact", "impact-fast", "impact-fast-soft"],
            seeds: vec![2020, 1],
            tunnel_sizes: vec![0.8, 0.8 / R2],
            impact_duration: Some(3e-4),
            tunnel_duration: Some(2e-3),
            tunnel_seeds: vec![2020],
            impact_field: (0.005 / R2, 0.005),
            tunnel_field: (0.8 / R2, 0.8),
            kernel_steps: 100,
        }
    }
}
