//! The sparse Cholesky factor (faer) of the vehicle/track stage's static stiffness: its
//! Hertz contact springs tie each wheel's dof, numbered after the track's, to the rail dofs
//! under it anywhere along the track, a pattern a general sparse factor orders well. The
//! time loop's effective matrix has no such springs and takes the skyline factor.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, factorize_symbolic_cholesky};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};

use super::TrackError;
use super::track::Triplets;

/// A symmetric positive definite matrix factorised by faer (symbolic step kept for reuse).
pub(super) struct Factor {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    scratch: MemBuffer,
}

impl Factor {
    pub(super) fn new(n: usize, t: &Triplets) -> Result<Self, TrackError> {
        let a = matrix(n, t)?;
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            Default::default(),
            Default::default(),
        )
        .map_err(|e| TrackError::Solver(format!("symbolic factorisation: {e:?}")))?;
        let req = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let mut f = Self {
            values: vec![0.0; symbolic.len_val()],
            symbolic,
            scratch: MemBuffer::new(req),
        };
        f.refactor(a)?;
        Ok(f)
    }

    /// Refactors with the values `t` of an n x n matrix of the same pattern.
    pub(super) fn refactor_with(&mut self, n: usize, t: &Triplets) -> Result<(), TrackError> {
        self.refactor(matrix(n, t)?)
    }

    /// Numeric factorisation of a matrix with the pattern of the symbolic step.
    fn refactor(&mut self, a: SparseColMat<usize, f64>) -> Result<(), TrackError> {
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.values,
                a.as_ref(),
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut self.scratch),
                Default::default(),
            )
            .map_err(|e| TrackError::Solver(format!("matrix not positive definite: {e:?}")))?;
        Ok(())
    }

    pub(super) fn solve(&mut self, x: &mut [f64]) {
        let n = x.len();
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(x, n, 1),
            Par::Seq,
            MemStack::new(&mut self.scratch),
        );
    }
}

/// The n x n sparse matrix of the triplets `t` (duplicates summed).
fn matrix(n: usize, t: &Triplets) -> Result<SparseColMat<usize, f64>, TrackError> {
    let entries: Vec<_> = t.iter().map(|&(r, c, v)| Triplet::new(r, c, v)).collect();
    SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries)
        .map_err(|e| TrackError::Solver(format!("matrix assembly: {e:?}")))
}
