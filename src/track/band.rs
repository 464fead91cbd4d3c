//! The Cholesky factor of the vehicle/track stage's effective matrix in its skyline, for
//! its time loop's one solve per step. The track's dofs are numbered bay by bay along the
//! rail, so each row of the lower triangle reaches back a few dofs only (1-9 on the
//! paper's track: the foundation masses' coupling spans a bay), and the vehicle's dofs are
//! a block of their own after it (no stiffness couples them to the track: the contacts
//! enter as forces). Each row is stored as one contiguous run from its first entry to the
//! diagonal, rows end to end: the factor has no fill outside the runs, and the solves are
//! plain loops over them, without a general sparse factor's index lookups.

use super::TrackError;
use super::track::Triplets;

/// The Cholesky factor L (A = L L^T) of a symmetric positive definite matrix in the
/// matrix's skyline: each row of the lower triangle from its first entry to the diagonal,
/// rows end to end (the factor has no fill outside it).
#[derive(Debug, Clone)]
pub(super) struct Cholesky {
    /// First stored column of each row.
    first: Vec<usize>,
    /// Row i's run, columns first[i]..=i, at values[start[i]..start[i + 1]].
    start: Vec<usize>,
    values: Vec<f64>,
    /// 1 / L_ii, so that the solves multiply.
    inv_diagonal: Vec<f64>,
}

impl Cholesky {
    /// Factorises the n x n matrix of the triplets `t` (both triangles given, duplicates
    /// summed; the lower one is read) row by row: L_ij = (A_ij - sum_k L_ik L_jk) / L_jj
    /// over the columns both rows store. An error names the first dof whose pivot is not
    /// positive.
    pub(super) fn new(n: usize, t: &Triplets) -> Result<Self, TrackError> {
        let mut first: Vec<usize> = (0..n).collect();
        for &(r, c, _) in t {
            if r >= n || c >= n {
                return Err(TrackError::Solver(format!(
                    "matrix assembly: entry ({r}, {c}) outside the {n} x {n} matrix"
                )));
            }
            if c < r {
                first[r] = first[r].min(c);
            }
        }
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        for (i, f) in first.iter().enumerate() {
            start.push(start[i] + i - f + 1);
        }
        let mut values = vec![0.0; start[n]];
        for &(r, c, v) in t {
            if c <= r {
                values[start[r] + c - first[r]] += v;
            }
        }
        let mut inv_diagonal = vec![0.0; n];
        for i in 0..n {
            let fi = first[i];
            let (done, rest) = values.split_at_mut(start[i]);
            let row = &mut rest[..i - fi + 1];
            for j in fi..i {
                let k0 = fi.max(first[j]);
                let lj = &done[start[j] + k0 - first[j]..start[j + 1] - 1];
                row[j - fi] = (row[j - fi] - dot(&row[k0 - fi..j - fi], lj)) * inv_diagonal[j];
            }
            let (left, diagonal) = row.split_at_mut(i - fi);
            let pivot = diagonal[0] - dot(left, left);
            if !(pivot > 0.0 && pivot.is_finite()) {
                return Err(TrackError::Solver(format!(
                    "matrix not positive definite: pivot {pivot:e} at dof {i}"
                )));
            }
            diagonal[0] = pivot.sqrt();
            inv_diagonal[i] = 1.0 / diagonal[0];
        }
        // The solves take the rows divided by their diagonal.
        for (i, inv) in inv_diagonal.iter().enumerate() {
            for v in &mut values[start[i]..start[i + 1] - 1] {
                *v *= inv;
            }
        }
        Ok(Self {
            first,
            start,
            values,
            inv_diagonal,
        })
    }

    /// Row i's entries left of the diagonal, divided by it (L'), and the first one's column.
    #[inline]
    fn left(&self, i: usize) -> (&[f64], usize) {
        (
            &self.values[self.start[i]..self.start[i + 1] - 1],
            self.first[i],
        )
    }

    /// x <- A^-1 x: forward substitution by rows, then back substitution by columns (the
    /// rows of L^T are L's columns), each over the contiguous runs. Both are a recurrence
    /// from dof to dof, whose latency sets the time: each carries its neighbour's value in
    /// a register, and the rows are stored divided by their diagonal (L' = D^-1 L), so that
    /// the chain from one dof to the next is one multiply and one subtraction.
    pub(super) fn solve(&self, x: &mut [f64]) {
        let n = self.first.len();
        // Forward, L y = b: y_i = b_i / L_ii - sum_j L'_ij y_j; `previous` is y[i - 1].
        let mut previous = 0.0;
        for i in 0..n {
            let (left, f) = self.left(i);
            let s = x[i] * self.inv_diagonal[i];
            previous = match left.split_last() {
                Some((&next_to, far)) => (s - dot(far, &x[f..i - 1])) - next_to * previous,
                None => s,
            };
            x[i] = previous;
        }
        // Back, L^T x = y: p_i = y_i - sum_k L_ki x_k = y_i - sum_k L'_ki p_k, x_i = p_i / L_ii;
        // `pending` is p_i, what is left of y_i once the rows below it are done.
        let mut pending = x.last().copied().unwrap_or(0.0);
        for i in (0..n).rev() {
            x[i] = pending * self.inv_diagonal[i];
            if i == 0 {
                break;
            }
            let (left, f) = self.left(i);
            pending = match left.split_last() {
                Some((&next_to, far)) => {
                    for (xk, a) in x[f..i - 1].iter_mut().zip(far) {
                        *xk -= a * pending;
                    }
                    x[i - 1] - next_to * pending
                }
                None => x[i - 1],
            };
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::factor::Factor;

    /// A chain of springs with a longer-range coupling, then a separate coupled block
    /// (the track's band and the vehicle's block): symmetric positive definite.
    fn chain(n: usize) -> Triplets {
        let mut t = Vec::new();
        let mut spring = |a: usize, b: usize, k: f64| {
            t.extend([(a, a, k), (b, b, k), (a, b, -k), (b, a, -k)]);
        };
        for i in 0..n - 6 {
            spring(i, i + 1, 1.0 + (i % 3) as f64);
            if i + 7 < n - 6 {
                spring(i, i + 7, 0.25);
            }
        }
        for i in n - 5..n - 1 {
            spring(i, i + 1, 3.0);
        }
        spring(n - 5, n - 1, 2.0);
        for i in 0..n {
            t.push((i, i, 0.5 + 0.01 * i as f64));
        }
        t
    }

    /// The band factor solves as the general sparse factor (faer) does, to rounding, and
    /// A x = b.
    #[test]
    fn solve_matches_the_sparse_factor() {
        let n = 60;
        let t = chain(n);
        let chol = Cholesky::new(n, &t).unwrap();
        let b: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64).cos()).collect();
        let mut x = b.clone();
        chol.solve(&mut x);
        let mut y = b.clone();
        Factor::new(n, &t).unwrap().solve(&mut y);
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!((x[i] - y[i]).abs() <= 1e-12 * scale, "dof {i}");
        }
        let mut ax = vec![0.0; n];
        for &(r, c, v) in &t {
            ax[r] += v * x[c];
        }
        for i in 0..n {
            assert!(
                (ax[i] - b[i]).abs() <= 1e-12 * b[i].abs().max(1.0),
                "row {i}"
            );
        }
    }

    #[test]
    fn an_indefinite_matrix_is_refused_at_its_pivot() {
        let t = vec![(0, 0, 1.0), (1, 1, 1.0), (0, 1, 2.0), (1, 0, 2.0)];
        let e = Cholesky::new(2, &t).unwrap_err();
        assert!(e.to_string().contains("not positive definite"), "{e}");
        assert!(e.to_string().contains("dof 1"), "{e}");
        let e = Cholesky::new(2, &vec![(0, 2, 1.0)]).unwrap_err();
        assert!(e.to_string().contains("(0, 2)"), "{e}");
    }
}
