//! Rust emission: each function's DAG walked once in topological order, shared nodes bound to
//! `let`s, then the file assembled with quote, parsed with syn and formatted with prettyplease.
//!
//! Names from the URDF and the spec reach the output only as string literals escaped by
//! `proc_macro2::Literal` or as identifiers rebuilt from `[a-z0-9_]`, never as raw text.
//!
//! Inputs are unpacked only where read (an unused half of `sincos` binds `_`), so the output
//! compiles without warnings. Each function's operation count ([`op_counts`]) goes into the
//! header and its doc; with [`EmitOptions::f32`] every function is repeated in single precision.

mod base;
mod print;

use crate::derive::{Derived, Function};
use crate::expr::{OpCount, Var};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// What the header names: the inputs as given and their content hash.
pub struct Provenance {
    /// The spec path as given to the generator.
    pub spec: String,
    /// The URDF path as written in the spec (relative to it).
    pub urdf: String,
    /// Hash of the spec and URDF contents.
    pub content_hash: u64,
}

/// 64-bit FNV-1a, for the header's content hash (stable across platforms and releases).
pub fn fnv1a(chunks: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for chunk in chunks {
        for &b in *chunk {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        // Separate the chunks so that moving bytes between them changes the hash.
        h ^= 0xff;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Arg {
    Q,
    Qd,
    /// q̈ or u, by name.
    U(&'static str),
    QdR,
    QddR,
    Lambda,
    Symbols,
}

impl Arg {
    fn name(self) -> &'static str {
        match self {
            Arg::Q => "q",
            Arg::Qd => "qd",
            Arg::U(name) => name,
            Arg::QdR => "qd_r",
            Arg::QddR => "qdd_r",
            Arg::Lambda => "lambda",
            Arg::Symbols => "symbols",
        }
    }
}

enum Ret {
    Vector(usize),
    Matrix(usize, usize),
    Pose,
}

struct Signature {
    name: &'static str,
    args: &'static [Arg],
    doc: &'static str,
}

const SIGNATURES: &[Signature] = &[
    Signature {
        name: "inverse_dynamics",
        args: &[Arg::Q, Arg::Qd, Arg::U("qdd"), Arg::Lambda],
        doc: "",
    },
    Signature {
        name: "mass_matrix",
        args: &[Arg::Q, Arg::Lambda],
        doc: "",
    },
    Signature {
        name: "coriolis",
        args: &[Arg::Q, Arg::Qd, Arg::Lambda],
        doc: "",
    },
    Signature {
        name: "coriolis_matrix",
        args: &[Arg::Q, Arg::Qd, Arg::Lambda],
        doc: "",
    },
    Signature {
        name: "gravity",
        args: &[Arg::Q, Arg::Lambda],
        doc: "",
    },
    Signature {
        name: "friction",
        args: &[Arg::Qd, Arg::Lambda],
        doc: "Joint friction F(q̇; λ) = viscous·q̇ + coulomb·sign(q̇), sign(0) = 0 (part of `coriolis`).",
    },
    Signature {
        name: "regressor_mass",
        args: &[Arg::Q, Arg::U("u")],
        doc: "",
    },
    Signature {
        name: "regressor_coriolis",
        args: &[Arg::Q, Arg::Qd],
        doc: "",
    },
    Signature {
        name: "regressor_gravity",
        args: &[Arg::Q],
        doc: "",
    },
    Signature {
        name: "regressor",
        args: &[Arg::Q, Arg::Qd, Arg::U("u")],
        doc: "",
    },
    Signature {
        name: "known",
        args: &[Arg::Q, Arg::Qd, Arg::U("u")],
        doc: "",
    },
    Signature {
        name: "regressor_slotine_li",
        args: &[Arg::Q, Arg::Qd, Arg::QdR, Arg::QddR],
        doc: "",
    },
    Signature {
        name: "known_slotine_li",
        args: &[Arg::Q, Arg::Qd, Arg::QdR, Arg::QddR],
        doc: "",
    },
    Signature {
        name: "tip_pose",
        args: &[Arg::Q],
        doc: "",
    },
    Signature {
        name: "tip_jacobian",
        args: &[Arg::Q],
        doc: "",
    },
    Signature {
        name: "tip_jacobian_dot_qd",
        args: &[Arg::Q, Arg::Qd],
        doc: "",
    },
    Signature {
        name: "lambda_from_symbols",
        args: &[Arg::Symbols],
        doc: "",
    },
];

fn arg_of(var: Var, sig: &Signature) -> Option<(Arg, u16)> {
    let (arg, i) = match var {
        Var::Sin(i) | Var::Cos(i) | Var::Q(i) => (Arg::Q, i),
        Var::Qd(i) | Var::SignQd(i) => (Arg::Qd, i),
        Var::U(i) => (*sig.args.iter().find(|a| matches!(a, Arg::U(_)))?, i),
        Var::QdR(i) => (Arg::QdR, i),
        Var::QddR(i) => (Arg::QddR, i),
        Var::Lambda(i) => (Arg::Lambda, i),
        Var::Symbol(i) => (Arg::Symbols, i),
    };
    sig.args.contains(&arg).then_some((arg, i))
}

fn ret_of(f: &Function) -> Ret {
    match f.name {
        "tip_pose" => Ret::Pose,
        _ if f.cols == 1 => Ret::Vector(f.rows),
        _ => Ret::Matrix(f.rows, f.cols),
    }
}

/// The scalar type of a generated function.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Precision {
    F64,
    /// Single precision, for microcontrollers: `NAME_f32` inherent functions.
    F32,
}

impl Precision {
    /// Vector type of `n` entries, as tokens and as text (for constructor paths).
    fn vector(self, n: usize) -> (TokenStream, String) {
        match self {
            Precision::F64 => (
                quote!(::dynreg::Vector<#n>),
                format!("::dynreg::Vector::<{n}>"),
            ),
            Precision::F32 => (
                quote!(::dynreg::nalgebra::SVector<f32, #n>),
                format!("::dynreg::nalgebra::SVector::<f32, {n}>"),
            ),
        }
    }

    fn matrix(self, r: usize, c: usize) -> (TokenStream, String) {
        match self {
            Precision::F64 => (
                quote!(::dynreg::Matrix<#r, #c>),
                format!("::dynreg::Matrix::<{r}, {c}>"),
            ),
            Precision::F32 => (
                quote!(::dynreg::nalgebra::SMatrix<f32, #r, #c>),
                format!("::dynreg::nalgebra::SMatrix::<f32, {r}, {c}>"),
            ),
        }
    }

    fn scalar(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

fn ret_type(ret: &Ret, precision: Precision) -> TokenStream {
    match ret {
        Ret::Vector(n) => precision.vector(*n).0,
        Ret::Matrix(r, c) => precision.matrix(*r, *c).0,
        Ret::Pose => match precision {
            Precision::F64 => quote!(::dynreg::nalgebra::Isometry3<f64>),
            Precision::F32 => quote!(::dynreg::nalgebra::Isometry3<f32>),
        },
    }
}

struct Emitted {
    tokens: TokenStream,
    count: OpCount,
    /// Multiply–add pairs printed as one `mul_add`.
    fused: usize,
}

fn emit_function(
    d: &Derived,
    f: &Function,
    sig: &Signature,
    public: bool,
    precision: Precision,
) -> Result<Emitted, String> {
    let count = d.graph.op_count(&f.outputs);
    let body = print::Body::new(&d.graph, &f.outputs, precision == Precision::F32);
    let sincos_fn = match precision {
        Precision::F64 => "sincos",
        Precision::F32 => "sincosf",
    };
    // Which inputs are read, to unpack only those (unused bindings would warn).
    let mut used: Vec<Var> = body.vars().to_vec();
    used.sort();
    let mut code = String::new();
    if body.fused() > 0 {
        let name = match precision {
            Precision::F64 => "mul_add",
            Precision::F32 => "mul_addf",
        };
        code.push_str(&format!("use ::dynreg::math::{name};\n"));
    }
    let mut params = Vec::new();
    for &arg in sig.args {
        let size = if arg == Arg::Lambda {
            d.p()
        } else if arg == Arg::Symbols {
            d.symbol_names.len()
        } else {
            d.n()
        };
        let mut element_used = vec![false; size];
        let mut sincos = Vec::new();
        for &v in &used {
            if let Some((a, i)) = arg_of(v, sig)
                && a == arg
            {
                element_used[usize::from(i)] = true;
                if matches!(v, Var::Sin(_) | Var::Cos(_)) && !sincos.contains(&i) {
                    sincos.push(i);
                }
            }
        }
        let name = arg.name();
        let any = element_used.iter().any(|&u| u);
        let param_name = if any {
            name.to_string()
        } else {
            format!("_{name}")
        };
        params.push((param_name, size));
        if !any {
            continue;
        }
        let prefix = print::var_prefix(arg_prefix(arg));
        let pattern: Vec<String> = element_used
            .iter()
            .enumerate()
            .map(|(i, &u)| {
                if u {
                    format!("{prefix}{i}")
                } else {
                    "_".to_string()
                }
            })
            .collect();
        code.push_str(&format!(
            "let [[{}]] = {name}.data.0;\n",
            pattern.join(", ")
        ));
        // Bind only the halves that are read, so that no binding is unused.
        let pairs: Vec<String> = sincos
            .iter()
            .map(|&i| {
                let sin = used.contains(&Var::Sin(i)).then(|| format!("s_{i}"));
                let cos = used.contains(&Var::Cos(i)).then(|| format!("c_{i}"));
                format!(
                    "({}, {})",
                    sin.unwrap_or_else(|| "_".to_string()),
                    cos.unwrap_or_else(|| "_".to_string())
                )
            })
            .collect();
        let angles: Vec<String> = sincos.iter().map(|i| format!("q_{i}")).collect();
        match pairs.len() {
            0 => {}
            1 => code.push_str(&format!(
                "let {} = ::dynreg::math::{sincos_fn}({});\n",
                pairs[0], angles[0]
            )),
            // All angles in one call: one range check, and the kernel can run in SIMD lanes.
            _ => code.push_str(&format!(
                "let [{}] = ::dynreg::math::{sincos_fn}_array([{}]);\n",
                pairs.join(", "),
                angles.join(", ")
            )),
        }
        if arg == Arg::Qd {
            for &v in &used {
                if let Var::SignQd(i) = v {
                    code.push_str(&format!("let sg_{i} = if qd_{i} > 0.0 {{ 1.0 }} else if qd_{i} < 0.0 {{ -1.0 }} else {{ 0.0 }};\n"));
                }
            }
        }
    }
    // The unpacking above binds q_i only where q_i itself or sin/cos q_i is read.
    code.push_str(&body.statements());
    let outputs: Vec<String> = f.outputs.iter().map(|&o| body.output(o)).collect();
    let ret = ret_of(f);
    match ret {
        Ret::Vector(n) => code.push_str(&format!(
            "{}::from_array_storage(::dynreg::nalgebra::ArrayStorage([[{}]]))",
            precision.vector(n).1,
            outputs.join(", ")
        )),
        Ret::Matrix(r, c) => {
            let cols: Vec<String> = (0..c)
                .map(|j| format!("[{}]", outputs[j * r..(j + 1) * r].join(", ")))
                .collect();
            code.push_str(&format!(
                "{}::from_array_storage(::dynreg::nalgebra::ArrayStorage([{}]))",
                precision.matrix(r, c).1,
                cols.join(", ")
            ));
        }
        Ret::Pose => {
            // outputs: rotation column-major (9), then translation (3).
            let m = |row: usize, col: usize| outputs[col * 3 + row].clone();
            code.push_str(&format!(
                "let rotation = ::dynreg::nalgebra::Rotation3::<{}>::from_matrix_unchecked(::dynreg::nalgebra::Matrix3::new({}, {}, {}, {}, {}, {}, {}, {}, {}));\n\
                 ::dynreg::nalgebra::Isometry3::from_parts(::dynreg::nalgebra::Translation3::new({}, {}, {}), \
                 ::dynreg::nalgebra::UnitQuaternion::from_rotation_matrix(&rotation))",
                precision.scalar(),
                m(0, 0),
                m(0, 1),
                m(0, 2),
                m(1, 0),
                m(1, 1),
                m(1, 2),
                m(2, 0),
                m(2, 1),
                m(2, 2),
                outputs[9],
                outputs[10],
                outputs[11]
            ));
        }
    }
    let body_tokens: TokenStream = format!("{{\n{code}\n}}")
        .parse()
        .map_err(|e| format!("generated body of {} does not lex: {e}", f.name))?;
    let fn_name = match precision {
        Precision::F64 => format_ident!("{}", f.name),
        Precision::F32 => format_ident!("{}_f32", f.name),
    };
    let ret_ty = ret_type(&ret, precision);
    let params_tokens: Vec<TokenStream> = params
        .iter()
        .map(|(name, size)| {
            let ident = format_ident!("{}", name);
            let ty = precision.vector(*size).0;
            quote!(#ident: &#ty)
        })
        .collect();
    let fused = body.fused();
    let counts = format!(
        "Cost: {} multiplications, {} additions, {} negations; {fused} multiply–add pairs \
         through `mul_add` (fused where the target has FMA).",
        count.mul, count.add, count.neg
    );
    let doc = match (precision, sig.doc.is_empty()) {
        (Precision::F32, _) => {
            let what = format!(
                "`{}` in single precision (trigonometry through `sincosf`), for targets \
                 without fast f64.",
                f.name
            );
            quote!(#[doc = #what] #[doc = ""] #[doc = #counts])
        }
        (Precision::F64, true) => quote!(#[doc = #counts]),
        (Precision::F64, false) => {
            let d = sig.doc;
            quote!(#[doc = #d] #[doc = ""] #[doc = #counts])
        }
    };
    let vis = if public { quote!(pub) } else { quote!() };
    let tokens = quote! {
        #doc
        #[inline]
        #vis fn #fn_name(&self, #(#params_tokens),*) -> #ret_ty #body_tokens
    };
    Ok(Emitted {
        tokens,
        count,
        fused,
    })
}

fn arg_prefix(arg: Arg) -> &'static str {
    match arg {
        Arg::Q => "q",
        Arg::Qd => "qd",
        Arg::U(_) => "u",
        Arg::QdR => "qdr",
        Arg::QddR => "qddr",
        Arg::Lambda => "l",
        Arg::Symbols => "sym",
    }
}

fn f64_literal(v: f64) -> TokenStream {
    let text = print::float(v);
    text.parse().unwrap_or_else(|_| quote!(0.0))
}

/// What to emit beyond the `Manipulator` implementation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EmitOptions {
    /// Also emit every function in single precision, as inherent `NAME_f32` functions on the
    /// model type (for microcontrollers without a fast f64 unit). On by default: it adds about
    /// half again to the file and its compile time, and unused functions cost nothing at run time.
    pub f32: bool,
}

impl Default for EmitOptions {
    fn default() -> Self {
        Self { f32: true }
    }
}

/// Operation counts of every generated function, in emission order (what the header prints).
pub fn op_counts(d: &Derived) -> Vec<(&'static str, OpCount)> {
    SIGNATURES
        .iter()
        .filter_map(|sig| {
            d.function(sig.name)
                .map(|f| (sig.name, d.graph.op_count(&f.outputs)))
        })
        .collect()
}

/// The whole generated file, with the default [`EmitOptions`].
pub fn emit(
    d: &Derived,
    spec_name: &str,
    type_name: &str,
    provenance: &Provenance,
) -> Result<String, String> {
    emit_with(d, spec_name, type_name, provenance, EmitOptions::default())
}

/// The whole generated file.
pub fn emit_with(
    d: &Derived,
    spec_name: &str,
    type_name: &str,
    provenance: &Provenance,
    options: EmitOptions,
) -> Result<String, String> {
    let n = d.n();
    let p = d.p();
    let s = d.symbol_names.len();
    let ty = format_ident!("{}", type_name);
    let name_lit = Literal::string(spec_name);
    let joint_lits: Vec<Literal> = d.joint_names.iter().map(|x| Literal::string(x)).collect();
    let param_lits: Vec<Literal> = d.param_names.iter().map(|x| Literal::string(x)).collect();
    let symbol_lits: Vec<Literal> = d.symbol_names.iter().map(|x| Literal::string(x)).collect();
    let nominal: Vec<TokenStream> = d.nominal.iter().map(|&v| f64_literal(v)).collect();
    let symbol_nominal: Vec<TokenStream> =
        d.symbol_nominal.iter().map(|&v| f64_literal(v)).collect();
    let gravity: Vec<TokenStream> = d.gravity.iter().map(|&v| f64_literal(v)).collect();

    let mut trait_fns = Vec::new();
    let mut inherent_fns = Vec::new();
    let mut symbol_fns = Vec::new();
    let mut single_fns = Vec::new();
    let mut counts = Vec::new();
    for sig in SIGNATURES {
        let f = d
            .function(sig.name)
            .ok_or_else(|| format!("internal: function {} was not derived", sig.name))?;
        let public = sig.name == "friction";
        let e = emit_function(d, f, sig, public, Precision::F64)?;
        counts.push((sig.name, e.count, e.fused));
        if options.f32 && sig.name != "lambda_from_symbols" {
            single_fns.push(emit_function(d, f, sig, true, Precision::F32)?.tokens);
        }
        match sig.name {
            "friction" => inherent_fns.push(e.tokens),
            "lambda_from_symbols" => symbol_fns.push(e.tokens),
            _ => trait_fns.push(e.tokens),
        }
    }
    let struct_doc = format!(
        "The generated model of robot {spec_name:?}: {n} joints, {p} {}parameters λ ({}), {s} physical symbols.",
        if d.base.is_some() { "base " } else { "" },
        if d.direct {
            "inverse dynamics by Newton–Euler on λ"
        } else {
            "λ-evaluated functions contract the regressor with λ"
        }
    );
    let base_items = d.base.as_ref().map(base::items);
    let file = quote! {
        #[doc = #struct_doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #ty;

        #[allow(clippy::approx_constant, clippy::unreadable_literal, clippy::too_many_lines, clippy::many_single_char_names, clippy::similar_names)]
        impl #ty {
            /// Number of degrees of freedom N.
            pub const DOF: usize = #n;
            /// Number of parameters P (entries of λ).
            pub const NUM_PARAMS: usize = #p;
            /// Number of physical symbols S.
            pub const NUM_SYMBOLS: usize = #s;
            /// Gravity in the base frame (m/s²).
            pub const GRAVITY: [f64; 3] = [#(#gravity),*];
            #base_items
            #(#inherent_fns)*
            #(#single_fns)*
        }

        #[allow(clippy::approx_constant, clippy::unreadable_literal, clippy::too_many_lines, clippy::many_single_char_names, clippy::similar_names)]
        impl ::dynreg::Manipulator<#n, #p> for #ty {
            const NAME: &'static str = #name_lit;
            const JOINT_NAMES: [&'static str; #n] = [#(#joint_lits),*];
            const PARAM_NAMES: [&'static str; #p] = [#(#param_lits),*];
            const NOMINAL: [f64; #p] = [#(#nominal),*];
            #(#trait_fns)*
        }

        #[allow(clippy::approx_constant, clippy::unreadable_literal)]
        impl ::dynreg::PhysicalParameters<#s, #p> for #ty {
            const SYMBOL_NAMES: [&'static str; #s] = [#(#symbol_lits),*];
            const SYMBOL_NOMINAL: [f64; #s] = [#(#symbol_nominal),*];
            #(#symbol_fns)*
        }
    };
    let parsed: syn::File =
        syn::parse2(file).map_err(|e| format!("internal: generated code does not parse: {e}"))?;
    let formatted = prettyplease::unparse(&parsed);
    let mut header = String::new();
    header.push_str(
        "// @generated by dynreg-codegen. Do not edit: regenerate with `dynreg generate`.\n",
    );
    header.push_str(&format!("// spec: {:?}\n", provenance.spec));
    header.push_str(&format!(
        "// urdf: {:?} (relative to the spec)\n",
        provenance.urdf
    ));
    header.push_str(&format!(
        "// content hash (FNV-1a 64 of spec and URDF): {:016x}\n",
        provenance.content_hash
    ));
    header.push_str(&format!(
        "// N = {n} joints, P = {p} parameters, S = {s} symbols\n"
    ));
    if let Some(bp) = &d.base {
        header.push_str(&base::header(bp));
    }
    header.push_str(
        "// operations per call (multiplications / additions / negations / multiply-adds):\n",
    );
    for (name, c, fused) in &counts {
        header.push_str(&format!(
            "//   {name:<22} {:>6} / {:>6} / {:>5} / {fused:>5}\n",
            c.mul, c.add, c.neg
        ));
    }
    header.push('\n');
    Ok(header + &formatted)
}
