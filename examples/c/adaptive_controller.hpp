// An adaptive joint controller for the planar2 arm shaped like a ros2_control controller
// (on_configure / on_activate / update over state and command interfaces), with no ROS
// dependency: the sampled Nam or Slotine-Li law of dynreg's C API, in storage the object owns.
// Nothing here allocates after construction, and update() is real-time safe.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include "planar2_control.h"

namespace dynreg_example {

enum class CallbackReturn { SUCCESS, FAILURE };
enum class ReturnType { OK, ERROR };

class Planar2AdaptiveController {
  public:
    using Joints = std::array<double, PLANAR2_DOF>;
    using Params = std::array<double, PLANAR2_NUM_PARAMS>;
    using Matrix = std::array<double, PLANAR2_DOF * PLANAR2_DOF>;

    enum class Law { Nam, SlotineLi };

    // What a ros2_control controller would read from its parameters.
    struct Parameters {
        Law law = Law::SlotineLi;
        double update_rate_hz = 1000.0;
        Params lambda_hat0{};  // the initial estimate
        // Nam: K = [K1 K2] of the reference filter H and the adaptation gain kappa.
        Matrix k1{}, k2{};
        double kappa = 0.0;
        // Slotine-Li: the sliding gain Lambda, K_D, the diagonal gamma of Gamma.
        Matrix sliding_gain{}, kd{};
        Params gamma{};
    };

    // State interfaces (the hardware writes them before update) and the command interface
    // (update writes it); the reference is this controller's chained input.
    Joints position{}, velocity{}, effort{};
    Joints reference_position{}, reference_velocity{}, reference_acceleration{};

    CallbackReturn on_configure(const Parameters &p) {
        law_ = p.law;
        const double period = 1.0 / p.update_rate_hz;
        const int status =
            law_ == Law::Nam
                ? planar2_nam_init(&nam_, p.k1.data(), p.k2.data(), p.kappa, p.lambda_hat0.data(),
                                   period)
                : planar2_slotine_li_init(&slotine_li_, p.sliding_gain.data(), p.kd.data(),
                                          p.gamma.data(), p.lambda_hat0.data(), period);
        return finish(status) ? CallbackReturn::SUCCESS : CallbackReturn::FAILURE;
    }

    // Restarts the law from the current state interfaces and the reference input (which the
    // law starts from: Nam's filters begin at the error between the two).
    CallbackReturn on_activate(double time) {
        const double *q_d = reference_position.data();
        const double *qd_d = reference_velocity.data();
        const double *qdd_d = reference_acceleration.data();
        int status = 0;
        if (law_ == Law::Nam) {
            status = planar2_nam_set_reference(&nam_, q_d, qd_d, qdd_d);
            if (status == DYNREG_OK) {
                status = planar2_nam_reset(&nam_, time, position.data(), velocity.data());
            }
        } else {
            status = planar2_slotine_li_set_reference(&slotine_li_, q_d, qd_d, qdd_d);
            if (status == DYNREG_OK) {
                status =
                    planar2_slotine_li_reset(&slotine_li_, time, position.data(), velocity.data());
            }
        }
        return finish(status) ? CallbackReturn::SUCCESS : CallbackReturn::FAILURE;
    }

    // One cycle at `time`: the torque for [time, time + period) into `effort`.
    ReturnType update(double time, double /* period: fixed at configure */) {
        const double *q_d = reference_position.data();
        const double *qd_d = reference_velocity.data();
        const double *qdd_d = reference_acceleration.data();
        int status = 0;
        if (law_ == Law::Nam) {
            status = planar2_nam_set_reference(&nam_, q_d, qd_d, qdd_d);
            if (status == DYNREG_OK) {
                status = planar2_nam_step(&nam_, time, position.data(), velocity.data(),
                                          effort.data(), &flags_);
            }
        } else {
            status = planar2_slotine_li_set_reference(&slotine_li_, q_d, qd_d, qdd_d);
            if (status == DYNREG_OK) {
                status = planar2_slotine_li_step(&slotine_li_, time, position.data(),
                                                 velocity.data(), effort.data(), &flags_);
            }
        }
        // A non-finite measurement gives zero torque and holds the law: report it.
        if ((flags_ & DYNREG_FLAG_INPUT_NOT_FINITE) != 0u) {
            error_ = "a joint position or velocity is not finite";
            return ReturnType::ERROR;
        }
        return finish(status) ? ReturnType::OK : ReturnType::ERROR;
    }

    Params lambda_hat() const {
        Params out{};
        if (law_ == Law::Nam) {
            planar2_nam_lambda_hat(&nam_, out.data());
        } else {
            planar2_slotine_li_lambda_hat(&slotine_li_, out.data());
        }
        return out;
    }

    std::uint32_t last_flags() const { return flags_; }
    const char *last_error() const { return error_; }

  private:
    bool finish(int status) {
        error_ = dynreg_status_message(status);
        return status == DYNREG_OK;
    }

    Law law_ = Law::SlotineLi;
    planar2_nam nam_{};
    planar2_slotine_li slotine_li_{};
    std::uint32_t flags_ = 0;
    const char *error_ = "not configured";
};

}  // namespace dynreg_example
