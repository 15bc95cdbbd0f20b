//! Dense dual active-set QP solver (work in progress).
#![no_std]
