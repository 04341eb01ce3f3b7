//! The C ABI of a model ([`EmitOptions::c_abi`](super::EmitOptions::c_abi)): a module `c_abi`
//! of `extern "C"` functions named `NAME_FUNCTION`, one per generated f64 function, and the C
//! header that declares them.
//!
//! Every array crosses as a pointer to a fixed-size Rust array: `Option<&[f64; N]>` in,
//! `Option<&mut [[f64; R]; C]>` out (column-major, the storage of nalgebra's matrices), which the
//! language guarantees has the ABI of a nullable C pointer. So a null pointer is checked without
//! `unsafe` and answered with status 1 (`DYNREG_NULL_POINTER`), nothing is written, and the only
//! unsafe token is the `#[unsafe(no_mangle)]` attribute. Alignment and length are the caller's
//! precondition, as for any `double *` in C. Inputs are fixed-size and every index is a constant,
//! so no function has a panic path; none allocates.

use super::{Arg, Ret, SIGNATURES, Signature, ret_of};
use crate::derive::{Derived, FunctionId};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use std::fmt::Write as _;

/// What the header says a function computes, and with which trait the Rust side calls it.
fn describe(id: FunctionId) -> (&'static str, Owner) {
    use FunctionId as F;
    match id {
        F::InverseDynamics => (
            "tau = D(q) qdd + C(q, qd) qd + friction + g(q)",
            Owner::Manipulator,
        ),
        F::MassMatrix => ("D(q), the joint-space mass matrix", Owner::Manipulator),
        F::CoriolisAndFriction => ("C(q, qd) qd + friction(qd)", Owner::Manipulator),
        F::CoriolisMatrix => (
            "the Christoffel Coriolis matrix C(q, qd)",
            Owner::Manipulator,
        ),
        F::Gravity => ("g(q), the gravity torque", Owner::Manipulator),
        F::Friction => ("viscous qd + Coulomb sign(qd)", Owner::Inherent),
        F::RegressorMassTimes => ("the regressor of D(q) u", Owner::Manipulator),
        F::RegressorCoriolisAndFriction => (
            "the regressor of C(q, qd) qd + friction",
            Owner::Manipulator,
        ),
        F::RegressorGravity => ("the regressor of g(q)", Owner::Manipulator),
        F::Regressor => ("Y(q, qd, u): tau = Y lambda + known", Owner::Manipulator),
        F::Known => ("the part of tau that no lambda scales", Owner::Manipulator),
        F::RegressorSlotineLi => (
            "Y(q, qd, qd_r, qdd_r) of Slotine-Li: D qdd_r + C qd_r + friction(qd_r) + g",
            Owner::Manipulator,
        ),
        F::KnownSlotineLi => (
            "the known part of the Slotine-Li torque",
            Owner::Manipulator,
        ),
        F::TipPose => (
            "the tip pose as a 4x4 homogeneous transform",
            Owner::Manipulator,
        ),
        F::TipJacobian => (
            "the tip Jacobian, rows linear (x, y, z) then angular",
            Owner::Manipulator,
        ),
        F::TipJacobianDotQd => ("dJ/dt qd at the tip", Owner::Manipulator),
        F::LambdaFromSymbols => ("lambda from the physical symbols", Owner::Physical),
        F::InverseDynamicsDq => ("d tau / d q", Owner::Derivatives),
        F::InverseDynamicsDqd => ("d tau / d qd", Owner::Derivatives),
        F::GravityDq => ("d g / d q", Owner::Derivatives),
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Owner {
    Manipulator,
    Derivatives,
    Physical,
    Inherent,
}

fn arg_len(d: &Derived, arg: Arg) -> usize {
    match arg {
        Arg::Lambda => d.p(),
        Arg::Symbols => d.symbol_names.len(),
        _ => d.n(),
    }
}

/// (rows, cols) of the output as C sees it: a pose is its 4×4 homogeneous matrix.
fn out_shape(d: &Derived, sig: &Signature) -> Option<(usize, usize)> {
    let f = d.function(sig.id)?;
    Some(match ret_of(f) {
        Ret::Vector(n) => (n, 1),
        Ret::Matrix(r, c) => (r, c),
        Ret::Pose => (4, 4),
    })
}

/// The `c_abi` module of the generated file.
pub(super) fn items(d: &Derived, spec_name: &str, type_name: &str) -> Result<TokenStream, String> {
    let ty = format_ident!("{}", type_name);
    let mut fns = Vec::new();
    for sig in SIGNATURES {
        let (rows, cols) = out_shape(d, sig)
            .ok_or_else(|| format!("internal: function {} was not derived", sig.id.name()))?;
        let (what, owner) = describe(sig.id);
        let c_name = format_ident!("{}_{}", spec_name, sig.id.name());
        let method = format_ident!("{}", sig.id.name());
        let names: Vec<_> = sig
            .args
            .iter()
            .map(|a| format_ident!("{}", a.name()))
            .collect();
        let params: Vec<TokenStream> = sig
            .args
            .iter()
            .zip(&names)
            .map(|(&a, name)| {
                let len = super::size(arg_len(d, a));
                quote!(#name: Option<&[f64; #len]>)
            })
            .collect();
        let converted: Vec<TokenStream> = names
            .iter()
            .map(|name| quote!(&::dynreg::nalgebra::SVector::from(*#name)))
            .collect();
        let call = match owner {
            Owner::Manipulator => quote!(::dynreg::Manipulator::#method(&#ty, #(#converted),*)),
            Owner::Derivatives => quote!(::dynreg::Derivatives::#method(&#ty, #(#converted),*)),
            Owner::Physical => {
                quote!(::dynreg::PhysicalParameters::#method(&#ty, #(#converted),*))
            }
            Owner::Inherent => quote!(#ty::#method(&#ty, #(#converted),*)),
        };
        let (r, c) = (super::size(rows), super::size(cols));
        let (out_ty, store) = if sig.id == FunctionId::TipPose {
            (
                quote!([[f64; #r]; #c]),
                quote!(*out = #call.to_homogeneous().data.0;),
            )
        } else if cols == 1 {
            (
                quote!([f64; #r]),
                quote!(let [column] = #call.data.0; *out = column;),
            )
        } else {
            (quote!([[f64; #r]; #c]), quote!(*out = #call.data.0;))
        };
        let doc = format!(
            " `{}`: {what} ({rows}×{cols}{}). Returns 0, or 1 when a pointer is null (nothing \
             written).",
            c_name,
            if cols > 1 { ", column-major" } else { "" }
        );
        fns.push(quote! {
            #[doc = #doc]
            #[unsafe(no_mangle)]
            pub extern "C" fn #c_name(#(#params,)* out: Option<&mut #out_ty>) -> i32 {
                let (#(Some(#names),)* Some(out)) = (#(#names,)* out) else {
                    return 1;
                };
                #store
                0
            }
        });
    }
    let doc = format!(
        " The C ABI of `{type_name}`: `{spec_name}_FUNCTION` for every function, declared by the \
         generated header `{spec_name}.h`. Pointers arrive as `Option<&…>`, the ABI of a nullable \
         C pointer, so the one unsafe token is `#[unsafe(no_mangle)]`."
    );
    Ok(quote! {
        #[doc = #doc]
        #[allow(unsafe_code, clippy::similar_names)]
        pub mod c_abi {
            use super::#ty;
            #(#fns)*
        }
    })
}

/// A C string literal for any text: printable ASCII as is except `"`, `\` and `?` (no trigraph
/// can form), everything else as three-digit octal escapes of its UTF-8 bytes.
pub fn c_string(text: &str) -> String {
    let mut out = String::from("\"");
    for b in text.bytes() {
        match b {
            b'"' | b'\\' | b'?' => {
                out.push('\\');
                out.push(char::from(b));
            }
            0x20..=0x7e => out.push(char::from(b)),
            _ => {
                let _ = write!(out, "\\{b:03o}");
            }
        }
    }
    out.push('"');
    out
}

/// A C double literal that reads back as exactly `v` (finite by the spec's limits).
fn c_double(v: f64) -> String {
    let text = format!("{v:?}");
    if text.contains(['.', 'e', 'E']) {
        text
    } else {
        format!("{text}.0")
    }
}

fn string_array(out: &mut String, name: &str, len: &str, items: &[String]) {
    let items: Vec<String> = items.iter().map(|s| c_string(s)).collect();
    let _ = writeln!(
        out,
        "static const char *const {name}[{len}] = {{{}}};",
        items.join(", ")
    );
}

/// The C header of a model: sizes, names, nominal values and one prototype per function with its
/// operation counts. Byte-deterministic: every name enters through [`c_string`], every number in
/// its shortest round-trip form.
pub fn header(d: &Derived, spec_name: &str, provenance: &super::Provenance) -> String {
    let upper = spec_name.to_ascii_uppercase();
    let (n, p, s) = (d.n(), d.p(), d.symbol_names.len());
    let mut h = String::new();
    h.push_str(
        "/* @generated by dynreg-codegen. Do not edit: regenerate with `dynreg generate \
         --c-header`. */\n",
    );
    let _ = writeln!(
        h,
        "/* spec: {} */",
        c_string(&provenance.spec).replace("*/", "*\\/")
    );
    let _ = writeln!(
        h,
        "/* content hash (FNV-1a 64 of spec and URDF): {:016x} */",
        provenance.content_hash
    );
    let _ = write!(
        h,
        "#ifndef DYNREG_{upper}_H\n#define DYNREG_{upper}_H\n\n\
         /*\n * The C ABI of the generated model {spec_name:?}. Every matrix is column-major:\n \
         * entry (i, j) of an R x C output is out[i + R * j]. Every pointer must point to an\n \
         * aligned array of the stated length; a null pointer is refused with\n \
         * DYNREG_NULL_POINTER and nothing is written. No function allocates or panics.\n \
         * Joint order is the model's (depth-first, as {upper}_JOINT_NAMES lists it).\n */\n\n\
         #ifdef __cplusplus\nextern \"C\" {{\n#endif\n\n"
    );
    h.push_str(
        "/* Status codes shared by every generated model (the same values in dynreg.h). */\n\
         #define DYNREG_OK 0\n#define DYNREG_NULL_POINTER 1\n\n",
    );
    let _ = writeln!(h, "#define {upper}_DOF {n}");
    let _ = writeln!(h, "#define {upper}_NUM_PARAMS {p}");
    let _ = writeln!(h, "#define {upper}_NUM_SYMBOLS {s}");
    h.push('\n');
    string_array(
        &mut h,
        &format!("{upper}_JOINT_NAMES"),
        &format!("{upper}_DOF"),
        &d.joint_names,
    );
    string_array(
        &mut h,
        &format!("{upper}_PARAM_NAMES"),
        &format!("{upper}_NUM_PARAMS"),
        &d.param_names,
    );
    if s > 0 {
        string_array(
            &mut h,
            &format!("{upper}_SYMBOL_NAMES"),
            &format!("{upper}_NUM_SYMBOLS"),
            &d.symbol_names,
        );
    }
    let doubles = |v: &[f64]| {
        v.iter()
            .map(|&x| c_double(x))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        h,
        "/* The nominal lambda (the URDF's values). */\n\
         static const double {upper}_NOMINAL[{upper}_NUM_PARAMS] = {{{}}};",
        doubles(&d.nominal)
    );
    let _ = writeln!(
        h,
        "/* Gravity in the base frame (m/s^2). */\n\
         static const double {upper}_GRAVITY[3] = {{{}}};\n",
        doubles(&d.gravity)
    );
    for sig in SIGNATURES {
        let (Some((rows, cols)), Some(f)) = (out_shape(d, sig), d.function(sig.id)) else {
            continue;
        };
        let count = d.graph.op_count(&f.outputs);
        let fused = super::print::Body::new(&d.graph, &f.outputs, false).fused();
        let (what, _) = describe(sig.id);
        let _ = writeln!(
            h,
            "/* {what}: out is {rows} x {cols}{}.\n   {} mul, {} add, {} neg, {fused} multiply-add. */",
            if cols > 1 { ", column-major" } else { "" },
            count.mul,
            count.add,
            count.neg
        );
        let mut params: Vec<String> = sig
            .args
            .iter()
            .map(|&a| {
                let len = arg_len(d, a);
                let size = match a {
                    Arg::Lambda => format!("{upper}_NUM_PARAMS"),
                    Arg::Symbols => format!("{upper}_NUM_SYMBOLS"),
                    _ => format!("{upper}_DOF"),
                };
                if len == 0 {
                    format!("const double *{}", a.name())
                } else {
                    format!("const double {}[{size}]", a.name())
                }
            })
            .collect();
        params.push(format!("double out[{}]", rows * cols));
        let _ = writeln!(
            h,
            "int {spec_name}_{}({});\n",
            sig.id.name(),
            params.join(", ")
        );
    }
    let _ = write!(
        h,
        "#ifdef __cplusplus\n}}\n#endif\n\n#endif /* DYNREG_{upper}_H */\n"
    );
    h
}

#[cfg(test)]
mod tests {
    use super::c_string;

    #[test]
    fn c_strings_escape_quotes_backslashes_trigraphs_and_bytes() {
        assert_eq!(c_string("joint1"), "\"joint1\"");
        assert_eq!(c_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
        assert_eq!(c_string("??="), "\"\\?\\?=\"");
        assert_eq!(c_string("x\ny"), "\"x\\012y\"");
        // Octal escapes stop after three digits, so a following digit stays itself.
        assert_eq!(c_string("λ1"), "\"\\316\\2731\"");
    }
}
