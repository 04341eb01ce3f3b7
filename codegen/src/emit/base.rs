//! The items a base-parameter model adds to its inherent impl: the full λ it reduces, the map
//! from full to base λ and back (minimum norm), and the null space.

use super::f64_literal;
use crate::derive::BaseParameters;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

fn rows(m: &[Vec<f64>]) -> Vec<TokenStream> {
    m.iter()
        .map(|row| {
            let entries = row.iter().map(|&v| f64_literal(v));
            quote!([#(#entries),*])
        })
        .collect()
}

pub(super) fn items(bp: &BaseParameters) -> TokenStream {
    let (b, p) = (bp.b(), bp.p_full());
    let nd = p - b;
    let full_names: Vec<Literal> = bp.full_names.iter().map(|x| Literal::string(x)).collect();
    let base_indices = bp.base.iter().map(|&k| Literal::usize_unsuffixed(k));
    let unidentifiable = bp
        .unidentifiable
        .iter()
        .map(|&k| Literal::usize_unsuffixed(k));
    let nu = bp.unidentifiable.len();
    let k = rows(&bp.base_from_full());
    let pinv = rows(&bp.full_from_base());
    let null = rows(&bp.null_space());
    quote! {
        /// Number of entries of the full λ whose base parameters this model's λ holds.
        pub const NUM_FULL_PARAMS: usize = #p;
        /// Names of the full λ.
        pub const FULL_PARAM_NAMES: [&'static str; #p] = [#(#full_names),*];
        /// The full-λ entry each base parameter is built on (its coefficient is 1).
        pub const BASE_INDICES: [usize; #b] = [#(#base_indices),*];
        /// Full-λ entries whose regressor column is zero: they never enter the dynamics.
        pub const UNIDENTIFIABLE: [usize; #nu] = [#(#unidentifiable),*];
        /// λ_base = BASE_FROM_FULL·λ (row i: the combination `PARAM_NAMES[i]` spells).
        pub const BASE_FROM_FULL: [[f64; #p]; #b] = [#(#k),*];
        /// The minimum-norm full λ for a base λ: BASE_FROM_FULLᵀ(BASE_FROM_FULL·BASE_FROM_FULLᵀ)⁻¹.
        pub const FULL_FROM_BASE: [[f64; #b]; #p] = [#(#pinv),*];
        /// A basis of the full-λ directions that change no torque (BASE_FROM_FULL·row = 0).
        pub const NULL_SPACE: [[f64; #p]; #nd] = [#(#null),*];

        /// The base parameters of a full λ.
        #[must_use]
        pub fn base_from_full(&self, full: &::dynreg::Vector<#p>) -> ::dynreg::Vector<#b> {
            ::dynreg::Vector::<#b>::from_iterator(Self::BASE_FROM_FULL.iter().map(|row| {
                row.iter().zip(full.iter()).map(|(k, x)| k * x).sum::<f64>()
            }))
        }

        /// The full λ of least norm whose base parameters are `base`.
        #[must_use]
        pub fn full_from_base(&self, base: &::dynreg::Vector<#b>) -> ::dynreg::Vector<#p> {
            ::dynreg::Vector::<#p>::from_iterator(Self::FULL_FROM_BASE.iter().map(|row| {
                row.iter().zip(base.iter()).map(|(k, x)| k * x).sum::<f64>()
            }))
        }
    }
}

/// The header lines of a base model.
pub(super) fn header(bp: &BaseParameters) -> String {
    format!(
        "// base parameters: B = {} of {} (rank of the stacked regressor at {} random states; \
         {} regroupings, {} never enter)\n",
        bp.b(),
        bp.p_full(),
        bp.report.samples,
        bp.dependent.len() - bp.unidentifiable.len(),
        bp.unidentifiable.len()
    )
}
