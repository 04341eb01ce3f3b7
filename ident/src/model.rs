//! The one shape identification needs of a model: the regressor, τ = Y(q, q̇, q̈)·λ + known, with
//! sizes known at run time, so the same code serves a generated model (`Manipulator<N, P>`, sizes
//! in its type) and a robot.toml evaluated by the generator's expression graph (sizes read from
//! the file).

use dynreg::{Manipulator, ParamKind, Vector};
use dynreg_codegen::{CompiledFunction, Derived, FunctionId, Inputs};
use nalgebra::DMatrixViewMut;

/// A model linear in its parameters: τ = Y(q, q̇, q̈)·λ + known(q, q̇, q̈).
pub trait Model {
    /// Number of moving joints N.
    fn dof(&self) -> usize;
    /// Number of parameters P.
    fn num_params(&self) -> usize;
    /// Joint names, in the model's order.
    fn joint_names(&self) -> Vec<String>;
    /// Parameter names (`PARAM_NAMES`).
    fn param_names(&self) -> Vec<String>;
    /// What each parameter is physically (`PARAM_KINDS`).
    fn param_kinds(&self) -> Vec<ParamKind>;
    /// λ at the nominal values.
    fn nominal(&self) -> Vec<f64>;
    /// Writes Y(q, q̇, q̈) into `y` (N×P) and the λ-free part into `known` (N). Slices of length N.
    fn regressor_into(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        y: DMatrixViewMut<'_, f64>,
        known: &mut [f64],
    );
}

impl<M, const N: usize, const P: usize> Model for Generated<M, N, P>
where
    M: Manipulator<N, P>,
{
    fn dof(&self) -> usize {
        N
    }
    fn num_params(&self) -> usize {
        P
    }
    fn joint_names(&self) -> Vec<String> {
        M::JOINT_NAMES.iter().map(|s| s.to_string()).collect()
    }
    fn param_names(&self) -> Vec<String> {
        M::PARAM_NAMES.iter().map(|s| s.to_string()).collect()
    }
    fn param_kinds(&self) -> Vec<ParamKind> {
        M::PARAM_KINDS.to_vec()
    }
    fn nominal(&self) -> Vec<f64> {
        M::NOMINAL.to_vec()
    }
    fn regressor_into(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        mut y: DMatrixViewMut<'_, f64>,
        known: &mut [f64],
    ) {
        let q = Vector::<N>::from_column_slice(q);
        let qd = Vector::<N>::from_column_slice(qd);
        let qdd = Vector::<N>::from_column_slice(qdd);
        y.copy_from(&self.0.regressor(&q, &qd, &qdd));
        known.copy_from_slice(self.0.known(&q, &qd, &qdd).as_slice());
    }
}

/// A generated model seen through [`Model`] (what [`generated`] returns).
#[derive(Clone, Copy, Debug, Default)]
pub struct Generated<M, const N: usize, const P: usize>(pub M);

/// The generated model `model` as a [`Model`] (N and P read from its `Manipulator` impl).
pub fn generated<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: M,
) -> Generated<M, N, P> {
    Generated(model)
}

/// A robot.toml evaluated numerically through the generator's expression graph: the λ, names and
/// kinds the generated code would have, without compiling it.
#[derive(Debug)]
pub struct SpecModel {
    derived: Derived,
    regressor: Option<CompiledFunction>,
    known: Option<CompiledFunction>,
}

impl SpecModel {
    /// The model of a derived spec (`dynreg_codegen::derive` or `derive_model`).
    pub fn new(derived: Derived) -> Self {
        SpecModel {
            regressor: derived.compile(FunctionId::Regressor),
            known: derived.compile(FunctionId::Known),
            derived,
        }
    }

    /// The derivation it evaluates.
    pub fn derived(&self) -> &Derived {
        &self.derived
    }
}

impl Model for SpecModel {
    fn dof(&self) -> usize {
        self.derived.n()
    }
    fn num_params(&self) -> usize {
        self.derived.p()
    }
    fn joint_names(&self) -> Vec<String> {
        self.derived.joint_names().to_vec()
    }
    fn param_names(&self) -> Vec<String> {
        self.derived.param_names().to_vec()
    }
    fn param_kinds(&self) -> Vec<ParamKind> {
        self.derived.param_kinds().to_vec()
    }
    fn nominal(&self) -> Vec<f64> {
        self.derived.nominal().to_vec()
    }
    fn regressor_into(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        mut y: DMatrixViewMut<'_, f64>,
        known: &mut [f64],
    ) {
        let inputs = Inputs {
            q,
            qd,
            u: qdd,
            ..Inputs::default()
        };
        let n = self.dof();
        // Every spec derives both functions; column-major N×P and N.
        if let Some(f) = &self.regressor {
            for (k, v) in f.eval(&inputs).iter().enumerate() {
                y[(k % n, k / n)] = *v;
            }
        }
        if let Some(f) = &self.known {
            known.copy_from_slice(&f.eval(&inputs));
        }
    }
}

impl<M: Model + ?Sized> Model for &M {
    fn dof(&self) -> usize {
        (**self).dof()
    }
    fn num_params(&self) -> usize {
        (**self).num_params()
    }
    fn joint_names(&self) -> Vec<String> {
        (**self).joint_names()
    }
    fn param_names(&self) -> Vec<String> {
        (**self).param_names()
    }
    fn param_kinds(&self) -> Vec<ParamKind> {
        (**self).param_kinds()
    }
    fn nominal(&self) -> Vec<f64> {
        (**self).nominal()
    }
    fn regressor_into(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        y: DMatrixViewMut<'_, f64>,
        known: &mut [f64],
    ) {
        (**self).regressor_into(q, qd, qdd, y, known)
    }
}
