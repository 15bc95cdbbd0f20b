//! Problem data from other linear-algebra crates.
//!
//! - feature `nalgebra`: [`FixedProblem::from_nalgebra`] and
//!   [`FixedProblem::with_bounds_nalgebra`] take static nalgebra matrices and vectors
//!   (`SMatrix`, `SVector`; no allocation, `no_std`-friendly). nalgebra stores matrices
//!   column-major; the entries are copied by `(row, column)` into the row-major arrays.
//! - feature `faer`: [`DenseProblem::from_faer`] and its `with_*_faer` builders take faer
//!   views (`MatRef<f64>`, `ColRef<f64>`, any strides) and check their shapes; the result's
//!   [`as_problem`](DenseProblem::as_problem) is what [`DynSolver`](crate::DynSolver)
//!   solves.

#[cfg(feature = "nalgebra")]
mod with_nalgebra {
    use crate::fixed::FixedProblem;
    use nalgebra::{SMatrix, SVector};

    impl<const N: usize, const ME: usize, const MI: usize> FixedProblem<N, ME, MI> {
        /// The problem `min 1/2 x'Px + q'x  s.t.  A x = b,  l <= C x <= u` from nalgebra's
        /// static types, with no bounds on `x` (add them with
        /// [`with_bounds_nalgebra`](Self::with_bounds_nalgebra)). Infinite sides of `l, u`
        /// are `±inf`.
        ///
        /// ```
        /// use nalgebra::{SMatrix, SVector};
        /// use qp_dual::{FixedProblem, FixedSolver};
        /// // minimize (x0 - 1)^2 + (x1 - 2)^2  s.t.  x0 + x1 = 1,  x0 - x1 <= 0
        /// let qp = FixedProblem::<2, 1, 1>::from_nalgebra(
        ///     &SMatrix::<f64, 2, 2>::from_row_slice(&[2.0, 0.0, 0.0, 2.0]),
        ///     &SVector::from([-2.0, -4.0]),
        ///     &SMatrix::<f64, 1, 2>::from_row_slice(&[1.0, 1.0]),
        ///     &SVector::from([1.0]),
        ///     &SMatrix::<f64, 1, 2>::from_row_slice(&[1.0, -1.0]),
        ///     &SVector::from([f64::NEG_INFINITY]),
        ///     &SVector::from([0.0]),
        /// );
        /// let mut solver = FixedSolver::new();
        /// let x = SVector::<f64, 2>::from_column_slice(solver.solve(&qp).unwrap().x);
        /// assert!((x - SVector::from([0.0, 1.0])).iter().all(|d| d.abs() < 1e-12));
        /// ```
        pub fn from_nalgebra(
            p: &SMatrix<f64, N, N>,
            q: &SVector<f64, N>,
            a: &SMatrix<f64, ME, N>,
            b: &SVector<f64, ME>,
            c: &SMatrix<f64, MI, N>,
            l: &SVector<f64, MI>,
            u: &SVector<f64, MI>,
        ) -> Self {
            let mut qp = FixedProblem::<N, ME, MI>::default();
            copy_rows(&mut qp.p, p);
            copy_rows(&mut qp.a, a);
            copy_rows(&mut qp.c, c);
            copy_vector(&mut qp.q, q);
            copy_vector(&mut qp.b, b);
            copy_vector(&mut qp.l, l);
            copy_vector(&mut qp.u, u);
            qp
        }

        /// The same problem with bounds `lb <= x <= ub` (`±inf` for an absent side).
        pub fn with_bounds_nalgebra(mut self, lb: &SVector<f64, N>, ub: &SVector<f64, N>) -> Self {
            copy_vector(&mut self.lb, lb);
            copy_vector(&mut self.ub, ub);
            self
        }
    }

    fn copy_rows<const R: usize, const C: usize>(
        dst: &mut [[f64; C]; R],
        src: &SMatrix<f64, R, C>,
    ) {
        for (i, row) in dst.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = src[(i, j)];
            }
        }
    }

    fn copy_vector<const R: usize>(dst: &mut [f64; R], src: &SVector<f64, R>) {
        for (i, v) in dst.iter_mut().enumerate() {
            *v = src[i];
        }
    }
}

#[cfg(feature = "faer")]
mod with_faer {
    extern crate alloc;
    use alloc::vec::Vec;

    use crate::owned::DenseProblem;
    use crate::status::{Field, InputError};
    use faer::{ColRef, MatRef};

    fn wrong(field: Field, expected: usize, got: usize) -> InputError {
        InputError::wrong_length(field, expected, got)
    }

    /// Row-major copy of `m`, which must have `ncols` columns (`field` names it in the error;
    /// `expected`/`got` are then column counts).
    fn row_major(field: Field, m: MatRef<'_, f64>, ncols: usize) -> Result<Vec<f64>, InputError> {
        if m.ncols() != ncols {
            return Err(wrong(field, ncols, m.ncols()));
        }
        let mut out = Vec::with_capacity(m.nrows() * ncols);
        for i in 0..m.nrows() {
            for j in 0..ncols {
                out.push(m[(i, j)]);
            }
        }
        Ok(out)
    }

    /// Copy of `v`, which must have `len` entries.
    fn column(field: Field, v: ColRef<'_, f64>, len: usize) -> Result<Vec<f64>, InputError> {
        if v.nrows() != len {
            return Err(wrong(field, len, v.nrows()));
        }
        Ok((0..len).map(|i| v[i]).collect())
    }

    impl DenseProblem {
        /// `min 1/2 x'Px + q'x` from faer views, with no rows and no bounds yet (add them with
        /// [`with_equalities_faer`](Self::with_equalities_faer),
        /// [`with_inequalities_faer`](Self::with_inequalities_faer),
        /// [`with_bounds_faer`](Self::with_bounds_faer)). `n` is `q`'s length; a `P` that is
        /// not `n x n` is an [`InputError`] (`WrongLength`, for field `P`, in rows or
        /// columns).
        ///
        /// ```
        /// use faer::{mat, col};
        /// use qp_dual::DenseProblem;
        /// // minimize x0^2 + x1^2 - 2 x0 - 5 x1  s.t.  x0 + x1 <= 1
        /// let p = mat![[2.0, 0.0], [0.0, 2.0]];
        /// let q = col![-2.0, -5.0];
        /// let c = mat![[1.0, 1.0]];
        /// let (l, u) = (col![f64::NEG_INFINITY], col![1.0]);
        /// let qp = DenseProblem::from_faer(p.as_ref(), q.as_ref())?
        ///     .with_inequalities_faer(c.as_ref(), l.as_ref(), u.as_ref())?;
        /// let mut solver = qp.solver();
        /// let sol = solver.solve(&qp.as_problem()).unwrap();
        /// assert!((sol.x[0] + 0.25).abs() < 1e-12 && (sol.x[1] - 1.25).abs() < 1e-12);
        /// # Ok::<(), qp_dual::InputError>(())
        /// ```
        pub fn from_faer(p: MatRef<'_, f64>, q: ColRef<'_, f64>) -> Result<Self, InputError> {
            let n = q.nrows();
            if p.nrows() != n {
                return Err(wrong(Field::P, n, p.nrows()));
            }
            Ok(DenseProblem {
                n,
                p: row_major(Field::P, p, n)?,
                q: column(Field::Q, q, n)?,
                ..DenseProblem::default()
            })
        }

        /// Replaces the equalities by `A x = b` (`A` is `me x n`, `b` has `me` entries).
        pub fn with_equalities_faer(
            mut self,
            a: MatRef<'_, f64>,
            b: ColRef<'_, f64>,
        ) -> Result<Self, InputError> {
            self.a = row_major(Field::A, a, self.n)?;
            self.b = column(Field::B, b, a.nrows())?;
            Ok(self)
        }

        /// Replaces the inequality rows by `l <= C x <= u` (`C` is `mi x n`; `±inf` for an
        /// absent side).
        pub fn with_inequalities_faer(
            mut self,
            c: MatRef<'_, f64>,
            l: ColRef<'_, f64>,
            u: ColRef<'_, f64>,
        ) -> Result<Self, InputError> {
            self.c = row_major(Field::C, c, self.n)?;
            self.l = column(Field::L, l, c.nrows())?;
            self.u = column(Field::U, u, c.nrows())?;
            Ok(self)
        }

        /// Sets the bounds `lb <= x <= ub` (`n` entries each; `±inf` for an absent side).
        pub fn with_bounds_faer(
            mut self,
            lb: ColRef<'_, f64>,
            ub: ColRef<'_, f64>,
        ) -> Result<Self, InputError> {
            self.lb = column(Field::Lb, lb, self.n)?;
            self.ub = column(Field::Ub, ub, self.n)?;
            Ok(self)
        }
    }
}
