// Times Pinocchio and the SymPy-generated C functions on the states of bench/states/NAME.txt.
//
// Usage: bench ROOT NAME...   (ROOT is the repo root; reads bench/states/NAME.txt and
// bench/out/NAME.pin.txt). Prints `check ROBOT FUNCTION IMPL MAXERR` lines (every implementation
// against Pinocchio, in our joint order) and then `time ROBOT FUNCTION IMPL NS` lines: the median
// over repetitions of ns per call, one call per state, states cycled. BENCH_REPS (default 51) sets
// the number of repetitions; each lasts about BENCH_REP_MS (default 2) milliseconds.

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
typedef void (*fn)(void);
struct symc_robot {
  const char *name;
  int n;
  fn f[5];
};
extern const struct symc_robot symc_robots[];
}

namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

typedef void (*TauFn)(const double *, const double *, const double *, const double *, double *);
typedef void (*MassFn)(const double *, const double *, double *);
typedef void (*GravFn)(const double *, const double *, double *);
typedef void (*CorFn)(const double *, const double *, const double *, double *);
typedef void (*RegFn)(const double *, const double *, const double *, double *);

struct States {
  int n = 0, k = 0;
  std::vector<std::string> joints;
  std::vector<double> params;
  std::vector<Vec> q, v, a, tau;
};

States read_states(const std::string &path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path + " (run bench/states.py)");
  States s;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "n") {
      ls >> s.n;
    } else if (key == "joints") {
      std::string j;
      while (ls >> j) s.joints.push_back(j);
    } else if (key == "params") {
      double x;
      while (ls >> x) s.params.push_back(x);
    } else if (key == "state") {
      Vec x(4 * s.n);
      for (int i = 0; i < 4 * s.n; ++i) ls >> x[i];
      s.q.push_back(x.segment(0, s.n));
      s.v.push_back(x.segment(s.n, s.n));
      s.a.push_back(x.segment(2 * s.n, s.n));
      s.tau.push_back(x.segment(3 * s.n, s.n));
    }
  }
  s.k = static_cast<int>(s.q.size());
  return s;
}

double env_num(const char *name, double fallback) {
  const char *v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}

volatile double sink;

// Median ns per call of body(i) over states i = 0..k-1.
template <class Body>
double measure(int k, Body &&body) {
  using clock = std::chrono::steady_clock;
  const int reps = static_cast<int>(env_num("BENCH_REPS", 51));
  const double rep_ns = env_num("BENCH_REP_MS", 2) * 1e6;
  auto run = [&](long iters) {
    double acc = 0;
    auto t0 = clock::now();
    for (long it = 0; it < iters; ++it)
      for (int i = 0; i < k; ++i) acc += body(i);
    auto t1 = clock::now();
    sink = acc;
    return std::chrono::duration<double, std::nano>(t1 - t0).count();
  };
  long iters = 1;
  while (run(iters) < rep_ns / 4 && iters < (1L << 30)) iters *= 2;
  iters = std::max(1L, static_cast<long>(iters * rep_ns / std::max(1.0, run(iters))));
  std::vector<double> t(reps);
  for (int r = 0; r < reps; ++r) t[r] = run(iters) / (static_cast<double>(iters) * k);
  std::nth_element(t.begin(), t.begin() + reps / 2, t.end());
  return t[reps / 2];
}

// Solves D x = b in place by Cholesky (D overwritten), N known at compile time like the generated code.
template <int N>
void chol_solve(double *D, double *b) {
  for (int j = 0; j < N; ++j) {
    double d = D[j * N + j];
    for (int k = 0; k < j; ++k) d -= D[j * N + k] * D[j * N + k];
    d = std::sqrt(d);
    D[j * N + j] = d;
    for (int i = j + 1; i < N; ++i) {
      double x = D[i * N + j];
      for (int k = 0; k < j; ++k) x -= D[i * N + k] * D[j * N + k];
      D[i * N + j] = x / d;
    }
  }
  for (int i = 0; i < N; ++i) {
    double x = b[i];
    for (int k = 0; k < i; ++k) x -= D[i * N + k] * b[k];
    b[i] = x / D[i * N + i];
  }
  for (int i = N - 1; i >= 0; --i) {
    double x = b[i];
    for (int k = i + 1; k < N; ++k) x -= D[k * N + i] * b[k];
    b[i] = x / D[i * N + i];
  }
}

typedef void (*SolveFn)(double *, double *);
SolveFn solver(int n) {
  switch (n) {
    case 1: return chol_solve<1>;
    case 2: return chol_solve<2>;
    case 3: return chol_solve<3>;
    case 4: return chol_solve<4>;
    case 5: return chol_solve<5>;
    case 6: return chol_solve<6>;
    case 7: return chol_solve<7>;
    case 8: return chol_solve<8>;
    case 9: return chol_solve<9>;
    default: throw std::runtime_error("chol_solve: add a size");
  }
}

void print_time(const std::string &robot, const char *f, const char *impl, double ns) {
  std::printf("time %s %s %s %.2f\n", robot.c_str(), f, impl, ns);
  std::fflush(stdout);
}

void print_check(const std::string &robot, const char *f, const char *impl, double err) {
  std::printf("check %s %s %s %.3e\n", robot.c_str(), f, impl, err);
}

void bench_robot(const std::string &root, const std::string &name) {
  const States s = read_states(root + "/bench/states/" + name + ".txt");
  const int n = s.n, k = s.k;
  pinocchio::Model model;
  model.loadFromText(root + "/bench/out/" + name + ".pin.txt");
  pinocchio::Data data(model);
  pinocchio::Model model0 = model;  // gravity off: rnea(q, v, 0) is then the Coriolis vector
  model0.gravity.setZero();
  pinocchio::Data data0(model0);
  if (model.nv != n) throw std::runtime_error(name + ": Pinocchio nv differs from the states");

  // Our index -> Pinocchio velocity index; configuration in Pinocchio's layout.
  std::vector<int> perm(n), cols(10 * n);
  std::vector<bool> unbounded(n);
  for (int i = 0; i < n; ++i) {
    const auto jid = model.getJointId(s.joints[i]);
    perm[i] = model.idx_vs[jid];
    unbounded[i] = model.nqs[jid] == 2;
    for (int c = 0; c < 10; ++c) cols[10 * i + c] = 10 * (static_cast<int>(jid) - 1) + c;
  }
  std::vector<Vec> pq(k), pv(k), pa(k), ptau(k);
  for (int t = 0; t < k; ++t) {
    pq[t] = Vec::Zero(model.nq);
    pv[t] = Vec::Zero(n);
    pa[t] = Vec::Zero(n);
    for (int i = 0; i < n; ++i) {
      const auto jid = model.getJointId(s.joints[i]);
      const int iq = model.idx_qs[jid];
      if (unbounded[i]) {
        pq[t][iq] = std::cos(s.q[t][i]);
        pq[t][iq + 1] = std::sin(s.q[t][i]);
      } else {
        pq[t][iq] = s.q[t][i];
      }
      pv[t][perm[i]] = s.v[t][i];
      pa[t][perm[i]] = s.a[t][i];
    }
    ptau[t] = pinocchio::rnea(model, data, pq[t], pv[t], pa[t]);
  }

  // Checks, in our order.
  const symc_robot *sym = nullptr;
  for (const symc_robot *r = symc_robots; r->name; ++r)
    if (name == r->name) sym = r;
  double e_pin = 0;
  for (int t = 0; t < k; ++t)
    for (int i = 0; i < n; ++i) e_pin = std::max(e_pin, std::abs(ptau[t][perm[i]] - s.tau[t][i]));
  print_check(name, "id", "pinocchio-vs-states", e_pin);
  if (sym) {
    const SolveFn solve = solver(n);
    std::vector<double> out(10 * n * n), D(n * n), c(n), g(n);
    double e[6] = {0, 0, 0, 0, 0, 0};
    const double *p = s.params.data();
    for (int t = 0; t < k; ++t) {
      const double *q = s.q[t].data(), *v = s.v[t].data(), *a = s.a[t].data();
      reinterpret_cast<TauFn>(sym->f[0])(q, v, a, p, out.data());
      for (int i = 0; i < n; ++i) e[0] = std::max(e[0], std::abs(out[i] - ptau[t][perm[i]]));
      Mat M = pinocchio::crba(model, data, pq[t]);
      M.triangularView<Eigen::StrictlyLower>() = M.transpose();
      reinterpret_cast<MassFn>(sym->f[1])(q, p, D.data());
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) e[1] = std::max(e[1], std::abs(D[i * n + j] - M(perm[i], perm[j])));
      Vec pg = pinocchio::computeGeneralizedGravity(model, data, pq[t]);
      reinterpret_cast<GravFn>(sym->f[2])(q, p, g.data());
      for (int i = 0; i < n; ++i) e[2] = std::max(e[2], std::abs(g[i] - pg[perm[i]]));
      Vec pc = pinocchio::rnea(model0, data0, pq[t], pv[t], Vec::Zero(n));
      reinterpret_cast<CorFn>(sym->f[3])(q, v, p, c.data());
      for (int i = 0; i < n; ++i) e[3] = std::max(e[3], std::abs(c[i] - pc[perm[i]]));
      Mat Y = pinocchio::computeJointTorqueRegressor(model, data, pq[t], pv[t], pa[t]);
      reinterpret_cast<RegFn>(sym->f[4])(q, v, a, out.data());
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < 10 * n; ++j)
          e[4] = std::max(e[4], std::abs(out[i * 10 * n + j] - Y(perm[i], cols[j])));
      Vec ddq = pinocchio::aba(model, data, pq[t], pv[t], ptau[t]);
      for (int i = 0; i < n; ++i) c[i] = ptau[t][perm[i]] - c[i] - g[i];
      solve(D.data(), c.data());
      for (int i = 0; i < n; ++i) e[5] = std::max(e[5], std::abs(c[i] - ddq[perm[i]]));
    }
    const char *names[6] = {"id", "mass", "gravity", "coriolis", "regressor", "fd"};
    for (int f = 0; f < 6; ++f) print_check(name, names[f], "sympy-c", e[f]);
  }
  std::fflush(stdout);

  // Timings. Each body returns one output entry so that nothing is optimised away.
  std::vector<double> sc(2 * n);
  print_time(name, "sincos", "c", measure(k, [&](int t) {
               for (int i = 0; i < n; ++i) sincos(s.q[t][i], &sc[2 * i], &sc[2 * i + 1]);
               return sc[0] + sc[2 * n - 1];
             }));
  const Vec zero = Vec::Zero(n);
  print_time(name, "id", "pinocchio", measure(k, [&](int t) {
               return pinocchio::rnea(model, data, pq[t], pv[t], pa[t])[0];
             }));
  print_time(name, "mass", "pinocchio", measure(k, [&](int t) {
               return pinocchio::crba(model, data, pq[t])(0, n - 1);
             }));
  print_time(name, "gravity", "pinocchio", measure(k, [&](int t) {
               return pinocchio::computeGeneralizedGravity(model, data, pq[t])[0];
             }));
  print_time(name, "coriolis", "pinocchio", measure(k, [&](int t) {
               return pinocchio::rnea(model0, data0, pq[t], pv[t], zero)[0];
             }));
  print_time(name, "regressor", "pinocchio", measure(k, [&](int t) {
               return pinocchio::computeJointTorqueRegressor(model, data, pq[t], pv[t], pa[t])(0, 0);
             }));
  print_time(name, "fd", "pinocchio", measure(k, [&](int t) {
               return pinocchio::aba(model, data, pq[t], pv[t], ptau[t])[0];
             }));
  // Analytical derivatives (Carpentier & Mansard 2018): dtau/dq and dtau/dv together; ddq/dq,
  // ddq/dv and M^-1 together; dg/dq.
  print_time(name, "id_derivs", "pinocchio", measure(k, [&](int t) {
               pinocchio::computeRNEADerivatives(model, data, pq[t], pv[t], pa[t]);
               return data.dtau_dq(0, n - 1) + data.dtau_dv(0, n - 1);
             }));
  print_time(name, "fd_derivs", "pinocchio", measure(k, [&](int t) {
               pinocchio::computeABADerivatives(model, data, pq[t], pv[t], ptau[t]);
               return data.ddq_dq(0, n - 1) + data.ddq_dv(0, n - 1) + data.Minv(0, n - 1);
             }));
  Mat dg = Mat::Zero(n, n);
  print_time(name, "gravity_derivs", "pinocchio", measure(k, [&](int t) {
               pinocchio::computeGeneralizedGravityDerivatives(model, data, pq[t], dg);
               return dg(0, n - 1);
             }));
  if (!sym) return;
  std::vector<double> out(10 * n * n), D(n * n), c(n), g(n);
  std::vector<std::vector<double>> tau(k);
  for (int t = 0; t < k; ++t) tau[t].assign(s.tau[t].data(), s.tau[t].data() + n);
  const double *p = s.params.data();
  const auto tau_f = reinterpret_cast<TauFn>(sym->f[0]);
  const auto mass_f = reinterpret_cast<MassFn>(sym->f[1]);
  const auto grav_f = reinterpret_cast<GravFn>(sym->f[2]);
  const auto cor_f = reinterpret_cast<CorFn>(sym->f[3]);
  const auto reg_f = reinterpret_cast<RegFn>(sym->f[4]);
  const SolveFn solve = solver(n);
  print_time(name, "id", "sympy-c", measure(k, [&](int t) {
               tau_f(s.q[t].data(), s.v[t].data(), s.a[t].data(), p, out.data());
               return out[0];
             }));
  print_time(name, "mass", "sympy-c", measure(k, [&](int t) {
               mass_f(s.q[t].data(), p, out.data());
               return out[n - 1];
             }));
  print_time(name, "gravity", "sympy-c", measure(k, [&](int t) {
               grav_f(s.q[t].data(), p, out.data());
               return out[0];
             }));
  print_time(name, "coriolis", "sympy-c", measure(k, [&](int t) {
               cor_f(s.q[t].data(), s.v[t].data(), p, out.data());
               return out[0];
             }));
  print_time(name, "regressor", "sympy-c", measure(k, [&](int t) {
               reg_f(s.q[t].data(), s.v[t].data(), s.a[t].data(), out.data());
               return out[10 * n - 1];
             }));
  print_time(name, "fd", "sympy-c", measure(k, [&](int t) {
               const double *q = s.q[t].data();
               mass_f(q, p, D.data());
               cor_f(q, s.v[t].data(), p, c.data());
               grav_f(q, p, g.data());
               for (int i = 0; i < n; ++i) c[i] = tau[t][i] - c[i] - g[i];
               solve(D.data(), c.data());
               return c[0];
             }));
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s ROOT NAME...\n", argv[0]);
    return 2;
  }
  try {
    for (int i = 2; i < argc; ++i) bench_robot(argv[1], argv[i]);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
