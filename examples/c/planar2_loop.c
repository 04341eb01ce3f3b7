/*
 * A 1 kHz control loop in C: the sampled Nam or Slotine-Li law on the generated planar2 model,
 * driving a plant integrated here from the model's own C functions at the true parameters.
 *
 *   planar2_loop nam|slotine_li [steps]
 *
 * Prints one line per step with t, q, qd, the reference q_d, qd_d, qdd_d, the torque (each
 * double as its hex bits: exact, so a test can replay the inputs through the Rust API and
 * compare the torques bit for bit) and the step's flags, then the final lambda_hat and the worst
 * tracking error over the second half of the run.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "planar2_control.h"

#define PERIOD 1e-3
#define SUBSTEPS 10

static void print_bits(const double *x, int n) {
    for (int i = 0; i < n; ++i) {
        uint64_t b;
        memcpy(&b, &x[i], sizeof b);
        printf(" %016" PRIx64, b);
    }
}

/* q_d = (0.5 sin t, 0.8 sin 1.3t) and its derivatives. */
static void reference(double t, double q[PLANAR2_DOF], double qd[PLANAR2_DOF],
                      double qdd[PLANAR2_DOF]) {
    q[0] = 0.5 * sin(t);
    qd[0] = 0.5 * cos(t);
    qdd[0] = -0.5 * sin(t);
    q[1] = 0.8 * sin(1.3 * t);
    qd[1] = 0.8 * 1.3 * cos(1.3 * t);
    qdd[1] = -0.8 * 1.69 * sin(1.3 * t);
}

/* One period of the plant D(q) qdd + C(q, qd) qd + g(q) = tau at the true lambda, semi-implicit
 * Euler in SUBSTEPS. */
static int plant(const double lambda[PLANAR2_NUM_PARAMS], const double tau[PLANAR2_DOF],
                 double q[PLANAR2_DOF], double qd[PLANAR2_DOF]) {
    const double dt = PERIOD / SUBSTEPS;
    for (int s = 0; s < SUBSTEPS; ++s) {
        double d[4], h[PLANAR2_DOF], g[PLANAR2_DOF];
        if (planar2_mass_matrix(q, lambda, d) != DYNREG_OK ||
            planar2_coriolis_and_friction(q, qd, lambda, h) != DYNREG_OK ||
            planar2_gravity(q, lambda, g) != DYNREG_OK) {
            return 1;
        }
        const double r0 = tau[0] - h[0] - g[0];
        const double r1 = tau[1] - h[1] - g[1];
        /* d is column-major: d[0] = D00, d[1] = D10, d[2] = D01, d[3] = D11. */
        const double det = d[0] * d[3] - d[2] * d[1];
        const double qdd0 = (d[3] * r0 - d[2] * r1) / det;
        const double qdd1 = (d[0] * r1 - d[1] * r0) / det;
        qd[0] += dt * qdd0;
        qd[1] += dt * qdd1;
        q[0] += dt * qd[0];
        q[1] += dt * qd[1];
    }
    return 0;
}

static int check(int status, const char *what) {
    if (status != DYNREG_OK) {
        fprintf(stderr, "%s: %s\n", what, dynreg_status_message(status));
    }
    return status != DYNREG_OK;
}

int main(int argc, char **argv) {
    const int nam = argc > 1 && strcmp(argv[1], "nam") == 0;
    const int slotine_li = argc > 1 && strcmp(argv[1], "slotine_li") == 0;
    const long steps = argc > 2 ? strtol(argv[2], NULL, 10) : 2000;
    if (!nam && !slotine_li) {
        fprintf(stderr, "usage: planar2_loop nam|slotine_li [steps]\n");
        return 2;
    }
    /* The truth differs from the model's nominal lambda, which is the initial estimate. */
    const double truth[PLANAR2_NUM_PARAMS] = {3.5, 32.0};
    static planar2_nam nam_storage;
    static planar2_slotine_li sl_storage;
    int failed = 0;
    if (nam) {
        const double k1[4] = {-100.0, 0.0, 0.0, -100.0};
        const double k2[4] = {-20.0, 0.0, 0.0, -20.0};
        /* A refused configuration is a status code with a message, never a crash. */
        if (planar2_nam_init(&nam_storage, k1, k2, 50.0, PLANAR2_NOMINAL, 0.0) != DYNREG_PERIOD) {
            fprintf(stderr, "a zero period was not refused\n");
            return 1;
        }
        failed |= check(planar2_nam_init(&nam_storage, k1, k2, 50.0, PLANAR2_NOMINAL, PERIOD),
                        "planar2_nam_init");
    } else {
        const double sliding_gain[4] = {5.0, 0.0, 0.0, 5.0};
        const double kd[4] = {100.0, 0.0, 0.0, 20.0};
        const double gamma[PLANAR2_NUM_PARAMS] = {1.0, 10.0};
        failed |= check(planar2_slotine_li_init(&sl_storage, sliding_gain, kd, gamma,
                                                PLANAR2_NOMINAL, PERIOD),
                        "planar2_slotine_li_init");
    }
    if (failed) {
        return 1;
    }
    double q[PLANAR2_DOF] = {0.1, -0.1}, qd[PLANAR2_DOF] = {0.0, 0.0};
    double worst_late_error = 0.0;
    for (long k = 0; k < steps; ++k) {
        const double t = (double)k * PERIOD;
        double q_d[PLANAR2_DOF], qd_d[PLANAR2_DOF], qdd_d[PLANAR2_DOF], tau[PLANAR2_DOF];
        uint32_t flags = 0;
        reference(t, q_d, qd_d, qdd_d);
        if (nam) {
            failed |= check(planar2_nam_set_reference(&nam_storage, q_d, qd_d, qdd_d), "reference");
            failed |= check(planar2_nam_step(&nam_storage, t, q, qd, tau, &flags), "step");
        } else {
            failed |= check(planar2_slotine_li_set_reference(&sl_storage, q_d, qd_d, qdd_d),
                            "reference");
            failed |= check(planar2_slotine_li_step(&sl_storage, t, q, qd, tau, &flags), "step");
        }
        if (failed) {
            return 1;
        }
        printf("step");
        print_bits(&t, 1);
        print_bits(q, PLANAR2_DOF);
        print_bits(qd, PLANAR2_DOF);
        print_bits(q_d, PLANAR2_DOF);
        print_bits(qd_d, PLANAR2_DOF);
        print_bits(qdd_d, PLANAR2_DOF);
        print_bits(tau, PLANAR2_DOF);
        printf(" %" PRIu32 "\n", flags);
        if (k >= steps / 2) {
            const double e = fmax(fabs(q[0] - q_d[0]), fabs(q[1] - q_d[1]));
            worst_late_error = fmax(worst_late_error, e);
        }
        if (plant(truth, tau, q, qd) != 0) {
            return 1;
        }
    }
    double lambda_hat[PLANAR2_NUM_PARAMS];
    failed |= check(nam ? planar2_nam_lambda_hat(&nam_storage, lambda_hat)
                        : planar2_slotine_li_lambda_hat(&sl_storage, lambda_hat),
                    "lambda_hat");
    printf("lambda_hat");
    print_bits(lambda_hat, PLANAR2_NUM_PARAMS);
    printf("\n");
    printf("worst tracking error over the second half: %.3e rad\n", worst_late_error);
    return failed;
}
