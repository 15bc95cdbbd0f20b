//! The solver's buffers, defined once for both front-ends: the fixed-size solver keeps them
//! in arrays sized by const generics, the runtime-sized one in vectors allocated up front.
//! [`Sizes`] says which; [`Workspace`] lists the buffers, makes them, and lends them to the
//! algorithm as the slices of a [`Work`].

use core::fmt::Debug;

use crate::active_set::{State, Work};
use crate::kernels::Kernels;
use crate::scalar::Real;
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

/// How the buffers of each size class are stored: `n x n` matrices of `T`, and vectors with
/// one entry per variable, per equality row and per inequality row.
pub(crate) trait Sizes<T> {
    type Matrix: Slab<T>;
    type PerVariable<U: Copy + Debug>: Slab<U>;
    type PerEquality<U: Copy + Debug>: Slab<U>;
    type PerInequality<U: Copy + Debug>: Slab<U>;
}

/// Buffers for `N` variables, `ME` equalities and `MI` inequality rows, in arrays.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fixed<const N: usize, const ME: usize, const MI: usize>;

impl<T: Copy + Debug, const N: usize, const ME: usize, const MI: usize> Sizes<T>
    for Fixed<N, ME, MI>
{
    type Matrix = [[T; N]; N];
    type PerVariable<U: Copy + Debug> = [U; N];
    type PerEquality<U: Copy + Debug> = [U; ME];
    type PerInequality<U: Copy + Debug> = [U; MI];
}

/// Buffers of sizes chosen at run time, in vectors.
#[cfg(feature = "alloc")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Heap;

#[cfg(feature = "alloc")]
impl<T: Copy + Debug> Sizes<T> for Heap {
    type Matrix = alloc::vec::Vec<T>;
    type PerVariable<U: Copy + Debug> = alloc::vec::Vec<U>;
    type PerEquality<U: Copy + Debug> = alloc::vec::Vec<U>;
    type PerInequality<U: Copy + Debug> = alloc::vec::Vec<U>;
}

/// Every buffer the algorithm uses (see [`Work`] for what each one holds), and the scalars
/// that persist between solves.
#[derive(Clone, Debug)]
pub(crate) struct Workspace<T: Real, S: Sizes<T>> {
    chol: S::Matrix,
    j: S::Matrix,
    r: S::Matrix,
    x: S::PerVariable<T>,
    d: S::PerVariable<T>,
    dual_step: S::PerVariable<T>,
    lambda: S::PerVariable<T>,
    tmp: S::PerVariable<T>,
    active: S::PerVariable<Constraint>,
    prev_active: S::PerVariable<Constraint>,
    bound_flags: S::PerVariable<u8>,
    y_bounds: S::PerVariable<T>,
    q_shift: S::PerVariable<T>,
    x_prev: S::PerVariable<T>,
    tau: S::PerVariable<T>,
    r_reciprocals: S::PerVariable<T>,
    eq_flags: S::PerEquality<u8>,
    eq_accepted: S::PerEquality<bool>,
    eq_value: S::PerEquality<T>,
    eq_norm: S::PerEquality<T>,
    y_eq: S::PerEquality<T>,
    ineq_flags: S::PerInequality<u8>,
    ineq_value: S::PerInequality<T>,
    ineq_norm: S::PerInequality<T>,
    y_ineq: S::PerInequality<T>,
    pub(crate) state: State<T>,
}

impl<T: Real, S: Sizes<T>> Workspace<T, S> {
    /// Buffers for up to `n` variables, `me` equalities and `mi` inequality rows.
    pub(crate) fn new(n: usize, me: usize, mi: usize) -> Self {
        let none = Constraint::Equality(0);
        let zero = T::ZERO;
        Workspace {
            chol: Slab::filled(n * n, zero),
            j: Slab::filled(n * n, zero),
            r: Slab::filled(n * n, zero),
            x: Slab::filled(n, zero),
            d: Slab::filled(n, zero),
            dual_step: Slab::filled(n, zero),
            lambda: Slab::filled(n, zero),
            tmp: Slab::filled(n, zero),
            active: Slab::filled(n, none),
            prev_active: Slab::filled(n, none),
            bound_flags: Slab::filled(n, 0),
            y_bounds: Slab::filled(n, zero),
            q_shift: Slab::filled(n, zero),
            x_prev: Slab::filled(n, zero),
            tau: Slab::filled(n, zero),
            r_reciprocals: Slab::filled(n, zero),
            eq_flags: Slab::filled(me, 0),
            eq_accepted: Slab::filled(me, false),
            eq_value: Slab::filled(me, zero),
            eq_norm: Slab::filled(me, zero),
            y_eq: Slab::filled(me, zero),
            ineq_flags: Slab::filled(mi, 0),
            ineq_value: Slab::filled(mi, zero),
            ineq_norm: Slab::filled(mi, zero),
            y_ineq: Slab::filled(mi, zero),
            state: State {
                dims: (n, me, mi),
                ..State::default()
            },
        }
    }

    /// The buffers as the slices the algorithm works on, for a problem of `n` variables.
    pub(crate) fn work(&mut self, n: usize, k: Kernels) -> Work<'_, T> {
        Work {
            n,
            k,
            chol: self.chol.slice_mut(),
            j: self.j.slice_mut(),
            r: self.r.slice_mut(),
            x: &mut self.x.slice_mut()[..n],
            d: &mut self.d.slice_mut()[..n],
            dual_step: &mut self.dual_step.slice_mut()[..n],
            lambda: &mut self.lambda.slice_mut()[..n],
            tmp: &mut self.tmp.slice_mut()[..n],
            active: self.active.slice_mut(),
            prev_active: self.prev_active.slice_mut(),
            bound_flags: self.bound_flags.slice_mut(),
            y_bounds: self.y_bounds.slice_mut(),
            q_shift: self.q_shift.slice_mut(),
            x_prev: self.x_prev.slice_mut(),
            tau: self.tau.slice_mut(),
            r_reciprocals: self.r_reciprocals.slice_mut(),
            eq_flags: self.eq_flags.slice_mut(),
            eq_accepted: self.eq_accepted.slice_mut(),
            eq_value: self.eq_value.slice_mut(),
            eq_norm: self.eq_norm.slice_mut(),
            y_eq: self.y_eq.slice_mut(),
            ineq_flags: self.ineq_flags.slice_mut(),
            ineq_value: self.ineq_value.slice_mut(),
            ineq_norm: self.ineq_norm.slice_mut(),
            y_ineq: self.y_ineq.slice_mut(),
            state: &mut self.state,
        }
    }

    /// The last solve's answer.
    pub(crate) fn solution(&self) -> Solution<'_, T> {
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
