// Hosts Planar2AdaptiveController as a ros2_control controller manager would: configure,
// activate, then update at 1 kHz, the "hardware" a plant integrated from the generated planar2
// model at the true parameters. Also evaluates the UR5's gravity torque: two generated robots
// link into one program.
//
//   controller_host nam|slotine_li [steps]
//
// Output as planar2_loop.c's (hex bits of every double), plus a line `ur5_gravity ...`.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "adaptive_controller.hpp"
#include "ur5.h"

using dynreg_example::CallbackReturn;
using dynreg_example::Planar2AdaptiveController;
using dynreg_example::ReturnType;

namespace {

constexpr double kPeriod = 1e-3;
constexpr int kSubsteps = 10;

void print_bits(const double *x, int n) {
    for (int i = 0; i < n; ++i) {
        std::uint64_t b;
        std::memcpy(&b, &x[i], sizeof b);
        std::printf(" %016" PRIx64, b);
    }
}

// One period of the plant, semi-implicit Euler in kSubsteps.
bool plant(const double *lambda, const double *tau, double *q, double *qd) {
    const double dt = kPeriod / kSubsteps;
    for (int s = 0; s < kSubsteps; ++s) {
        double d[4], h[2], g[2];
        if (planar2_mass_matrix(q, lambda, d) != DYNREG_OK ||
            planar2_coriolis_and_friction(q, qd, lambda, h) != DYNREG_OK ||
            planar2_gravity(q, lambda, g) != DYNREG_OK) {
            return false;
        }
        const double r0 = tau[0] - h[0] - g[0];
        const double r1 = tau[1] - h[1] - g[1];
        const double det = d[0] * d[3] - d[2] * d[1];
        qd[0] += dt * ((d[3] * r0 - d[2] * r1) / det);
        qd[1] += dt * ((d[0] * r1 - d[1] * r0) / det);
        q[0] += dt * qd[0];
        q[1] += dt * qd[1];
    }
    return true;
}

// q_d = (0.5 sin t, 0.8 sin 1.3t) and its derivatives, into the controller's reference input.
void set_reference(Planar2AdaptiveController &c, double t) {
    c.reference_position = {0.5 * std::sin(t), 0.8 * std::sin(1.3 * t)};
    c.reference_velocity = {0.5 * std::cos(t), 0.8 * 1.3 * std::cos(1.3 * t)};
    c.reference_acceleration = {-0.5 * std::sin(t), -0.8 * 1.69 * std::sin(1.3 * t)};
}

}  // namespace

int main(int argc, char **argv) {
    const bool nam = argc > 1 && std::strcmp(argv[1], "nam") == 0;
    const bool slotine_li = argc > 1 && std::strcmp(argv[1], "slotine_li") == 0;
    const long steps = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 2000;
    if (!nam && !slotine_li) {
        std::fprintf(stderr, "usage: controller_host nam|slotine_li [steps]\n");
        return 2;
    }
    Planar2AdaptiveController::Parameters p;
    p.law = nam ? Planar2AdaptiveController::Law::Nam : Planar2AdaptiveController::Law::SlotineLi;
    p.update_rate_hz = 1.0 / kPeriod;
    p.lambda_hat0 = {PLANAR2_NOMINAL[0], PLANAR2_NOMINAL[1]};
    p.k1 = {-100.0, 0.0, 0.0, -100.0};
    p.k2 = {-20.0, 0.0, 0.0, -20.0};
    p.kappa = 50.0;
    p.sliding_gain = {5.0, 0.0, 0.0, 5.0};
    p.kd = {100.0, 0.0, 0.0, 20.0};
    p.gamma = {1.0, 10.0};

    static Planar2AdaptiveController controller;
    Planar2AdaptiveController::Parameters refused = p;
    refused.update_rate_hz = -1.0;
    if (controller.on_configure(refused) != CallbackReturn::FAILURE) {
        std::fprintf(stderr, "a negative rate was not refused\n");
        return 1;
    }
    if (controller.on_configure(p) != CallbackReturn::SUCCESS) {
        std::fprintf(stderr, "configure: %s\n", controller.last_error());
        return 1;
    }
    const double truth[PLANAR2_NUM_PARAMS] = {3.5, 32.0};
    double q[2] = {0.1, -0.1}, qd[2] = {0.0, 0.0};
    for (int i = 0; i < 2; ++i) {
        controller.position[i] = q[i];
        controller.velocity[i] = qd[i];
    }
    // The reference at t = 0 is the one the law starts from.
    set_reference(controller, 0.0);
    if (controller.on_activate(0.0) != CallbackReturn::SUCCESS) {
        std::fprintf(stderr, "activate: %s\n", controller.last_error());
        return 1;
    }
    for (long k = 0; k < steps; ++k) {
        const double t = static_cast<double>(k) * kPeriod;
        set_reference(controller, t);
        for (int i = 0; i < 2; ++i) {
            controller.position[i] = q[i];
            controller.velocity[i] = qd[i];
        }
        if (controller.update(t, kPeriod) != ReturnType::OK) {
            std::fprintf(stderr, "update: %s\n", controller.last_error());
            return 1;
        }
        std::printf("step");
        print_bits(&t, 1);
        print_bits(q, 2);
        print_bits(qd, 2);
        print_bits(controller.reference_position.data(), 2);
        print_bits(controller.reference_velocity.data(), 2);
        print_bits(controller.reference_acceleration.data(), 2);
        print_bits(controller.effort.data(), 2);
        std::printf(" %" PRIu32 "\n", controller.last_flags());
        if (!plant(truth, controller.effort.data(), q, qd)) {
            return 1;
        }
    }
    const auto lambda_hat = controller.lambda_hat();
    std::printf("lambda_hat");
    print_bits(lambda_hat.data(), PLANAR2_NUM_PARAMS);
    std::printf("\n");

    const double ur5_q[UR5_DOF] = {0.1, -0.5, 0.7, 0.2, -0.3, 0.4};
    double ur5_g[UR5_DOF];
    if (ur5_gravity(ur5_q, UR5_NOMINAL, ur5_g) != DYNREG_OK) {
        return 1;
    }
    std::printf("ur5_gravity");
    print_bits(ur5_g, UR5_DOF);
    std::printf("\n");
    return 0;
}
