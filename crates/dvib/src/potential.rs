//! Bond potentials (PHYSICS.md section 3) behind one small abstraction.
//!
//! A bond law is a type implementing [`BondPotential`]: its force, tangent and energy as
//! functions of the bond strain `D = l / l0 - 1` and of the bond's irreversible
//! [`BondState`]. Every law of PHYSICS.md scales with the calibrated stiffness `k` (N/m) and
//! the initial length `l0` (m) in the same way, so a law is written once in *normalised* form
//! (a unit bond, `k = 1`, `l0 = 1`):
//!
//! | normalised            | physical                                   | unit |
//! | --------------------- | ------------------------------------------ | ---- |
//! | `g(D)`  force factor  | force `f = k l0 g(D)` (tension positive)    | N    |
//! | `g'(D)` tangent factor| tangent `df/dl = k g'(D)`                  | N/m  |
//! | `G(D)`  energy factor | strain energy `Phi = k l0^2 G(D)`, `G' = g` | J    |
//!
//! The provided methods [`BondPotential::force`], [`BondPotential::tangent`],
//! [`BondPotential::energy`] and [`BondPotential::max_tangent`] do the scaling. As in LAMMPS'
//! bond styles, a new law is one new type implementing the trait; the solvers are generic over
//! it and need no edit. [`BondLaw`] (the parameters stored with a model) implements the trait
//! by dispatching to [`Elastobrittle`] and [`Exponential`].

use crate::model::BondLaw;

/// The irreversible state of one bond. Stored as one byte (`state` element data in the MSH
/// files: 0 intact, 1 broken, 2 failed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum BondState {
    /// Carries tension and compression.
    #[default]
    Intact = 0,
    /// An elastobrittle bond stretched past `beta - 1`: compression only, forever.
    Broken = 1,
    /// An exponential bond stretched to `n * dc`: compression only, forever.
    Failed = 2,
}

impl BondState {
    /// The byte written to files (0 intact, 1 broken, 2 failed).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The state of a file byte; `None` for any other value.
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::Intact),
            1 => Some(Self::Broken),
            2 => Some(Self::Failed),
            _ => None,
        }
    }

    /// Whether the bond is still intact (may carry tension).
    pub fn is_intact(self) -> bool {
        self == Self::Intact
    }
}

/// A bond force law in normalised form (see the module documentation).
///
/// Contract, relied on by the solvers and checked by the tests:
/// - `force_factor` is the derivative of `energy_factor` in `D`, and `tangent_factor` the
///   derivative of `force_factor`, for every state (away from the kinks a law declares);
/// - `update_state` is monotone: a bond never goes back to [`BondState::Intact`];
/// - `max_tangent_factor` bounds `tangent_factor` over every strain and state the bond can
///   reach (`None` when no bound exists), so that a time step below the bound built from it
///   cannot go unstable through stiffening.
pub trait BondPotential {
    /// The state after the bond has been seen at strain `d` (irreversible transitions only).
    fn update_state(&self, d: f64, state: BondState) -> BondState;

    /// Normalised force `g(D) = f / (k l0)` (tension positive, dimensionless).
    fn force_factor(&self, d: f64, state: BondState) -> f64;

    /// Normalised tangent `g'(D) = (df/dl) / k` (dimensionless).
    fn tangent_factor(&self, d: f64, state: BondState) -> f64;

    /// Normalised strain energy `G(D) = Phi / (k l0^2)`, zero at `D = 0` (dimensionless).
    fn energy_factor(&self, d: f64, state: BondState) -> f64;

    /// The largest normalised tangent the bond can reach, `None` when it is unbounded.
    fn max_tangent_factor(&self) -> Option<f64>;

    /// Checks the law's parameters; the message names the offending parameter.
    fn validate(&self) -> Result<(), String> {
        Ok(())
    }

    /// A fast-path promise for the solvers: `Some(t)` means that for an intact bond at any
    /// strain `D <= t`, [`BondPotential::step`] returns exactly `D` and leaves the bond
    /// intact, so a solver may skip the law there. Default `None` (no promise).
    fn linear_intact_limit(&self) -> Option<f64> {
        None
    }

    /// Force `f = k l0 g(D)` (N, tension positive) for stiffness `k` (N/m), length `l0` (m).
    #[inline]
    fn force(&self, k: f64, l0: f64, d: f64, state: BondState) -> f64 {
        k * l0 * self.force_factor(d, state)
    }

    /// Tangent `df/dl = k g'(D)` (N/m); `l0` is unused by the laws of PHYSICS.md but kept so
    /// that all three functions take the same arguments.
    #[inline]
    fn tangent(&self, k: f64, _l0: f64, d: f64, state: BondState) -> f64 {
        k * self.tangent_factor(d, state)
    }

    /// Strain energy `Phi = k l0^2 G(D)` (J).
    #[inline]
    fn energy(&self, k: f64, l0: f64, d: f64, state: BondState) -> f64 {
        k * l0 * l0 * self.energy_factor(d, state)
    }

    /// The largest tangent (N/m) a bond of stiffness `k` can reach: `k` for intra-block bonds,
    /// `k e^m (1 + m)` for capped inter-block bonds, `None` when uncapped.
    #[inline]
    fn max_tangent(&self, k: f64) -> Option<f64> {
        self.max_tangent_factor().map(|t| k * t)
    }

    /// The solvers' hot path: update `state` at strain `d`, then return the normalised force.
    /// Override only to fuse the two for speed; the result must equal the default.
    #[inline]
    fn step(&self, d: f64, state: &mut BondState) -> f64 {
        *state = self.update_state(d, *state);
        self.force_factor(d, *state)
    }
}

/// Intra-block elastobrittle law (paper's Eq. 8): `g = D` while intact; broken, irreversibly,
/// when `D > beta - 1`; once broken (or failed) `g = min(D, 0)`, compression only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastobrittle {
    /// Critical stretch ratio `l / l0` (dimensionless, >= 1); `None` is linear elastic and
    /// unbreakable.
    pub beta: Option<f64>,
}

impl BondPotential for Elastobrittle {
    #[inline]
    fn update_state(&self, d: f64, state: BondState) -> BondState {
        match (state, self.beta) {
            (BondState::Intact, Some(beta)) if d > beta - 1.0 => BondState::Broken,
            _ => state,
        }
    }

    #[inline]
    fn force_factor(&self, d: f64, state: BondState) -> f64 {
        if state.is_intact() { d } else { d.min(0.0) }
    }

    #[inline]
    fn tangent_factor(&self, d: f64, state: BondState) -> f64 {
        if state.is_intact() || d < 0.0 { 1.0 } else { 0.0 }
    }

    #[inline]
    fn energy_factor(&self, d: f64, state: BondState) -> f64 {
        let d = if state.is_intact() { d } else { d.min(0.0) };
        0.5 * d * d
    }

    #[inline]
    fn max_tangent_factor(&self) -> Option<f64> {
        Some(1.0)
    }

    fn validate(&self) -> Result<(), String> {
        match self.beta {
            Some(beta) if !(beta.is_finite() && beta >= 1.0) => {
                Err(format!("beta must be a finite number >= 1 (or null), got {beta}"))
            }
            _ => Ok(()),
        }
    }

    #[inline]
    fn linear_intact_limit(&self) -> Option<f64> {
        Some(self.beta.map_or(f64::INFINITY, |beta| beta - 1.0))
    }

    #[inline]
    fn step(&self, d: f64, state: &mut BondState) -> f64 {
        if state.is_intact() {
            match self.beta {
                Some(beta) if d > beta - 1.0 => {
                    *state = BondState::Broken;
                    d.min(0.0)
                }
                _ => d,
            }
        } else {
            d.min(0.0)
        }
    }
}

/// Inter-block exponential cohesion (paper's Eq. 6): `g = D exp(-D / dc)`, peak `dc / e` at
/// `D = dc`, cohesive energy `dc^2` (normalised). Below `D = -m dc` the force continues
/// linearly with its tangent there, `e^m (1 + m)` (C1); failed once `D >= n dc`, after which
/// `g = g(min(D, 0))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exponential {
    /// `dc = B - 1`, the strain at the force peak (dimensionless, > 0).
    pub dc: f64,
    /// Compression cap `m` in units of `dc` (>= 0, default 1); `None` keeps the pure
    /// exponential, which has no stable time step bound.
    pub cap: Option<f64>,
    /// Failure factor `n` in units of `dc` (> 0, default 10).
    pub failure: f64,
}

impl Exponential {
    /// Intact-branch normalised force.
    #[inline]
    fn g(&self, d: f64) -> f64 {
        let dc = self.dc;
        if let Some(m) = self.cap {
            let dcap = -m * dc;
            if d < dcap {
                let em = m.exp();
                return dcap * em + em * (1.0 + m) * (d - dcap);
            }
        }
        d * (-d / dc).exp()
    }

    #[inline]
    fn dg(&self, d: f64) -> f64 {
        let dc = self.dc;
        if let Some(m) = self.cap
            && d < -m * dc
        {
            return m.exp() * (1.0 + m);
        }
        let x = d / dc;
        (-x).exp() * (1.0 - x)
    }

    /// Pure exponential energy `dc^2 (1 - e^{-x} (1 + x))`, `x = D / dc`, without the
    /// cancellation of the closed form at small `x`.
    #[inline]
    fn g_energy_pure(&self, d: f64) -> f64 {
        let dc = self.dc;
        let x = d / dc;
        let e = if x.abs() < 0.05 {
            // sum_{n>=2} (-1)^n (n - 1) x^n / n!, truncated after n = 11 (error < 1e-17 rel).
            let mut term = x * x / 2.0; // x^n / n! at n = 2
            let mut sum = term;
            for n in 3..=11 {
                term *= -x / n as f64;
                sum += (n - 1) as f64 * term;
            }
            sum
        } else {
            -(-x).exp_m1() - x * (-x).exp()
        };
        dc * dc * e
    }

    #[inline]
    fn big_g(&self, d: f64) -> f64 {
        if let Some(m) = self.cap {
            let dcap = -m * self.dc;
            if d < dcap {
                let em = m.exp();
                let s = d - dcap;
                return self.g_energy_pure(dcap) + dcap * em * s + 0.5 * em * (1.0 + m) * s * s;
            }
        }
        self.g_energy_pure(d)
    }

    #[inline]
    fn branch(d: f64, state: BondState) -> f64 {
        if state.is_intact() { d } else { d.min(0.0) }
    }
}

impl BondPotential for Exponential {
    #[inline]
    fn update_state(&self, d: f64, state: BondState) -> BondState {
        if state.is_intact() && d >= self.failure * self.dc { BondState::Failed } else { state }
    }

    #[inline]
    fn force_factor(&self, d: f64, state: BondState) -> f64 {
        self.g(Self::branch(d, state))
    }

    #[inline]
    fn tangent_factor(&self, d: f64, state: BondState) -> f64 {
        if !state.is_intact() && d >= 0.0 { 0.0 } else { self.dg(d) }
    }

    #[inline]
    fn energy_factor(&self, d: f64, state: BondState) -> f64 {
        self.big_g(Self::branch(d, state))
    }

    #[inline]
    fn max_tangent_factor(&self) -> Option<f64> {
        self.cap.map(|m| m.exp() * (1.0 + m))
    }

    fn validate(&self) -> Result<(), String> {
        if !(self.dc.is_finite() && self.dc > 0.0) {
            return Err(format!("B - 1 (dc) must be a finite number > 0, got {}", self.dc));
        }
        if let Some(m) = self.cap {
            // e^m overflows past m ~ 709; anything near that is not a cap.
            if !(m.is_finite() && (0.0..=700.0).contains(&m)) {
                return Err(format!("compression_cap must be in [0, 700] (or null), got {m}"));
            }
        }
        if !(self.failure.is_finite() && self.failure > 0.0) {
            return Err(format!("failure_factor must be a finite number > 0, got {}", self.failure));
        }
        Ok(())
    }
}

impl BondLaw {
    /// The elastobrittle law, if this is one.
    pub fn as_elastobrittle(&self) -> Option<Elastobrittle> {
        match *self {
            BondLaw::Elastobrittle { beta } => Some(Elastobrittle { beta }),
            BondLaw::Exponential { .. } => None,
        }
    }

    /// The exponential law, if this is one.
    pub fn as_exponential(&self) -> Option<Exponential> {
        match *self {
            BondLaw::Exponential { dc, cap, failure } => Some(Exponential { dc, cap, failure }),
            BondLaw::Elastobrittle { .. } => None,
        }
    }
}

/// Dispatches every method to [`Elastobrittle`] or [`Exponential`].
macro_rules! dispatch {
    ($self:ident, $law:ident => $body:expr) => {
        match *$self {
            BondLaw::Elastobrittle { beta } => {
                let $law = Elastobrittle { beta };
                $body
            }
            BondLaw::Exponential { dc, cap, failure } => {
                let $law = Exponential { dc, cap, failure };
                $body
            }
        }
    };
}

impl BondPotential for BondLaw {
    #[inline]
    fn update_state(&self, d: f64, state: BondState) -> BondState {
        dispatch!(self, law => law.update_state(d, state))
    }
    #[inline]
    fn force_factor(&self, d: f64, state: BondState) -> f64 {
        dispatch!(self, law => law.force_factor(d, state))
    }
    #[inline]
    fn tangent_factor(&self, d: f64, state: BondState) -> f64 {
        dispatch!(self, law => law.tangent_factor(d, state))
    }
    #[inline]
    fn energy_factor(&self, d: f64, state: BondState) -> f64 {
        dispatch!(self, law => law.energy_factor(d, state))
    }
    #[inline]
    fn max_tangent_factor(&self) -> Option<f64> {
        dispatch!(self, law => law.max_tangent_factor())
    }
    fn validate(&self) -> Result<(), String> {
        dispatch!(self, law => law.validate())
    }
    fn linear_intact_limit(&self) -> Option<f64> {
        dispatch!(self, law => law.linear_intact_limit())
    }
    #[inline]
    fn step(&self, d: f64, state: &mut BondState) -> f64 {
        dispatch!(self, law => law.step(d, state))
    }
}
