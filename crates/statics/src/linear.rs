//! Sparse direct solves of the tangent system with faer: Cholesky (`LL^T`, lower triangle)
//! while the tangent is positive definite, LU with partial pivoting when Cholesky meets a
//! non-positive pivot. Each symbolic factorisation (ordering, elimination tree, supernodes) is
//! computed once, on first use, and reused for every later numeric factorisation: the pattern
//! of the tangent never changes (broken bonds keep their entries, with zero values).

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, Lu, SymbolicLlt, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{MatMut, Side};
use std::time::Instant;

/// Which factorisation solved a system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Sparse Cholesky `LL^T` (symmetric positive definite tangent).
    Cholesky,
    /// Sparse LU with partial pivoting (indefinite tangent: softening bonds, compression).
    Lu,
}

/// Time spent in the linear algebra (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LinearTimes {
    /// Symbolic factorisations (once per method per solver).
    pub symbolic: f64,
    /// Numeric factorisations (including failed Cholesky attempts).
    pub factorize: f64,
    /// Triangular solves.
    pub solve: f64,
}

impl std::ops::AddAssign for LinearTimes {
    fn add_assign(&mut self, o: Self) {
        self.symbolic += o.symbolic;
        self.factorize += o.factorize;
        self.solve += o.solve;
    }
}

/// Why a linear solve failed.
#[derive(Clone, Debug, PartialEq)]
pub enum LinearFailure {
    /// faer refused the factorisation (message).
    Factorisation(String),
    /// The solution was not finite.
    NonFinite,
    /// The solution does not satisfy the system (relative residual).
    Inaccurate(f64),
}

impl std::fmt::Display for LinearFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LinearFailure::Factorisation(m) => write!(f, "the LU factorisation failed: {m}"),
            LinearFailure::NonFinite => write!(f, "the solution is not finite"),
            LinearFailure::Inaccurate(r) => {
                write!(f, "the solution misses the system by {r:.1e} of its right-hand side")
            }
        }
    }
}

/// The largest relative residual `||K x - b|| / ||b||` accepted from a direct solve; above it
/// the matrix is taken as numerically singular.
pub const MAX_LINEAR_RESIDUAL: f64 = 1e-6;

/// A sparse symmetric matrix pattern with its values and cached symbolic factorisations.
pub struct LinearSolver {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    llt: Option<SymbolicLlt<usize>>,
    lu: Option<SymbolicLu<usize>>,
    /// Accumulated times since creation.
    pub times: LinearTimes,
}

impl LinearSolver {
    /// A solver for `n x n` matrices of one compressed-column pattern (both triangles, sorted
    /// rows per column).
    pub fn new(n: usize, col_ptr: Vec<usize>, row_idx: Vec<usize>) -> Self {
        LinearSolver { n, col_ptr, row_idx, llt: None, lu: None, times: LinearTimes::default() }
    }

    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }

    /// Number of stored entries.
    pub fn nonzeros(&self) -> usize {
        self.row_idx.len()
    }

    /// `y = K x` for the stored pattern and `values`.
    pub fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for c in 0..self.n {
            let xc = x[c];
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                y[self.row_idx[k]] += values[k] * xc;
            }
        }
    }

    /// Solve `K x = b` in place (`rhs`: b in, x out), trying `first` and falling back from
    /// Cholesky to LU. Returns the method that solved it.
    pub fn solve(&mut self, values: &[f64], rhs: &mut [f64], first: Method) -> Result<Method, LinearFailure> {
        let b = rhs.to_vec();
        let mut method = first;
        loop {
            match self.try_solve(values, rhs, method) {
                Ok(()) => {}
                Err(e) if method == Method::Cholesky => {
                    let _ = e;
                    rhs.copy_from_slice(&b);
                    method = Method::Lu;
                    continue;
                }
                Err(e) => return Err(e),
            }
            // Accept only a finite solution that satisfies the system.
            if !rhs.iter().all(|v| v.is_finite()) {
                if method == Method::Cholesky {
                    rhs.copy_from_slice(&b);
                    method = Method::Lu;
                    continue;
                }
                return Err(LinearFailure::NonFinite);
            }
            let mut kx = vec![0.0; self.n];
            self.multiply(values, rhs, &mut kx);
            let (mut num, mut den) = (0.0, 0.0);
            for (a, c) in kx.iter().zip(&b) {
                num += (a - c) * (a - c);
                den += c * c;
            }
            let rel = if den > 0.0 { (num / den).sqrt() } else { num.sqrt() };
            if rel > MAX_LINEAR_RESIDUAL {
                if method == Method::Cholesky {
                    rhs.copy_from_slice(&b);
                    method = Method::Lu;
                    continue;
                }
                return Err(LinearFailure::Inaccurate(rel));
            }
            return Ok(method);
        }
    }

    fn try_solve(&mut self, values: &[f64], rhs: &mut [f64], method: Method) -> Result<(), LinearFailure> {
        let fail = |e: &dyn std::fmt::Debug| LinearFailure::Factorisation(format!("{e:?}"));
        let n = self.n;
        match method {
            Method::Cholesky => {
                if self.llt.is_none() {
                    let t = Instant::now();
                    let s = SymbolicLlt::try_new(self.symbolic(), Side::Lower).map_err(|e| fail(&e))?;
                    self.times.symbolic += t.elapsed().as_secs_f64();
                    self.llt = Some(s);
                }
                let sym = self.llt.clone().expect("just set");
                let t = Instant::now();
                let mat = SparseColMatRef::new(self.symbolic(), values);
                let llt = Llt::try_new_with_symbolic(sym, mat, Side::Lower);
                self.times.factorize += t.elapsed().as_secs_f64();
                let llt = llt.map_err(|e| fail(&e))?;
                let t = Instant::now();
                llt.solve_in_place(MatMut::from_column_major_slice_mut(rhs, n, 1));
                self.times.solve += t.elapsed().as_secs_f64();
            }
            Method::Lu => {
                if self.lu.is_none() {
                    let t = Instant::now();
                    let s = SymbolicLu::try_new(self.symbolic()).map_err(|e| fail(&e))?;
                    self.times.symbolic += t.elapsed().as_secs_f64();
                    self.lu = Some(s);
                }
                let sym = self.lu.clone().expect("just set");
                let t = Instant::now();
                let mat = SparseColMatRef::new(self.symbolic(), values);
                let lu = Lu::try_new_with_symbolic(sym, mat);
                self.times.factorize += t.elapsed().as_secs_f64();
                let lu = lu.map_err(|e| fail(&e))?;
                let t = Instant::now();
                lu.solve_in_place(MatMut::from_column_major_slice_mut(rhs, n, 1));
                self.times.solve += t.elapsed().as_secs_f64();
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 1D Laplacian with Dirichlet ends (SPD), as a full pattern.
    fn laplacian(n: usize, shift: f64) -> (LinearSolver, Vec<f64>) {
        let (mut cp, mut ri, mut v) = (vec![0], vec![], vec![]);
        for c in 0..n {
            for r in c.saturating_sub(1)..(c + 2).min(n) {
                ri.push(r);
                v.push(if r == c { 2.0 - shift } else { -1.0 });
            }
            cp.push(ri.len());
        }
        (LinearSolver::new(n, cp, ri), v)
    }

    #[test]
    fn cholesky_solves_an_spd_system() {
        let (mut s, v) = laplacian(50, 0.0);
        let mut x = vec![1.0; 50];
        assert_eq!(s.solve(&v, &mut x, Method::Cholesky).unwrap(), Method::Cholesky);
        let mut y = vec![0.0; 50];
        s.multiply(&v, &x, &mut y);
        assert!(y.iter().all(|a| (a - 1.0).abs() < 1e-10));
    }

    #[test]
    fn an_indefinite_system_falls_back_to_lu() {
        // Shifting the spectrum (eigenvalues 2 - 2cos(k pi / 51)) by 0.9 makes it indefinite (and keeps it regular).
        let (mut s, v) = laplacian(50, 0.9);
        let mut x = vec![1.0; 50];
        assert_eq!(s.solve(&v, &mut x, Method::Cholesky).unwrap(), Method::Lu);
        let mut y = vec![0.0; 50];
        s.multiply(&v, &x, &mut y);
        assert!(y.iter().all(|a| (a - 1.0).abs() < 1e-9), "{y:?}");
    }

    #[test]
    fn a_singular_system_is_refused() {
        // A free chain: the Laplacian without Dirichlet ends has the constant null vector;
        // a right-hand side with a nonzero sum is inconsistent.
        let n: usize = 20;
        let (mut cp, mut ri, mut v) = (vec![0], vec![], vec![]);
        for c in 0..n {
            for r in c.saturating_sub(1)..(c + 2).min(n) {
                ri.push(r);
                let deg = if c == 0 || c == n - 1 { 1.0 } else { 2.0 };
                v.push(if r == c { deg } else { -1.0 });
            }
            cp.push(ri.len());
        }
        let mut s = LinearSolver::new(n, cp, ri);
        let mut x = vec![1.0; n];
        assert!(s.solve(&v, &mut x, Method::Cholesky).is_err());
    }
}
