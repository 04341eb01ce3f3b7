//! The symbolic engine: a hash-consed expression DAG over the state atoms, and polynomials in the
//! spec's physical symbols whose coefficients are DAG nodes.
//!
//! Hash-consing gives common-subexpression elimination for free; the constructors fold constants
//! and structural zeros and ones, so an axis along z or a zero offset costs nothing downstream.

pub mod graph;
pub mod opt;
pub mod poly;

pub use graph::{Graph, Node, NodeId, OpCount, Tape, Var};
pub use poly::{Monomial, NumPoly, Poly, monomial_name};
