//! Every generated function as DAG outputs.

use super::SymModel;
use super::alg::{Alg, NodeAlg, PolyAlg};
use super::rnea::{self, JointTerms, State};
use crate::expr::poly::monomial_value;
use crate::expr::{Graph, Monomial, NodeId, Poly, Var, monomial_name};
use crate::model::Model;
use crate::spec::{Error, Spec};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// One generated function: `rows`×`cols` outputs, column-major.
#[derive(Clone, Debug)]
pub struct Function {
    pub name: &'static str,
    pub rows: usize,
    pub cols: usize,
    pub outputs: Vec<NodeId>,
}

/// Everything the emitter needs.
#[derive(Debug)]
pub struct Derived {
    pub graph: Graph,
    pub joint_names: Vec<String>,
    pub symbol_names: Vec<String>,
    pub symbol_nominal: Vec<f64>,
    pub lambda: Vec<Monomial>,
    pub param_names: Vec<String>,
    pub nominal: Vec<f64>,
    pub gravity: [f64; 3],
    /// Whether the λ-evaluated functions run Newton–Euler on λ directly (otherwise they contract
    /// the regressor with λ, because a joint placement depends on a symbol).
    pub direct: bool,
    pub functions: Vec<Function>,
}

impl Derived {
    pub fn function(&self, name: &str) -> Option<&Function> {
        self.functions.iter().find(|f| f.name == name)
    }

    pub fn n(&self) -> usize {
        self.joint_names.len()
    }

    pub fn p(&self) -> usize {
        self.lambda.len()
    }
}

fn vars(g: &mut Graph, n: usize, f: impl Fn(u16) -> Var) -> Vec<NodeId> {
    (0..n)
        .map(|i| g.var(f(u16::try_from(i).unwrap_or(u16::MAX))))
        .collect()
}

fn poly_vars(g: &mut Graph, n: usize, f: impl Fn(u16) -> Var) -> Vec<Poly> {
    vars(g, n, f)
        .into_iter()
        .map(|v| Poly::from_node(g, v))
        .collect()
}

fn unit(g: &mut Graph, n: usize, j: usize) -> Vec<Poly> {
    (0..n)
        .map(|i| {
            if i == j {
                let one = g.one();
                Poly::from_node(g, one)
            } else {
                Poly::zero()
            }
        })
        .collect()
}

fn unit_nodes(g: &mut Graph, n: usize, j: usize) -> Vec<NodeId> {
    (0..n)
        .map(|i| if i == j { g.one() } else { g.zero() })
        .collect()
}

/// Mirrors the upper triangle so that D is exactly symmetric. `cols[j][i]` = D(i, j).
fn symmetric<T: Clone>(cols: &[Vec<T>]) -> Vec<Vec<T>> {
    let n = cols.len();
    (0..n)
        .map(|j| {
            (0..n)
                .map(|i| {
                    if i <= j {
                        cols[j][i].clone()
                    } else {
                        cols[i][j].clone()
                    }
                })
                .collect()
        })
        .collect()
}

/// Christoffel-form C(q, q̇) from D(q): C_kj = Σᵢ ½(∂D_kj/∂qᵢ + ∂D_ki/∂q_j − ∂D_ij/∂q_k) q̇ᵢ.
/// Returned column-major: `out[j][k]` = C(k, j).
fn christoffel(g: &mut Graph, d: &[Vec<Poly>], qd: &[Poly]) -> Vec<Vec<Poly>> {
    let n = d.len();
    // dd[k][j][i] = ∂D(i, j)/∂q_k
    let mut dd: Vec<Vec<Vec<Poly>>> = Vec::with_capacity(n);
    for k in 0..n {
        let mut memo = HashMap::new();
        let dof = u16::try_from(k).unwrap_or(u16::MAX);
        let per_k = (0..n)
            .map(|j| {
                (0..n)
                    .map(|i| d[j][i].map(g, |g, c| g.diff(c, dof, &mut memo)))
                    .collect()
            })
            .collect();
        dd.push(per_k);
    }
    let half = g.constant(0.5);
    (0..n)
        .map(|j| {
            (0..n)
                .map(|k| {
                    let mut acc = Poly::zero();
                    for (i, qdi) in qd.iter().enumerate() {
                        let sym = dd[i][j][k].add(&dd[j][i][k], g);
                        let c = sym.add(&dd[k][j][i].neg(g), g).scale(half, g);
                        let term = c.mul(qdi, g);
                        acc = acc.add(&term, g);
                    }
                    acc
                })
                .collect()
        })
        .collect()
}

fn monomials(into: &mut BTreeSet<Monomial>, polys: &[Poly]) {
    for p in polys {
        for m in p.terms.keys() {
            if !m.is_empty() {
                into.insert(m.clone());
            }
        }
    }
}

/// Regressor columns of a polynomial vector: entry (i, k) is the coefficient of λₖ in polys[i].
fn regressor(g: &mut Graph, polys: &[Poly], lambda: &[Monomial]) -> Vec<NodeId> {
    let mut out = Vec::with_capacity(polys.len() * lambda.len());
    for m in lambda {
        for p in polys {
            out.push(match p.terms.get(m) {
                Some(&c) => c,
                None => g.zero(),
            });
        }
    }
    out
}

fn known(g: &mut Graph, polys: &[Poly]) -> Vec<NodeId> {
    polys.iter().map(|p| p.constant_part(g)).collect()
}

pub fn derive(model: &Model, spec: &Spec) -> Result<Derived, Error> {
    let mut g = Graph::new();
    let sm = SymModel::new(model, spec, &mut g)?;
    let n = sm.dofs.len();
    if n == 0 {
        return Err(Error::new(format!(
            "{}: the model has no moving joint",
            model.source
        )));
    }
    let nominal_symbols = spec.nominal_symbols();
    let all = JointTerms {
        friction: true,
        armature: true,
    };
    let none = JointTerms {
        friction: false,
        armature: false,
    };
    let armature_only = JointTerms {
        friction: false,
        armature: true,
    };
    let friction_only = JointTerms {
        friction: true,
        armature: false,
    };

    // Polynomial (regressor) forms.
    let qd_p = poly_vars(&mut g, n, Var::Qd);
    let u_p = poly_vars(&mut g, n, Var::U);
    let qdr_p = poly_vars(&mut g, n, Var::QdR);
    let qddr_p = poly_vars(&mut g, n, Var::QddR);
    let (tau_full, tau_mass, tau_cor, tau_grav, d_poly, sl_base, friction_poly) = {
        let mut a = PolyAlg { g: &mut g };
        let place = rnea::placements(&mut a, &sm);
        let full = rnea::rnea(
            &mut a,
            &sm,
            &place,
            &State {
                qd: Some(qd_p.clone()),
                qdd: Some(u_p.clone()),
                gravity: true,
            },
            all,
        );
        let mass = rnea::rnea(
            &mut a,
            &sm,
            &place,
            &State {
                qd: None,
                qdd: Some(u_p.clone()),
                gravity: false,
            },
            armature_only,
        );
        let cor = rnea::rnea(
            &mut a,
            &sm,
            &place,
            &State {
                qd: Some(qd_p.clone()),
                qdd: None,
                gravity: false,
            },
            friction_only,
        );
        let grav = rnea::rnea(
            &mut a,
            &sm,
            &place,
            &State {
                qd: None,
                qdd: None,
                gravity: true,
            },
            none,
        );
        let mut cols = Vec::with_capacity(n);
        for j in 0..n {
            let e = unit(a.g, n, j);
            cols.push(rnea::rnea(
                &mut a,
                &sm,
                &place,
                &State {
                    qd: None,
                    qdd: Some(e),
                    gravity: false,
                },
                armature_only,
            ));
        }
        let d = symmetric(&cols);
        let sl = rnea::rnea(
            &mut a,
            &sm,
            &place,
            &State {
                qd: None,
                qdd: Some(qddr_p.clone()),
                gravity: true,
            },
            armature_only,
        );
        let friction: Vec<Poly> = (0..n)
            .map(|i| {
                let dof = &sm.dofs[i];
                let idx = u16::try_from(i).unwrap_or(u16::MAX);
                let qd = a.var(Var::Qd(idx));
                let sg = a.var(Var::SignQd(idx));
                let v = a.mul(&dof.viscous, &qd);
                let c = a.mul(&dof.coulomb, &sg);
                a.add(&v, &c)
            })
            .collect();
        (full, mass, cor, grav, d, sl, friction)
    };
    let c_poly = christoffel(&mut g, &d_poly, &qd_p);
    // Slotine–Li: D q̈r + g (from the recursion) + C(q, q̇) q̇r + F(q̇).
    let sl_poly: Vec<Poly> = (0..n)
        .map(|k| {
            let mut acc = sl_base[k].add(&friction_poly[k], &mut g);
            for j in 0..n {
                let term = c_poly[j][k].mul(&qdr_p[j], &mut g);
                acc = acc.add(&term, &mut g);
            }
            acc
        })
        .collect();

    let mut set = BTreeSet::new();
    monomials(&mut set, &tau_full);
    for col in d_poly.iter().chain(c_poly.iter()) {
        monomials(&mut set, col);
    }
    monomials(&mut set, &sl_poly);
    for (i, s) in spec.symbols.iter().enumerate() {
        if s.standard {
            set.insert(vec![(u16::try_from(i).unwrap_or(u16::MAX), 1)]);
        }
    }
    let lambda: Vec<Monomial> = set.into_iter().collect();
    if lambda.is_empty() {
        return Err(Error::new(format!(
            "{}: no uncertain parameter enters the dynamics; declare at least one",
            spec.spec_path.display()
        )));
    }
    let index: BTreeMap<Monomial, usize> = lambda
        .iter()
        .enumerate()
        .map(|(k, m)| (m.clone(), k))
        .collect();
    let symbol_names = spec.symbol_names();
    let param_names: Vec<String> = lambda
        .iter()
        .map(|m| monomial_name(m, &symbol_names))
        .collect();
    let nominal: Vec<f64> = lambda
        .iter()
        .map(|m| monomial_value(m, &nominal_symbols))
        .collect();

    let mut functions = Vec::new();
    let push = |functions: &mut Vec<Function>,
                name: &'static str,
                rows: usize,
                cols: usize,
                outputs: Vec<NodeId>| {
        debug_assert_eq!(outputs.len(), rows * cols);
        functions.push(Function {
            name,
            rows,
            cols,
            outputs,
        });
    };

    let direct = !sm.symbolic_geometry;
    let qd_n = vars(&mut g, n, Var::Qd);
    let u_n = vars(&mut g, n, Var::U);
    {
        let mut a = NodeAlg {
            g: &mut g,
            lambda: &index,
            nominal: &nominal_symbols,
        };
        if direct {
            let place = rnea::placements(&mut a, &sm);
            let tau = rnea::rnea(
                &mut a,
                &sm,
                &place,
                &State {
                    qd: Some(qd_n.clone()),
                    qdd: Some(u_n.clone()),
                    gravity: true,
                },
                all,
            );
            push(&mut functions, "inverse_dynamics", n, 1, tau);
            let mut cols = Vec::with_capacity(n);
            for j in 0..n {
                let e = unit_nodes(a.g, n, j);
                cols.push(rnea::rnea(
                    &mut a,
                    &sm,
                    &place,
                    &State {
                        qd: None,
                        qdd: Some(e),
                        gravity: false,
                    },
                    armature_only,
                ));
            }
            push(
                &mut functions,
                "mass_matrix",
                n,
                n,
                symmetric(&cols).concat(),
            );
            let cor = rnea::rnea(
                &mut a,
                &sm,
                &place,
                &State {
                    qd: Some(qd_n.clone()),
                    qdd: None,
                    gravity: false,
                },
                friction_only,
            );
            push(&mut functions, "coriolis", n, 1, cor);
        } else {
            let tau = tau_full.iter().map(|p| a.contract(p)).collect();
            push(&mut functions, "inverse_dynamics", n, 1, tau);
            let d: Vec<NodeId> = d_poly
                .iter()
                .flat_map(|col| col.iter().map(|p| a.contract(p)).collect::<Vec<_>>())
                .collect();
            push(&mut functions, "mass_matrix", n, n, d);
            let cor = tau_cor.iter().map(|p| a.contract(p)).collect();
            push(&mut functions, "coriolis", n, 1, cor);
        }
        let cm: Vec<NodeId> = c_poly
            .iter()
            .flat_map(|col| col.iter().map(|p| a.contract(p)).collect::<Vec<_>>())
            .collect();
        push(&mut functions, "coriolis_matrix", n, n, cm);
        let grav = if direct {
            let place = rnea::placements(&mut a, &sm);
            rnea::rnea(
                &mut a,
                &sm,
                &place,
                &State {
                    qd: None,
                    qdd: None,
                    gravity: true,
                },
                none,
            )
        } else {
            tau_grav.iter().map(|p| a.contract(p)).collect()
        };
        push(&mut functions, "gravity", n, 1, grav);
        let fr = friction_poly.iter().map(|p| a.contract(p)).collect();
        push(&mut functions, "friction", n, 1, fr);
    }
    let p = lambda.len();
    let reg_mass = regressor(&mut g, &tau_mass, &lambda);
    push(&mut functions, "regressor_mass", n, p, reg_mass);
    let reg_cor = regressor(&mut g, &tau_cor, &lambda);
    push(&mut functions, "regressor_coriolis", n, p, reg_cor);
    let reg_grav = regressor(&mut g, &tau_grav, &lambda);
    push(&mut functions, "regressor_gravity", n, p, reg_grav);
    let reg = regressor(&mut g, &tau_full, &lambda);
    push(&mut functions, "regressor", n, p, reg);
    let kn = known(&mut g, &tau_full);
    push(&mut functions, "known", n, 1, kn);
    let reg_sl = regressor(&mut g, &sl_poly, &lambda);
    push(&mut functions, "regressor_slotine_li", n, p, reg_sl);
    let kn_sl = known(&mut g, &sl_poly);
    push(&mut functions, "known_slotine_li", n, 1, kn_sl);
    let _ = tau_mass;

    // Kinematics at the nominal geometry.
    {
        let empty = BTreeMap::new();
        let mut a = NodeAlg {
            g: &mut g,
            lambda: &empty,
            nominal: &nominal_symbols,
        };
        let place = rnea::placements(&mut a, &sm);
        let poses = rnea::world_poses(&mut a, &sm, &place);
        let (r, o) = rnea::tip_pose(&mut a, &sm, &poses);
        let mut pose: Vec<NodeId> = (0..3)
            .flat_map(|c| (0..3).map(move |row| (row, c)))
            .map(|(row, c)| r[row][c])
            .collect();
        pose.extend(o);
        push(&mut functions, "tip_pose", 12, 1, pose);
        let jac = rnea::tip_jacobian(&mut a, &sm, &poses, &o);
        let mut j_out = Vec::with_capacity(6 * n);
        for (lin, ang) in &jac {
            j_out.extend(lin.iter().copied());
            j_out.extend(ang.iter().copied());
        }
        push(&mut functions, "tip_jacobian", 6, n, j_out);
        let (lin, ang) = rnea::tip_jacobian_dot_qd(&mut a, &sm, &place, &poses, qd_n.clone());
        let mut jd: Vec<NodeId> = lin.to_vec();
        jd.extend(ang);
        push(&mut functions, "tip_jacobian_dot_qd", 6, 1, jd);
    }

    let from_symbols: Vec<NodeId> = lambda
        .iter()
        .map(|m| {
            let mut acc = g.one();
            for &(s, e) in m {
                let v = g.var(Var::Symbol(s));
                for _ in 0..e {
                    acc = g.mul(acc, v);
                }
            }
            acc
        })
        .collect();
    push(&mut functions, "lambda_from_symbols", p, 1, from_symbols);

    Ok(Derived {
        graph: g,
        joint_names: sm.dofs.iter().map(|d| d.name.clone()).collect(),
        symbol_names,
        symbol_nominal: nominal_symbols,
        lambda,
        param_names,
        nominal,
        gravity: spec.gravity,
        direct,
        functions,
    })
}

/// Values of the inputs of a generated function (missing ones are zero).
#[derive(Clone, Debug, Default)]
pub struct Inputs<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub u: &'a [f64],
    pub qd_r: &'a [f64],
    pub qdd_r: &'a [f64],
    pub lambda: &'a [f64],
    pub symbols: &'a [f64],
}

impl Derived {
    /// Evaluates a function's outputs in f64 straight from the DAG (column-major).
    pub fn eval(&self, name: &str, inputs: &Inputs<'_>) -> Option<Vec<f64>> {
        let f = self.function(name)?;
        let get = |v: &[f64], i: u16| v.get(usize::from(i)).copied().unwrap_or(0.0);
        let env = |var: Var| match var {
            Var::Sin(i) => get(inputs.q, i).sin(),
            Var::Cos(i) => get(inputs.q, i).cos(),
            Var::Q(i) => get(inputs.q, i),
            Var::Qd(i) => get(inputs.qd, i),
            Var::SignQd(i) => {
                let v = get(inputs.qd, i);
                if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Var::U(i) => get(inputs.u, i),
            Var::QdR(i) => get(inputs.qd_r, i),
            Var::QddR(i) => get(inputs.qdd_r, i),
            Var::Lambda(i) => get(inputs.lambda, i),
            Var::Symbol(i) => get(inputs.symbols, i),
        };
        Some(self.graph.eval(&f.outputs, &env))
    }
}
