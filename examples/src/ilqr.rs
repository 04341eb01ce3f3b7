//! Iterative LQR with torque limits on a generated model: the discrete (A, B) of every step from
//! `dynreg::linearize`, a quadratic cost on the state error and the torque, and the box on τ
//! handled as box-DDP does on its free subspace: controls clamped on the current trajectory
//! keep their value (zero feedforward and feedback rows), the others are solved for exactly.
//!
//! State x = [q; q̇] (2N, dynamic vectors: stable Rust cannot size a matrix 2N in generic code),
//! input τ (N). Step: semi-implicit Euler with τ held.

use dynreg::linearize::{Integrator, Linearization, linearize};
use dynreg::nalgebra::{DMatrix, DVector};
use dynreg::{Derivatives, Vector};

/// The problem: from x0 to a target at rest, within |τᵢ| ≤ limitᵢ.
#[derive(Clone, Debug)]
pub struct Problem<const N: usize> {
    pub q0: Vector<N>,
    pub qd0: Vector<N>,
    pub q_target: Vector<N>,
    /// Step length (s) and number of steps.
    pub h: f64,
    pub steps: usize,
    /// |τᵢ| ≤ torque_limit[i].
    pub torque_limit: Vector<N>,
    /// Running weights on the position and velocity error and on τ (per step, times h).
    pub w_q: f64,
    pub w_qd: f64,
    pub w_tau: f64,
    /// Terminal weights on the position and velocity error.
    pub w_q_final: f64,
    pub w_qd_final: f64,
}

/// One iLQR iteration's summary.
#[derive(Clone, Copy, Debug)]
pub struct Iteration {
    pub cost: f64,
    /// Line-search step taken (0 when none reduced the cost).
    pub alpha: f64,
    /// Levenberg–Marquardt regularization of Q_uu used.
    pub mu: f64,
    /// Number of (step, joint) torques at a limit.
    pub clamped: usize,
}

/// A trajectory: states x₀..x_T and torques τ₀..τ_{T−1}.
#[derive(Clone, Debug)]
pub struct Trajectory<const N: usize> {
    pub q: Vec<Vector<N>>,
    pub qd: Vec<Vector<N>>,
    pub tau: Vec<Vector<N>>,
}

/// The result: the final trajectory and the history.
#[derive(Clone, Debug)]
pub struct Solution<const N: usize> {
    pub trajectory: Trajectory<N>,
    /// Cost of the initial guess (gravity compensation at q0, held).
    pub initial_cost: f64,
    pub iterations: Vec<Iteration>,
}

fn clamp<const N: usize>(tau: &Vector<N>, limit: &Vector<N>) -> Vector<N> {
    tau.zip_map(limit, |t, l| t.clamp(-l, l))
}

fn step<M: Derivatives<N, P>, const N: usize, const P: usize>(
    model: &M,
    lambda: &Vector<P>,
    h: f64,
    q: &Vector<N>,
    qd: &Vector<N>,
    tau: &Vector<N>,
) -> Result<Linearization<N>, String> {
    linearize(model, q, qd, tau, lambda, h, Integrator::SemiImplicitEuler)
        .ok_or_else(|| format!("D(q) is not positive definite at q = {q:?}"))
}

impl<const N: usize> Problem<N> {
    fn running_cost(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> f64 {
        let e = q - self.q_target;
        0.5 * self.h
            * (self.w_q * e.norm_squared()
                + self.w_qd * qd.norm_squared()
                + self.w_tau * tau.norm_squared())
    }

    fn final_cost(&self, q: &Vector<N>, qd: &Vector<N>) -> f64 {
        let e = q - self.q_target;
        0.5 * (self.w_q_final * e.norm_squared() + self.w_qd_final * qd.norm_squared())
    }

    /// Simulates τ (clamped to the limits) from x0; returns the trajectory and its cost.
    fn rollout<M: Derivatives<N, P>, const P: usize>(
        &self,
        model: &M,
        lambda: &Vector<P>,
        tau: impl Fn(usize, &Vector<N>, &Vector<N>) -> Vector<N>,
    ) -> Result<(Trajectory<N>, f64), String> {
        let mut t = Trajectory {
            q: vec![self.q0],
            qd: vec![self.qd0],
            tau: Vec::with_capacity(self.steps),
        };
        let mut cost = 0.0;
        for k in 0..self.steps {
            let (q, qd) = (t.q[k], t.qd[k]);
            let u = clamp(&tau(k, &q, &qd), &self.torque_limit);
            cost += self.running_cost(&q, &qd, &u);
            let qdd = model
                .forward_dynamics(&q, &qd, &u, lambda)
                .ok_or_else(|| format!("D(q) is not positive definite at step {k}"))?;
            let qd_next = qd + qdd * self.h;
            t.q.push(q + qd_next * self.h);
            t.qd.push(qd_next);
            t.tau.push(u);
        }
        cost += self.final_cost(&t.q[self.steps], &t.qd[self.steps]);
        if !cost.is_finite() {
            return Err("the rollout diverged".into());
        }
        Ok((t, cost))
    }

    /// Runs iLQR from gravity compensation at q0 for at most `iterations` iterations, stopping
    /// when the relative cost decrease falls below 1e-6.
    pub fn solve<M: Derivatives<N, P>, const P: usize>(
        &self,
        model: &M,
        lambda: &Vector<P>,
        iterations: usize,
    ) -> Result<Solution<N>, String> {
        let hold = model.gravity(&self.q0, lambda);
        let (mut traj, mut cost) = self.rollout(model, lambda, |_, _, _| hold)?;
        let initial_cost = cost;
        let mut history = Vec::new();
        let mut mu = 1e-6;
        let n2 = 2 * N;
        for _ in 0..iterations {
            // Backward pass on the current trajectory.
            let mut vx = DVector::<f64>::zeros(n2);
            let mut vxx = DMatrix::<f64>::zeros(n2, n2);
            let (q_t, qd_t) = (traj.q[self.steps], traj.qd[self.steps]);
            for i in 0..N {
                vx[i] = self.w_q_final * (q_t[i] - self.q_target[i]);
                vx[N + i] = self.w_qd_final * qd_t[i];
                vxx[(i, i)] = self.w_q_final;
                vxx[(N + i, N + i)] = self.w_qd_final;
            }
            let mut gains: Vec<(DVector<f64>, DMatrix<f64>)> =
                vec![(DVector::zeros(N), DMatrix::zeros(N, n2)); self.steps];
            let mut clamped = 0;
            for k in (0..self.steps).rev() {
                let (q, qd, u) = (traj.q[k], traj.qd[k], traj.tau[k]);
                let lin = step(model, lambda, self.h, &q, &qd, &u)?;
                let (a, b) = dense(&lin);
                let mut lx = DVector::<f64>::zeros(n2);
                let mut lxx = DMatrix::<f64>::zeros(n2, n2);
                for i in 0..N {
                    lx[i] = self.h * self.w_q * (q[i] - self.q_target[i]);
                    lx[N + i] = self.h * self.w_qd * qd[i];
                    lxx[(i, i)] = self.h * self.w_q;
                    lxx[(N + i, N + i)] = self.h * self.w_qd;
                }
                let lu = DVector::from_iterator(N, u.iter().map(|t| self.h * self.w_tau * t));
                let qx = &lx + a.transpose() * &vx;
                let mut qu = &lu + b.transpose() * &vx;
                let qxx = &lxx + a.transpose() * &vxx * &a;
                let mut quu = DMatrix::<f64>::identity(N, N) * (self.h * self.w_tau)
                    + b.transpose() * &vxx * &b;
                let mut qux = b.transpose() * &vxx * &a;
                let quu_plain = quu.clone();
                quu += DMatrix::<f64>::identity(N, N) * mu;
                // Torques held at a limit where the gradient pushes further out stay there.
                for i in 0..N {
                    let at_upper = u[i] >= self.torque_limit[i] && qu[i] < 0.0;
                    let at_lower = u[i] <= -self.torque_limit[i] && qu[i] > 0.0;
                    if at_upper || at_lower {
                        clamped += 1;
                        qu[i] = 0.0;
                        for j in 0..N {
                            quu[(i, j)] = if i == j { 1.0 } else { 0.0 };
                            quu[(j, i)] = if i == j { 1.0 } else { 0.0 };
                        }
                        qux.row_mut(i).fill(0.0);
                    }
                }
                let chol = quu
                    .clone()
                    .cholesky()
                    .ok_or_else(|| "Q_uu is not positive definite".to_string())?;
                let kff = -chol.solve(&qu);
                let kfb = -chol.solve(&qux);
                // V from the unregularized Q, at the gains chosen.
                vx = &qx
                    + kfb.transpose() * &quu_plain * &kff
                    + kfb.transpose() * &qu
                    + qux.transpose() * &kff;
                vxx = &qxx
                    + kfb.transpose() * &quu_plain * &kfb
                    + kfb.transpose() * &qux
                    + qux.transpose() * &kfb;
                vxx = (&vxx + vxx.transpose()) * 0.5;
                gains[k] = (kff, kfb);
            }
            // Forward pass with a backtracking line search.
            let mut accepted = None;
            for alpha in [1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125] {
                let reference = &traj;
                let policy = |k: usize, q: &Vector<N>, qd: &Vector<N>| {
                    let (kff, kfb) = &gains[k];
                    let mut dx = DVector::<f64>::zeros(n2);
                    for i in 0..N {
                        dx[i] = q[i] - reference.q[k][i];
                        dx[N + i] = qd[i] - reference.qd[k][i];
                    }
                    let du = kff * alpha + kfb * dx;
                    reference.tau[k] + Vector::<N>::from_iterator(du.iter().copied())
                };
                if let Ok((candidate, c)) = self.rollout(model, lambda, policy)
                    && c < cost
                {
                    accepted = Some((candidate, c, alpha));
                    break;
                }
            }
            match accepted {
                Some((candidate, c, alpha)) => {
                    let decrease = (cost - c) / cost;
                    traj = candidate;
                    cost = c;
                    history.push(Iteration {
                        cost,
                        alpha,
                        mu,
                        clamped,
                    });
                    mu = (mu * 0.3).max(1e-9);
                    if decrease < 1e-6 {
                        break;
                    }
                }
                None => {
                    history.push(Iteration {
                        cost,
                        alpha: 0.0,
                        mu,
                        clamped,
                    });
                    mu *= 10.0;
                    if mu > 1e6 {
                        break;
                    }
                }
            }
        }
        Ok(Solution {
            trajectory: traj,
            initial_cost,
            iterations: history,
        })
    }
}

/// A and B of a linearization as dense 2N×2N and 2N×N matrices.
fn dense<const N: usize>(lin: &Linearization<N>) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut a = DMatrix::<f64>::zeros(2 * N, 2 * N);
    let mut b = DMatrix::<f64>::zeros(2 * N, N);
    for i in 0..N {
        for j in 0..N {
            a[(i, j)] = lin.a.b11[(i, j)];
            a[(i, N + j)] = lin.a.b12[(i, j)];
            a[(N + i, j)] = lin.a.b21[(i, j)];
            a[(N + i, N + j)] = lin.a.b22[(i, j)];
            b[(i, j)] = lin.b_q[(i, j)];
            b[(N + i, j)] = lin.b_qd[(i, j)];
        }
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynreg::Manipulator;
    use dynreg_robots::panda::Panda;

    /// iLQR moves the Panda to its target within the torque limits, and every accepted
    /// iteration lowers the cost.
    #[test]
    fn ilqr_reaches_the_target_within_the_limits() {
        let model = Panda;
        let lambda = model.nominal();
        let problem = Problem::<7> {
            q0: Vector::<7>::from_column_slice(&[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]),
            qd0: Vector::<7>::zeros(),
            q_target: Vector::<7>::from_column_slice(&[0.8, -0.3, 0.4, -1.8, 0.5, 1.9, 0.2]),
            h: 0.01,
            steps: 100,
            torque_limit: Vector::<7>::from_column_slice(&[
                87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0,
            ]),
            w_q: 10.0,
            w_qd: 0.1,
            w_tau: 1e-3,
            w_q_final: 1e4,
            w_qd_final: 1e3,
        };
        let solution = problem.solve(&model, &lambda, 60).expect("iLQR runs");
        let t = &solution.trajectory;
        let last = problem.steps;
        let error = (t.q[last] - problem.q_target).amax();
        assert!(error < 2e-2, "final position error {error}");
        assert!(
            t.qd[last].amax() < 0.1,
            "final velocity {}",
            t.qd[last].amax()
        );
        for tau in &t.tau {
            for i in 0..7 {
                assert!(tau[i].abs() <= problem.torque_limit[i] + 1e-12);
            }
        }
        let costs: Vec<f64> = std::iter::once(solution.initial_cost)
            .chain(solution.iterations.iter().map(|i| i.cost))
            .collect();
        assert!(costs.windows(2).all(|w| w[1] <= w[0]), "costs {costs:?}");
        assert!(
            solution.iterations.iter().any(|i| i.clamped > 0),
            "the limits were never active: the test does not exercise them"
        );
    }
}
