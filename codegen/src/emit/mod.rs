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
pub mod c_abi;
mod print;

use crate::derive::{Derived, Function, FunctionId};
use crate::expr::{OpCount, Var};
use dynreg::{Axis, InertiaEntry, ParamKind};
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
    /// q̇, or a floating model's v, by name.
    Qd(&'static str),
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
            Arg::Qd(name) | Arg::U(name) => name,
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
    id: FunctionId,
    args: &'static [Arg],
    doc: &'static str,
}

impl Signature {
    /// The function's name in the generated code: the id's, except where the floating trait
    /// names it after its inputs (`tip_jacobian_dot_v`).
    fn name(&self, floating: bool) -> &'static str {
        match self.id {
            FunctionId::TipJacobianDotQd if floating => "tip_jacobian_dot_v",
            id => id.name(),
        }
    }
}

const SIGNATURES: &[Signature] = &[
    Signature {
        id: FunctionId::InverseDynamics,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::U("qdd"), Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::MassMatrix,
        args: &[Arg::Q, Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::CoriolisAndFriction,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::CoriolisMatrix,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::Gravity,
        args: &[Arg::Q, Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::Friction,
        args: &[Arg::Qd("qd"), Arg::Lambda],
        doc: "Joint friction F(q̇; λ) = viscous·q̇ + coulomb·sign(q̇), sign(0) = 0 (part of `coriolis_and_friction`).",
    },
    Signature {
        id: FunctionId::RegressorMassTimes,
        args: &[Arg::Q, Arg::U("u")],
        doc: "",
    },
    Signature {
        id: FunctionId::RegressorCoriolisAndFriction,
        args: &[Arg::Q, Arg::Qd("qd")],
        doc: "",
    },
    Signature {
        id: FunctionId::RegressorGravity,
        args: &[Arg::Q],
        doc: "",
    },
    Signature {
        id: FunctionId::Regressor,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::U("u")],
        doc: "",
    },
    Signature {
        id: FunctionId::Known,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::U("u")],
        doc: "",
    },
    Signature {
        id: FunctionId::RegressorSlotineLi,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::QdR, Arg::QddR],
        doc: "",
    },
    Signature {
        id: FunctionId::KnownSlotineLi,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::QdR, Arg::QddR],
        doc: "",
    },
    Signature {
        id: FunctionId::InverseDynamicsDq,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::U("qdd"), Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::InverseDynamicsDqd,
        args: &[Arg::Q, Arg::Qd("qd"), Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::GravityDq,
        args: &[Arg::Q, Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::TipPose,
        args: &[Arg::Q],
        doc: "",
    },
    Signature {
        id: FunctionId::TipJacobian,
        args: &[Arg::Q],
        doc: "",
    },
    Signature {
        id: FunctionId::TipJacobianDotQd,
        args: &[Arg::Q, Arg::Qd("qd")],
        doc: "",
    },
    Signature {
        id: FunctionId::LambdaFromSymbols,
        args: &[Arg::Symbols],
        doc: "",
    },
];

/// The functions of a floating-base model (`dynreg::FloatingBase`): q of length NQ, the
/// velocity `v` and acceleration `vd` of length NV.
const FLOATING_SIGNATURES: &[Signature] = &[
    Signature {
        id: FunctionId::InverseDynamics,
        args: &[Arg::Q, Arg::Qd("v"), Arg::U("vd"), Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::MassMatrix,
        args: &[Arg::Q, Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::CoriolisAndFriction,
        args: &[Arg::Q, Arg::Qd("v"), Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::Gravity,
        args: &[Arg::Q, Arg::Lambda],
        doc: "",
    },
    Signature {
        id: FunctionId::Regressor,
        args: &[Arg::Q, Arg::Qd("v"), Arg::U("vd")],
        doc: "",
    },
    Signature {
        id: FunctionId::Known,
        args: &[Arg::Q, Arg::Qd("v"), Arg::U("vd")],
        doc: "",
    },
    Signature {
        id: FunctionId::TipPose,
        args: &[Arg::Q],
        doc: "",
    },
    Signature {
        id: FunctionId::TipJacobian,
        args: &[Arg::Q],
        doc: "",
    },
    Signature {
        id: FunctionId::TipJacobianDotQd,
        args: &[Arg::Q, Arg::Qd("v")],
        doc: "",
    },
    Signature {
        id: FunctionId::LambdaFromSymbols,
        args: &[Arg::Symbols],
        doc: "",
    },
];

/// The signature table of a model: the fixed-base functions or the floating-base ones.
fn signatures(d: &Derived) -> &'static [Signature] {
    if d.floating() {
        FLOATING_SIGNATURES
    } else {
        SIGNATURES
    }
}

fn arg_of(var: Var, sig: &Signature) -> Option<(Arg, u16)> {
    let (arg, i) = match var {
        Var::Sin(i) | Var::Cos(i) | Var::Q(i) => (Arg::Q, i),
        Var::Qd(i) | Var::SignQd(i) => (*sig.args.iter().find(|a| matches!(a, Arg::Qd(_)))?, i),
        Var::U(i) => (*sig.args.iter().find(|a| matches!(a, Arg::U(_)))?, i),
        Var::QdR(i) | Var::SignQdR(i) => (Arg::QdR, i),
        Var::QddR(i) => (Arg::QddR, i),
        Var::Lambda(i) => (Arg::Lambda, i),
        Var::Symbol(i) => (Arg::Symbols, i),
    };
    sig.args.contains(&arg).then_some((arg, i))
}

fn ret_of(f: &Function) -> Ret {
    match f.id {
        FunctionId::TipPose => Ret::Pose,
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
    /// Vector type of `n` entries.
    fn vector(self, n: usize) -> TokenStream {
        let n = size(n);
        match self {
            Precision::F64 => quote!(::dynreg::Vector<#n>),
            Precision::F32 => quote!(::dynreg::nalgebra::SVector<f32, #n>),
        }
    }

    fn matrix(self, r: usize, c: usize) -> TokenStream {
        let (r, c) = (size(r), size(c));
        match self {
            Precision::F64 => quote!(::dynreg::Matrix<#r, #c>),
            Precision::F32 => quote!(::dynreg::nalgebra::SMatrix<f32, #r, #c>),
        }
    }

    fn scalar(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

/// A size as generated code writes it: `2`, not `2usize`.
fn size(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

fn ret_type(ret: &Ret, precision: Precision) -> TokenStream {
    match ret {
        Ret::Vector(n) => precision.vector(*n),
        Ret::Matrix(r, c) => precision.matrix(*r, *c),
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
        let size = match arg {
            Arg::Lambda => d.p(),
            Arg::Symbols => d.symbol_names.len(),
            Arg::Q => d.nq(),
            Arg::Qd(_) | Arg::U(_) => d.nv(),
            Arg::QdR | Arg::QddR => d.n(),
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
        if matches!(arg, Arg::Qd(_)) {
            for &v in &used {
                if let Var::SignQd(i) = v {
                    code.push_str(&format!("let sg_{i} = if qd_{i} > 0.0 {{ 1.0 }} else if qd_{i} < 0.0 {{ -1.0 }} else {{ 0.0 }};\n"));
                }
            }
        }
        if arg == Arg::QdR {
            for &v in &used {
                if let Var::SignQdR(i) = v {
                    code.push_str(&format!("let sgr_{i} = if qdr_{i} > 0.0 {{ 1.0 }} else if qdr_{i} < 0.0 {{ -1.0 }} else {{ 0.0 }};\n"));
                }
            }
        }
    }
    // The unpacking above binds q_i only where q_i itself or sin/cos q_i is read.
    code.push_str(&body.statements());
    let outputs: Vec<String> = f.outputs.iter().map(|&o| body.output(o)).collect();
    let ret = ret_of(f);
    match ret {
        Ret::Vector(_) => code.push_str(&format!(
            "::dynreg::math::columns([[{}]])",
            outputs.join(", ")
        )),
        Ret::Matrix(r, c) => {
            let cols: Vec<String> = (0..c)
                .map(|j| format!("[{}]", outputs[j * r..(j + 1) * r].join(", ")))
                .collect();
            code.push_str(&format!("::dynreg::math::columns([{}])", cols.join(", ")));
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
        .map_err(|e| format!("generated body of {} does not lex: {e}", f.id.name()))?;
    let fn_name = match precision {
        Precision::F64 => format_ident!("{}", sig.name(d.floating())),
        Precision::F32 => format_ident!("{}_f32", sig.name(d.floating())),
    };
    let ret_ty = ret_type(&ret, precision);
    let params_tokens: Vec<TokenStream> = params
        .iter()
        .map(|(name, size)| {
            let ident = format_ident!("{}", name);
            let ty = precision.vector(*size);
            quote!(#ident: &#ty)
        })
        .collect();
    let fused = body.fused();
    let counts = format!(
        " Cost: {} multiplications, {} additions, {} negations; {fused} multiply–add pairs \
         through `mul_add` (fused where the target has FMA).",
        count.mul, count.add, count.neg
    );
    let doc = match (precision, sig.doc.is_empty()) {
        (Precision::F32, _) => {
            let what = format!(
                " `{}` in single precision (trigonometry through `sincosf`), for targets \
                 without fast f64.",
                sig.name(d.floating())
            );
            quote!(#[doc = #what] #[doc = ""] #[doc = #counts])
        }
        (Precision::F64, true) => quote!(#[doc = #counts]),
        (Precision::F64, false) => {
            let d = format!(" {}", sig.doc);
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
        Arg::Qd(_) => "qd",
        Arg::U(_) => "u",
        Arg::QdR => "qdr",
        Arg::QddR => "qddr",
        Arg::Lambda => "l",
        Arg::Symbols => "sym",
    }
}

/// `…` for a kind, every path spelled out (the file may be included
/// anywhere).
fn kind_tokens(kind: ParamKind) -> TokenStream {
    let axis = |a: Axis| match a {
        Axis::X => quote!(X),
        Axis::Y => quote!(Y),
        Axis::Z => quote!(Z),
    };
    let entry = |e: InertiaEntry| {
        let ident = format_ident!("{}", format!("{e:?}"));
        quote!(#ident)
    };
    let index = Literal::u16_unsuffixed;
    match kind {
        ParamKind::Mass { body } => {
            let b = index(body);
            quote!(Mass { body: #b })
        }
        ParamKind::FirstMoment { body, axis: a } => {
            let (b, a) = (index(body), axis(a));
            quote!(FirstMoment { body: #b, axis: #a })
        }
        ParamKind::Inertia { body, entry: e } => {
            let (b, e) = (index(body), entry(e));
            quote!(Inertia { body: #b, entry: #e })
        }
        ParamKind::ComPosition { body, axis: a } => {
            let (b, a) = (index(body), axis(a));
            quote!(ComPosition { body: #b, axis: #a })
        }
        ParamKind::ComInertia { body, entry: e } => {
            let (b, e) = (index(body), entry(e));
            quote!(ComInertia { body: #b, entry: #e })
        }
        ParamKind::Viscous { joint } => {
            let j = index(joint);
            quote!(Viscous { joint: #j })
        }
        ParamKind::Coulomb { joint } => {
            let j = index(joint);
            quote!(Coulomb { joint: #j })
        }
        ParamKind::Armature { joint } => {
            let j = index(joint);
            quote!(Armature { joint: #j })
        }
        ParamKind::Origin { axis: a } => {
            let a = axis(a);
            quote!(Origin { axis: #a })
        }
        ParamKind::Symbol => quote!(Symbol),
        ParamKind::Product => quote!(Product),
        ParamKind::Combination => quote!(Combination),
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
    /// Also emit the C ABI (module `c_abi`, `#[no_mangle] extern "C"` functions named
    /// `NAME_FUNCTION`); its header is [`c_abi::header`]. Off by default. The C ABI covers the
    /// fixed-base functions only: a floating-base model asked for it is an error, unless
    /// `c_abi_fixed_base_only` (the build script's choice over a folder of robots) skips it.
    pub c_abi: bool,
    /// With `c_abi`: emit it for fixed-base models and leave floating-base ones without it.
    pub c_abi_fixed_base_only: bool,
}

impl Default for EmitOptions {
    fn default() -> Self {
        Self {
            f32: true,
            c_abi: false,
            c_abi_fixed_base_only: false,
        }
    }
}

/// A function's name in the generated code of `d` (the floating trait names J̇·v after v), as
/// the header and `dynreg inspect` print it next to [`op_counts`].
pub fn function_name(d: &Derived, id: FunctionId) -> &'static str {
    signatures(d)
        .iter()
        .find(|sig| sig.id == id)
        .map_or(id.name(), |sig| sig.name(d.floating()))
}

/// Operation counts of every generated function, in emission order (what the header prints).
pub fn op_counts(d: &Derived) -> Vec<(FunctionId, OpCount)> {
    signatures(d)
        .iter()
        .filter_map(|sig| {
            d.function(sig.id)
                .map(|f| (sig.id, d.graph.op_count(&f.outputs)))
        })
        .collect()
}

/// The whole generated file.
pub fn emit(
    d: &Derived,
    spec_name: &str,
    type_name: &str,
    provenance: &Provenance,
    options: EmitOptions,
) -> Result<String, String> {
    let (n, p, s) = (d.n(), d.p(), d.symbol_names.len());
    let (n_lit, p_lit, s_lit) = (size(n), size(p), size(s));
    let ty = format_ident!("{}", type_name);
    let name_lit = Literal::string(spec_name);
    let joint_lits: Vec<Literal> = d.joint_names.iter().map(|x| Literal::string(x)).collect();
    let param_lits: Vec<Literal> = d.param_names.iter().map(|x| Literal::string(x)).collect();
    let param_kinds: Vec<TokenStream> = d.param_kinds.iter().map(|&k| kind_tokens(k)).collect();
    // Only the enums whose variants appear: an unused glob import would warn.
    let mut kind_scopes = vec![quote!(ParamKind::*)];
    if d.param_kinds.iter().any(|k| {
        matches!(
            k,
            ParamKind::FirstMoment { .. }
                | ParamKind::ComPosition { .. }
                | ParamKind::Origin { .. }
        )
    }) {
        kind_scopes.push(quote!(Axis::*));
    }
    if d.param_kinds
        .iter()
        .any(|k| matches!(k, ParamKind::Inertia { .. } | ParamKind::ComInertia { .. }))
    {
        kind_scopes.push(quote!(InertiaEntry::*));
    }
    let symbol_lits: Vec<Literal> = d.symbol_names.iter().map(|x| Literal::string(x)).collect();
    let nominal: Vec<TokenStream> = d.nominal.iter().map(|&v| f64_literal(v)).collect();
    let symbol_nominal: Vec<TokenStream> =
        d.symbol_nominal.iter().map(|&v| f64_literal(v)).collect();
    let gravity: Vec<TokenStream> = d.gravity.iter().map(|&v| f64_literal(v)).collect();

    let mut trait_fns = Vec::new();
    let mut inherent_fns = Vec::new();
    let mut symbol_fns = Vec::new();
    let mut single_fns = Vec::new();
    let mut derivative_fns = Vec::new();
    let mut counts = Vec::new();
    for sig in signatures(d) {
        let f = d
            .function(sig.id)
            .ok_or_else(|| format!("internal: function {} was not derived", sig.id.name()))?;
        let public = sig.id == FunctionId::Friction;
        let e = emit_function(d, f, sig, public, Precision::F64)?;
        counts.push((sig.name(d.floating()), e.count, e.fused));
        if options.f32 && sig.id != FunctionId::LambdaFromSymbols {
            single_fns.push(emit_function(d, f, sig, true, Precision::F32)?.tokens);
        }
        match sig.id {
            FunctionId::Friction => inherent_fns.push(e.tokens),
            FunctionId::LambdaFromSymbols => symbol_fns.push(e.tokens),
            id if id.is_derivative() => derivative_fns.push(e.tokens),
            _ => trait_fns.push(e.tokens),
        }
    }
    let struct_doc = format!(
        " The generated model of robot {spec_name:?}: {n} joints{}, {p} {}parameters λ ({}), {s} physical symbols.",
        if d.floating() {
            " on a floating base"
        } else {
            ""
        },
        if d.base.is_some() { "base " } else { "" },
        if d.direct {
            "inverse dynamics by Newton–Euler on λ"
        } else {
            "λ-evaluated functions contract the regressor with λ"
        }
    );
    let allow = quote!(#[allow(clippy::approx_constant, clippy::unreadable_literal, clippy::too_many_lines, clippy::many_single_char_names, clippy::similar_names)]);
    let single = (!single_fns.is_empty()).then(|| {
        quote! {
            /// The functions of the model in single precision.
            #allow
            impl #ty {
                #(#single_fns)*
            }
        }
    });
    let base_items = d.base.as_ref().map(base::items);
    let c_items = if options.c_abi {
        if d.floating() {
            return Err(format!(
                "the C ABI is generated for fixed-base models only; {spec_name:?} has a floating \
                 base (base = \"floating\"): generate it without a C header"
            ));
        }
        Some(c_abi::items(d, spec_name, type_name)?)
    } else {
        None
    };
    let file = if d.floating() {
        floating_file(
            d,
            &FloatingItems {
                ty: &ty,
                name_lit: &name_lit,
                joint_lits: &joint_lits,
                param_lits: &param_lits,
                param_kinds: &param_kinds,
                kind_scopes: &kind_scopes,
                nominal: &nominal,
                symbol_lits: &symbol_lits,
                symbol_nominal: &symbol_nominal,
                gravity: &gravity,
                trait_fns: &trait_fns,
                symbol_fns: &symbol_fns,
                single: single.as_ref(),
                allow: &allow,
                struct_doc: &struct_doc,
            },
        )
    } else {
        quote! {
            #[doc = #struct_doc]
            #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
            pub struct #ty;

            #allow
            impl #ty {
                /// Number of degrees of freedom N.
                pub const DOF: usize = #n_lit;
                /// Number of parameters P (entries of λ).
                pub const NUM_PARAMS: usize = #p_lit;
                /// Number of physical symbols S.
                pub const NUM_SYMBOLS: usize = #s_lit;
                /// Gravity in the base frame (m/s²).
                pub const GRAVITY: [f64; 3] = [#(#gravity),*];
                #base_items
                #(#inherent_fns)*
            }

            #allow
            impl ::dynreg::Manipulator<#n_lit, #p_lit> for #ty {
                const NAME: &'static str = #name_lit;
                const JOINT_NAMES: [&'static str; #n_lit] = [#(#joint_lits),*];
                const PARAM_NAMES: [&'static str; #p_lit] = [#(#param_lits),*];
                const PARAM_KINDS: [::dynreg::ParamKind; #p_lit] = {
                    use ::dynreg::{#(#kind_scopes),*};
                    [#(#param_kinds),*]
                };
                const NOMINAL: [f64; #p_lit] = [#(#nominal),*];
                #(#trait_fns)*
            }

            #[allow(clippy::approx_constant, clippy::unreadable_literal, clippy::too_many_lines, clippy::many_single_char_names, clippy::similar_names)]
            impl ::dynreg::Derivatives<#n_lit, #p_lit> for #ty {
                #(#derivative_fns)*
            }

            #[allow(clippy::approx_constant, clippy::unreadable_literal)]
            impl ::dynreg::PhysicalParameters<#s_lit, #p_lit> for #ty {
                const SYMBOL_NAMES: [&'static str; #s_lit] = [#(#symbol_lits),*];
                const SYMBOL_NOMINAL: [f64; #s_lit] = [#(#symbol_nominal),*];
                #(#symbol_fns)*
            }

            #single

            #c_items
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
    if d.floating() {
        header.push_str(&format!(
            "// floating base: N = {n} joints, NQ = {} (position, quaternion, joints), NV = {} \
             (base twist, joint rates), P = {p} parameters, S = {s} symbols\n",
            d.nq(),
            d.nv()
        ));
    } else {
        header.push_str(&format!(
            "// N = {n} joints, P = {p} parameters, S = {s} symbols\n"
        ));
    }
    // Which input l_k of the λ-evaluated functions is which entry of λ.
    let mut line = "// lambda:".to_string();
    for (k, name) in d.param_names.iter().enumerate() {
        let entry = format!(" l_{k} = {name:?}{}", if k + 1 < p { "," } else { "" });
        if line.len() + entry.len() > 100 && line.len() > "// lambda:".len() {
            header.push_str(&line);
            header.push('\n');
            line = "//        ".to_string();
        }
        line.push_str(&entry);
    }
    header.push_str(&line);
    header.push('\n');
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

/// The pieces of a generated file that the floating-base layout arranges differently.
struct FloatingItems<'a> {
    ty: &'a proc_macro2::Ident,
    name_lit: &'a Literal,
    joint_lits: &'a [Literal],
    param_lits: &'a [Literal],
    param_kinds: &'a [TokenStream],
    kind_scopes: &'a [TokenStream],
    nominal: &'a [TokenStream],
    symbol_lits: &'a [Literal],
    symbol_nominal: &'a [TokenStream],
    gravity: &'a [TokenStream],
    trait_fns: &'a [TokenStream],
    symbol_fns: &'a [TokenStream],
    single: Option<&'a TokenStream>,
    allow: &'a TokenStream,
    struct_doc: &'a str,
}

/// A floating-base model: `impl dynreg::FloatingBase<NQ, NV, P>` (not `Manipulator`, which
/// assumes q̇ = v), its sizes, and `PhysicalParameters`.
fn floating_file(d: &Derived, it: &FloatingItems<'_>) -> TokenStream {
    let (n, nq, nv, p, s) = (
        size(d.n()),
        size(d.nq()),
        size(d.nv()),
        size(d.p()),
        size(d.symbol_names.len()),
    );
    let FloatingItems {
        ty,
        name_lit,
        joint_lits,
        param_lits,
        param_kinds,
        kind_scopes,
        nominal,
        symbol_lits,
        symbol_nominal,
        gravity,
        trait_fns,
        symbol_fns,
        single,
        allow,
        struct_doc,
    } = it;
    quote! {
        #[doc = #struct_doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #ty;

        #allow
        impl #ty {
            /// Number of joint degrees of freedom n (the base's six not counted).
            pub const DOF: usize = #n;
            /// Length of q: the base position (3), its unit quaternion (x, y, z, w), the joints.
            pub const NQ: usize = #nq;
            /// Length of v, v̇ and τ: the base twist in the base frame (linear, angular), the joints.
            pub const NV: usize = #nv;
            /// Number of parameters P (entries of λ).
            pub const NUM_PARAMS: usize = #p;
            /// Number of physical symbols S.
            pub const NUM_SYMBOLS: usize = #s;
            /// Gravity in the world frame (m/s²).
            pub const GRAVITY: [f64; 3] = [#(#gravity),*];
        }

        #allow
        impl ::dynreg::FloatingBase<#nq, #nv, #p> for #ty {
            const NAME: &'static str = #name_lit;
            const JOINT_NAMES: &'static [&'static str] = &[#(#joint_lits),*];
            const PARAM_NAMES: [&'static str; #p] = [#(#param_lits),*];
            const PARAM_KINDS: [::dynreg::ParamKind; #p] = {
                use ::dynreg::{#(#kind_scopes),*};
                [#(#param_kinds),*]
            };
            const NOMINAL: [f64; #p] = [#(#nominal),*];
            #(#trait_fns)*
        }

        #[allow(clippy::approx_constant, clippy::unreadable_literal)]
        impl ::dynreg::PhysicalParameters<#s, #p> for #ty {
            const SYMBOL_NAMES: [&'static str; #s] = [#(#symbol_lits),*];
            const SYMBOL_NOMINAL: [f64; #s] = [#(#symbol_nominal),*];
            #(#symbol_fns)*
        }

        #single
    }
}
