//! The solver's buffers, defined once for both front-ends: the fixed-size solver keeps them
//! in arrays sized by const generics, the runtime-sized one in vectors allocated up front.
//! [`Sizes`] says which; [`Workspace`] lists the buffers, makes them, and lends them to the
//! algorithm as the slices of a [`Work`].

use core::fmt::Debug;

use crate::active_set::{State, Work};
use crate::linalg::Dim;
use crate::status::{Constraint, Solution};

/// A buffer: an array (fixed-size) or a vector (runtime-sized) viewed as a slice.
pub(crate) trait Slab<T>: Clone + Debug {
    /// A buffer of `len` copies of `value` (arrays have their own length and ignore `len`).
    fn filled(len: usize, value: T) -> Self;
    fn slice(&self) -> &[T];
    fn slice_mut(&mut self) -> &mut [T];
}

impl<T: Copy + Debug, const K: usize> Slab<T> for [T; K] {
    fn filled(_len: usize, value: T) -> Self {
        [value; K]
    }
    fn slice(&self) -> &[T] {
        self
    }
    fn slice_mut(&mut self) -> &mut [T] {
        self
    }
}

/// An `L x K` matrix as one row-major slice.
impl<T: Copy + Debug, const K: usize, const L: usize> Slab<T> for [[T; K]; L] {
    fn filled(_len: usize, value: T) -> Self {
        [[value; K]; L]
    }
    fn slice(&self) -> &[T] {
        self.as_flattened()
    }
    fn slice_mut(&mut self) -> &mut [T] {
        self.as_flattened_mut()
    }
}

#[cfg(feature = "alloc")]
impl<T: Copy + Debug> Slab<T> for alloc::vec::Vec<T> {
    fn filled(len: usize, value: T) -> Self {
        alloc::vec![value; len]
    }
    fn slice(&self) -> &[T] {
        self
    }
    fn slice_mut(&mut self) -> &mut [T] {
        self
    }
}

/// How the buffers of each size class are stored: `n x n` matrices, and vectors with one
/// entry per variable, per equality row and per inequality row.
pub(crate) trait Sizes {
    type Dim: Dim;
    type Matrix: Slab<f64>;
    type PerVariable<T: Copy + Debug>: Slab<T>;
    type PerEquality<T: Copy + Debug>: Slab<T>;
    type PerInequality<T: Copy + Debug>: Slab<T>;
    fn dim(n: usize) -> Self::Dim;
}

/// Buffers for `N` variables, `ME` equalities and `MI` inequality rows, in arrays.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fixed<const N: usize, const ME: usize, const MI: usize>;

impl<const N: usize, const ME: usize, const MI: usize> Sizes for Fixed<N, ME, MI> {
    type Dim = crate::linalg::Const<N>;
    type Matrix = [[f64; N]; N];
    type PerVariable<T: Copy + Debug> = [T; N];
    type PerEquality<T: Copy + Debug> = [T; ME];
    type PerInequality<T: Copy + Debug> = [T; MI];
    fn dim(_n: usize) -> Self::Dim {
        crate::linalg::Const::<N>
    }
}

/// Buffers of sizes chosen at run time, in vectors.
#[cfg(feature = "alloc")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Heap;

#[cfg(feature = "alloc")]
impl Sizes for Heap {
    type Dim = crate::linalg::Runtime;
    type Matrix = alloc::vec::Vec<f64>;
    type PerVariable<T: Copy + Debug> = alloc::vec::Vec<T>;
    type PerEquality<T: Copy + Debug> = alloc::vec::Vec<T>;
    type PerInequality<T: Copy + Debug> = alloc::vec::Vec<T>;
    fn dim(n: usize) -> Self::Dim {
        crate::linalg::Runtime(n)
    }
}

/// Every buffer the algorithm uses (see [`Work`] for what each one holds), and the scalars
/// that persist between solves.
#[derive(Clone, Debug)]
pub(crate) struct Workspace<S: Sizes> {
    chol: S::Matrix,
    j: S::Matrix,
    r: S::Matrix,
    x: S::PerVariable<f64>,
    d: S::PerVariable<f64>,
    dual_step: S::PerVariable<f64>,
    lambda: S::PerVariable<f64>,
    active: S::PerVariable<Constraint>,
    prev_active: S::PerVariable<Constraint>,
    bound_flags: S::PerVariable<u8>,
    y_bounds: S::PerVariable<f64>,
    q_shift: S::PerVariable<f64>,
    x_prev: S::PerVariable<f64>,
    tau: S::PerVariable<f64>,
    eq_flags: S::PerEquality<u8>,
    eq_norm: S::PerEquality<f64>,
    y_eq: S::PerEquality<f64>,
    ineq_flags: S::PerInequality<u8>,
    ineq_norm: S::PerInequality<f64>,
    y_ineq: S::PerInequality<f64>,
    pub(crate) state: State,
}

impl<S: Sizes> Workspace<S> {
    /// Buffers for up to `n` variables, `me` equalities and `mi` inequality rows.
    pub(crate) fn new(n: usize, me: usize, mi: usize) -> Self {
        let none = Constraint::Equality(0);
        Workspace {
            chol: Slab::filled(n * n, 0.0),
            j: Slab::filled(n * n, 0.0),
            r: Slab::filled(n * n, 0.0),
            x: Slab::filled(n, 0.0),
            d: Slab::filled(n, 0.0),
            dual_step: Slab::filled(n, 0.0),
            lambda: Slab::filled(n, 0.0),
            active: Slab::filled(n, none),
            prev_active: Slab::filled(n, none),
            bound_flags: Slab::filled(n, 0),
            y_bounds: Slab::filled(n, 0.0),
            q_shift: Slab::filled(n, 0.0),
            x_prev: Slab::filled(n, 0.0),
            tau: Slab::filled(n, 0.0),
            eq_flags: Slab::filled(me, 0),
            eq_norm: Slab::filled(me, 0.0),
            y_eq: Slab::filled(me, 0.0),
            ineq_flags: Slab::filled(mi, 0),
            ineq_norm: Slab::filled(mi, 0.0),
            y_ineq: Slab::filled(mi, 0.0),
            state: State {
                dims: (n, me, mi),
                ..State::default()
            },
        }
    }

    /// The buffers as the slices the algorithm works on, for a problem of `n` variables.
    pub(crate) fn work(&mut self, n: usize) -> Work<'_, S::Dim> {
        Work {
            dim: S::dim(n),
            chol: self.chol.slice_mut(),
            j: self.j.slice_mut(),
            r: self.r.slice_mut(),
            x: &mut self.x.slice_mut()[..n],
            d: &mut self.d.slice_mut()[..n],
            dual_step: &mut self.dual_step.slice_mut()[..n],
            lambda: &mut self.lambda.slice_mut()[..n],
            active: self.active.slice_mut(),
            prev_active: self.prev_active.slice_mut(),
            bound_flags: self.bound_flags.slice_mut(),
            y_bounds: self.y_bounds.slice_mut(),
            q_shift: self.q_shift.slice_mut(),
            x_prev: self.x_prev.slice_mut(),
            tau: self.tau.slice_mut(),
            eq_flags: self.eq_flags.slice_mut(),
            eq_norm: self.eq_norm.slice_mut(),
            y_eq: self.y_eq.slice_mut(),
            ineq_flags: self.ineq_flags.slice_mut(),
            ineq_norm: self.ineq_norm.slice_mut(),
            y_ineq: self.y_ineq.slice_mut(),
            state: &mut self.state,
        }
    }

    /// The last solve's answer.
    pub(crate) fn solution(&self) -> Solution<'_> {
        let (n, me, mi) = self.state.dims;
        Solution {
            status: self.state.status,
            x: &self.x.slice()[..n],
            y_eq: &self.y_eq.slice()[..me],
            y_ineq: &self.y_ineq.slice()[..mi],
            y_bounds: &self.y_bounds.slice()[..n],
            active_set: &self.active.slice()[..self.state.n_active],
            objective: self.state.objective,
            iterations: self.state.iterations,
            proximal_steps: self.state.proximal_steps,
        }
    }
}
